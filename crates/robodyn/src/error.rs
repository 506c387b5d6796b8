//! The crate's error type.

use alloc::string::String;

/// Everything that can go wrong in `robodyn`.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RobodynError {
    /// The inertia matrix is not positive definite at the configuration the caller passed
    /// (Cholesky failed).
    #[error("the {dof}-joint inertia matrix is not positive definite at this configuration")]
    NotPositiveDefinite {
        /// Joints of the model.
        dof: usize,
    },
    /// A state or torque entry is NaN or infinite.
    #[error("non-finite {what}[{index}] = {value}")]
    NonFinite {
        /// Which argument (`"q"`, `"qd"`, `"tau"`…).
        what: &'static str,
        /// Joint index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A model description is invalid (negative mass, non-finite parameter, a robot
    /// description that is not a serial chain…).
    #[error("invalid model `{model}`: {reason}")]
    InvalidModel {
        /// The model's name (or file).
        model: String,
        /// What is wrong, and where.
        reason: String,
    },
    /// No built-in model has this name.
    #[cfg(feature = "std")]
    #[error("unknown model `{name}` (known: {known})")]
    UnknownModel {
        /// The requested name.
        name: String,
        /// Comma-separated list of the known names.
        known: String,
    },
    /// A vector has the wrong number of joints.
    #[error("`{what}` has {got} entries, the model has {expected} joints")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// Degrees of freedom of the model.
        expected: usize,
        /// Entries given.
        got: usize,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, RobodynError>;
