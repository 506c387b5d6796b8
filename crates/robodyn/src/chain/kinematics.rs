//! Forward kinematics of the link frames.

use super::SerialChain;
use crate::manipulator::Vector;
use crate::spatial::Transform;

impl<const N: usize> SerialChain<N> {
    /// World poses of the conventional link frames (DH frame `j` for DH models; the joint's
    /// child frame for URDF models), base first.
    pub fn link_frames(&self, q: &Vector<N>) -> [Transform; N] {
        let mut out = [Transform::identity(); N];
        let mut body = self.base;
        for (j, o) in out.iter_mut().enumerate() {
            body = body.compose(&self.bodies[j].pose(q[j]));
            *o = body.compose(&self.bodies[j].distal);
        }
        out
    }

    /// World pose of the tool frame.
    pub fn end_frame(&self, q: &Vector<N>) -> Transform {
        match self.link_frames(q).last() {
            Some(last) => last.compose(&self.tool),
            None => self.base.compose(&self.tool),
        }
    }
}

impl<const N: usize> SerialChain<N> {
    /// Potential energy `P(q) = −Σ_j m_j g · c_j(q)` (J), centres of mass in the base frame;
    /// `G(q) = ∂P/∂q`.
    pub fn potential_energy(&self, q: &Vector<N>) -> f64 {
        let mut pose = crate::spatial::Transform::identity();
        let mut p = 0.0;
        for (j, b) in self.bodies.iter().enumerate() {
            pose = pose.compose(&b.pose(q[j]));
            let c = pose.point(&b.inertia.com());
            p -= b.inertia.m * self.gravity.dot(&c);
        }
        p
    }
}
