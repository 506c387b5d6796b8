//! Parameters and reading options of FONFTSM-FTC, validated when the controller is built.

use nalgebra::SVector;
use robodyn::Vector;

use crate::error::{Result, invalid, positive, positive_at, positive_entries};
use crate::gain::Gain;
use crate::scalar::Precision;
use crate::sig::sig_vec;

/// Which fractional derivative the surface (14) uses (NOTES.md, "Sliding surface").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum SurfaceDerivative {
    /// The paper's Riemann–Liouville `D^α e` (definition 1b), with its `e(0) t^-α/Γ(1-α)`
    /// term when `e(0) ≠ 0`. The paper's reading.
    #[default]
    RiemannLiouville,
    /// Caputo: `D^α (e − e(0))`.
    Caputo,
}

/// Which reaching law eq. (19) uses (NOTES.md, "Control law").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum ReachingLaw {
    /// As printed: `K (S + sig(S)^μ) ∘ |S|`.
    #[default]
    Paper,
    /// The standard finite-time law `K (S + sig(S)^μ)`, without the `∘ |S|` factor.
    Standard,
}

impl ReachingLaw {
    /// The reaching term of eq. (19) for the sliding variable `s`, gain `k` (the diagonal of
    /// `K`) and exponent `mu`: `K (S + sig(S)^μ)`, times `|S|` element-wise for the paper's
    /// reading.
    pub fn term<T: crate::Scalar, const N: usize>(self, k: &SVector<T, N>, mu: T, s: &SVector<T, N>) -> SVector<T, N> {
        let mut reach = k.component_mul(&(s + sig_vec(s, mu)));
        if self == ReachingLaw::Paper {
            reach.component_mul_assign(&s.abs());
        }
        reach
    }
}

/// An optional robustness modification of the adaptive laws (21)–(23).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields))]
pub enum AdaptiveModification {
    /// The paper's laws: the estimates only grow.
    #[default]
    None,
    /// σ-modification: each rate gets `− σ β̂` (leakage, 1/s).
    Sigma {
        /// Leakage rate σ > 0 (1/s).
        sigma: f64,
    },
    /// Dead zone: no adaptation while `‖S‖ ≤ width`.
    DeadZone {
        /// Dead-zone half width (in the units of S) > 0.
        width: f64,
    },
    /// No adaptation: the estimates stay at `β̂(0)` (the law without its adaptive part, to
    /// separate what the adaptation buys).
    Frozen,
}

/// FONFTSM-FTC parameters (paper §4; the values of §6.2 in
/// [`FonftsmConfig::paper_section_6_2`]): every gain and every reading option of the law.
///
/// Diagonal gain matrices are [`Gain`]s (one value or one per joint). The control period
/// is not part of the configuration: it is given once, to
/// [`FonftsmFtc::new`](super::FonftsmFtc::new), by whoever owns time.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct FonftsmConfig {
    /// Fractional order α ∈ (0, 1).
    pub alpha: f64,
    /// Surface gain `k1` (diagonal, > 0).
    pub k1: Gain,
    /// Surface gain `k2` (diagonal, > 0).
    pub k2: Gain,
    /// Exponent of the `k1` term, φ > r.
    pub phi: f64,
    /// Exponent `r = l/q` of the `k2` term, 1 < r < 2.
    pub r: f64,
    /// Reaching gain `K` (diagonal, > 0).
    pub k: Gain,
    /// Reaching exponent μ ∈ (0, 1).
    pub mu: f64,
    /// Adaptation gains `Γ0, Γ1, Γχ` (> 0).
    pub gamma: [f64; 3],
    /// Initial estimates `β̂0(0), β̂1(0), β̂χ(0)` (≥ 0).
    pub beta_init: [f64; 3],
    /// Surface derivative reading (default: the paper's Riemann–Liouville).
    #[cfg_attr(feature = "serde", serde(default))]
    pub surface: SurfaceDerivative,
    /// Reaching-law reading (default: the paper's).
    #[cfg_attr(feature = "serde", serde(default))]
    pub reaching_law: ReachingLaw,
    /// Adaptive-law modification (default: none, the paper's laws).
    #[cfg_attr(feature = "serde", serde(default))]
    pub adaptation: AdaptiveModification,
    /// Discretisation of `D^α` and `D^-α` (default: Grünwald–Letnikov, the paper's reading).
    #[cfg_attr(feature = "serde", serde(default))]
    pub method: fracal::Method,
    /// History of the fractional operators (default: the sum-of-exponentials history,
    /// constant cost and exact to 1e-12 on the weights; `{ kind = "full", capacity = … }` is
    /// the exact direct sum).
    #[cfg_attr(feature = "serde", serde(default))]
    pub backend: fracal::Backend,
    /// The operators' continuous-time representation, used when the law is evaluated
    /// continuously ([`ContinuousFonftsm`](super::ContinuousFonftsm)); the sampled law uses
    /// `method` and `backend` instead (default: diffusive modes, 1e-9, 1 µs, 10⁶ s).
    #[cfg_attr(feature = "serde", serde(default))]
    pub continuous: fracal::Representation,
    /// The float type of the control path (default `f64`; `f32` for a single-precision
    /// FPU): [`ControllerSpec::build`](crate::ControllerSpec::build) builds
    /// [`FonftsmFtc<M, N, f32>`](super::FonftsmFtc) for `f32`. Left out of a serialised
    /// configuration when it is the default.
    #[cfg_attr(feature = "serde", serde(default, skip_serializing_if = "Precision::is_default"))]
    pub precision: Precision,
}

