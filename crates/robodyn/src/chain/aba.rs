//! The articulated-body algorithm for forward dynamics.

use super::frame::Articulated;
use super::rnea::{joint_force, joint_motion};
use super::{JointType, SerialChain};
use crate::error::{Result, RobodynError};
use crate::manipulator::Vector;
use crate::spatial::{Force, Motion, Vec3};

/// `U = I_A S`: the column of the articulated inertia along the joint axis.
#[inline(always)]
fn axis_column(ia: &Articulated, joint: JointType) -> Force {
    match joint {
        // S = (e_z, 0): n = A e_z, f = Bᵀ e_z.
        JointType::Revolute => Force { n: ia.a.column(2).into(), f: ia.b.row(2).transpose() },
        // S = (0, e_z): n = B e_z, f = C e_z.
        JointType::Prismatic => Force { n: ia.b.column(2).into(), f: ia.c.column(2).into() },
    }
}

impl<const N: usize> SerialChain<N> {
    /// Forward dynamics `q̈ = M⁻¹ (τ + F(q̇) − C q̇ − G)` by the articulated-body algorithm
    /// (Featherstone 1983; 2008, Table 7.1), armature and friction included. `O(N)`,
    /// allocation-free.
    ///
    /// # Errors
    /// [`RobodynError::NotPositiveDefinite`] if an articulated joint inertia is not positive.
    pub fn aba(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>> {
        let x = self.frames(q);
        let mut c = [Motion::zero(); N];
        let mut ia = [Articulated::default(); N];
        let mut pa = [Force::zero(); N];
        let mut v_parent = Motion::zero();
        for j in 0..N {
            let b = &self.bodies[j];
            let vj = joint_motion(b.joint, qd[j]);
            let v = x[j].motion_to_child(&v_parent) + vj;
            c[j] = v.cross_motion(&vj);
            ia[j] = Articulated::from_inertia(&b.inertia);
            pa[j] = v.cross_force(&b.inertia.apply(&v));
            v_parent = v;
        }
        let mut u = [Force::zero(); N];
        let mut d = [0.0; N];
        let mut uu = [0.0; N];
        for j in (0..N).rev() {
            let b = &self.bodies[j];
            u[j] = axis_column(&ia[j], b.joint);
            d[j] = joint_force(b.joint, &u[j]) + b.armature;
            if d[j].is_nan() || d[j] <= 0.0 {
                return Err(RobodynError::NotPositiveDefinite { dof: N });
            }
            uu[j] = tau[j] + b.friction(qd[j]) - joint_force(b.joint, &pa[j]);
            if j > 0 {
                let (un, uf) = (u[j].n, u[j].f);
                let inv = 1.0 / d[j];
                let reduced = Articulated {
                    a: ia[j].a - un * un.transpose() * inv,
                    b: ia[j].b - un * uf.transpose() * inv,
                    c: ia[j].c - uf * uf.transpose() * inv,
                };
                let ic = reduced.apply(&c[j]);
                let pa_a = Force { n: pa[j].n + ic.n + un * (uu[j] * inv), f: pa[j].f + ic.f + uf * (uu[j] * inv) };
                let up = x[j].articulated_to_parent(&reduced);
                ia[j - 1] += up;
                let fp = x[j].force_to_parent(&pa_a);
                pa[j - 1] += fp;
            }
        }
        let mut qdd = Vector::<N>::zeros();
        let mut a_parent = Motion { w: Vec3::zeros(), v: -self.gravity };
        for j in 0..N {
            let b = &self.bodies[j];
            let a_prime = x[j].motion_to_child(&a_parent) + c[j];
            let ua = u[j].n.dot(&a_prime.w) + u[j].f.dot(&a_prime.v);
            qdd[j] = (uu[j] - ua) / d[j];
            a_parent = a_prime + joint_motion(b.joint, qdd[j]);
        }
        Ok(qdd)
    }
}
