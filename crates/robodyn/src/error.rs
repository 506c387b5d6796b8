//! The crate's error type.

#[cfg(feature = "std")]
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
    #[error("non-finite {what}[{index}] = {value:?}")]
    NonFinite {
        /// Which argument (`"q"`, `"qd"`, `"tau"`…).
        what: &'static str,
        /// Joint index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A parameter of a chain or model is outside its valid range (a body's mass, armature,
    /// friction, transform, limit or inertia; a DH link's parameter; a scale; gravity). Static
    /// text and numbers only, so that it is the same without `std`.
    #[error("invalid {}: {value:?} {reason}", Indexed { what, index: *index })]
    InvalidParameter {
        /// The parameter (`"body mass"`, `"inertia_scale"`, `"gravity"`, `"DH link parameter"` …).
        what: &'static str,
        /// The body, link or entry (0-based) it belongs to.
        index: Option<usize>,
        /// The offending value (NaN for a parameter that is not one number: a transform, an
        /// inertia matrix).
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// A robot description is invalid (a URDF that is malformed or not a serial chain, an
    /// unknown named constant …); with `std`.
    #[cfg(feature = "std")]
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

/// `what` or `what[index]`, for messages.
struct Indexed {
    what: &'static str,
    index: Option<usize>,
}

impl core::fmt::Display for Indexed {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self.index {
            Some(i) => write!(f, "{}[{i}]", self.what),
            None => f.write_str(self.what),
        }
    }
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, RobodynError>;
