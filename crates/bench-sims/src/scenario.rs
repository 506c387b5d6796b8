//! Scenarios: one closed-loop run described as plain, serializable data.

use faults::{Basis, FaultEffect, FaultSet, JointFault, Term, TimeProfile, Variable};
use std::sync::Arc;

use robodyn::catalog::{self, AnyModel};
use robodyn::{Manipulator, Vector};
use serde::{Deserialize, Serialize};
use smc_ftc::fonftsm::{AdaptiveModification, FonftsmConfig, FonftsmFtc, ReachingLaw, SurfaceDerivative};
use smc_ftc::reference::{
    Feng2002Trajectory, PaperTrajectory3, ReferenceSample, Sinusoid, TimeScaleReading, Trajectory,
};
use smc_ftc::{ComputedTorque, Controller};

use crate::error::{Result, SimError};
use crate::plant::{ManipulatorPlant, NoUncertainty, PaperUncertainty3, State, Uncertainty};
use crate::sim::{SimSettings, simulate};
use crate::trace::Trace;

/// Which control law a scenario runs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// The paper's FONFTSM-FTC with the §6.2 gains.
    FonftsmFtc,
    /// Computed-torque PD (natural frequency in `ctc_omega`), a harness sanity check.
    ComputedTorque,
}

/// The unknown friction and load the plant adds.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum UncertaintyKind {
    /// None.
    None,
    /// F and W of the paper's §6.1.
    PaperSection61,
}

/// How the paper's printed `0.75 τ3 (75 % partial loss)` is read (NOTES.md §6.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum LossReading {
    /// The joint delivers `0.25 τ3`: `Gτ3 = −0.75 τ3` (default).
    #[default]
    Loss,
    /// The literal `Gτ3 = +0.75 τ3` (a 75 % gain increase).
    LiteralPlus,
}

/// The readings of the paper's ambiguous equations a run uses (NOTES.md).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Readings {
    /// `D^α` of the surface (14).
    pub surface: SurfaceDerivative,
    /// Reaching law of (19).
    pub reaching_law: ReachingLaw,
    /// Adaptive-law modification of (21)–(23).
    pub adaptation: AdaptiveModification,
    /// `cos(t/5π)` of the trajectory.
    pub trajectory: TimeScaleReading,
}

/// The reference trajectory of a scenario.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum TrajectoryKind {
    /// The paper's §6.1 trajectory (3 joints).
    #[default]
    Paper,
    /// The two-link benchmark trajectory (REFERENCES.md §2.4, 2 joints).
    Feng2002,
    /// `q_d,i = q0_i + amplitude sin(ω t + i π/N)` (any number of joints).
    Sinusoid {
        /// Amplitude (rad).
        amplitude: f64,
        /// Angular frequency (rad/s).
        omega: f64,
    },
}

/// One closed-loop run, as data (all SI units).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Control law.
    pub controller: ControllerKind,
    /// Fractional order α (FONFTSM-FTC).
    pub alpha: Option<f64>,
    /// Computed-torque natural frequency (rad/s).
    pub ctc_omega: Option<f64>,
    /// Control period Ts (s).
    pub ts: f64,
    /// Integration step h (s).
    pub h: f64,
    /// Run length (s).
    pub horizon: f64,
    /// Initial joint positions (rad).
    pub q0: Vec<f64>,
    /// Initial joint velocities (rad/s).
    pub qd0: Vec<f64>,
    /// Actuator faults.
    pub faults: Vec<JointFault>,
    /// Plant model (a `robodyn::catalog` name, with its armature and friction); the
    /// controller's nominal model is the same model (its friction stays unknown to the
    /// controller: FONFTSM-FTC uses only `M`, `C q̇` and `G`).
    pub model: String,
    /// Reference trajectory.
    #[serde(default)]
    pub trajectory: TrajectoryKind,
    /// Friction and load.
    pub uncertainty: UncertaintyKind,
    /// Readings of the ambiguous equations.
    pub readings: Readings,
    /// Discretisation of the controller's fractional operators.
    #[serde(default)]
    pub fractional_method: fracal::Method,
    /// History backend of the controller's fractional operators.
    #[serde(default)]
    pub fractional_backend: fracal::Backend,
}

