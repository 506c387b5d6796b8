//! The closed loop: a sampled controller with zero-order hold on a plant advanced by an
//! [`Integrator`], every sample handed to [`Observer`]s (metrics, traces, figures) so that
//! nothing of the run is kept that they do not keep.

use robodyn::Vector;
use serde::{Deserialize, Serialize};
use smc_ftc::Controller;
use smc_ftc::reference::Trajectory;

use crate::error::{Result, SimError};
use crate::integrator::Integrator;
use crate::plant::{Plant, State};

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
        Self {
            q: 4.0 * core::f64::consts::PI,
            qd: 1e3,
        }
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
    /// positive, or more than [`MAX_SAMPLES`] samples.
    pub fn samples(&self) -> Result<u64> {
        let positive = |name, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(())
            } else {
                Err(SimError::InvalidSetting {
                    name,
                    value,
                    reason: "must be finite and > 0",
                })
            }
        };
        positive("simulation.ts", self.ts)?;
        positive("simulation.horizon", self.horizon)?;
        positive("simulation.bounds.q", self.bounds.q)?;
        positive("simulation.bounds.qd", self.bounds.qd)?;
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
        Self {
            t,
            reason,
            q: x.q.iter().copied().collect(),
            qd: x.qd.iter().copied().collect(),
        }
    }
}

/// One control sample: what the controller saw and commanded at `t_k`.
#[derive(Debug, Clone, Copy)]
pub struct Sample<'a, const N: usize> {
    /// Sample index `k`.
    pub k: u64,
    /// Sample time `t_k = k Ts` (s).
    pub t: f64,
    /// Measured state.
    pub state: &'a State<N>,
    /// Reference position `q_d(t_k)` (rad).
    pub q_ref: &'a Vector<N>,
    /// Commanded torque `τ_k` (N·m), held until `t_{k+1}`.
    pub tau: &'a Vector<N>,
    /// Sliding variable `S_k`, if the controller has one.
    pub surface: Option<Vector<N>>,
    /// Adaptive estimates after the step.
    pub estimates: &'a [f64],
}

impl<const N: usize> Sample<'_, N> {
    /// Tracking error `e = q − q_d` (rad).
    pub fn error(&self) -> Vector<N> {
        self.state.q - self.q_ref
    }
}

/// Something that looks at every control sample of a run as it happens.
pub trait Observer<const N: usize> {
    /// Called once per control sample, in time order.
    fn sample(&mut self, s: &Sample<'_, N>);
}

/// How a run ended.
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Control samples taken.
    pub samples: u64,
    /// Time of the last sample (s).
    pub t_end: f64,
    /// `Some` if the run stopped early.
    pub divergence: Option<Divergence>,
}

/// Runs the closed loop from `x0`.
///
/// At each `t_k = k Ts` the controller (sample `k`) gets the measured state and the reference
/// and its torque is held (zero-order hold; the plant [latches](Plant::latch) it) while the
/// integrator advances the plant to `t_{k+1}`, ending steps at the plant's breakpoints (fault
/// onsets and switches). Every sample goes to
/// every observer. A non-finite state, a state beyond the bounds, a plant failure or a
/// controller divergence ([`smc_ftc::ControlError::is_divergence`]) stops the run.
///
/// # Errors
/// Invalid settings, or a controller error that is not a divergence (misuse, a full
/// history).
pub fn simulate<P, C, T, I, const N: usize>(
    plant: &mut P,
    controller: &mut C,
    trajectory: &T,
    integrator: &mut I,
    x0: State<N>,
    settings: SimSettings,
    observers: &mut [&mut dyn Observer<N>],
) -> Result<Outcome>
where
    P: Plant<N> + ?Sized,
    C: Controller<N> + ?Sized,
    T: Trajectory<N> + ?Sized,
    I: Integrator<N>,
{
    let n = settings.samples()?;
    let mut x = x0;
    let mut outcome = Outcome {
        samples: 0,
        t_end: 0.0,
        divergence: None,
    };
    if let Err(d) = settings.bounds.check(0.0, &x) {
        outcome.divergence = Some(d);
        return Ok(outcome);
    }
    for k in 0..n {
        let t = k as f64 * settings.ts;
        let r = trajectory.sample(t);
        let tau = match controller.control(k, &x.q, &x.qd, &r) {
            Ok(tau) => tau,
            Err(e) if e.is_divergence() => {
                outcome.divergence = Some(Divergence::at(t, &x, format!("controller: {e}")));
                return Ok(outcome);
            }
            Err(e) => return Err(e.into()),
        };
        let sample = Sample {
            k,
            t,
            state: &x,
            q_ref: &r.q,
            tau: &tau,
            surface: controller.surface(),
            estimates: controller.adaptive_estimates(),
        };
        for o in observers.iter_mut() {
            o.sample(&sample);
        }
        outcome.samples = k + 1;
        outcome.t_end = t;
        if k + 1 == n {
            break;
        }
        if let Err(e) = plant.latch(t, &x, &tau) {
            outcome.divergence = Some(Divergence::at(t, &x, format!("plant: {e}")));
            return Ok(outcome);
        }
        let t_next = (k + 1) as f64 * settings.ts;
        match integrator.advance(&*plant, (t, t_next), x, &tau, &settings.bounds) {
            Ok(next) => x = next,
            Err(d) => {
                outcome.divergence = Some(d);
                return Ok(outcome);
            }
        }
    }
    Ok(outcome)
}
