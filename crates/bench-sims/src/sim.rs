//! The closed loop: a sampled controller with zero-order hold on a plant integrated by RK4.

use robodyn::Vector;
use smc_ftc::Controller;
use smc_ftc::reference::Trajectory;

use crate::error::{Result, SimError};
use crate::plant::{Plant, State};

/// Timing and safety settings of one closed-loop run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSettings {
    /// Control period `Ts` (s): the controller runs at `t_k = k Ts` and its torque is held.
    pub ts: f64,
    /// Integration step `h` (s) of the fixed-step RK4; `Ts/h` must be an integer.
    pub h: f64,
    /// Length of the run (s).
    pub horizon: f64,
    /// Divergence bound on `|q_i|` (rad).
    pub q_bound: f64,
    /// Divergence bound on `|q̇_i|` (rad/s).
    pub qd_bound: f64,
}

impl SimSettings {
    /// `Ts = 1 ms`, `h = 0.1 ms`, the given horizon, bounds 4π rad and 1000 rad/s.
    pub fn new(horizon: f64) -> Self {
        Self {
            ts: 1e-3,
            h: 1e-4,
            horizon,
            q_bound: 4.0 * core::f64::consts::PI,
            qd_bound: 1e3,
        }
    }

    /// Integration substeps per control period.
    pub fn substeps(&self) -> usize {
        (self.ts / self.h).round() as usize
    }

    /// Number of control samples in the run, `floor(horizon/Ts) + 1`.
    pub fn samples(&self) -> usize {
        (self.horizon / self.ts + 1e-9).floor() as usize + 1
    }

    fn validate(&self) -> Result<()> {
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
        positive("ts", self.ts)?;
        positive("h", self.h)?;
        positive("horizon", self.horizon)?;
        positive("q_bound", self.q_bound)?;
        positive("qd_bound", self.qd_bound)?;
        let ratio = self.ts / self.h;
        if self.h > self.ts || (ratio - ratio.round()).abs() > 1e-9 * ratio {
            return Err(SimError::InvalidSetting {
                name: "h",
                value: self.h,
                reason: "Ts/h must be a positive integer",
            });
        }
        Ok(())
    }
}

/// One control sample: what the controller saw and commanded at `t_k`.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample<const N: usize> {
    /// Sample time `t_k` (s).
    pub t: f64,
    /// Measured state.
    pub state: State<N>,
    /// Reference position `q_d(t_k)` (rad).
    pub q_ref: Vector<N>,
    /// Commanded torque `τ_k` (N·m), held until `t_{k+1}`.
    pub tau: Vector<N>,
    /// Sliding variable `S_k`, if the controller has one.
    pub surface: Option<Vector<N>>,
    /// Adaptive estimates after the step.
    pub estimates: Vec<f64>,
}

impl<const N: usize> Sample<N> {
    /// Tracking error `e = q − q_d` (rad).
    pub fn error(&self) -> Vector<N> {
        self.state.q - self.q_ref
    }
}

/// Why and where a run diverged.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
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

/// What a run produced: the samples up to the end or the divergence.
#[derive(Debug, Clone)]
pub struct RunOutcome<const N: usize> {
    /// The control samples, in time order.
    pub samples: Vec<Sample<N>>,
    /// `Some` if the run stopped early.
    pub divergence: Option<Divergence>,
    /// The settings of the run.
    pub settings: SimSettings,
}

impl<const N: usize> RunOutcome<N> {
    /// The samples, or the divergence as an error.
    ///
    /// # Errors
    /// The [`Divergence`] if the run diverged.
    pub fn into_result(self) -> core::result::Result<Vec<Sample<N>>, Divergence> {
        match self.divergence {
            Some(d) => Err(d),
            None => Ok(self.samples),
        }
    }
}

fn diverged<const N: usize>(t: f64, x: &State<N>, reason: String) -> Divergence {
    Divergence {
        t,
        reason,
        q: x.q.iter().copied().collect(),
        qd: x.qd.iter().copied().collect(),
    }
}

/// Checks a state against NaN/Inf and the bounds.
fn check_state<const N: usize>(t: f64, x: &State<N>, s: &SimSettings) -> core::result::Result<(), Divergence> {
    if !x.is_finite() {
        return Err(diverged(t, x, "non-finite state".into()));
    }
    if let Some(i) = x.q.iter().position(|v| v.abs() > s.q_bound) {
        return Err(diverged(t, x, format!("|q{}| > {} rad", i + 1, s.q_bound)));
    }
    if let Some(i) = x.qd.iter().position(|v| v.abs() > s.qd_bound) {
        return Err(diverged(t, x, format!("|q̇{}| > {} rad/s", i + 1, s.qd_bound)));
    }
    Ok(())
}

/// One classical RK4 step of length `h` from `(t, x)` with the torque held. With
/// `left_limit`, the last stage is evaluated just before `t + h` (the largest float below
/// it), so a jump of the dynamics at `t + h` (a fault onset) does not leak into the step.
fn rk4<P: Plant<N> + ?Sized, const N: usize>(
    plant: &P,
    t: f64,
    x: &State<N>,
    tau: &Vector<N>,
    h: f64,
    left_limit: bool,
) -> core::result::Result<State<N>, robodyn::RobodynError> {
    let t_end = if left_limit { (t + h).next_down() } else { t + h };
    let k1 = plant.derivative(t, x, tau)?;
    let k2 = plant.derivative(t + h / 2.0, &x.advanced(&k1, h / 2.0), tau)?;
    let k3 = plant.derivative(t + h / 2.0, &x.advanced(&k2, h / 2.0), tau)?;
    let k4 = plant.derivative(t_end, &x.advanced(&k3, h), tau)?;
    Ok(State {
        q: x.q + (k1.q + k2.q * 2.0 + k3.q * 2.0 + k4.q) * (h / 6.0),
        qd: x.qd + (k1.qd + k2.qd * 2.0 + k3.qd * 2.0 + k4.qd) * (h / 6.0),
    })
}

