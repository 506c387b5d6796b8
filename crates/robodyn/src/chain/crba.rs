//! The composite-rigid-body algorithm for the joint-space inertia matrix.

use super::SerialChain;
use super::rnea::{joint_force, joint_motion};
use crate::manipulator::{Matrix, Vector};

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
            let mut f = composite[j].apply(&joint_motion(bj.joint, 1.0));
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
