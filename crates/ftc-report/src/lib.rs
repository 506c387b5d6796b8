//! # ftc-report — what a reader sees
//!
//! The outputs of the harness, from typed records (never from labels):
//!
//! * [`reproduce`]: the reproduction's `report.md` (setup, readings, divergences, claims,
//!   comparisons, the analyses), `metrics.json`, `results.jsonl` and `figures/*.svg`, from
//!   `ftc-studies`' records;
//! * [`campaign`]: a campaign's summary — per grid cell and controller the failure rate and
//!   the distribution of each statistic ([`campaign::STATISTICS`]) — as CSV, Markdown and
//!   distribution figures, and the survival table of a fault campaign;
//! * [`run`]: the figures of one run (`ftc run --out`);
//! * [`tuning`]: the tuning table and the searches' convergence figures (`ftc tune`);
//! * [`plot`] and [`heatmap`]: SVG line figures and heat maps (plotters).
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod campaign;
mod error;
pub mod heatmap;
pub mod plot;
pub mod reproduce;
pub mod run;
mod table;
pub mod tuning;

pub use error::{ReportError, Result};