/// The step ends in `(t0, t1]`: the grid `t0 + j h` with every breakpoint inside the interval
/// added (a breakpoint within a millionth of a step of a grid point replaces it). Each end is
/// flagged `true` if it is a breakpoint.
fn step_ends(breakpoints: &[f64], (t0, t1): (f64, f64), n: usize, h: f64) -> impl Iterator<Item = (f64, bool)> + '_ {
    let snap = 1e-6 * h;
    let grid = (1..=n).map(move |j| if j == n { t1 } else { t0 + j as f64 * h });
    let mut inside = breakpoints
        .iter()
        .copied()
        .filter(move |&b| b > t0 + snap && b <= t1 + snap)
        .peekable();
    let mut pending: Option<f64> = None;
    let mut grid = grid.peekable();
    core::iter::from_fn(move || {
        let g = pending.take().or_else(|| grid.next())?;
        match inside.peek().copied() {
            Some(b) if (b - g).abs() <= snap => {
                inside.next();
                Some((b, true))
            }
            Some(b) if b < g => {
                inside.next();
                pending = Some(g);
                Some((b, true))
            }
            _ => Some((g, false)),
        }
    })
}

/// Integrates from `t0` to `t1` with steps of at most `h`, ending a step at every breakpoint
/// inside the interval.
fn integrate<P: Plant<N> + ?Sized, const N: usize>(
    plant: &P,
    breakpoints: &[f64],
    interval: (f64, f64),
    x0: State<N>,
    tau: &Vector<N>,
    s: &SimSettings,
) -> core::result::Result<State<N>, Divergence> {
    let mut x = x0;
    let mut t = interval.0;
    for (end, at_breakpoint) in step_ends(breakpoints, interval, s.substeps(), s.h) {
        x = rk4(plant, t, &x, tau, end - t, at_breakpoint).map_err(|e| diverged(t, &x, format!("plant: {e}")))?;
        t = end;
        check_state(t, &x, s)?;
    }
    Ok(x)
}

/// `true` for controller errors that mean the numbers blew up (a divergence), not misuse.
fn is_numerical(e: &smc_ftc::ControlError) -> bool {
    matches!(
        e,
        smc_ftc::ControlError::NonFinite { .. }
            | smc_ftc::ControlError::Fractional(fracal::FracalError::NonFiniteInput { .. })
    )
}

/// Runs the closed loop from `x0` over `settings.horizon`.
///
/// At each `t_k = k Ts` the controller gets the measured state and the reference and its
/// torque is held (zero-order hold) while the plant is integrated to `t_{k+1}` by RK4 with
/// step `h`, ending steps at the plant's breakpoints (fault onsets). A non-finite state, a
/// state beyond the bounds, a plant failure or a non-finite controller output stops the run:
/// the outcome keeps the samples so far and the [`Divergence`].
///
/// # Errors
/// Invalid settings, or a controller error that is not a non-finite value (for instance a
/// history built too short for the horizon).
pub fn simulate<P, C, T, const N: usize>(
    plant: &P,
    controller: &mut C,
    trajectory: &T,
    x0: State<N>,
    settings: SimSettings,
) -> Result<RunOutcome<N>>
where
    P: Plant<N> + ?Sized,
    C: Controller<N> + ?Sized,
    T: Trajectory<N> + ?Sized,
{
    settings.validate()?;
    if (controller.sample_period() - settings.ts).abs() > 1e-12 * settings.ts {
        return Err(SimError::InvalidSetting {
            name: "ts",
            value: settings.ts,
            reason: "must equal the controller's sample period",
        });
    }
    let breakpoints = plant.breakpoints();
    let n = settings.samples();
    let mut samples = Vec::with_capacity(n);
    let mut x = x0;
    let outcome = |samples, divergence| RunOutcome {
        samples,
        divergence,
        settings,
    };
    if let Err(d) = check_state(0.0, &x, &settings) {
        return Ok(outcome(samples, Some(d)));
    }
    for k in 0..n {
        let t = k as f64 * settings.ts;
        let r = trajectory.sample(t);
        let tau = match controller.control(t, &x.q, &x.qd, &r) {
            Ok(tau) => tau,
            Err(e) if is_numerical(&e) => {
                return Ok(outcome(samples, Some(diverged(t, &x, format!("controller: {e}")))));
            }
            Err(e) => return Err(e.into()),
        };
        samples.push(Sample {
            t,
            state: x,
            q_ref: r.q,
            tau,
            surface: controller.surface(),
            estimates: controller.adaptive_estimates().to_vec(),
        });
        if k + 1 == n {
            break;
        }
        let t_next = (k + 1) as f64 * settings.ts;
        match integrate(plant, &breakpoints, (t, t_next), x, &tau, &settings) {
            Ok(next) => x = next,
            Err(d) => return Ok(outcome(samples, Some(d))),
        }
    }
    Ok(outcome(samples, None))
}
