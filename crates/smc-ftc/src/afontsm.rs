//! AFONTSM (Nojavanzadeh & Badamchizadeh 2016, the paper's \[15\]) as reconstructed in
//! REFERENCES.md §2.5 — **a reconstruction, not \[15\]'s text**, which could not be read:
//! the seed paper's fractional surface (14), the standard finite-time reaching law
//! `K (S + sig(S)^μ)`, and the uncertainty adaptation (21)–(22) only (no fault bound).

use alloc::format;

use robodyn::{Manipulator, Vector};

use crate::controller::Controller;
use crate::error::Result;
use crate::fonftsm::{
    AdaptiveModification, ContinuousFonftsm, FonftsmConfig, FonftsmFtc, ReachingLaw, SurfaceDerivative,
};
use crate::gain::Gain;
use crate::reference::ReferenceSample;

/// AFONTSM parameters (the reconstruction's): every gain of the surface and reaching law,
/// two adaptation gains and initial estimates, and the fractional operators.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AfontsmConfig {
    /// Fractional order α ∈ (0, 1).
    pub alpha: f64,
    /// Surface gain `k1` (diagonal, > 0).
    pub k1: Gain,
    /// Surface gain `k2` (diagonal, > 0).
    pub k2: Gain,
    /// Exponent of the `k1` term, φ > r.
    pub phi: f64,
    /// Exponent `r` of the `k2` term, 1 < r < 2.
    pub r: f64,
    /// Reaching gain `K` (diagonal, > 0).
    pub k: Gain,
    /// Reaching exponent μ ∈ (0, 1).
    pub mu: f64,
    /// Adaptation gains `Γ0, Γ1` of (21)–(22) (> 0).
    pub gamma: [f64; 2],
    /// Initial estimates `β̂0(0), β̂1(0)` (≥ 0).
    pub beta_init: [f64; 2],
    /// Surface derivative reading (default Riemann–Liouville).
    #[cfg_attr(feature = "serde", serde(default))]
    pub surface: SurfaceDerivative,
    /// Discretisation of `D^α` and `D^-α` (default Grünwald–Letnikov).
    #[cfg_attr(feature = "serde", serde(default))]
    pub method: fracal::Method,
    /// History of the fractional operators (default SOE).
    #[cfg_attr(feature = "serde", serde(default))]
    pub backend: fracal::Backend,
    /// Continuous-time representation of the operators (default diffusive modes).
    #[cfg_attr(feature = "serde", serde(default))]
    pub continuous: fracal::Representation,
}

impl AfontsmConfig {
    /// The seed paper's §6.3 gains on the reconstruction: `φ = 1.05`, `r = 1.01`, the other
    /// gains of §6.2 (the compared paper's own gains are not available).
    pub fn paper_section_6_3(alpha: f64) -> Self {
        let f = FonftsmConfig::paper_section_6_3(alpha);
        Self {
            alpha,
            k1: f.k1,
            k2: f.k2,
            phi: f.phi,
            r: f.r,
            k: f.k,
            mu: f.mu,
            gamma: [f.gamma[0], f.gamma[1]],
            beta_init: [f.beta_init[0], f.beta_init[1]],
            surface: SurfaceDerivative::default(),
            method: fracal::Method::GrunwaldLetnikov,
            backend: fracal::Backend::default(),
            continuous: fracal::Representation::default(),
        }
    }

    /// The FONFTSM configuration with the same structure (standard reaching law, no fault
    /// estimate; the unused `Γχ` set to 1 so that it validates).
    fn as_fonftsm(&self) -> FonftsmConfig {
        FonftsmConfig {
            alpha: self.alpha,
            k1: self.k1.clone(),
            k2: self.k2.clone(),
            phi: self.phi,
            r: self.r,
            k: self.k.clone(),
            mu: self.mu,
            gamma: [self.gamma[0], self.gamma[1], 1.0],
            beta_init: [self.beta_init[0], self.beta_init[1], 0.0],
            surface: self.surface,
            reaching_law: ReachingLaw::Standard,
            adaptation: AdaptiveModification::None,
            method: self.method,
            backend: self.backend,
            continuous: self.continuous,
            precision: crate::Precision::F64,
        }
    }

    /// The continuous-time law (see [`ContinuousFonftsm`]).
    ///
    /// # Errors
    /// As [`ContinuousFonftsm::new`].
    pub fn continuous<M: Manipulator<N>, const N: usize>(&self, model: M) -> Result<ContinuousFonftsm<M, N>> {
        let name = format!(
            "AFONTSM continuous (reconstruction of [15]: surface {:?}, standard reaching law, {:?})",
            self.surface, self.continuous
        );
        Ok(ContinuousFonftsm::new(self.as_fonftsm(), model)?.without_fault_bound(name))
    }
}

/// AFONTSM as REFERENCES.md §2.5 reconstructs it, built from the FONFTSM-FTC blocks: each
/// sample, `S` of eq. (14), then
///
/// ```text
/// τ = C q̇ + G + M q̈_d − D^-α{ M [ K (S + sig(S)^μ) + k1 φ |e|^(φ−1) ∘ ė + k2 r |e|^(r−1) ∘ ė ] }
///       − D^-α{ M (β̂0 + β̂1 ‖q‖) S },      β̂0' = Γ0 ‖S‖²,  β̂1' = Γ1 ‖S‖² ‖q‖
/// ```
///
/// (reconstructed, not \[15\]'s equations).
pub struct Afontsm<M, const N: usize>(FonftsmFtc<M, N>);

impl<M: Manipulator<N>, const N: usize> Afontsm<M, N> {
    /// Builds the controller for control period `ts` (s).
    ///
    /// # Errors
    /// As [`FonftsmFtc::new`].
    pub fn new(config: &AfontsmConfig, model: M, ts: f64) -> Result<Self> {
        let inner = FonftsmFtc::new(config.as_fonftsm(), model, ts)?;
        let name = format!(
            "AFONTSM (reconstruction of [15]: surface {:?}, standard reaching law, fractional {:?}/{:?})",
            config.surface, config.method, config.backend
        );
        Ok(Self(inner.without_fault_bound(name)))
    }
}

impl<M: Manipulator<N>, const N: usize> Controller<N> for Afontsm<M, N> {
    fn name(&self) -> &str {
        self.0.name()
    }
    fn sample_period(&self) -> f64 {
        self.0.sample_period()
    }
    fn control(&mut self, k: u64, q: &Vector<N>, qd: &Vector<N>, r: &ReferenceSample<N>) -> Result<Vector<N>> {
        self.0.control(k, q, qd, r)
    }
    fn reset(&mut self) {
        self.0.reset();
    }
    fn surface(&self) -> Option<Vector<N>> {
        self.0.surface()
    }
    fn adaptive_estimates(&self) -> &[f64] {
        self.0.adaptive_estimates()
    }
    fn estimate_names(&self) -> &'static [&'static str] {
        self.0.estimate_names()
    }
    fn memory_len(&self) -> Option<usize> {
        self.0.memory_len()
    }
    fn read_memory(&self, out: &mut [f64]) {
        self.0.read_memory(out);
    }
    fn write_memory(&mut self, k: u64, x: &[f64]) -> Result<()> {
        self.0.write_memory(k, x)
    }
}
