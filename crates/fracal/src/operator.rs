//! The streaming-operator interface shared by every method and history backend.

use crate::error::Result;
use crate::real::Real;

/// Which operator a stream computes, with its order α > 0 (lower terminal 0).
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(tag = "op", content = "alpha", rename_all = "snake_case"))]
pub enum Operation {
    /// Riemann–Liouville derivative `D^α f = (d/dt)^⌈α⌉ I^(⌈α⌉−α) f` (paper eq. 1b).
    Derivative(f64),
    /// Caputo derivative `ᶜD^α f = I^(1−α) f'` (`0 < α < 1`): the RL derivative of `f − f(0)`.
    CaputoDerivative(f64),
    /// Riemann–Liouville integral `D^-α f = I^α f` (paper eq. 1a).
    Integral(f64),
}

impl Operation {
    /// The signed order ν: `+α` for a derivative, `−α` for an integral.
    pub fn signed_order(self) -> f64 {
        match self {
            Operation::Derivative(a) | Operation::CaputoDerivative(a) => a,
            Operation::Integral(a) => -a,
        }
    }

    /// The order α > 0 (unsigned).
    pub fn alpha(self) -> f64 {
        match self {
            Operation::Derivative(a) | Operation::CaputoDerivative(a) | Operation::Integral(a) => a,
        }
    }
}

/// A fractional operator applied sample by sample to a vector signal.
///
/// Samples arrive at `t_k = k h`, `k = 0, 1, …` (the lower terminal is `t = 0`, the first
/// sample). Each call of [`step`](StreamingOperator::step) takes the signal's value at the
/// next `t_k`, one entry per channel, and writes the operator's value at that same `t_k`.
/// Channels are independent: the operator is applied to each one separately.
///
/// Implementations preallocate at construction: `step` never allocates, and the same
/// sequence of inputs always gives the same bits. `T` is the float type of the samples and
/// the state ([`Real`]: `f64` by default; [`FractionalStream<f32>`](crate::FractionalStream)
/// for a single-precision FPU).
pub trait StreamingOperator<T: Real = f64> {
    /// Number of channels (the length of every input and output slice).
    fn channels(&self) -> usize;

    /// Sampling period `h` in seconds.
    fn step_size(&self) -> f64;

    /// Feeds `input = f(t_k)` and writes the operator's value at `t_k` into `output`.
    ///
    /// # Errors
    /// A slice of the wrong length, a non-finite sample, or a full history; the operator's
    /// state is unchanged when an error is returned.
    fn step(&mut self, input: &[T], output: &mut [T]) -> Result<()>;

    /// Reverts the last successful [`step`](StreamingOperator::step) exactly, leaving the
    /// operator as it was before it (one level). A caller that steps several operators as
    /// one transaction (a controller step) undoes the ones already stepped when a later one
    /// fails. Costs `O(channels)`: nothing is copied on the step itself.
    ///
    /// # Errors
    /// [`FracalError::NothingToUndo`](crate::FracalError::NothingToUndo) if there was no
    /// step since construction, the last reset or the last undo.
    fn undo(&mut self) -> Result<()>;

    /// Forgets the history: the next sample is again `t = 0`.
    fn reset(&mut self);

    /// Number of samples consumed since construction or the last reset.
    fn len(&self) -> usize;

    /// Length of the operator's state vector (see [`read_state`](StreamingOperator::read_state)).
    fn state_len(&self) -> usize;

    /// Writes the operator's memory as a flat vector: everything the next outputs depend on
    /// besides the next inputs (past samples, history modes, the first samples), in an order
    /// that does not depend on where a ring buffer stands. With
    /// [`write_state`](StreamingOperator::write_state) this makes the operator a state-space
    /// system for linearisation and checkpoints; the sample count is not part of it.
    fn read_state(&self, out: &mut [T]);

    /// Overwrites the operator's memory with `x` (as [`read_state`](StreamingOperator::read_state)
    /// lays it out), keeping the sample count; the last step can no longer be undone.
    ///
    /// # Errors
    /// [`FracalError::ChannelMismatch`](crate::FracalError::ChannelMismatch) if `x` does not
    /// have [`state_len`](StreamingOperator::state_len) entries.
    fn write_state(&mut self, x: &[T]) -> Result<()>;

    /// `true` before the first sample.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Validates one input sample against the stream's channel count.
pub(crate) fn check_sample<T: Real>(input: &[T], output: &[T], channels: usize, sample: usize) -> Result<()> {
    for got in [input.len(), output.len()] {
        if got != channels {
            return Err(crate::FracalError::ChannelMismatch { expected: channels, got });
        }
    }
    if let Some((channel, &value)) = input.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(crate::FracalError::NonFiniteInput { sample, channel, value: value.widen() });
    }
    Ok(())
}
