//! Shared helpers of the robodyn tests.

use robodyn::{Manipulator, Vector};

/// Integrates `q̈ = FD(q, q̇, τ)` under a constant torque by classical RK4 (`steps` steps of
/// `h`) and returns the final state.
pub fn simulate_constant_torque<const N: usize>(
    arm: &dyn Manipulator<N>,
    tau: &Vector<N>,
    (mut q, mut qd): (Vector<N>, Vector<N>),
    h: f64,
    steps: usize,
) -> (Vector<N>, Vector<N>) {
    let f = |q: &Vector<N>, qd: &Vector<N>| (*qd, arm.forward_dynamics(q, qd, tau).unwrap());
    for _ in 0..steps {
        let (k1q, k1v) = f(&q, &qd);
        let (k2q, k2v) = f(&(q + k1q * (h / 2.0)), &(qd + k1v * (h / 2.0)));
        let (k3q, k3v) = f(&(q + k2q * (h / 2.0)), &(qd + k2v * (h / 2.0)));
        let (k4q, k4v) = f(&(q + k3q * h), &(qd + k3v * h));
        q += (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0);
        qd += (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0);
    }
    (q, qd)
}
