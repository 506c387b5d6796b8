//! Parameters and reading options of FONFTSM-FTC, validated at construction.

use robodyn::Vector;

use crate::error::{ControlError, Result, positive, positive_entries};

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

/// An optional robustness modification of the adaptive laws (21)–(23).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "kind", rename_all = "snake_case"))]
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
}

/// FONFTSM-FTC parameters (paper §4, values of §6.2 in [`FonftsmConfig::paper_section_6_2`]).
///
/// Diagonal gain matrices are given by their diagonals.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct FonftsmConfig<const N: usize> {
    /// Fractional order α ∈ (0, 1).
    pub alpha: f64,
    /// Surface gain `k1` (diagonal, > 0).
    pub k1: Vector<N>,
    /// Surface gain `k2` (diagonal, > 0).
    pub k2: Vector<N>,
    /// Exponent of the `k1` term, φ > r.
    pub phi: f64,
    /// Exponent `r = l/q` of the `k2` term, 1 < r < 2.
    pub r: f64,
    /// Reaching gain `K` (diagonal, > 0).
    pub k: Vector<N>,
    /// Reaching exponent μ ∈ (0, 1).
    pub mu: f64,
    /// Adaptation gains `Γ0, Γ1, Γχ` (> 0).
    pub gamma: [f64; 3],
    /// Initial estimates `β̂0(0), β̂1(0), β̂χ(0)`.
    pub beta_init: [f64; 3],
    /// Control period `Ts` (s); also the step of the fractional operators.
    pub ts: f64,
    /// Longest run (s) the controller must support (sizes the fractional histories).
    pub horizon: f64,
    /// Surface derivative reading.
    pub surface: SurfaceDerivative,
    /// Reaching-law reading.
    pub reaching_law: ReachingLaw,
    /// Adaptive-law modification.
    pub adaptation: AdaptiveModification,
    /// Discretisation of `D^α` and `D^-α` (the paper's reading: Grünwald–Letnikov).
    pub method: fracal::Method,
    /// History backend of the fractional operators (default: the full, exact history).
    pub backend: fracal::Backend,
}

impl<const N: usize> FonftsmConfig<N> {
    /// The gains of the paper's §6.2: `k1 = 1800 I`, `k2 = 200 I`, `r = 1.05`, `φ = 1.5`,
    /// `K = 10 I`, `μ = 0.9`, `Γ = 5`, `β̂(0) = 1`, with the paper's readings.
    pub fn paper_section_6_2(alpha: f64, ts: f64, horizon: f64) -> Self {
        Self {
            alpha,
            k1: Vector::repeat(1800.0),
            k2: Vector::repeat(200.0),
            phi: 1.5,
            r: 1.05,
            k: Vector::repeat(10.0),
            mu: 0.9,
            gamma: [5.0; 3],
            beta_init: [1.0; 3],
            ts,
            horizon,
            surface: SurfaceDerivative::default(),
            reaching_law: ReachingLaw::default(),
            adaptation: AdaptiveModification::default(),
            method: fracal::Method::GrunwaldLetnikov,
            backend: fracal::Backend::Full,
        }
    }

    /// Checks every parameter against the paper's conditions.
    ///
    /// # Errors
    /// [`ControlError::InvalidParameter`] naming the first bad parameter.
    pub fn validate(&self) -> Result<()> {
        let bad = |name: &str, value: f64, reason| {
            Err(ControlError::InvalidParameter {
                name: name.to_owned(),
                value,
                reason,
            })
        };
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
        positive_entries("k1", &self.k1)?;
        positive_entries("k2", &self.k2)?;
        positive_entries("K", &self.k)?;
        for (name, g) in ["gamma0", "gamma1", "gamma_chi"].iter().zip(self.gamma) {
            positive(*name, g)?;
        }
        for (name, b) in ["beta0_init", "beta1_init", "beta_chi_init"].iter().zip(self.beta_init) {
            if !(b.is_finite() && b >= 0.0) {
                return bad(name, b, "must be finite and >= 0");
            }
        }
        positive("ts", self.ts)?;
        positive("horizon", self.horizon)?;
        match self.adaptation {
            AdaptiveModification::None => {}
            AdaptiveModification::Sigma { sigma } => positive("sigma", sigma)?,
            AdaptiveModification::DeadZone { width } => positive("dead_zone_width", width)?,
        }
        Ok(())
    }

    /// Samples the fractional histories must hold: `floor(horizon/Ts) + 2`.
    pub fn history_capacity(&self) -> usize {
        (self.horizon / self.ts).floor() as usize + 2
    }
}
