//! The crate's error type.

/// Setup and I/O failures of the harness. A diverging simulation is not an error of this
/// kind: it is a result ([`crate::sim::Divergence`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A simulation setting is invalid.
    #[error("invalid simulation setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
    /// A scenario refers to something that does not exist or does not fit.
    #[error("invalid scenario: {0}")]
    Scenario(String),
    /// Building the controller failed.
    #[error("controller: {0}")]
    Control(#[from] smc_ftc::ControlError),
    /// A model error outside a run (e.g. an unknown model name).
    #[error("model: {0}")]
    Model(#[from] robodyn::RobodynError),
    /// A fault description is invalid.
    #[error("fault: {0}")]
    Fault(#[from] faults::FaultError),
    /// Writing an output failed.
    #[error("writing {path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// Drawing a figure failed.
    #[error("plotting {path}: {message}")]
    Plot {
        /// The figure file.
        path: String,
        /// What the plotting backend said.
        message: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, SimError>;

pub(crate) fn io_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> SimError + '_ {
    move |source| SimError::Io {
        path: path.display().to_string(),
        source,
    }
}
