//! Laws of mechanics for the general serial-chain algorithms, over random configurations and
//! random chains (revolute and prismatic, both DH conventions).

mod common;

use approx::assert_relative_eq;
use proptest::prelude::*;
use robodyn::chain::{DhConvention, DhLink, DhTable, JointType, SerialChain};
use robodyn::models::{puma560, twolink};
use robodyn::{Manipulator, Vector};

/// A random 4-joint chain: DH parameters, joint types, masses, centres and SPD inertias.
fn random_chain() -> impl Strategy<Value = SerialChain<4>> {
    let link = (
        (-1.0f64..1.0, -3.2f64..3.2, -0.5f64..0.5, any::<bool>()),
        (0.1f64..5.0, prop::array::uniform3(-0.3f64..0.3)),
        (prop::array::uniform3(0.01f64..1.0), prop::array::uniform3(-3.2f64..3.2)),
        (0.0f64..0.5, 0.0f64..2.0),
    )
        .prop_map(|((a, alpha, d, prismatic), (m, com), (principal, angles), (armature, viscous))| {
            // I = R diag R^T with R from three angles.
            let r = nalgebra::Rotation3::from_euler_angles(angles[0], angles[1], angles[2]);
            let i = r.matrix()
                * nalgebra::Matrix3::from_diagonal(&nalgebra::Vector3::from(principal))
                * r.matrix().transpose();
            let mut l = DhLink::revolute(a, alpha, d)
                .with_inertia(
                    m,
                    com,
                    [
                        [i[(0, 0)], i[(0, 1)], i[(0, 2)]],
                        [i[(1, 0)], i[(1, 1)], i[(1, 2)]],
                        [i[(2, 0)], i[(2, 1)], i[(2, 2)]],
                    ],
                )
                .with_motor(armature, 1.0, viscous, (0.0, 0.0));
            if prismatic {
                l.joint = JointType::Prismatic;
                l.theta = alpha * 0.5;
            }
            l
        });
    (prop::collection::vec(link, 4), any::<bool>()).prop_map(|(links, standard)| {
        DhTable {
            name: "random".into(),
            convention: if standard { DhConvention::Standard } else { DhConvention::Modified },
            links,
            gravity: [0.3, -1.0, -9.81],
        }
        .to_chain::<4>()
        .unwrap()
    })
}

fn vec4(lim: f64) -> impl Strategy<Value = Vector<4>> {
    prop::array::uniform4(-lim..lim).prop_map(Vector::<4>::from)
}

fn vec6(lim: f64) -> impl Strategy<Value = Vector<6>> {
    prop::array::uniform6(-lim..lim).prop_map(Vector::<6>::from)
}

fn eigenvalues<const N: usize>(m: &robodyn::Matrix<N>) -> nalgebra::DVector<f64> {
    nalgebra::DMatrix::from_iterator(N, N, m.iter().copied()).symmetric_eigenvalues()
}

fn check_laws<const N: usize>(
    m: &SerialChain<N>,
    q: &Vector<N>,
    qd: &Vector<N>,
    qdd: &Vector<N>,
) -> Result<(), TestCaseError> {
    // M symmetric positive definite.
    let mm = m.mass_matrix(q);
    prop_assert!((mm - mm.transpose()).abs().max() < 1e-12 * mm.abs().max());
    prop_assert!(eigenvalues(&mm).min() > 0.0);
    // Ṁ − 2C skew-symmetric (Ṁ by central differences along q̇).
    let eps = 1e-6;
    let m_dot = (m.mass_matrix(&(q + qd * eps)) - m.mass_matrix(&(q - qd * eps))) / (2.0 * eps);
    let n = m_dot - m.coriolis_matrix(q, qd) * 2.0;
    prop_assert!((n + n.transpose()).abs().max() < 1e-6 * (1.0 + mm.abs().max() * qd.abs().max()), "{n}");
    // C q̇ from the matrix equals the RNEA velocity product.
    prop_assert!(
        (m.coriolis_matrix(q, qd) * qd - m.coriolis_times_qd(q, qd)).abs().max()
            < 1e-11 * (1.0 + mm.abs().max() * qd.norm_squared())
    );
    // RNEA = M q̈ + C q̇ + G − F.
    let tau = m.inverse_dynamics(q, qd, qdd);
    let assembled = mm * qdd + m.coriolis_times_qd(q, qd) + m.gravity(q) - m.friction(qd);
    prop_assert!((tau - assembled).abs().max() < 1e-10 * (1.0 + tau.abs().max()));
    // ABA inverts RNEA and agrees with the Cholesky solve.
    let aba = m.forward_dynamics(q, qd, &tau).unwrap();
    let chol = m.forward_dynamics_cholesky(q, qd, &tau).unwrap();
    let cond = eigenvalues(&mm);
    let kappa = cond.max() / cond.min();
    prop_assert!((aba - qdd).abs().max() < 1e-12 * kappa * (1.0 + qdd.abs().max()), "ABA {aba} vs {qdd}");
    prop_assert!((aba - chol).abs().max() < 1e-12 * kappa * (1.0 + qdd.abs().max()));
    // G = ∂P/∂q.
    for j in 0..N {
        let mut e = Vector::<N>::zeros();
        e[j] = 1e-6;
        let fd = (m.potential_energy(&(q + e)) - m.potential_energy(&(q - e))) / 2e-6;
        prop_assert!((fd - m.gravity(q)[j]).abs() < 1e-6 * (1.0 + m.gravity(q).abs().max()));
    }
    Ok(())
}

