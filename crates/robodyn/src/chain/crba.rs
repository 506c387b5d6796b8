//! The composite-rigid-body algorithm for the joint-space inertia matrix.

use super::SerialChain;
use super::rnea::joint_force;
use crate::chain::JointType;
use crate::manipulator::{Matrix, Vector};
use crate::spatial::{Force, Inertia, Vec3};

/// `I S`: the force of a composite inertia moving with unit rate about (along) the joint's
/// `z` axis, read off its columns (`I` applied to `S = (e_z; 0)` or `(0; e_z)` without the
/// products by zero).
#[inline(always)]
fn joint_column(i: &Inertia, joint: JointType) -> Force {
    let h = &i.h;
    match joint {
        // n = I_o e_z, f = e_z × h.
        JointType::Revolute => {
            Force { n: Vec3::new(i.io[(0, 2)], i.io[(1, 2)], i.io[(2, 2)]), f: Vec3::new(-h.y, h.x, 0.0) }
        }
        // n = h × e_z, f = m e_z.
        JointType::Prismatic => Force { n: Vec3::new(h.y, -h.x, 0.0), f: Vec3::new(0.0, 0.0, i.m) },
    }
}

impl<const N: usize> SerialChain<N> {
    /// `M(q)` by the composite-rigid-body algorithm (Walker & Orin 1982; Featherstone 2008,
    /// Table 6.2), armature on the diagonal. `O(N²)`, allocation-free.
    pub fn crba(&self, q: &Vector<N>) -> Matrix<N> {
        let x = self.frames(q);
        let mut composite: [_; N] = core::array::from_fn(|j| self.bodies[j].inertia);
        for j in (1..N).rev() {
            let up = x[j].inertia_to_parent(&composite[j]);
            composite[j - 1] += up;
        }
        let mut m = Matrix::<N>::zeros();
        for j in 0..N {
            let bj = &self.bodies[j];
            let mut f = joint_column(&composite[j], bj.joint);
            m[(j, j)] = joint_force(bj.joint, &f) + bj.armature;
            for k in (0..j).rev() {
                f = x[k + 1].force_to_parent(&f);
                let mkj = joint_force(self.bodies[k].joint, &f);
                m[(k, j)] = mkj;
                m[(j, k)] = mkj;
            }
        }
        m
    }
}
