//! Conventional sliding mode control with a boundary layer: the classic robust baseline.

use robodyn::{Manipulator, Vector};

use crate::controller::{ContinuousController, ContinuousOutput, Controller, SampleIndex, state_length};
use crate::error::{Result, finite_entries, positive, positive_entries};
use crate::gain::Gain;
use crate::reference::ReferenceSample;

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
        Ok(Self {
            model,
            lambda,
            k,
            boundary: config.boundary,
        })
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

impl<M: Manipulator<N>, const N: usize> ContinuousController<N> for SmcLaw<M, N> {
    fn name(&self) -> &str {
        "SMC with boundary layer (continuous)"
    }
    fn state_len(&self) -> usize {
        0
    }
    fn initial_state(&self, _: &Vector<N>, _: &Vector<N>, _: &ReferenceSample<N>, x: &mut [f64]) -> Result<()> {
        state_length(0, x.len())
    }
    fn evaluate(
        &self,
        t: f64,
        (q, qd): (&Vector<N>, &Vector<N>),
        r: &ReferenceSample<N>,
        x: &[f64],
        dx: &mut [f64],
    ) -> Result<ContinuousOutput<N>> {
        state_length(0, x.len())?;
        state_length(0, dx.len())?;
        let (tau, s) = self.torque(t, q, qd, r)?;
        Ok(ContinuousOutput { tau, surface: Some(s) })
    }
    fn decay_rates(&self, out: &mut [f64]) -> Result<()> {
        crate::controller::state_length(0, out.len())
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
pub struct SmcBoundaryLayer<M, const N: usize> {
    law: SmcLaw<M, N>,
    ts: f64,
    index: SampleIndex,
    surface: Vector<N>,
}

impl<M: Manipulator<N>, const N: usize> SmcBoundaryLayer<M, N> {
    /// The law for control period `ts` (s).
    ///
    /// # Errors
    /// A gain, the boundary or `ts` that is not finite and positive; a per-joint gain of the
    /// wrong length.
    pub fn new(config: &SmcConfig, model: M, ts: f64) -> Result<Self> {
        let law = SmcLaw::new(config, model)?;
        positive("ts", ts)?;
        Ok(Self {
            law,
            ts,
            index: SampleIndex::default(),
            surface: Vector::zeros(),
        })
    }
}

impl<M: Manipulator<N>, const N: usize> Controller<N> for SmcBoundaryLayer<M, N> {
    fn name(&self) -> &str {
        "SMC with boundary layer"
    }

    fn sample_period(&self) -> f64 {
        self.ts
    }

    fn control(&mut self, k: u64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<Vector<N>> {
        let t = self.index.begin(k, self.ts, (q, qd), r)?;
        let (tau, s) = self.law.torque(t, q, qd, r)?;
        self.surface = s;
        self.index.advance();
        Ok(tau)
    }

    fn reset(&mut self) {
        self.index.reset();
        self.surface = Vector::zeros();
    }

    fn surface(&self) -> Option<Vector<N>> {
        Some(self.surface)
    }
    fn memory_len(&self) -> Option<usize> {
        Some(0)
    }
    fn write_memory(&mut self, k: u64, x: &[f64]) -> Result<()> {
        crate::controller::state_length(0, x.len())?;
        self.index.set(k);
        Ok(())
    }
}