proptest! {
    #[test]
    fn random_chains_obey_the_laws(m in random_chain(), q in vec4(3.0), qd in vec4(2.0), qdd in vec4(5.0)) {
        check_laws(&m, &q, &qd, &qdd)?;
    }

    #[test]
    fn puma560_6dof_obeys_the_laws(q in vec6(3.0), qd in vec6(2.0), qdd in vec6(5.0)) {
        check_laws(&puma560::rtb_6dof().unwrap(), &q, &qd, &qdd)?;
        check_laws(&puma560::akb_mdh_6dof().unwrap(), &q, &qd, &qdd)?;
    }
}

/// d/dt (½ q̇ᵀ M q̇ + P) = q̇ᵀ τ along a frictionless motion under a constant torque: the
/// energy gained equals τᵀ (q(T) − q(0)). RK4 at 0.1 ms over 0.5 s on the 6-DOF PUMA.
#[test]
fn energy_balance_along_a_simulated_motion() {
    let arm = puma560::rtb_6dof().unwrap().without_friction();
    let tau = Vector::<6>::new(3.0, -20.0, 2.0, 0.1, -0.05, 0.02);
    let energy = |q: &Vector<6>, qd: &Vector<6>| 0.5 * qd.dot(&(arm.mass_matrix(q) * qd)) + arm.potential_energy(q);
    let (q0, qd0) =
        (Vector::<6>::new(0.2, -0.4, 0.9, 0.3, 0.5, -0.2), Vector::<6>::new(1.0, -0.5, 0.3, 0.2, -0.1, 0.4));
    let e0 = energy(&q0, &qd0);
    let (q, qd) = common::simulate_constant_torque(&arm, &tau, (q0, qd0), 1e-4, 5_000);
    let work = tau.dot(&(q - q0));
    assert!((q - q0).norm() > 0.3, "the arm moved");
    assert!((energy(&q, &qd) - e0 - work).abs() < 1e-7 * (1.0 + work.abs()));
}

/// Closed forms: the planar rods (Spong) and the Feng–Yu–Man benchmark (REFERENCES.md §2.4).
#[test]
fn two_link_closed_forms() {
    let g = 9.81;
    for (q1, q2, d1, d2) in [(0.3, -1.2, 0.7, -0.4), (2.0, 0.4, -1.5, 2.2)] {
        let (q, qd) = (Vector::<2>::new(q1, q2), Vector::<2>::new(d1, d2));
        let (c2, s2, c12) = (f64::cos(q2), f64::sin(q2), f64::cos(q1 + q2));
        // Rods: l1 = 1, l2 = 0.8, m1 = 2, m2 = 1.5, lc = l/2, I = m l²/12.
        let (l1, m1, m2, lc1, lc2) = (1.0, 2.0, 1.5, 0.5, 0.4);
        let (i1, i2) = (m1 / 12.0, m2 * 0.64 / 12.0);
        let rods = twolink::planar_rods().unwrap();
        let m = rods.mass_matrix(&q);
        assert_relative_eq!(
            m[(0, 0)],
            m1 * lc1 * lc1 + i1 + m2 * (l1 * l1 + lc2 * lc2 + 2.0 * l1 * lc2 * c2) + i2,
            epsilon = 1e-13
        );
        assert_relative_eq!(m[(0, 1)], m2 * (lc2 * lc2 + l1 * lc2 * c2) + i2, epsilon = 1e-13);
        assert_relative_eq!(m[(1, 1)], m2 * lc2 * lc2 + i2, epsilon = 1e-13);
        let h = -m2 * l1 * lc2 * s2;
        let c = rods.coriolis_matrix(&q, &qd);
        assert_relative_eq!(c, robodyn::Matrix::<2>::new(h * d2, h * (d1 + d2), -h * d1, 0.0), epsilon = 1e-13);
        let gv = rods.gravity(&q);
        assert_relative_eq!(gv[0], (m1 * lc1 + m2 * l1) * g * q1.cos() + m2 * lc2 * g * c12, epsilon = 1e-12);
        assert_relative_eq!(gv[1], m2 * lc2 * g * c12, epsilon = 1e-12);

        // Feng–Yu–Man: point masses m1 = 0.5, m2 = 1.5 at r1 = 1, r2 = 0.8, J1 = J2 = 5.
        let (m1, m2, r1, r2, j) = (0.5, 1.5, 1.0, 0.8, 5.0);
        let fym = twolink::feng2002().unwrap();
        let m = fym.mass_matrix(&q);
        assert_relative_eq!(
            m[(0, 0)],
            (m1 + m2) * r1 * r1 + m2 * r2 * r2 + 2.0 * m2 * r1 * r2 * c2 + j,
            epsilon = 1e-13
        );
        assert_relative_eq!(m[(0, 1)], m2 * r2 * r2 + m2 * r1 * r2 * c2, epsilon = 1e-13);
        assert_relative_eq!(m[(1, 1)], m2 * r2 * r2 + j, epsilon = 1e-13);
        let b = fym.coriolis_times_qd(&q, &qd);
        assert_relative_eq!(b[0], -m2 * r1 * r2 * s2 * (d2 * d2 + 2.0 * d1 * d2), epsilon = 1e-13);
        assert_relative_eq!(b[1], m2 * r1 * r2 * s2 * d1 * d1, epsilon = 1e-13);
        let gv = fym.gravity(&q);
        assert_relative_eq!(gv[0], (m1 + m2) * r1 * g * q1.cos() + m2 * r2 * g * c12, epsilon = 1e-12);
        assert_relative_eq!(gv[1], m2 * r2 * g * c12, epsilon = 1e-12);
    }
}
