//! The integrator seam: how the plant is advanced over one control period with the torque
//! held (zero-order hold). Fixed-step RK4 is the first implementation.

use robodyn::Vector;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::plant::{Plant, State};
use crate::sim::{Bounds, Divergence};

/// Advances a plant from one control sample to the next with the commanded torque held.
pub trait Integrator<const N: usize> {
    /// Integrates `plant` from `(t0, x0)` to `t1` with `tau` held, ending a step at every
    /// breakpoint of the plant inside `(t0, t1]`, and checks the state against `bounds` after
    /// every step.
    ///
    /// # Errors
    /// The [`Divergence`] (time, state, reason) if the state leaves the bounds, becomes
    /// non-finite, or the plant cannot be evaluated.
    fn advance<P: Plant<N> + ?Sized>(
        &mut self,
        plant: &P,
        interval: (f64, f64),
        x0: State<N>,
        tau: &Vector<N>,
        bounds: &Bounds,
    ) -> core::result::Result<State<N>, Divergence>;
}

/// How the plant is integrated between control samples (a scenario's
/// `simulation.integrator`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
#[non_exhaustive]
pub enum IntegratorSpec {
    /// Classical fourth-order Runge–Kutta with `substeps` equal steps per control period
    /// (`h = Ts / substeps`), a step ending at every fault onset.
    Rk4 {
        /// Steps per control period (1 … 100 000).
        substeps: u32,
    },
}

impl Default for IntegratorSpec {
    /// RK4 with 10 steps per control period (h = Ts/10).
    fn default() -> Self {
        IntegratorSpec::Rk4 { substeps: 10 }
    }
}

impl IntegratorSpec {
    /// The integrator for control period `ts` (s).
    ///
    /// # Errors
    /// [`SimError::InvalidSetting`] for a substep count outside 1 … 100 000.
    pub fn build(&self, ts: f64) -> Result<Rk4> {
        match *self {
            IntegratorSpec::Rk4 { substeps } => {
                if !(1..=100_000).contains(&substeps) {
                    return Err(SimError::InvalidSetting {
                        name: "simulation.integrator.substeps",
                        value: f64::from(substeps),
                        reason: "must be in 1 ..= 100000",
                    });
                }
                Ok(Rk4 {
                    substeps: substeps as usize,
                    h: ts / f64::from(substeps),
                })
            }
        }
    }
}

/// Fixed-step RK4: `substeps` steps of `h = Ts/substeps` per control period; a step ends at
/// every breakpoint, and the last stage before a breakpoint is evaluated at its left limit
/// so that an abrupt fault does not leak into the step before it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    substeps: usize,
    h: f64,
}

impl Rk4 {
    /// The step `h` (s).
    pub fn step(&self) -> f64 {
        self.h
    }
}

/// One classical RK4 step of length `h` from `(t, x)` with the torque held. With
/// `left_limit`, the last stage is evaluated just before `t + h` (the largest float below
/// it), so a jump of the dynamics at `t + h` (a fault onset) does not leak into the step.
fn rk4_step<P: Plant<N> + ?Sized, const N: usize>(
    plant: &P,
    t: f64,
    x: &State<N>,
    tau: &Vector<N>,
    h: f64,
    left_limit: bool,
) -> core::result::Result<State<N>, crate::error::PlantError> {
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
/// flagged `true` if it is a breakpoint. `next(after)` gives the first breakpoint after
/// `after`.
fn step_ends<'a>(
    next: impl Fn(f64) -> Option<f64> + 'a,
    (t0, t1): (f64, f64),
    n: usize,
    h: f64,
) -> impl Iterator<Item = (f64, bool)> + 'a {
    let snap = 1e-6 * h;
    let grid = (1..=n).map(move |j| if j == n { t1 } else { t0 + j as f64 * h });
    let mut after = t0 + snap;
    let mut inside = core::iter::from_fn(move || {
        let b = next(after).filter(|&b| b <= t1 + snap)?;
        after = b;
        Some(b)
    })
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

impl<const N: usize> Integrator<N> for Rk4 {
    fn advance<P: Plant<N> + ?Sized>(
        &mut self,
        plant: &P,
        interval: (f64, f64),
        x0: State<N>,
        tau: &Vector<N>,
        bounds: &Bounds,
    ) -> core::result::Result<State<N>, Divergence> {
        let mut x = x0;
        let mut t = interval.0;
        for (end, at_breakpoint) in step_ends(|after| plant.next_breakpoint(after), interval, self.substeps, self.h) {
            x = rk4_step(plant, t, &x, tau, end - t, at_breakpoint)
                .map_err(|e| Divergence::at(t, &x, format!("plant: {e}")))?;
            t = end;
            bounds.check(t, &x)?;
        }
        Ok(x)
    }
}
