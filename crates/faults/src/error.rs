//! The crate's error type.

/// Everything that can go wrong when building or evaluating a fault model.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FaultError {
    /// A real parameter is outside its valid range.
    #[error("invalid fault parameter `{name}` = {value:?}: {reason}")]
    InvalidParameter {
        /// Parameter name.
        name: &'static str,
        /// Rejected value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
    /// A joint index is not a joint of the arm.
    #[error("fault refers to joint {joint} (0-based) of an arm with {dof} joints")]
    JointOutOfRange {
        /// The index used (0-based).
        joint: usize,
        /// Degrees of freedom of the arm.
        dof: usize,
    },
    /// A state or torque slice does not have one entry per joint.
    #[error("`{what}` has {got} entries, the arm has {dof} joints")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Degrees of freedom the fault set was built for.
        dof: usize,
        /// Entries given.
        got: usize,
    },
    /// A fault torque is not finite: finite but extreme states or commands overflowed, or an
    /// input was NaN or infinite.
    #[error("non-finite fault torque {value:?} on joint {joint} at t = {t} s")]
    NonFiniteTorque {
        /// The joint (0-based).
        joint: usize,
        /// The value.
        value: f64,
        /// The time (s).
        t: f64,
    },
    /// [`latch`](crate::ActuatorFault::latch) was called with a time that is not finite or
    /// is before the previous latch (samples go forward in time).
    #[error("latch at t = {t} s after a latch at t = {last} s: latches must go forward in time")]
    TimeOrder {
        /// The time given (s).
        t: f64,
        /// The previous latch's time (s; NaN if none).
        last: f64,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, FaultError>;

pub(crate) fn finite(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() { Ok(()) } else { Err(FaultError::InvalidParameter { name, value, reason: "must be finite" }) }
}

pub(crate) fn positive(name: &'static str, value: f64) -> Result<()> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(FaultError::InvalidParameter { name, value, reason: "must be finite and > 0" })
    }
}
