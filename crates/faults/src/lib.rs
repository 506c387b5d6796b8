//! # faults — actuator fault models for robot manipulators
//!
//! A faulty actuator adds a fault torque to what the controller commands (eqs. 8–11 of the
//! FONFTSM-FTC paper): joint `i` receives `τ_i + η_i(t − T_f) g_i(q, q̇, τ)`, where
//!
//! * [`TimeProfile`] is `η` (eq. 10): abrupt (a step), incipient (`1 − e^{−ς(t − T_f)}`) or
//!   intermittent (on/off periods);
//! * [`FaultEffect`] is `g`: an additive state-dependent torque, a loss of effectiveness, a
//!   proportional change, a bias, a slow drift, a stuck or floating actuator, saturation, or a
//!   rate limit (stateful: [`ActuatorFault::latch`] at each control sample);
//! * [`JointFault`] puts one of each on a joint, and [`FaultSet`] composes several;
//! * [`ActuatorFault`] is what a plant calls.
//!
//! Slices carry one entry per joint, so the crate works for any number of joints and has no
//! linear-algebra dependency. Feature `serde` (off by default) makes the descriptions
//! serializable, for scenario files.
//!
//! ## Example: the fault vector of the paper's §6.4
//!
//! ```
//! use faults::{ActuatorFault, Basis, FaultEffect, FaultSet, JointFault, Term, TimeProfile, Variable};
//!
//! let faults = FaultSet::new(3, vec![
//!     // joint 2 from 10 s: 20 q2² + 15 q̇2² + 25 cos q2
//!     JointFault {
//!         joint: 1,
//!         profile: TimeProfile::Abrupt { onset: 10.0 },
//!         effect: FaultEffect::Additive { terms: vec![
//!             Term::new(20.0, Variable::Position(1), Basis::Power(2)),
//!             Term::new(15.0, Variable::Velocity(1), Basis::Power(2)),
//!             Term::new(25.0, Variable::Position(1), Basis::Cos),
//!         ]},
//!     },
//!     // joint 3 from 20 s: 75 % loss of effectiveness
//!     JointFault {
//!         joint: 2,
//!         profile: TimeProfile::Abrupt { onset: 20.0 },
//!         effect: FaultEffect::LossOfEffectiveness { loss: 0.75 },
//!     },
//! ])?;
//! let mut g = [0.0; 3];
//! faults.fault_torque(25.0, &[0.0; 3], &[0.0; 3], &[1.0, 2.0, 4.0], &mut g)?;
//! for (got, want) in g.iter().zip([0.0, 25.0, -3.0]) {
//!     assert!((got - want).abs() < 1e-12);
//! }
//! # Ok::<(), faults::FaultError>(())
//! ```
#![cfg_attr(not(feature = "std"), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]

extern crate alloc;

mod effect;
mod error;
mod fault;
mod profile;

pub use effect::{Basis, FaultEffect, Term, Variable};
pub use error::{FaultError, Result};
pub use fault::{ActuatorFault, FaultSet, JointFault};
pub use profile::TimeProfile;

/// The README examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
