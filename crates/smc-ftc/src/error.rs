//! The crate's error type.

/// Everything that can go wrong when building or stepping a controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ControlError {
    /// A gain or other parameter is outside its valid range.
    #[error("invalid controller parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as in the paper (`alpha`, `r`, `phi`, `k1[0]`…).
        name: String,
        /// The rejected value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// The controller was called at a time that is not its next sample instant.
    #[error("controller sampled at t = {t} s, expected its next sample t = {expected} s")]
    SampleTimeMismatch {
        /// The time passed.
        t: f64,
        /// The next sample instant `k Ts`.
        expected: f64,
    },
    /// A measured state, reference or computed torque is NaN or infinite.
    #[error("non-finite {what}[{index}] = {value} at t = {t} s")]
    NonFinite {
        /// Which quantity.
        what: &'static str,
        /// Joint index.
        index: usize,
        /// The offending value.
        value: f64,
        /// Time (s).
        t: f64,
    },
    /// A fractional operator failed (its history is full, or it got a bad sample).
    #[error("fractional operator: {0}")]
    Fractional(#[from] fracal::FracalError),
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, ControlError>;

pub(crate) fn positive(name: impl Into<String>, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(ControlError::InvalidParameter {
            name: name.into(),
            value,
            reason: "must be finite and > 0",
        })
    }
}

pub(crate) fn positive_entries<const N: usize>(name: &str, v: &robodyn::Vector<N>) -> Result<()> {
    v.iter()
        .enumerate()
        .try_for_each(|(i, &x)| positive(format!("{name}[{i}]"), x))
}

pub(crate) fn finite_entries<const N: usize>(what: &'static str, v: &robodyn::Vector<N>, t: f64) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        Some(index) => Err(ControlError::NonFinite {
            what,
            index,
            value: v[index],
            t,
        }),
        None => Ok(()),
    }
}
