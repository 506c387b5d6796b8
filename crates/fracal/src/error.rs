//! The crate's error type.

/// Everything that can go wrong when building or stepping a fractional operator.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FracalError {
    /// An order, step or other real parameter is outside its valid range.
    #[error("invalid parameter `{name}` = {value:?}: {reason}")]
    InvalidParameter {
        /// Name of the parameter as it appears in the constructor.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A count (channels, capacity) is zero or otherwise unusable.
    #[error("invalid size `{name}` = {value:?}: {reason}")]
    InvalidSize {
        /// Name of the parameter.
        name: &'static str,
        /// The rejected value.
        value: usize,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A sample slice does not have one entry per channel.
    #[error("expected {expected} channels, got a slice of length {got}")]
    ChannelMismatch {
        /// Channels the operator was built with.
        expected: usize,
        /// Length of the slice that was passed.
        got: usize,
    },
    /// The preallocated history is full; the operator was built for fewer samples.
    #[error("history is full after {capacity} samples (build the operator with a larger capacity)")]
    HistoryFull {
        /// Number of samples the operator can hold.
        capacity: usize,
    },
    /// A special function cannot be evaluated at this argument.
    #[error("{what} cannot be evaluated at this argument")]
    NotComputable {
        /// Which function.
        what: &'static str,
    },
    /// The operation, method and backend do not go together.
    #[error("unsupported combination: {reason}")]
    Unsupported {
        /// What is not supported and why.
        reason: &'static str,
    },
    /// The sum-of-exponentials approximation could not reach the requested tolerance.
    #[error("sum-of-exponentials history cannot reach tolerance {tolerance:e} (best {achieved:e})")]
    SoeTolerance {
        /// Requested relative tolerance on the weights.
        tolerance: f64,
        /// Best achieved.
        achieved: f64,
    },
    /// [`undo`](crate::StreamingOperator::undo) was called with no step to revert.
    #[error("nothing to undo: no step since construction, reset or the last undo")]
    NothingToUndo,
    /// A sample is NaN or infinite.
    #[error("non-finite input {value:?} at sample {sample}, channel {channel}")]
    NonFiniteInput {
        /// Index of the sample in the stream (0 = first).
        sample: usize,
        /// Channel of the offending value.
        channel: usize,
        /// The offending value.
        value: f64,
    },
    /// A step's output overflowed (finite but extreme inputs or parameters): the step was
    /// reverted, the operator is as before it (the step before it can then no longer be
    /// undone).
    #[error("non-finite output {value:?} at sample {sample}, channel {channel}")]
    NonFiniteOutput {
        /// Index of the sample in the stream (0 = first).
        sample: usize,
        /// Channel of the offending value.
        channel: usize,
        /// The offending value.
        value: f64,
    },
}

/// The first non-finite entry of a step's output, as an error.
pub(crate) fn check_output<T: crate::Real>(output: &[T], sample: usize) -> Result<()> {
    match output.iter().position(|x| !x.is_finite()) {
        Some(channel) => Err(FracalError::NonFiniteOutput { sample, channel, value: output[channel].widen() }),
        None => Ok(()),
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, FracalError>;

/// Checks that `value` is finite and strictly positive.
pub(crate) fn positive(name: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(FracalError::InvalidParameter { name, value, reason: "must be finite and > 0" })
    }
}

/// Fails with [`FracalError::InvalidParameter`] `{ name, value, reason }` when `condition`
/// holds.
pub(crate) fn invalid_if(condition: bool, name: &'static str, value: f64, reason: &'static str) -> Result<()> {
    if condition { Err(FracalError::InvalidParameter { name, value, reason }) } else { Ok(()) }
}

/// Checks that a count is at least one.
pub(crate) fn nonzero(name: &'static str, value: usize) -> Result<usize> {
    if value == 0 { Err(FracalError::InvalidSize { name, value, reason: "must be at least 1" }) } else { Ok(value) }
}
