//! What the loops hand out: every control sample to [`Observer`]s (metrics, traces, figures),
//! so that nothing of a run is kept that they do not keep, and how the run ended
//! ([`Outcome`]).

use robodyn::Vector;

use crate::plant::State;
use crate::settings::Divergence;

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
