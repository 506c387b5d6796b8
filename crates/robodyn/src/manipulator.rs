//! The manipulator-model trait: the seam between dynamics and everything that uses it.

use alloc::vec::Vec;

use nalgebra::{SMatrix, SVector};

use crate::error::{Result, RobodynError};

/// Joint-space vector of an `N`-joint arm (rad, rad/s, rad/s², N·m per entry).
pub type Vector<const N: usize> = SVector<f64, N>;
/// Joint-space `N × N` matrix.
pub type Matrix<const N: usize> = SMatrix<f64, N, N>;

/// Rigid-body dynamics of an `N`-joint serial manipulator,
///
/// ```text
/// M(q) q̈ + C(q, q̇) q̇ + G(q) = τ
/// ```
///
/// Units are SI: `q` in rad, `q̇` in rad/s, `q̈` in rad/s², torques in N·m, `M` in kg·m².
/// `C` is the Christoffel-symbol Coriolis matrix, for which `Ṁ − 2C` is skew-symmetric;
/// `G` is the torque that holds the arm still against gravity. Friction and disturbances
/// are not part of this trait: they belong to the plant that uses the model.
///
/// All methods take `&self` and return fixed-size values: they never allocate.
pub trait Manipulator<const N: usize> {
    /// Name of the model, including which parameter set it uses.
    fn name(&self) -> &str;

    /// Degrees of freedom (the number of joints, `N`).
    fn dof(&self) -> usize {
        N
    }

    /// Joint-space inertia matrix `M(q)`, symmetric positive definite (kg·m²).
    fn mass_matrix(&self, q: &Vector<N>) -> Matrix<N>;

    /// Coriolis/centripetal matrix `C(q, q̇)` (Christoffel form; N·m·s/rad).
    fn coriolis_matrix(&self, q: &Vector<N>, qd: &Vector<N>) -> Matrix<N>;

    /// Velocity-product torque `C(q, q̇) q̇` (N·m).
    fn coriolis_times_qd(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
        self.coriolis_matrix(q, qd) * qd
    }

    /// Gravity torque `G(q)` (N·m).
    fn gravity(&self, q: &Vector<N>) -> Vector<N>;

    /// `C(q, q̇) q̇ + G(q)` (N·m), the torque that holds the motion against Coriolis,
    /// centrifugal and gravity terms. Models that can compute both in one pass override it.
    fn nonlinear_effects(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
        self.coriolis_times_qd(q, qd) + self.gravity(q)
    }

    /// Physically impossible parameters of the model (zero masses, inertias that break the
    /// triangle inequality), found by checking its bodies; empty when none are known (the
    /// default, for models without bodies such as closed forms). Not for hot paths: it
    /// allocates.
    fn physical_issues(&self) -> Vec<crate::chain::PhysicalIssue> {
        Vec::new()
    }

    /// The torque that joint friction applies at velocity `q̇` (N·m; opposes the motion).
    /// Zero unless the model has friction.
    fn friction(&self, qd: &Vector<N>) -> Vector<N> {
        let _ = qd;
        Vector::zeros()
    }

    /// Inverse dynamics `τ = M q̈ + C q̇ + G − F(q̇)` (N·m).
    fn inverse_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Vector<N> {
        self.mass_matrix(q) * qdd + self.coriolis_times_qd(q, qd) + self.gravity(q) - self.friction(qd)
    }

    /// Forward dynamics `q̈ = M⁻¹ (τ + F(q̇) − C q̇ − G)` (rad/s²), by a Cholesky solve.
    ///
    /// # Errors
    /// [`RobodynError::NonFinite`] if an entry of `q`, `q̇` or `τ` is NaN or infinite, or if
    /// the result `q̈` is not finite (finite but extreme states overflow: `what = "qdd"`);
    /// [`RobodynError::NotPositiveDefinite`] if `M(q)` cannot be factored.
    fn forward_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>> {
        self.forward_dynamics_cholesky(q, qd, tau)
    }

