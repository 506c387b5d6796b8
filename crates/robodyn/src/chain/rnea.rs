//! Recursive Newton–Euler inverse dynamics, gravity and velocity-product torques, and the
//! Christoffel Coriolis matrix.

use super::frame::JointFrame;
use super::{JointType, SerialChain};
use crate::manipulator::{Matrix, Vector};
use crate::spatial::{Force, Motion, Vec3};

/// The joint's motion subspace `S q̇` in body coordinates.
#[inline]
pub(super) fn joint_motion(joint: JointType, rate: f64) -> Motion {
    match joint {
        JointType::Revolute => Motion { w: Vec3::new(0.0, 0.0, rate), v: Vec3::zeros() },
        JointType::Prismatic => Motion { w: Vec3::zeros(), v: Vec3::new(0.0, 0.0, rate) },
    }
}

/// `Sᵀ f`: the joint-axis component of a body force.
#[inline]
pub(super) fn joint_force(joint: JointType, f: &Force) -> f64 {
    match joint {
        JointType::Revolute => f.n.z,
        JointType::Prismatic => f.f.z,
    }
}

impl<const N: usize> SerialChain<N> {
    /// RNEA on precomputed joint transforms: `M q̈ + C q̇ (+ G)`, armature included, no friction.
    fn rnea_with_frames(&self, x: &[JointFrame<'_>; N], qd: &Vector<N>, qdd: &Vector<N>, gravity: bool) -> Vector<N> {
        let mut f = [Force::zero(); N];
        let mut v_parent = Motion::zero();
        let mut a_parent = Motion { w: Vec3::zeros(), v: if gravity { -self.gravity } else { Vec3::zeros() } };
        for j in 0..N {
            let b = &self.bodies[j];
            let vj_joint = joint_motion(b.joint, qd[j]);
            let v = x[j].motion_to_child(&v_parent) + vj_joint;
            let a = x[j].motion_to_child(&a_parent) + joint_motion(b.joint, qdd[j]) + v.cross_motion(&vj_joint);
            let momentum = b.inertia.apply(&v);
            f[j] = b.inertia.apply(&a) + v.cross_force(&momentum);
            v_parent = v;
            a_parent = a;
        }
        let mut tau = Vector::<N>::zeros();
        for j in (0..N).rev() {
            let b = &self.bodies[j];
            tau[j] = joint_force(b.joint, &f[j]) + b.armature * qdd[j];
            if j > 0 {
                let fp = x[j].force_to_parent(&f[j]);
                f[j - 1] += fp;
            }
        }
        tau
    }

    /// `M q̈ + C q̇ (+ G if gravity)`, armature included, friction excluded.
    pub(super) fn rnea_core(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>, gravity: bool) -> Vector<N> {
        self.rnea_with_frames(&self.frames(q), qd, qdd, gravity)
    }

    /// Inverse dynamics by the recursive Newton–Euler algorithm (Luh, Walker & Paul 1980;
    /// Featherstone 2008, Table 5.1): `τ = M q̈ + C q̇ + G − F(q̇)`, armature and friction
    /// included. `O(N)`, allocation-free.
    pub fn rnea(&self, q: &Vector<N>, qd: &Vector<N>, qdd: &Vector<N>) -> Vector<N> {
        let mut tau = self.rnea_core(q, qd, qdd, true);
        for j in 0..N {
            tau[j] -= self.bodies[j].friction(qd[j]);
        }
        tau
    }

    /// Gravity torque `G(q)`: the RNEA with `q̇ = q̈ = 0` (velocities skipped).
    pub fn gravity_torque(&self, q: &Vector<N>) -> Vector<N> {
        let x = self.frames(q);
        let mut f = [Force::zero(); N];
        let mut a_parent = Motion { w: Vec3::zeros(), v: -self.gravity };
        for j in 0..N {
            let a = x[j].motion_to_child(&a_parent);
            f[j] = self.bodies[j].inertia.apply(&a);
            a_parent = a;
        }
        let mut tau = Vector::<N>::zeros();
        for j in (0..N).rev() {
            tau[j] = joint_force(self.bodies[j].joint, &f[j]);
            if j > 0 {
                let fp = x[j].force_to_parent(&f[j]);
                f[j - 1] += fp;
            }
        }
        tau
    }

    /// The Christoffel Coriolis matrix, `C_ij = Σ_k Γ_ijk q̇_k`, by polarization of the
    /// velocity-product torque `b(x) = C(q, x) x` (quadratic in `x`):
    /// `C e_j = ½ [b(q̇ + e_j) − b(q̇) − b(e_j)]`. `2N + 1` velocity passes on shared poses.
    /// `Ṁ − 2C` is skew-symmetric.
    pub fn coriolis_by_polarization(&self, q: &Vector<N>, qd: &Vector<N>) -> Matrix<N> {
        let x = self.frames(q);
        let zero = Vector::<N>::zeros();
        let b_qd = self.rnea_with_frames(&x, qd, &zero, false);
        let mut c = Matrix::<N>::zeros();
        for j in 0..N {
            let mut e = Vector::<N>::zeros();
            e[j] = 1.0;
            let b_e = self.rnea_with_frames(&x, &e, &zero, false);
            e += qd;
            let b_sum = self.rnea_with_frames(&x, &e, &zero, false);
            c.set_column(j, &((b_sum - b_qd - b_e) * 0.5));
        }
        c
    }
}
