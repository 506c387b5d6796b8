//! # bench-sims — closed-loop scenarios for manipulator controllers
//!
//! The harness that puts the layers together: a [`plant::Plant`] (a `robodyn` model plus
//! friction, load disturbance and `faults`), a `smc_ftc` controller sampled every `Ts` with
//! zero-order hold, and a reference trajectory, integrated by RK4 ([`sim::simulate`]).
//! [`scenario::Scenario`] describes a run as data; [`metrics::Metrics`] scores it;
//! [`reproduce`] re-runs the paper's §6 experiments and writes figures, traces, metrics and
//! a report. The `ftc` binary is the command-line front end.
//!
//! ## Example
//!
//! ```
//! use bench_sims::scenario::Scenario;
//!
//! // FONFTSM-FTC, α = 0.3, started on the reference, 0.2 s.
//! let run = Scenario::paper(0.3, vec![0.0; 3], 0.2).run()?;
//! assert!(!run.metrics.diverged);
//! assert!(run.metrics.rmse.iter().all(|&e| e < 1e-2));
//! # Ok::<(), bench_sims::SimError>(())
//! ```

pub mod bench;
mod error;
pub mod experiments;
pub mod metrics;
mod parallel;
pub mod plant;
pub mod plot;
pub mod regression;
pub mod report;
pub mod reproduce;
pub mod scenario;
pub mod sim;
pub mod trace;

pub use error::{Result, SimError};

/// The README examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
