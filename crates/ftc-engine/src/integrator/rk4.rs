//! Fixed-step RK4 over one control period: `substeps` equal steps, a step ending at every
//! breakpoint of the plant (a fault onset), the last stage before it at its left limit.

use robodyn::Vector;

use super::{Advanced, Hold, Integrator};
use crate::plant::{Plant, State};
use crate::settings::Divergence;

/// Fixed-step RK4: `substeps` steps of `h = Ts/substeps` per control period; a step ends at
/// every breakpoint, and the last stage before a breakpoint is evaluated at its left limit
/// so that an abrupt fault does not leak into the step before it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Rk4 {
    pub(super) substeps: usize,
    pub(super) h: f64,
}

impl Rk4 {
    /// RK4 with `substeps` equal steps over an interval of length `length` (s).
    pub(super) fn over(length: f64, substeps: usize) -> Self {
        Self { substeps, h: length / substeps as f64 }
    }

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
    fn advance<P: Plant<N> + ?Sized>(&mut self, plant: &P, x0: State<N>, hold: Hold<'_, N>) -> Advanced<N> {
        let Hold { interval, tau, bounds } = hold;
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
