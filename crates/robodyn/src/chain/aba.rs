//! The articulated-body algorithm for forward dynamics.

use nalgebra::{Matrix6, Vector6};

use super::SerialChain;
use super::rnea::joint_motion;
use crate::error::{Result, RobodynError};
use crate::manipulator::Vector;
use crate::spatial::{Force, Inertia, Motion, Transform, Vec3, skew};

type M6 = Matrix6<f64>;
type V6 = Vector6<f64>;

fn inertia6(i: &Inertia) -> M6 {
    let hx = skew(&i.h);
    let mut m = M6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&i.io);
    m.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
    m.fixed_view_mut::<3, 3>(3, 3)
        .copy_from(&(nalgebra::Matrix3::identity() * i.m));
    m
}

/// The 6 × 6 motion transform parent → child, `[[Eᵀ, 0], [−Eᵀ r×, Eᵀ]]`.
fn motion_matrix(x: &Transform) -> M6 {
    let et = x.e.transpose();
    let mut m = M6::zeros();
    m.fixed_view_mut::<3, 3>(0, 0).copy_from(&et);
    m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-et * skew(&x.r)));
    m.fixed_view_mut::<3, 3>(3, 3).copy_from(&et);
    m
}

fn motion6(m: &Motion) -> V6 {
    V6::new(m.w.x, m.w.y, m.w.z, m.v.x, m.v.y, m.v.z)
}

fn force6(f: &Force) -> V6 {
    V6::new(f.n.x, f.n.y, f.n.z, f.f.x, f.f.y, f.f.z)
}

impl<const N: usize> SerialChain<N> {
    /// Forward dynamics `q̈ = M⁻¹ (τ + F(q̇) − C q̇ − G)` by the articulated-body algorithm
    /// (Featherstone 1983; 2008, Table 7.1), armature and friction included. `O(N)`,
    /// allocation-free.
    ///
    /// # Errors
    /// [`RobodynError::NotPositiveDefinite`] if an articulated joint inertia is not positive.
    pub fn aba(&self, q: &Vector<N>, qd: &Vector<N>, tau: &Vector<N>) -> Result<Vector<N>> {
        let x = self.poses(q);
        let xm: [M6; N] = core::array::from_fn(|j| motion_matrix(&x[j]));
        let mut c = [V6::zeros(); N];
        let mut ia = [M6::zeros(); N];
        let mut pa = [V6::zeros(); N];
        let mut v_parent = Motion::zero();
        for j in 0..N {
            let b = &self.bodies[j];
            let vj = joint_motion(b.joint, qd[j]);
            let v = x[j].motion_to_child(&v_parent) + vj;
            c[j] = motion6(&v.cross_motion(&vj));
            ia[j] = inertia6(&b.inertia);
            pa[j] = force6(&v.cross_force(&b.inertia.apply(&v)));
            v_parent = v;
        }
        let axis = |j: usize| match self.bodies[j].joint {
            super::JointType::Revolute => 2,
            super::JointType::Prismatic => 5,
        };
        let mut u = [V6::zeros(); N];
        let mut d = [0.0; N];
        let mut uu = [0.0; N];
        for j in (0..N).rev() {
            let k = axis(j);
            u[j] = ia[j].column(k).into_owned();
            d[j] = u[j][k] + self.bodies[j].armature;
            if d[j].is_nan() || d[j] <= 0.0 {
                return Err(RobodynError::NotPositiveDefinite {
                    q: q.iter().copied().collect(),
                });
            }
            uu[j] = tau[j] + self.bodies[j].friction(qd[j]) - pa[j][k];
            if j > 0 {
                let ia_a = ia[j] - u[j] * u[j].transpose() / d[j];
                let pa_a = pa[j] + ia_a * c[j] + u[j] * (uu[j] / d[j]);
                let xt = xm[j].transpose();
                ia[j - 1] += xt * ia_a * xm[j];
                pa[j - 1] += xt * pa_a;
            }
        }
        let mut qdd = Vector::<N>::zeros();
        let mut a_parent = motion6(&Motion {
            w: Vec3::zeros(),
            v: -self.gravity,
        });
        for j in 0..N {
            let k = axis(j);
            let a_prime = xm[j] * a_parent + c[j];
            qdd[j] = (uu[j] - u[j].dot(&a_prime)) / d[j];
            let mut a = a_prime;
            a[k] += qdd[j];
            a_parent = a;
        }
        Ok(qdd)
    }
}
