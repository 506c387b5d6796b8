//! # smc-ftc — fault-tolerant sliding-mode control of robot manipulators
//!
//! * [`Controller`]: the sampled-controller interface (state and reference in, torque out,
//!   allocation-free and deterministic after construction).
//! * [`fonftsm::FonftsmFtc`]: the paper's FONFTSM-FTC, eqs. (14), (18)–(23), with the
//!   readings of the garbled equations as named options.
//! * [`ComputedTorque`]: computed-torque PD, the classic model-based baseline.
//! * [`reference`](mod@reference): reference trajectories, including the paper's §6.1 trajectory.
//!
//! The nominal model is any [`robodyn::Manipulator`]; fractional operators come from
//! [`fracal`].
//!
//! ## Example
//!
//! ```
//! use robodyn::{Vector, models::Puma560AkbExplicit};
//! use smc_ftc::fonftsm::{FonftsmConfig, FonftsmFtc};
//! use smc_ftc::reference::{PaperTrajectory3, Trajectory};
//! use smc_ftc::Controller;
//!
//! let config = FonftsmConfig::<3>::paper_section_6_2(0.1, 1e-3, 1.0);
//! let mut ctrl = FonftsmFtc::new(config, Puma560AkbExplicit::new())?;
//! let reference = PaperTrajectory3::default().sample(0.0);
//! // Starting on the reference: zero error, so the torque is the model's feed-forward.
//! let tau = ctrl.control(0.0, &reference.q, &reference.qd, &reference)?;
//! assert!(tau.iter().all(|x| x.is_finite()));
//! assert!(ctrl.surface().unwrap().norm() < 1e-12);
//! # Ok::<(), smc_ftc::ControlError>(())
//! ```

mod computed_torque;
mod controller;
mod error;
pub mod fonftsm;
pub mod reference;
pub mod sig;

pub use computed_torque::ComputedTorque;
pub use controller::Controller;
pub use error::{ControlError, Result};

/// The README examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
