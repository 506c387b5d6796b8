//! The crate's error type: [`ScenarioError`], for documents that cannot be read, values that
//! cannot be built and campaigns that cannot be expanded. Every error about a value names its
//! key path; an error found in a file names the file, line and column too.

/// A scenario or campaign that cannot be read or built.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum ScenarioError {
    /// A document could not be read as a scenario: where, and what was expected.
    #[error("{file}{}: `{path}`: {message}", location.map_or(String::new(), |(l, c)| format!(":{l}:{c}")))]
    File {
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
    At {
        /// Key path of the offending value (`controller.alpha`, `model.plant`…).
        path: String,
        /// What was wrong.
        source: Box<ScenarioError>,
    },
    /// Something does not exist or does not fit (a misfit of parts, a bad override, an
    /// invalid sweep).
    #[error("{0}")]
    Invalid(String),
    /// More than can be held or finished: what, how many, and the limit.
    #[error("{what}: {size} is more than the limit of {limit} ({reason})")]
    TooLarge {
        /// What is too large (`simulation`: samples of a run, `sweep`: runs of a campaign…).
        what: String,
        /// Its size.
        size: u128,
        /// The limit.
        limit: u128,
        /// Why the limit is there, and how to pass it where that is possible.
        reason: &'static str,
    },
    /// The engine refused a setting, or a part (controller, model, fault) could not be built:
    /// [`SimError`](ftc_engine::SimError) carries the typed error of the part's crate (boxed:
    /// it is the largest variant, and every `Result` of the build carries this type).
    #[error("{0}")]
    Sim(#[source] Box<ftc_engine::SimError>),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

macro_rules! through_engine {
    ($($error:ty),*) => {$(
        impl From<$error> for ScenarioError {
            fn from(e: $error) -> Self {
                ScenarioError::Sim(Box::new(e.into()))
            }
        }
    )*};
}
through_engine!(ftc_engine::SimError, smc_ftc::ControlError, robodyn::RobodynError, faults::FaultError);

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, ScenarioError>;

/// Maps an I/O error on `path` to [`ScenarioError::Io`].
pub fn io_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ScenarioError + '_ {
    move |source| ScenarioError::Io { path: path.display().to_string(), source }
}
