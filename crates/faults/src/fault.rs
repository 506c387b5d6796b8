//! Faults on joints, their composition, and the trait a plant uses.

use alloc::vec;
use alloc::vec::Vec;

use crate::effect::FaultEffect;
use crate::error::{FaultError, Result};
use crate::profile::TimeProfile;

/// An actuator fault as the plant sees it: the fault torque `η(t − T_f) ∘ Gτ(q, q̇, τ)` that
/// the actuators add to the commanded torque `τ` (eqs. 8–11).
///
/// Slices have one entry per joint: `q` (rad), `qd` (rad/s), `tau` and `out` (N·m).
/// Implementations never allocate.
pub trait ActuatorFault {
    /// Degrees of freedom of the arm the fault was built for.
    fn dof(&self) -> usize;

    /// Writes the fault torque at time `t` (s) into `out` (N·m, overwritten) for the
    /// commanded torque `tau` held since the last [`latch`](Self::latch).
    ///
    /// # Errors
    /// [`FaultError::DimensionMismatch`] if a slice does not have [`dof`](Self::dof) entries;
    /// [`FaultError::NonFiniteTorque`] if a fault torque is not finite (`out` is then
    /// unspecified).
    fn fault_torque(&self, t: f64, q: &[f64], qd: &[f64], tau: &[f64], out: &mut [f64]) -> Result<()>;

    /// Tells the faults a new command `tau` (N·m) is held from time `t` (s) on (a control
    /// sample): stateful faults such as a rate limit update their delivered torque here.
    /// Call it once per sample, in time order, before integrating the sample's interval.
    ///
    /// # Errors
    /// [`FaultError::DimensionMismatch`] if `tau` does not have [`dof`](Self::dof) entries;
    /// [`FaultError::TimeOrder`] if `t` is not finite or is before the previous latch.
    fn latch(&mut self, t: f64, tau: &[f64]) -> Result<()>;

    /// The first time after `after` (s) at which the fault torque may jump (an onset, a
    /// switch of an intermittent fault), or `None`; an integrator ends a step there.
    fn next_breakpoint(&self, after: f64) -> Option<f64>;
}

/// One fault on one joint: what it does and when.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct JointFault {
    /// The faulty joint (0-based).
    pub joint: usize,
    /// When the fault develops.
    pub profile: TimeProfile,
    /// What it does.
    pub effect: FaultEffect,
}

/// A validated collection of joint faults on an arm with `dof` joints.
///
/// Several faults on the same joint compose additively: each computes its fault torque from
/// the commanded torque, and the torques add (eq. 11, `τ = τ0 + Gτ`).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct FaultSet {
    dof: usize,
    faults: Vec<JointFault>,
    /// Per fault, the delivered torque of a rate limit (the command while inactive).
    delivered: Vec<f64>,
    /// Time of the last latch, if any.
    last_latch: Option<f64>,
}

impl FaultSet {
    /// Validates `faults` against an arm with `dof` joints.
    ///
    /// # Errors
    /// A joint out of range or an invalid parameter, naming it.
    pub fn new(dof: usize, faults: Vec<JointFault>) -> Result<Self> {
        for f in &faults {
            if f.joint >= dof {
                return Err(FaultError::JointOutOfRange { joint: f.joint, dof });
            }
            f.profile.validate()?;
            f.effect.validate(dof)?;
        }
        Ok(Self { dof, delivered: vec![0.0; faults.len()], faults, last_latch: None })
    }

    /// A fault-free arm.
    pub fn none(dof: usize) -> Self {
        Self { dof, ..Self::default() }
    }

    /// The faults.
    pub fn faults(&self) -> &[JointFault] {
        &self.faults
    }

    /// `true` if there are no faults.
    pub fn is_empty(&self) -> bool {
        self.faults.is_empty()
    }
}

impl ActuatorFault for FaultSet {
    fn dof(&self) -> usize {
        self.dof
    }

    fn fault_torque(&self, t: f64, q: &[f64], qd: &[f64], tau: &[f64], out: &mut [f64]) -> Result<()> {
        for (what, got) in [("q", q.len()), ("qd", qd.len()), ("tau", tau.len()), ("out", out.len())] {
            if got != self.dof {
                return Err(FaultError::DimensionMismatch { what, dof: self.dof, got });
            }
        }
        out.fill(0.0);
        for (f, &delivered) in self.faults.iter().zip(&self.delivered) {
            let eta = f.profile.eta(t);
            if eta != 0.0 {
                let elapsed = t - f.profile.onset();
                out[f.joint] += eta * f.effect.torque(q, qd, tau[f.joint], elapsed, delivered);
            }
        }
        match out.iter().position(|g| !g.is_finite()) {
            Some(joint) => Err(FaultError::NonFiniteTorque { joint, value: out[joint], t }),
            None => Ok(()),
        }
    }

    fn latch(&mut self, t: f64, tau: &[f64]) -> Result<()> {
        if tau.len() != self.dof {
            return Err(FaultError::DimensionMismatch { what: "tau", dof: self.dof, got: tau.len() });
        }
        if !t.is_finite() || self.last_latch.is_some_and(|last| t < last) {
            return Err(FaultError::TimeOrder { t, last: self.last_latch.unwrap_or(f64::NAN) });
        }
        let dt = self.last_latch.map_or(0.0, |last| t - last);
        for (f, u) in self.faults.iter().zip(self.delivered.iter_mut()) {
            let command = tau[f.joint];
            *u = match f.effect {
                // Active: move towards the command by at most rate · Δt; the first sample
                // (Δt = 0) starts from the command.
                FaultEffect::RateLimit { rate } if f.profile.eta(t) != 0.0 && self.last_latch.is_some() => {
                    let step = rate * dt;
                    *u + (command - *u).clamp(-step, step)
                }
                _ => command,
            };
        }
        self.last_latch = Some(t);
        Ok(())
    }

    fn next_breakpoint(&self, after: f64) -> Option<f64> {
        self.faults.iter().filter_map(|f| f.profile.next_breakpoint(after)).min_by(f64::total_cmp)
    }
}