/// The paper's first initial state, `q(0) = −π/16` on every joint.
pub fn paper_q0() -> Vec<f64> {
    vec![-core::f64::consts::PI / 16.0; 3]
}

/// The paper's second initial state, `q(0) = (−π/12, −π/9, π/12)`.
pub fn paper_q0_second() -> Vec<f64> {
    use core::f64::consts::PI;
    vec![-PI / 12.0, -PI / 9.0, PI / 12.0]
}

/// The §6.4 fault vector: joint 2 from 10 s `20 q2² + 15 q̇2² + 25 cos q2`, joint 3 from
/// 20 s a 75 % loss (or the literal `+0.75 τ3`), abrupt (the paper gives no ς).
pub fn paper_faults(reading: LossReading) -> Vec<JointFault> {
    vec![
        JointFault {
            joint: 1,
            profile: TimeProfile::Abrupt { onset: 10.0 },
            effect: FaultEffect::Additive {
                terms: vec![
                    Term::new(20.0, Variable::Position(1), Basis::Power(2)),
                    Term::new(15.0, Variable::Velocity(1), Basis::Power(2)),
                    Term::new(25.0, Variable::Position(1), Basis::Cos),
                ],
            },
        },
        JointFault {
            joint: 2,
            profile: TimeProfile::Abrupt { onset: 20.0 },
            effect: match reading {
                LossReading::Loss => FaultEffect::LossOfEffectiveness { loss: 0.75 },
                LossReading::LiteralPlus => FaultEffect::Proportional { gain: 0.75 },
            },
        },
    ]
}

impl Scenario {
    /// FONFTSM-FTC with the §6.2 gains on the AK&B explicit PUMA with the §6.1 uncertainty,
    /// from `q0` at rest, 1 ms control and 0.1 ms RK4, no faults.
    pub fn paper(alpha: f64, q0: Vec<f64>, horizon: f64) -> Self {
        Self {
            controller: ControllerKind::FonftsmFtc,
            alpha: Some(alpha),
            ctc_omega: None,
            ts: 1e-3,
            h: 1e-4,
            horizon,
            qd0: vec![0.0; q0.len()],
            q0,
            faults: Vec::new(),
            model: robodyn::models::Puma560AkbExplicit::NAME.to_owned(),
            trajectory: TrajectoryKind::Paper,
            uncertainty: UncertaintyKind::PaperSection61,
            readings: Readings::default(),
            fractional_method: fracal::Method::GrunwaldLetnikov,
            fractional_backend: fracal::Backend::Full,
        }
    }

    /// The same scenario with another history backend for the fractional operators.
    pub fn with_backend(&self, backend: fracal::Backend) -> Self {
        Self {
            fractional_backend: backend,
            ..self.clone()
        }
    }

    /// The same scenario with both the control period and the integration step divided by
    /// `factor`.
    pub fn refined(&self, factor: f64) -> Self {
        Self {
            ts: self.ts / factor,
            h: self.h / factor,
            ..self.clone()
        }
    }

    /// Runs the scenario.
    ///
    /// # Errors
    /// An invalid scenario (unknown model, wrong vector lengths, a trajectory or uncertainty
    /// that does not fit the model, bad parameters). A divergence is a result, in the trace.
    pub fn run(&self) -> Result<Trace> {
        match catalog::model(&self.model)? {
            AnyModel::Dof2(m) => self.run_generic::<2>(Arc::from(m)),
            AnyModel::Dof3(m) => self.run_generic::<3>(Arc::from(m)),
            AnyModel::Dof6(m) => self.run_generic::<6>(Arc::from(m)),
        }
    }

