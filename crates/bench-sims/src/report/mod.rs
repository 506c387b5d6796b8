//! The outputs of `cargo xtask reproduce`: figures, `metrics.json` and `report.md`.

mod figures;
mod json;
mod markdown;

pub use figures::{FigureFile, write_figures};
pub use json::metrics_document;
pub use markdown::report_markdown;
