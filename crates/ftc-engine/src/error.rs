//! The engine's error types: [`SimError`] for settings that cannot be built or run, and
//! [`PlantError`] for a plant that cannot be evaluated at a state (in a closed loop, a
//! divergence).

/// A closed loop that cannot be set up or run. A diverging run is not an error of this kind:
/// it is a result ([`crate::settings::Divergence`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A numeric setting out of its range.
    #[error("invalid simulation setting `{name}` = {value:?}: {reason}")]
    InvalidSetting {
        /// The setting's key (its key path in a scenario file).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// The valid range.
        reason: &'static str,
    },
    /// Settings that do not fit together (an integrator for the wrong loop, parts built for
    /// another number of joints).
    #[error("{0}")]
    Mismatch(String),
    /// The controller failed in a way that is not a divergence (misuse, a full history).
    #[error("controller: {0}")]
    Control(#[from] smc_ftc::ControlError),
    /// A model error outside a run.
    #[error("model: {0}")]
    Model(#[from] robodyn::RobodynError),
    /// A fault description is invalid.
    #[error("fault: {0}")]
    Fault(#[from] faults::FaultError),
    /// Writing a trace failed.
    #[error("{path}: {source}")]
    Io {
        /// What was written.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, SimError>;

/// Why a plant could not give its state derivative: in a closed loop, a divergence.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PlantError {
    /// The model failed (a non-finite state or torque, an inertia matrix that cannot be
    /// factored).
    #[error("{0}")]
    Model(#[from] robodyn::RobodynError),
    /// The fault model failed.
    #[error("fault: {0}")]
    Fault(#[from] faults::FaultError),
}
