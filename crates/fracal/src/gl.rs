//! Streaming Grünwald–Letnikov operator with the full history (exact direct sum).

use crate::error::{FracalError, Result, nonzero, positive};
use crate::operator::{Operation, StreamingOperator};
use crate::weights::gl_weights;

/// Grünwald–Letnikov derivative or integral of order α over a vector signal, full history.
///
/// ```text
/// D^ν f(t_n) ≈ h^-ν Σ_{k=0}^{n} w_k f(t_{n-k})     (ν = α or -α)
/// ```
///
/// Every past sample is kept and the sum is evaluated directly, so step `n` costs `O(n)`
/// per channel; memory is `capacity × channels` samples plus `capacity` weights, allocated
/// at construction.
///
/// **Accuracy.** For a smooth `f` the scheme is first order, `O(h)`, at fixed `t > 0`, for the
/// Riemann–Liouville derivative and integral alike (it includes the singular `f(0) t^-α`
/// term of the RL derivative automatically). Near `t = 0` the error is `O(h^(1-α))`-relative
/// for derivatives of functions with `f(0) ≠ 0`, as the exact value itself is singular there.
///
/// ```
/// use fracal::{GrunwaldLetnikov, Operation, StreamingOperator};
/// // Half-integral of f = 1 is 2 sqrt(t/π).
/// let h = 1e-3;
/// let mut op = GrunwaldLetnikov::new(Operation::Integral(0.5), h, 1, 1001)?;
/// let mut y = [0.0];
/// for _ in 0..=1000 {
///     op.step(&[1.0], &mut y)?;
/// }
/// let exact = 2.0 * (1.0 / std::f64::consts::PI).sqrt();
/// assert!((y[0] - exact).abs() < 1e-3);
/// # Ok::<(), fracal::FracalError>(())
/// ```
#[derive(Debug, Clone)]
pub struct GrunwaldLetnikov {
    operation: Operation,
    h: f64,
    scale: f64,
    channels: usize,
    capacity: usize,
    weights: Vec<f64>,
    /// Channel-major, newest first: sample `n` of channel `c` is at `c·capacity + capacity−1−n`,
    /// so the samples `f(t_n), f(t_{n−1}), …, f(t_0)` pair with `w_0, w_1, …, w_n` as two
    /// contiguous slices.
    history: Vec<f64>,
    len: usize,
}

impl GrunwaldLetnikov {
    /// Builds the operator for `channels` channels sampled every `h` seconds, able to take
    /// `capacity` samples (for a horizon `T`, `capacity = floor(T/h) + 1`).
    ///
    /// # Errors
    /// α not finite and > 0, `h` not finite and > 0, or a zero `channels`/`capacity`.
    pub fn new(operation: Operation, h: f64, channels: usize, capacity: usize) -> Result<Self> {
        positive("alpha", operation.alpha())?;
        positive("h", h)?;
        nonzero("channels", channels)?;
        nonzero("capacity", capacity)?;
        let order = operation.signed_order();
        let mut weights = vec![0.0; capacity];
        gl_weights(order, &mut weights)?;
        Ok(Self {
            operation,
            h,
            scale: h.powf(-order),
            channels,
            capacity,
            weights,
            history: vec![0.0; capacity * channels],
            len: 0,
        })
    }

    /// The operation and order this stream computes.
    pub fn operation(&self) -> Operation {
        self.operation
    }

    /// Number of samples the preallocated history holds.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// The Grünwald–Letnikov weights `w_0 … w_{capacity-1}`.
    pub fn weights(&self) -> &[f64] {
        &self.weights
    }
}

/// Validates one input sample against the stream's channel count.
pub(crate) fn check_sample(
    input: &[f64],
    output: &[f64],
    channels: usize,
    sample: usize,
) -> Result<()> {
    for got in [input.len(), output.len()] {
        if got != channels {
            return Err(FracalError::ChannelMismatch {
                expected: channels,
                got,
            });
        }
    }
    if let Some((channel, &value)) = input.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(FracalError::NonFiniteInput {
            sample,
            channel,
            value,
        });
    }
    Ok(())
}

impl StreamingOperator for GrunwaldLetnikov {
    fn channels(&self) -> usize {
        self.channels
    }

    fn step_size(&self) -> f64 {
        self.h
    }

    fn step(&mut self, input: &[f64], output: &mut [f64]) -> Result<()> {
        let c = self.channels;
        check_sample(input, output, c, self.len)?;
        if self.len == self.capacity {
            return Err(FracalError::HistoryFull {
                capacity: self.capacity,
            });
        }
        let n = self.len;
        let cap = self.capacity;
        let weights = &self.weights[..=n];
        for (ch, (y, &x)) in output.iter_mut().zip(input).enumerate() {
            let column = &mut self.history[ch * cap..(ch + 1) * cap];
            column[cap - 1 - n] = x;
            *y = self.scale * dot(weights, &column[cap - 1 - n..]);
        }
        self.len += 1;
        Ok(())
    }

    fn reset(&mut self) {
        self.len = 0;
    }

    fn len(&self) -> usize {
        self.len
    }
}

/// `Σ a_i b_i` with four independent accumulators (a fixed summation order, so the result is
/// deterministic, and no loop-carried dependency on a single sum).
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for i in 0..4 {
            acc[i] += x[i] * y[i];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}
