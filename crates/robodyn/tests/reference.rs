//! Every field of every case of `tests/data/manipulators.json`, every model and variant.

use robodyn::chain::SerialChain;
use robodyn::models::{puma560, twolink};
use robodyn::{Manipulator, Matrix, Vector};
use serde_json::Value;

fn reference() -> Value {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/data/manipulators.json");
    serde_json::from_str(&std::fs::read_to_string(path).expect("reference file")).expect("valid JSON")
}

fn vector<const N: usize>(v: &Value) -> Vector<N> {
    let xs: Vec<f64> = v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect();
    assert_eq!(xs.len(), N);
    Vector::<N>::from_column_slice(&xs)
}

fn matrix<const N: usize>(v: &Value) -> Matrix<N> {
    let rows = v.as_array().unwrap();
    Matrix::<N>::from_fn(|i, j| rows[i][j].as_f64().unwrap())
}

fn close(what: &str, got: f64, want: f64, tol: f64) {
    assert!((got - want).abs() <= tol, "{what}: {got} vs {want} (diff {:e})", (got - want).abs());
}

/// Checks one model against its cases; `fd_rel` is the relative tolerance of forward dynamics.
fn check<const N: usize>(name: &str, model: &SerialChain<N>, fd_rel: f64) -> usize {
    let doc = reference();
    let cases = doc["cases"][name].as_array().unwrap_or_else(|| panic!("no cases for {name}"));
    let mut checked = 0;
    for case in cases {
        let label = case["label"].as_str().unwrap();
        let (q, qd, qdd, tau_test) = (
            vector::<N>(&case["q"]),
            vector::<N>(&case["qd"]),
            vector::<N>(&case["qdd"]),
            vector::<N>(&case["tau_test"]),
        );
        // Forward kinematics (variant independent).
        let t = model.end_frame(&q).to_homogeneous();
        for i in 0..4 {
            for j in 0..4 {
                close(&format!("{name} {label} T0n[{i}][{j}]"), t[i][j], case["T0n"][i][j].as_f64().unwrap(), 1e-12);
            }
        }
        for (variant, m) in [("rigid", model.rigid()), ("motor", model.without_friction()), ("full", model.clone())] {
            let Some(r) = case.get(variant) else { continue };
            let tag = |field: &str| format!("{name} {label} {variant} {field}");
            let (mm, c, cqd, g, fr, tau) = (
                m.mass_matrix(&q),
                m.coriolis_matrix(&q, &qd),
                m.coriolis_times_qd(&q, &qd),
                m.gravity(&q),
                m.friction(&qd),
                m.inverse_dynamics(&q, &qd, &qdd),
            );
            let (rm, rc) = (matrix::<N>(&r["M"]), matrix::<N>(&r["C"]));
            for i in 0..N {
                for j in 0..N {
                    close(&tag(&format!("M[{i}][{j}]")), mm[(i, j)], rm[(i, j)], 1e-12);
                    close(&tag(&format!("C[{i}][{j}]")), c[(i, j)], rc[(i, j)], 1e-12);
                }
                close(&tag(&format!("Cqd[{i}]")), cqd[i], vector::<N>(&r["Cqd"])[i], 1e-12);
                close(&tag(&format!("G[{i}]")), g[i], vector::<N>(&r["G"])[i], 1e-12);
                close(&tag(&format!("friction[{i}]")), fr[i], vector::<N>(&r["friction"])[i], 1e-12);
                close(&tag(&format!("tau[{i}]")), tau[i], vector::<N>(&r["tau"])[i], 1e-12);
            }
            let want = vector::<N>(&r["qdd_fd"]);
            for (label_fd, got) in [
                ("ABA", m.forward_dynamics(&q, &qd, &tau_test).unwrap()),
                ("Cholesky", m.forward_dynamics_cholesky(&q, &qd, &tau_test).unwrap()),
            ] {
                let scale = want.abs().max().max(1.0);
                for i in 0..N {
                    close(&tag(&format!("qdd_fd[{i}] ({label_fd})")), got[i], want[i], fd_rel * scale);
                }
            }
            checked += 1;
        }
    }
    checked
}

#[test]
fn puma560_rtb_consensus() {
    assert_eq!(check("puma560_6dof", &puma560::rtb_6dof().unwrap(), 1e-9), 9);
    assert_eq!(check("puma560_3dof_links123", &puma560::rtb_3dof_links123().unwrap(), 1e-12), 9);
    assert_eq!(check("puma560_3dof_wrist_locked", &puma560::rtb_3dof_wrist_locked().unwrap(), 1e-12), 9);
}

#[test]
fn puma560_akb_link_table() {
    assert_eq!(check("puma560akb_mdh_6dof", &puma560::akb_mdh_6dof().unwrap(), 1e-9), 6);
    assert_eq!(check("puma560akb_mdh_3dof_wrist_locked", &puma560::akb_mdh_3dof_wrist_locked().unwrap(), 1e-12), 6);
}

#[test]
fn twolink_planar_rods() {
    assert_eq!(check("twolink_planar", &twolink::planar_rods().unwrap(), 1e-12), 3);
}

/// The lumped link 3 of the wrist-locked arms: mass, centre of mass and inertia in frame 3.
#[test]
fn wrist_locked_lumped_link() {
    let doc = reference();
    for (key, model) in [
        ("puma560_3dof_wrist_locked", puma560::rtb_3dof_wrist_locked().unwrap()),
        ("puma560akb_mdh_3dof_wrist_locked", puma560::akb_mdh_3dof_wrist_locked().unwrap()),
    ] {
        let want = &doc["lumped_link3_wrist_locked"][key];
        let body = &model.bodies()[2];
        // Express the body-frame inertia in the conventional link frame 3.
        let inertia = body.inertia.to_parent(&body.distal.inverse());
        close(&format!("{key} m"), inertia.m, want["m"].as_f64().unwrap(), 1e-12);
        let c = inertia.com();
        let ic = inertia.inertia_about_com();
        for i in 0..3 {
            close(&format!("{key} r[{i}]"), c[i], want["r"][i].as_f64().unwrap(), 1e-12);
            for j in 0..3 {
                close(&format!("{key} I[{i}][{j}]"), ic[(i, j)], want["I_about_com"][i][j].as_f64().unwrap(), 1e-12);
            }
        }
    }
}
