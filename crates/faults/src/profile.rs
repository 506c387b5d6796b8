//! Time profiles η(t − T_f) of a fault (eq. 10).

use crate::error::{FaultError, Result, finite};

/// How a fault develops after its onset time `T_f` (eq. 10):
///
/// ```text
/// η(t − T_f) = 0                           t < T_f
///            = 1 − exp(−ς (t − T_f))       t ≥ T_f
/// ```
///
/// A small evolution rate ς is an *incipient* fault; ς → ∞ is an *abrupt* fault (a step).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(
    feature = "serde",
    serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)
)]
pub enum TimeProfile {
    /// A step at `onset` (s): η = 1 for t ≥ T_f.
    Abrupt {
        /// Onset time T_f (s).
        onset: f64,
    },
    /// Exponential development at `rate` ς (1/s) from `onset` (s).
    Incipient {
        /// Onset time T_f (s).
        onset: f64,
        /// Evolution rate ς > 0 (1/s).
        rate: f64,
    },
}

impl TimeProfile {
    /// The onset time T_f (s).
    pub fn onset(&self) -> f64 {
        match *self {
            TimeProfile::Abrupt { onset } | TimeProfile::Incipient { onset, .. } => onset,
        }
    }

    /// η(t − T_f) ∈ [0, 1] at time `t` (s).
    pub fn eta(&self, t: f64) -> f64 {
        match *self {
            TimeProfile::Abrupt { onset } => {
                if t >= onset {
                    1.0
                } else {
                    0.0
                }
            }
            TimeProfile::Incipient { onset, rate } => {
                if t >= onset {
                    -(-rate * (t - onset)).exp_m1()
                } else {
                    0.0
                }
            }
        }
    }

    /// Checks the onset is finite and ≥ 0 and the rate finite and > 0.
    ///
    /// # Errors
    /// [`FaultError::InvalidParameter`] naming the bad field.
    pub fn validate(&self) -> Result<()> {
        let onset = self.onset();
        finite("onset", onset)?;
        if onset < 0.0 {
            return Err(FaultError::InvalidParameter {
                name: "onset",
                value: onset,
                reason: "must be >= 0",
            });
        }
        if let TimeProfile::Incipient { rate, .. } = *self {
            if !(rate.is_finite() && rate > 0.0) {
                return Err(FaultError::InvalidParameter {
                    name: "rate",
                    value: rate,
                    reason: "must be finite and > 0",
                });
            }
        }
        Ok(())
    }
}