/// The gains of [`FonftsmConfig`] resolved for an `N`-joint arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Gains<const N: usize> {
    pub(crate) k1: Vector<N>,
    pub(crate) k2: Vector<N>,
    pub(crate) k: Vector<N>,
}

impl FonftsmConfig {
    /// The gains of the paper's §6.2: `k1 = 1800 I`, `k2 = 200 I`, `r = 1.05`, `φ = 1.5`,
    /// `K = 10 I`, `μ = 0.9`, `Γ = 5`, `β̂(0) = 1`, with the paper's readings, Grünwald–
    /// Letnikov operators and the default (SOE) history.
    pub fn paper_section_6_2(alpha: f64) -> Self {
        Self {
            alpha,
            k1: Gain::Uniform(1800.0),
            k2: Gain::Uniform(200.0),
            phi: 1.5,
            r: 1.05,
            k: Gain::Uniform(10.0),
            mu: 0.9,
            gamma: [5.0; 3],
            beta_init: [1.0; 3],
            surface: SurfaceDerivative::default(),
            reaching_law: ReachingLaw::default(),
            adaptation: AdaptiveModification::default(),
            method: fracal::Method::GrunwaldLetnikov,
            backend: fracal::Backend::default(),
            continuous: fracal::Representation::default(),
            precision: Precision::F64,
        }
    }

    /// The paper's §6.3 gains for the two-link comparison: those of §6.2 with `φ = 1.05`,
    /// `r = 1.01`.
    pub fn paper_section_6_3(alpha: f64) -> Self {
        Self { phi: 1.05, r: 1.01, ..Self::paper_section_6_2(alpha) }
    }

    /// Refuses the configuration unless its `precision` is `built`, the float type of the law
    /// being built (`hint`: what to do instead).
    pub(crate) fn check_precision(&self, built: Precision, hint: &'static str) -> Result<()> {
        if self.precision == built {
            Ok(())
        } else {
            Err(crate::ControlError::PrecisionMismatch { configured: self.precision, built, hint })
        }
    }

    /// Checks every parameter against the paper's conditions for an `N`-joint arm and
    /// returns the resolved gains.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`](crate::ControlError::InvalidParameter) naming the first bad parameter;
    /// [`ControlError::DimensionMismatch`](crate::ControlError::DimensionMismatch) for a per-joint gain of the wrong length.
    pub(crate) fn validate<const N: usize>(&self) -> Result<Gains<N>> {
        let bad = |name: &'static str, value: f64, reason| invalid(name, None, value, reason);
        if !(self.alpha > 0.0 && self.alpha < 1.0) {
            return bad("alpha", self.alpha, "must be in (0, 1)");
        }
        if !(self.r > 1.0 && self.r < 2.0) {
            return bad("r", self.r, "r = l/q must be in (1, 2)");
        }
        if !(self.phi.is_finite() && self.phi > self.r) {
            return bad("phi", self.phi, "must be finite and > r");
        }
        if !(self.mu > 0.0 && self.mu < 1.0) {
            return bad("mu", self.mu, "must be in (0, 1)");
        }
        let gains = Gains { k1: self.k1.resolve("k1")?, k2: self.k2.resolve("k2")?, k: self.k.resolve("k")? };
        positive_entries("k1", &gains.k1)?;
        positive_entries("k2", &gains.k2)?;
        positive_entries("k", &gains.k)?;
        for (i, g) in self.gamma.into_iter().enumerate() {
            positive_at("gamma", Some(i), g)?;
        }
        for (i, b) in self.beta_init.into_iter().enumerate() {
            if !(b.is_finite() && b >= 0.0) {
                return invalid("beta_init", Some(i), b, "must be finite and >= 0");
            }
        }
        match self.adaptation {
            AdaptiveModification::None | AdaptiveModification::Frozen => {}
            AdaptiveModification::Sigma { sigma } => positive("adaptation.sigma", sigma)?,
            AdaptiveModification::DeadZone { width } => positive("adaptation.width", width)?,
        }
        Ok(gains)
    }
}
