//! The adaptive laws (21)–(23): the estimates of the uncertainty and fault bounds.

use super::config::AdaptiveModification;

/// The estimates `β̂0, β̂1, β̂χ` of the bounds (16)–(17) and their update laws (21)–(23),
/// integrated by explicit Euler at the control period. A building block: AFONTSM-type laws
/// use the first two estimates only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AdaptiveLaws {
    gamma: [f64; 3],
    modification: AdaptiveModification,
    initial: [f64; 3],
    estimates: [f64; 3],
}

impl AdaptiveLaws {
    /// Laws with gains `Γ0, Γ1, Γχ`, initial estimates and a modification (validated by the
    /// controller that owns them).
    pub fn new(gamma: [f64; 3], initial: [f64; 3], modification: AdaptiveModification) -> Self {
        Self {
            gamma,
            modification,
            initial,
            estimates: initial,
        }
    }

    /// The current estimates `β̂0, β̂1, β̂χ`.
    pub fn estimates(&self) -> &[f64; 3] {
        &self.estimates
    }

    /// The gain of the fault-compensation term (20), `(β̂0 + β̂1 ‖q‖) + β̂χ (1 + ‖q‖)`.
    pub fn compensation_gain(&self, q_norm: f64) -> f64 {
        let [b0, b1, bx] = self.estimates;
        (b0 + b1 * q_norm) + bx * (1.0 + q_norm)
    }

    /// The rates of eqs. (21)–(23) for `‖S‖²` and `‖q‖`:
    /// `β̂0' = Γ0 ‖S‖²`, `β̂1' = Γ1 ‖S‖² ‖q‖`, `β̂χ' = Γχ (‖S‖² ‖q‖ + ‖S‖²)`,
    /// with the configured modification.
    pub fn rates(&self, s_norm_sq: f64, q_norm: f64) -> [f64; 3] {
        let law = [
            self.gamma[0] * s_norm_sq,
            self.gamma[1] * s_norm_sq * q_norm,
            self.gamma[2] * (s_norm_sq * q_norm + s_norm_sq),
        ];
        match self.modification {
            AdaptiveModification::None => law,
            AdaptiveModification::Sigma { sigma } => core::array::from_fn(|i| law[i] - sigma * self.estimates[i]),
            AdaptiveModification::DeadZone { width } => {
                if s_norm_sq > width * width {
                    law
                } else {
                    [0.0; 3]
                }
            }
        }
    }

    /// The estimates after one explicit-Euler step of length `ts` (not committed: see
    /// [`AdaptiveLaws::set`]). The estimate used at sample `k` integrates the rates of samples
    /// `0 … k−1`, so the first sample uses the initial estimates.
    pub fn advanced(&self, ts: f64, s_norm_sq: f64, q_norm: f64) -> [f64; 3] {
        let rates = self.rates(s_norm_sq, q_norm);
        core::array::from_fn(|i| self.estimates[i] + ts * rates[i])
    }

    /// Commits new estimates (from [`AdaptiveLaws::advanced`]).
    pub fn set(&mut self, estimates: [f64; 3]) {
        self.estimates = estimates;
    }

    /// Back to the initial estimates.
    pub fn reset(&mut self) {
        self.estimates = self.initial;
    }
}
