//! The crate's error types: [`SimError`] for setup and I/O, [`PlantError`] for a plant that
//! cannot be evaluated.

/// Setup and I/O failures of the harness. A diverging simulation is not an error of this
/// kind: it is a result ([`crate::sim::Divergence`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SimError {
    /// A simulation setting is invalid.
    #[error("invalid simulation setting `{name}` = {value}: {reason}")]
    InvalidSetting {
        /// Setting name (its key in a scenario file).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// Valid range.
        reason: &'static str,
    },
    /// A scenario file could not be read as a scenario: where, and what was expected.
    #[error("{file}{}: `{path}`: {message}", location.map_or(String::new(), |(l, c)| format!(":{l}:{c}")))]
    ScenarioFile {
        /// The file (or `<string>`).
        file: String,
        /// 1-based line and column of the offending value (of its table, for errors inside
        /// one), where known.
        location: Option<(usize, usize)>,
        /// Key path of the offending value (`controller.alpha`, `faults[1].effect`…; `.`
        /// for the document).
        path: String,
        /// What was wrong and what was expected.
        message: String,
    },
    /// A value of a scenario is invalid: the key path, and the typed error.
    #[error("`{path}`: {source}")]
    InScenario {
        /// Key path of the offending value (`controller.alpha`, `model.plant`…).
        path: String,
        /// What was wrong.
        source: Box<SimError>,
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
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The closed loop cannot be set up.
    #[error("{0}")]
    Engine(#[from] ftc_engine::SimError),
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