    /// Forward dynamics by a Cholesky solve of `M(q)` (the default of
    /// [`forward_dynamics`](Manipulator::forward_dynamics); models with a faster algorithm
    /// override that one and keep this for comparison).
    ///
    /// # Errors
    /// As [`forward_dynamics`](Manipulator::forward_dynamics).
    fn forward_dynamics_cholesky(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>> {
        check_finite("q", q)?;
        check_finite("qd", qd)?;
        check_finite("tau", tau)?;
        let rhs = tau + self.friction(qd) - self.coriolis_times_qd(q, qd) - self.gravity(q);
        let qdd = solve_spd(&self.mass_matrix(q), &rhs).ok_or(RobodynError::NotPositiveDefinite { dof: N })?;
        check_finite("qdd", &qdd)?;
        Ok(qdd)
    }
}

/// Checks that every entry of `v` is finite.
///
/// # Errors
/// [`RobodynError::NonFinite`] naming the first offending entry.
pub fn check_finite<const N: usize>(what: &'static str, v: &Vector<N>) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(RobodynError::NonFinite { what, index, value: v[index] }),
        None => Ok(()),
    }
}

/// Solves `A x = b` for a symmetric positive definite `A` by Cholesky; `None` if `A` is not SPD.
///
/// nalgebra's fixed-size Cholesky: measured on this project's machine it solves a 3 × 3 system
/// in 66 ns and a 6 × 6 one in 206 ns, 6.4× and 2.2× faster than faer's dynamic-size LLᵀ (which
/// also allocates), so faer is not used for these sizes.
pub fn solve_spd<const N: usize>(a: &Matrix<N>, b: &Vector<N>) -> Option<Vector<N>> {
    a.cholesky().map(|c| c.solve(b))
}

/// The Christoffel-symbol Coriolis matrix from the partial derivatives of `M`,
/// `dm[k] = ∂M/∂q_k`:
///
/// ```text
/// C_ij = ½ Σ_k (∂M_ij/∂q_k + ∂M_ik/∂q_j − ∂M_jk/∂q_i) q̇_k  =  ½ (Ṁ + P − Pᵀ),
/// P[:, j] = (∂M/∂q_j) q̇,   Ṁ = Σ_k q̇_k ∂M/∂q_k
/// ```
///
/// so that `Ṁ − 2C = Pᵀ − P` is skew-symmetric by construction.
pub fn christoffel_coriolis<const N: usize>(dm: &[Matrix<N>; N], qd: &Vector<N>) -> Matrix<N> {
    let mut m_dot = Matrix::<N>::zeros();
    let mut p = Matrix::<N>::zeros();
    for (j, dmj) in dm.iter().enumerate() {
        m_dot += dmj * qd[j];
        p.set_column(j, &(dmj * qd));
    }
    (m_dot + p - p.transpose()) * 0.5
}

macro_rules! forward_manipulator {
    ($($ptr:ty),*) => {$(
        impl<const N: usize, T: Manipulator<N> + ?Sized> Manipulator<N> for $ptr {
            fn name(&self) -> &str {
                (**self).name()
            }
            fn mass_matrix(&self, q: &Vector<N>) -> Matrix<N> {
                (**self).mass_matrix(q)
            }
            fn coriolis_matrix(&self, q: &Vector<N>, qd: &Vector<N>) -> Matrix<N> {
                (**self).coriolis_matrix(q, qd)
            }
            fn coriolis_times_qd(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
                (**self).coriolis_times_qd(q, qd)
            }
            fn gravity(&self, q: &Vector<N>) -> Vector<N> {
                (**self).gravity(q)
            }
            fn friction(&self, qd: &Vector<N>) -> Vector<N> {
                (**self).friction(qd)
            }
            fn physical_issues(&self) -> Vec<crate::chain::PhysicalIssue> {
                (**self).physical_issues()
            }
            fn nonlinear_effects(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
                (**self).nonlinear_effects(q, qd)
            }
            fn inverse_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Vector<N> {
                (**self).inverse_dynamics(q, qd, qdd)
            }
            fn forward_dynamics(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>> {
                (**self).forward_dynamics(q, qd, tau)
            }
            fn forward_dynamics_cholesky(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>> {
                (**self).forward_dynamics_cholesky(q, qd, tau)
            }
        }
    )*};
}

forward_manipulator!(&T, alloc::boxed::Box<T>, alloc::sync::Arc<T>);