    fn run_generic<const N: usize>(&self, model: Arc<dyn Manipulator<N> + Send + Sync>) -> Result<Trace> {
        let x0 = State {
            q: vector::<N>("q0", &self.q0)?,
            qd: vector::<N>("qd0", &self.qd0)?,
        };
        let faults = FaultSet::new(N, self.faults.clone())?;
        let settings = SimSettings {
            ts: self.ts,
            h: self.h,
            horizon: self.horizon,
            ..SimSettings::new(self.horizon)
        };
        let trajectory = self.trajectory_for::<N>()?;
        let nominal = Arc::clone(&model);
        let mut controller: Box<dyn Controller<N>> = match self.controller {
            ControllerKind::FonftsmFtc => {
                let alpha = self
                    .alpha
                    .ok_or_else(|| SimError::Scenario("FONFTSM-FTC needs `alpha`".into()))?;
                let config = FonftsmConfig {
                    surface: self.readings.surface,
                    reaching_law: self.readings.reaching_law,
                    adaptation: self.readings.adaptation,
                    method: self.fractional_method,
                    backend: self.fractional_backend,
                    ..FonftsmConfig::paper_section_6_2(alpha, self.ts, self.horizon)
                };
                Box::new(FonftsmFtc::new(config, nominal)?)
            }
            ControllerKind::ComputedTorque => {
                let omega = self
                    .ctc_omega
                    .ok_or_else(|| SimError::Scenario("computed torque needs `ctc_omega`".into()))?;
                Box::new(ComputedTorque::critically_damped(nominal, omega, self.ts)?)
            }
        };
        let uncertainty: Box<dyn Uncertainty<N> + Send + Sync> = match self.uncertainty {
            UncertaintyKind::None => Box::new(NoUncertainty),
            UncertaintyKind::PaperSection61 if N == 3 => Box::new(Embed::<3, _>(PaperUncertainty3)),
            UncertaintyKind::PaperSection61 => {
                return Err(SimError::Scenario(format!(
                    "the §6.1 uncertainty is for 3 joints, `{}` has {N}",
                    self.model
                )));
            }
        };
        let plant = ManipulatorPlant::new(model, uncertainty, faults)?;
        let outcome = simulate(&plant, controller.as_mut(), trajectory.as_ref(), x0, settings)?;
        Ok(Trace::from_outcome(&outcome, controller.estimate_names()))
    }

    fn trajectory_for<const N: usize>(&self) -> Result<Box<dyn Trajectory<N>>> {
        match self.trajectory {
            TrajectoryKind::Paper if N == 3 => Ok(Box::new(Embed::<3, _>(PaperTrajectory3 {
                reading: self.readings.trajectory,
            }))),
            TrajectoryKind::Feng2002 if N == 2 => Ok(Box::new(Embed::<2, _>(Feng2002Trajectory))),
            TrajectoryKind::Sinusoid { amplitude, omega } => {
                if !(amplitude.is_finite() && omega.is_finite() && omega > 0.0) {
                    return Err(SimError::Scenario(
                        "a sinusoid needs a finite amplitude and omega > 0".into(),
                    ));
                }
                let q0 = vector::<N>("q0", &self.q0)?;
                Ok(Box::new(Sinusoid {
                    offset: q0,
                    amplitude: Vector::repeat(amplitude),
                    omega,
                }))
            }
            other => Err(SimError::Scenario(format!(
                "trajectory {other:?} does not fit `{}` ({N} joints)",
                self.model
            ))),
        }
    }
}

/// An `M`-joint trajectory or uncertainty seen as one of `N` joints (the callers check
/// `N == M` before building one).
struct Embed<const M: usize, T>(T);

fn widen<const M: usize, const N: usize>(v: &Vector<M>) -> Vector<N> {
    Vector::from_fn(|i, _| v[i])
}

fn narrow<const N: usize, const M: usize>(v: &Vector<N>) -> Vector<M> {
    Vector::from_fn(|i, _| v[i])
}

impl<const M: usize, const N: usize, T: Trajectory<M>> Trajectory<N> for Embed<M, T> {
    fn sample(&self, t: f64) -> ReferenceSample<N> {
        let r = self.0.sample(t);
        ReferenceSample {
            q: widen(&r.q),
            qd: widen(&r.qd),
            qdd: widen(&r.qdd),
        }
    }
}

impl<const M: usize, const N: usize, U: Uncertainty<M>> Uncertainty<N> for Embed<M, U> {
    fn friction(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
        widen(&self.0.friction(&narrow(q), &narrow(qd)))
    }
    fn load(&self, q: &Vector<N>, qd: &Vector<N>) -> Vector<N> {
        widen(&self.0.load(&narrow(q), &narrow(qd)))
    }
}

fn vector<const N: usize>(what: &str, v: &[f64]) -> Result<Vector<N>> {
    if v.len() != N {
        return Err(SimError::Scenario(format!(
            "`{what}` has {} entries, the model has {N} joints",
            v.len()
        )));
    }
    Ok(Vector::<N>::from_column_slice(v))
}
