//! The crate's error type.

use ftc_runner::RunnerError;
use ftc_scenario::ScenarioError;

/// A study that cannot be read, run or checked.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum StudyError {
    /// A manifest or scenario cannot be read or built.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// The executor failed.
    #[error("{0}")]
    Runner(#[from] RunnerError),
    /// A manifest that is well formed but does not hold together (a figure naming a run that
    /// does not exist, an axis role naming no axis…).
    #[error("{0}")]
    Invalid(String),
    /// A run's committed tuned gains are missing or were found for another scenario or
    /// tuning.
    #[error("{run}: {why} (run `cargo xtask tune` to tune again)")]
    Stale {
        /// The run (`experiment/label`).
        run: String,
        /// What does not match.
        why: String,
    },
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, StudyError>;

pub(crate) fn io_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> StudyError + '_ {
    move |source| StudyError::Io { path: path.display().to_string(), source }
}
