//! # ftc-engine — the closed loop of a manipulator and its controller
//!
//! The engine of the FONFTSM-FTC harness, with no notion of files: a [`plant::Plant`] (a
//! `robodyn` model with friction, load and `faults`), advanced between control samples by an
//! [`integrator::Integrator`], in the sampled loop [`sampled::simulate`] (a digital
//! controller with zero-order hold) or the continuous loop [`continuous::simulate_continuous`]
//! (the law evaluated inside the ODE, integrated by [`ode::Adaptive`]). Every sample goes to
//! [`observer::Observer`]s — [`metrics::MetricsAccumulator`], [`trace::CsvTrace`],
//! [`trace::Envelope`] — so memory does not depend on the horizon. What lies between
//! controller and arm (sensor noise, quantisation, saturation) is [`inloop`]. Scenario files,
//! campaigns and reports are the crates above (`ftc-scenario`, `ftc-runner`, `ftc-studies`,
//! `ftc-report`; `bench-sims` for the whole harness).
//!
//! ## Example
//!
//! Computed torque on the closed-form PUMA 560, held to a set point:
//!
//! ```
//! use ftc_engine::integrator::IntegratorSpec;
//! use ftc_engine::metrics::MetricsAccumulator;
//! use ftc_engine::observer::Observer;
//! use ftc_engine::plant::{ManipulatorPlant, NoUncertainty, State};
//! use ftc_engine::sampled::simulate;
//! use ftc_engine::settings::{Bounds, SimSettings};
//! use robodyn::Vector;
//! use robodyn::models::Puma560AkbExplicit;
//! use smc_ftc::reference::SetPoint;
//! use smc_ftc::{ComputedTorque, ComputedTorqueConfig};
//!
//! let ts = 1e-3;
//! let mut plant = ManipulatorPlant::new(Puma560AkbExplicit::new(), NoUncertainty, faults::FaultSet::none(3))?;
//! let config = ComputedTorqueConfig::critically_damped(20.0);
//! let mut controller = ComputedTorque::<_, 3>::new(&config, Puma560AkbExplicit::new(), ts)?;
//! let goal = SetPoint(Vector::<3>::new(0.3, -0.2, 0.1));
//! let mut integrator = IntegratorSpec::default().build(ts)?;
//! let settings = SimSettings { ts, horizon: 2.0, bounds: Bounds::default() };
//! let mut metrics = MetricsAccumulator::<3>::new(ts, None);
//! let x0 = State { q: Vector::zeros(), qd: Vector::zeros() };
//! let outcome = simulate(&mut plant, &mut controller, &goal, &mut integrator, x0, settings, &mut [&mut metrics])?;
//! let (m, _) = metrics.finish(&outcome);
//! assert!(!m.diverged && m.final_abs_error.iter().all(|&e| e < 1e-4));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod chattering;
pub mod continuous;
mod error;
pub mod inloop;
pub mod integrator;
pub mod metrics;
pub mod observer;
pub mod ode;
pub mod plant;
pub mod sampled;
pub mod settings;
pub mod trace;

pub use error::{PlantError, Result, SimError};

/// The layers below, re-exported so that a user of the engine needs no matching versions of
/// their own.
pub use faults;
pub use smc_ftc;
