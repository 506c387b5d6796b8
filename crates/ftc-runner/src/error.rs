//! The executor's error type.

use ftc_scenario::ScenarioError;

/// Runs that could not be executed, stored or read back.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RunnerError {
    /// A run could not be built or run: which one, and why.
    #[error("{label}: {source}")]
    Run {
        /// The run (its experiment and label, or its index in a campaign).
        label: String,
        /// What went wrong (boxed: the variant stays small).
        source: Box<ScenarioError>,
    },
    /// A campaign or scenario could not be read.
    #[error("{0}")]
    Scenario(#[from] ScenarioError),
    /// A results file has a line that is not a result (not at its end, where a crash may
    /// have cut it: there it is dropped with a warning).
    #[error("{file}:{line}: not a run result ({message}); move the file away to start over")]
    Corrupt {
        /// The file.
        file: String,
        /// Its 1-based line.
        line: usize,
        /// What the reader said.
        message: String,
    },
    /// Another process writes to the directory.
    #[error("{dir}: another `ftc` process is writing here (its lock is held); wait for it or use another directory")]
    Busy {
        /// The directory.
        dir: String,
    },
    /// Directories, campaigns or shards that do not fit together.
    #[error("{0}")]
    Mismatch(String),
    /// Reading or writing a file failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or directory.
        path: String,
        /// The underlying error.
        source: std::io::Error,
    },
    /// The thread pool could not be started.
    #[error("thread pool: {0}")]
    Pool(String),
}

/// Shorthand for results of this crate.
pub type Result<T> = core::result::Result<T, RunnerError>;

pub(crate) fn io_error(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> RunnerError + '_ {
    move |source| RunnerError::Io { path: path.display().to_string(), source }
}
