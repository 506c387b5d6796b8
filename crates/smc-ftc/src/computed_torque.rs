//! Computed-torque PD control, the classic model-based baseline.

use robodyn::{Manipulator, Vector};

use crate::error::{Result, finite_entries, positive_entries};
use crate::gain::Gain;
use crate::reference::ReferenceSample;
use crate::stateless::{Sampled, StatelessLaw};

/// The gains of [`ComputedTorque`]: `Kp` (1/s²) and `Kd` (1/s), diagonal.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct ComputedTorqueConfig {
    /// Proportional gain `Kp` (1/s², > 0).
    pub kp: Gain,
    /// Derivative gain `Kd` (1/s, > 0).
    pub kd: Gain,
}

impl ComputedTorqueConfig {
    /// Critically damped gains for a closed-loop natural frequency `omega` (rad/s):
    /// `Kp = ω²`, `Kd = 2ω`.
    pub fn critically_damped(omega: f64) -> Self {
        Self { kp: Gain::Uniform(omega * omega), kd: Gain::Uniform(2.0 * omega) }
    }
}

/// The computed-torque law without a sample clock: its continuous form (no states).
#[derive(Debug, Clone)]
pub struct ComputedTorqueLaw<M, const N: usize> {
    model: M,
    kp: Vector<N>,
    kd: Vector<N>,
}

impl<M: Manipulator<N>, const N: usize> ComputedTorqueLaw<M, N> {
    /// The law with `config`'s gains.
    ///
    /// # Errors
    /// A gain that is not finite and positive, or a per-joint gain of the wrong length.
    pub fn new(config: &ComputedTorqueConfig, model: M) -> Result<Self> {
        let kp = config.kp.resolve("kp")?;
        let kd = config.kd.resolve("kd")?;
        positive_entries("kp", &kp)?;
        positive_entries("kd", &kd)?;
        Ok(Self { model, kp, kd })
    }

    fn torque(&self, t: f64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<Vector<N>> {
        let e = q - r.q;
        let ed = qd - r.qd;
        let v = r.qdd - self.kd.component_mul(&ed) - self.kp.component_mul(&e);
        let tau = self.model.mass_matrix(q) * v + self.model.nonlinear_effects(q, qd);
        finite_entries("tau", &tau, t)?;
        Ok(tau)
    }
}

impl<M: Manipulator<N>, const N: usize> StatelessLaw<N> for ComputedTorqueLaw<M, N> {
    const NAME: &'static str = "computed-torque PD";
    const CONTINUOUS_NAME: &'static str = "computed-torque PD (continuous)";
    const HAS_SURFACE: bool = false;

    fn law(&self, t: f64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<(Vector<N>, Vector<N>)> {
        Ok((self.torque(t, q, qd, r)?, Vector::zeros()))
    }
}

/// Computed-torque (inverse-dynamics) PD control:
///
/// ```text
/// τ = M(q) (q̈_d − Kd ė − Kp e) + C(q, q̇) q̇ + G(q)
/// ```
///
/// With an exact model and no disturbance the error obeys `ë + Kd ė + Kp e = 0`.
pub type ComputedTorque<M, const N: usize> = Sampled<ComputedTorqueLaw<M, N>, N>;

impl<M: Manipulator<N>, const N: usize> ComputedTorque<M, N> {
    /// The controller with `config`'s gains for control period `ts` (s).
    ///
    /// # Errors
    /// A gain or `ts` that is not finite and positive, or a per-joint gain of the wrong
    /// length.
    pub fn new(config: &ComputedTorqueConfig, model: M, ts: f64) -> Result<Self> {
        Sampled::with_period(ComputedTorqueLaw::new(config, model)?, ts)
    }
}
