//! Computed-torque PD control, the classic model-based baseline.

use robodyn::{Manipulator, Vector};

use crate::controller::{Controller, SampleClock};
use crate::error::{Result, finite_entries, positive, positive_entries};
use crate::reference::ReferenceSample;

/// Computed-torque (inverse-dynamics) PD control:
///
/// ```text
/// τ = M(q) (q̈_d − Kd ė − Kp e) + C(q, q̇) q̇ + G(q)
/// ```
///
/// With an exact model and no disturbance the error obeys `ë + Kd ė + Kp e = 0`.
pub struct ComputedTorque<M, const N: usize> {
    model: M,
    kp: Vector<N>,
    kd: Vector<N>,
    clock: SampleClock,
}

impl<M: Manipulator<N>, const N: usize> ComputedTorque<M, N> {
    /// Gains `Kp` (1/s²) and `Kd` (1/s) as diagonals, control period `ts` (s).
    ///
    /// # Errors
    /// A gain or `ts` that is not finite and positive.
    pub fn new(model: M, kp: Vector<N>, kd: Vector<N>, ts: f64) -> Result<Self> {
        positive_entries("kp", &kp)?;
        positive_entries("kd", &kd)?;
        positive("ts", ts)?;
        Ok(Self {
            model,
            kp,
            kd,
            clock: SampleClock::new(ts),
        })
    }

    /// Critically damped gains for a closed-loop natural frequency `omega` (rad/s):
    /// `Kp = ω²`, `Kd = 2ω`.
    ///
    /// # Errors
    /// As [`ComputedTorque::new`].
    pub fn critically_damped(model: M, omega: f64, ts: f64) -> Result<Self> {
        Self::new(model, Vector::repeat(omega * omega), Vector::repeat(2.0 * omega), ts)
    }
}

impl<M: Manipulator<N>, const N: usize> Controller<N> for ComputedTorque<M, N> {
    fn name(&self) -> &str {
        "computed-torque PD"
    }

    fn sample_period(&self) -> f64 {
        self.clock.ts()
    }

    fn control(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<Vector<N>> {
        finite_entries("q", q, t)?;
        finite_entries("qd", qd, t)?;
        self.clock.tick(t)?;
        let e = q - r.q;
        let ed = qd - r.qd;
        let v = r.qdd - self.kd.component_mul(&ed) - self.kp.component_mul(&e);
        let tau = self.model.mass_matrix(q) * v + self.model.nonlinear_effects(q, qd);
        finite_entries("tau", &tau, t)?;
        Ok(tau)
    }

    fn reset(&mut self) {
        self.clock.reset();
    }
}
