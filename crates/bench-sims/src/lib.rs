//! # bench-sims — closed-loop scenarios for manipulator controllers
//!
//! The harness that puts the layers together. A run is data that flows one way:
//!
//! ```text
//! scenario file ─▶ Scenario ─▶ run(): plant + controller + trajectory + integrator ─▶ RunResult ─▶ report
//! ```
//!
//! * [`scenario::Scenario`]: one run as plain serde data (TOML or JSON files, unknown keys
//!   rejected, errors located by key path and line); [`Scenario::run`](scenario::Scenario::run)
//!   builds every part from it and yields a [`result::RunResult`].
//! * [`plant::Plant`] (a `robodyn` model plus friction, load disturbance and `faults`),
//!   advanced between control samples by an [`integrator::Integrator`] (fixed-step RK4), in
//!   the sampled closed loop [`sim::simulate`], which hands every sample to
//!   [`sim::Observer`]s: [`metrics::MetricsAccumulator`], [`trace::CsvTrace`],
//!   [`trace::Envelope`]. Memory does not grow with the horizon.
//! * [`experiment`]: experiments as a manifest of scenario files with overrides;
//!   [`reproduce`] runs them (in parallel, with the step-halving check); [`report`] writes
//!   `results.jsonl`, `metrics.json`, figures and `report.md` from the records;
//!   [`regression`] holds a run against committed reference numbers.
//! * The `ftc` binary is the command-line front end.
//!
//! ## Example
//!
//! ```
//! use bench_sims::scenario::{Recording, Scenario};
//!
//! // FONFTSM-FTC, α = 0.3, started on the reference, 0.2 s.
//! let run = Scenario::paper(0.3, vec![0.0; 3], 0.2).run(Recording::default())?;
//! assert!(!run.result.metrics.diverged);
//! assert!(run.result.metrics.rmse.iter().all(|&e| e < 1e-2));
//! # Ok::<(), bench_sims::SimError>(())
//! ```
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod bench;
pub mod campaign;
mod error;
pub mod experiment;
pub mod heatmap;
pub mod linearize;
mod parallel;
pub mod plot;
pub mod regression;
pub mod report;
pub mod reproduce;
pub mod result;
pub mod scenario;
pub mod tuning;

pub use error::{Result, SimError};
pub use ftc_engine::PlantError;
pub use ftc_engine::{continuous, inloop, integrator, metrics, observer, ode, plant, sampled, settings, trace};

/// The layers below, re-exported so that a user of the harness needs no matching versions of
/// their own (the controllers re-export `fracal`, `robodyn` and `nalgebra`).
pub use faults;
pub use serde_json;
pub use smc_ftc;

/// The README examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
