//! Conventional sliding mode control with a boundary layer: the classic robust baseline.

use robodyn::{Manipulator, Vector};

use crate::error::{Result, finite_entries, positive, positive_entries};
use crate::gain::Gain;
use crate::reference::ReferenceSample;
use crate::stateless::{Sampled, StatelessLaw};

/// Parameters of [`SmcBoundaryLayer`].
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SmcConfig {
    /// Surface slope Λ (diagonal, 1/s, > 0).
    pub lambda: Gain,
    /// Switching gain `K` (diagonal, rad/s², > 0).
    pub k: Gain,
    /// Boundary-layer half width φ (rad/s, > 0): `sat(s/φ)` replaces `sgn(s)`.
    pub boundary: f64,
}

/// The boundary-layer law itself, without a sample clock: evaluated at any instant. It is
/// the continuous form of [`SmcBoundaryLayer`] (no states).
#[derive(Debug, Clone)]
pub struct SmcLaw<M, const N: usize> {
    model: M,
    lambda: Vector<N>,
    k: Vector<N>,
    boundary: f64,
}

impl<M: Manipulator<N>, const N: usize> SmcLaw<M, N> {
    /// The law with `config`'s gains.
    ///
    /// # Errors
    /// A gain or the boundary that is not finite and positive; a per-joint gain of the wrong
    /// length.
    pub fn new(config: &SmcConfig, model: M) -> Result<Self> {
        let lambda = config.lambda.resolve("lambda")?;
        let k = config.k.resolve("k")?;
        positive_entries("lambda", &lambda)?;
        positive_entries("k", &k)?;
        positive("boundary", config.boundary)?;
        Ok(Self { model, lambda, k, boundary: config.boundary })
    }

    /// `(τ, s)` at time `t` (checked finite).
    fn torque(&self, t: f64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<(Vector<N>, Vector<N>)> {
        let e = q - r.q;
        let ed = qd - r.qd;
        let s = ed + self.lambda.component_mul(&e);
        let sat = (s / self.boundary).map(|x| x.clamp(-1.0, 1.0));
        let v = r.qdd - self.lambda.component_mul(&ed) - self.k.component_mul(&sat);
        let tau = self.model.nonlinear_effects(q, qd) + self.model.mass_matrix(q) * v;
        finite_entries("tau", &tau, t)?;
        Ok((tau, s))
    }
}

impl<M: Manipulator<N>, const N: usize> StatelessLaw<N> for SmcLaw<M, N> {
    const NAME: &'static str = "SMC with boundary layer";
    const CONTINUOUS_NAME: &'static str = "SMC with boundary layer (continuous)";
    const HAS_SURFACE: bool = true;

    fn law(&self, t: f64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<(Vector<N>, Vector<N>)> {
        self.torque(t, q, qd, r)
    }
}

/// Sliding mode control with a linear surface and a boundary layer (Slotine & Li):
///
/// ```text
/// s = ė + Λ e,      τ = C q̇ + G + M (q̈_d − Λ ė − K sat(s/φ)),   sat(x) = clamp(x, −1, 1)
/// ```
///
/// With an exact model and no disturbance `ṡ = −K sat(s/φ)`: `s` reaches the layer in finite
/// time and decays exponentially inside it.
pub type SmcBoundaryLayer<M, const N: usize> = Sampled<SmcLaw<M, N>, N>;

impl<M: Manipulator<N>, const N: usize> SmcBoundaryLayer<M, N> {
    /// The law for control period `ts` (s).
    ///
    /// # Errors
    /// A gain, the boundary or `ts` that is not finite and positive; a per-joint gain of the
    /// wrong length.
    pub fn new(config: &SmcConfig, model: M, ts: f64) -> Result<Self> {
        Sampled::with_period(SmcLaw::new(config, model)?, ts)
    }
}
