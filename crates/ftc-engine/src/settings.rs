//! A run's timing and safety: the control period and horizon ([`SimSettings`]), the bounds a
//! state must stay within ([`Bounds`]), and where and why a run left them ([`Divergence`]).

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::plant::State;

/// The divergence bounds of a run: it stops when a state leaves them.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Bounds {
    /// Bound on `|q_i|` (rad).
    pub q: f64,
    /// Bound on `|q̇_i|` (rad/s).
    pub qd: f64,
}

impl Default for Bounds {
    /// 4π rad and 1000 rad/s.
    fn default() -> Self {
        Self { q: 4.0 * core::f64::consts::PI, qd: 1e3 }
    }
}

impl Bounds {
    /// Checks a state against NaN/Inf and the bounds.
    ///
    /// # Errors
    /// The [`Divergence`] at `t`.
    pub fn check<const N: usize>(&self, t: f64, x: &State<N>) -> core::result::Result<(), Divergence> {
        if !x.is_finite() {
            return Err(Divergence::at(t, x, "non-finite state".into()));
        }
        if let Some(i) = x.q.iter().position(|v| v.abs() > self.q) {
            return Err(Divergence::at(t, x, format!("|q{}| > {} rad", i + 1, self.q)));
        }
        if let Some(i) = x.qd.iter().position(|v| v.abs() > self.qd) {
            return Err(Divergence::at(t, x, format!("|q̇{}| > {} rad/s", i + 1, self.qd)));
        }
        Ok(())
    }
}

/// Why and where a run diverged.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, thiserror::Error)]
#[error("diverged at t = {t:.6} s ({reason}); q = {q:?} rad, q̇ = {qd:?} rad/s")]
pub struct Divergence {
    /// Time (s) at which divergence was detected.
    pub t: f64,
    /// What was detected.
    pub reason: String,
    /// Joint positions at that time (rad).
    pub q: Vec<f64>,
    /// Joint velocities at that time (rad/s).
    pub qd: Vec<f64>,
}

impl Divergence {
    /// A divergence at `t` in state `x`.
    pub fn at<const N: usize>(t: f64, x: &State<N>, reason: String) -> Self {
        Self { t, reason, q: x.q.iter().copied().collect(), qd: x.qd.iter().copied().collect() }
    }
}

/// Timing and safety settings of one closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Control period `Ts` (s): the controller runs at `t_k = k Ts` and its torque is held.
    pub ts: f64,
    /// Length of the run (s).
    pub horizon: f64,
    /// Divergence bounds.
    pub bounds: Bounds,
}

/// Most samples a run may have: sample times `k Ts` stay exact integers times `Ts`.
pub const MAX_SAMPLES: u64 = 1 << 53;

impl SimSettings {
    /// Number of control samples in the run, `floor(horizon/Ts) + 1`.
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a `Ts`, horizon or bound that is not finite and
    /// positive, a `Ts` longer than the horizon, or more than [`MAX_SAMPLES`] samples.
    pub fn samples(&self) -> Result<u64> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SimError::InvalidSetting { name, value, reason: "must be finite and > 0" })
            }
        };
        positive("simulation.ts", self.ts)?;
        positive("simulation.horizon", self.horizon)?;
        positive("simulation.bounds.q", self.bounds.q)?;
        positive("simulation.bounds.qd", self.bounds.qd)?;
        if self.ts > self.horizon {
            return Err(SimError::InvalidSetting {
                name: "simulation.ts",
                value: self.ts,
                reason: "must not exceed simulation.horizon: a run lasts at least one control period",
            });
        }
        let n = (self.horizon / self.ts + 1e-9).floor();
        if n.is_nan() || n >= MAX_SAMPLES as f64 {
            return Err(SimError::InvalidSetting {
                name: "simulation.horizon",
                value: self.horizon,
                reason: "horizon / ts must be below 2^53 samples",
            });
        }
        Ok(n as u64 + 1)
    }
}
