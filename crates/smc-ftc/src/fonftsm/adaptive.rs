//! The adaptive laws (21)–(23).

use super::config::AdaptiveModification;

/// The estimates `β̂0, β̂1, β̂χ` and their update.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct AdaptiveLaws {
    pub(crate) gamma: [f64; 3],
    pub(crate) modification: AdaptiveModification,
    pub(crate) estimates: [f64; 3],
}

impl AdaptiveLaws {
    /// The rates of eqs. (21)–(23) for `‖S‖²` and `‖q‖`:
    /// `β̂0' = Γ0 ‖S‖²`, `β̂1' = Γ1 ‖S‖² ‖q‖`, `β̂χ' = Γχ (‖S‖² ‖q‖ + ‖S‖²)`,
    /// with the configured modification.
    pub(crate) fn rates(&self, s_norm_sq: f64, q_norm: f64) -> [f64; 3] {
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

    /// One explicit-Euler step of length `ts`: the estimate used at sample `k` integrates the
    /// rates of samples `0 … k−1`, so the first sample uses the initial estimates.
    pub(crate) fn advance(&mut self, ts: f64, s_norm_sq: f64, q_norm: f64) {
        let rates = self.rates(s_norm_sq, q_norm);
        for (b, r) in self.estimates.iter_mut().zip(rates) {
            *b += ts * r;
        }
    }
}
