//! A two-link planar arm from URDF text: its mass matrix M(q) against the textbook closed form,
//! and its forward dynamics (the accelerations a torque gives at rest, and a second of motion).
//!
//! Each link is a uniform rod of length `l` and mass `m` about its centre (`I = m l² / 12`),
//! the joints turn about z, so gravity (along −z) does no work. For such an arm
//!
//! ```text
//! M11 = I1 + I2 + m1 c1² + m2 (l1² + c2² + 2 l1 c2 cos q2)
//! M12 = I2 + m2 (c2² + l1 c2 cos q2)
//! M22 = I2 + m2 c2²                      (c = l / 2)
//! ```
//!
//! ```sh
//! cargo run -p robodyn --features urdf --example urdf_arm
//! ```
#![allow(clippy::print_stdout)] // an example prints its results

use robodyn::urdf::chain_from_urdf;
use robodyn::{Manipulator, Vector};

const L1: f64 = 1.0;
const M1: f64 = 2.0;
const L2: f64 = 0.8;
const M2: f64 = 1.5;

fn urdf() -> String {
    let link = |name: &str, m: f64, l: f64| {
        let i = m * l * l / 12.0;
        format!(
            r#"<link name="{name}"><inertial><origin xyz="{c} 0 0"/><mass value="{m}"/><inertia ixx="0" ixy="0" ixz="0" iyy="{i}" iyz="0" izz="{i}"/></inertial></link>"#,
            c = l / 2.0
        )
    };
    format!(
        r#"<robot name="planar-rr"><link name="base"/>
        <joint name="shoulder" type="continuous"><parent link="base"/><child link="upper"/><axis xyz="0 0 1"/></joint>{}
        <joint name="elbow" type="continuous"><parent link="upper"/><child link="fore"/><origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/></joint>{}
        </robot>"#,
        link("upper", M1, L1),
        link("fore", M2, L2)
    )
}

/// The closed-form mass matrix at elbow angle `q2`.
fn closed_form(q2: f64) -> [[f64; 2]; 2] {
    let (i1, i2) = (M1 * L1 * L1 / 12.0, M2 * L2 * L2 / 12.0);
    let (c1, c2) = (L1 / 2.0, L2 / 2.0);
    let m11 = i1 + i2 + M1 * c1 * c1 + M2 * (L1 * L1 + c2 * c2 + 2.0 * L1 * c2 * q2.cos());
    let m12 = i2 + M2 * (c2 * c2 + L1 * c2 * q2.cos());
    [[m11, m12], [m12, i2 + M2 * c2 * c2]]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = chain_from_urdf::<2>(&urdf())?;
    println!("{}: {} joints", arm.name(), arm.dof());
    let mut worst: f64 = 0.0;
    for q2 in [0.0, 0.5, 1.5, 3.0] {
        let q = Vector::<2>::new(0.3, q2);
        let m = arm.mass_matrix(&q);
        let want = closed_form(q2);
        for i in 0..2 {
            for j in 0..2 {
                worst = worst.max((m[(i, j)] - want[i][j]).abs());
            }
        }
        println!("q2 = {q2:>4}: M = [[{:.6}, {:.6}], [{:.6}, {:.6}]]", m[(0, 0)], m[(0, 1)], m[(1, 0)], m[(1, 1)]);
    }
    println!("largest |M − closed form| = {worst:.1e}");
    // At rest C q̇ = 0 and g = 0: q̈ = M⁻¹ τ.
    let (q, tau) = (Vector::<2>::new(0.3, 0.5), Vector::<2>::new(1.0, -0.5));
    let qdd = arm.forward_dynamics(&q, &Vector::zeros(), &tau)?;
    let residual = arm.mass_matrix(&q) * qdd - tau;
    println!(
        "q̈ at rest under τ = [1, −0.5] N·m: [{:.6}, {:.6}] rad/s² (|M q̈ − τ| = {:.1e})",
        qdd[0],
        qdd[1],
        residual.norm()
    );
    // A second of free motion from a spin of the shoulder (semi-implicit Euler, 1 ms): the
    // kinetic energy ½ q̇ᵀ M q̇ is conserved.
    let (mut q, mut qd) = (Vector::<2>::new(0.0, 0.5), Vector::<2>::new(2.0, 0.0));
    let energy = |q: &Vector<2>, qd: &Vector<2>| 0.5 * qd.dot(&(arm.mass_matrix(q) * qd));
    let e0 = energy(&q, &qd);
    for _ in 0..1000 {
        qd += arm.forward_dynamics(&q, &qd, &Vector::zeros())? * 1e-3;
        q += qd * 1e-3;
    }
    let drift = (energy(&q, &qd) - e0).abs() / e0;
    println!("after 1 s: q = [{:.4}, {:.4}] rad, energy drift {drift:.1e}", q[0], q[1]);
    if worst > 1e-12 || residual.norm() > 1e-12 || drift > 1e-2 {
        return Err(format!("M error {worst:e}, residual {:e}, energy drift {drift:e}", residual.norm()).into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// `cargo test` runs the example (its `[[example]]` has `test = true`): CI checks it so.
    #[test]
    fn the_example_succeeds() {
        assert!(super::main().is_ok());
    }
}
