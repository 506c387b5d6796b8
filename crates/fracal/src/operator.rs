//! The streaming-operator interface shared by every method and history backend.

use crate::error::Result;

/// Which operator a stream computes, with its order α > 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Operation {
    /// Fractional derivative `D^α` (Riemann–Liouville / Grünwald–Letnikov, lower terminal 0).
    Derivative(f64),
    /// Fractional integral `D^-α = I^α` (Riemann–Liouville, eq. 1a of the paper).
    Integral(f64),
}

impl Operation {
    /// The signed order ν: `+α` for a derivative, `-α` for an integral.
    pub fn signed_order(self) -> f64 {
        match self {
            Operation::Derivative(a) => a,
            Operation::Integral(a) => -a,
        }
    }

    /// The order α > 0 (unsigned).
    pub fn alpha(self) -> f64 {
        match self {
            Operation::Derivative(a) | Operation::Integral(a) => a,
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
/// sequence of inputs always gives the same bits.
pub trait StreamingOperator {
    /// Number of channels (the length of every input and output slice).
    fn channels(&self) -> usize;

    /// Sampling period `h` in seconds.
    fn step_size(&self) -> f64;

    /// Feeds `input = f(t_k)` and writes `output = (D^ν f)(t_k)` for the next `k`.
    ///
    /// # Errors
    /// A slice of the wrong length, a non-finite sample, or a full history; the operator's
    /// state is unchanged when an error is returned.
    fn step(&mut self, input: &[f64], output: &mut [f64]) -> Result<()>;

    /// Forgets the history: the next sample is again `t = 0`.
    fn reset(&mut self);

    /// Number of samples consumed since construction or the last reset.
    fn len(&self) -> usize;

    /// `true` before the first sample.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
}
