//! The controller trait: the seam between control laws and the simulation harness.

use robodyn::Vector;

use crate::error::Result;
use crate::reference::ReferenceSample;

/// A sampled joint-torque controller for an `N`-joint arm.
///
/// The harness calls [`control`](Controller::control) at the sample instants
/// `t_k = k Ts` (`k = 0, 1, …`) with the measured state and the reference at `t_k`, and holds
/// the returned torque until the next sample (zero-order hold).
///
/// After construction a control step never allocates, and the same sequence of inputs gives
/// the same bits.
pub trait Controller<const N: usize> {
    /// A short name of the control law and its variant, for reports.
    fn name(&self) -> &str;

    /// The control period `Ts` (s) the controller was built for.
    fn sample_period(&self) -> f64;

    /// Joint torques `τ` (N·m) at time `t` (s) for the measured `q` (rad), `q̇` (rad/s) and
    /// the reference `q_d, q̇_d, q̈_d`.
    ///
    /// # Errors
    /// A non-finite input or output, a `t` that is not the next sample instant, or a failure
    /// of an internal operator (a history built too short for the run).
    fn control(&mut self, t: f64, q: &Vector<N>, qd: &Vector<N>, reference: &ReferenceSample<N>) -> Result<Vector<N>>;

    /// Returns the controller to its state at construction (`t = 0`, initial estimates).
    fn reset(&mut self);

    /// The sliding variable `S` of the last step, for controllers that have one.
    fn surface(&self) -> Option<Vector<N>> {
        None
    }

    /// The adaptive estimates after the last step (empty for non-adaptive laws); their
    /// meaning is given by [`estimate_names`](Controller::estimate_names).
    fn adaptive_estimates(&self) -> &[f64] {
        &[]
    }

    /// Names of the adaptive estimates, e.g. `["beta0", "beta1", "beta_chi"]`.
    fn estimate_names(&self) -> &'static [&'static str] {
        &[]
    }
}

/// Tracks the sample index so a controller can insist on being called at `k Ts`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct SampleClock {
    ts: f64,
    k: usize,
}

impl SampleClock {
    pub(crate) fn new(ts: f64) -> Self {
        Self { ts, k: 0 }
    }

    /// Checks `t` against the next sample instant and advances.
    pub(crate) fn tick(&mut self, t: f64) -> Result<()> {
        let expected = self.k as f64 * self.ts;
        if (t - expected).abs() > 1e-6 * self.ts + 1e-12 * expected.abs() {
            return Err(crate::ControlError::SampleTimeMismatch { t, expected });
        }
        self.k += 1;
        Ok(())
    }

    pub(crate) fn reset(&mut self) {
        self.k = 0;
    }

    pub(crate) fn ts(&self) -> f64 {
        self.ts
    }
}
