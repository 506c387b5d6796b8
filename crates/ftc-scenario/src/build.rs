//! Building a scenario into a closed loop, and running it: the one place each setting of the
//! spec becomes an object. [`Scenario::build`] makes the run's parts once ([`BuiltRun`]); a
//! check is a build, and the same build is what runs.

use std::io::Write;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use faults::FaultSet;
use ftc_engine::continuous::simulate_continuous;
use ftc_engine::inloop::{Measured, Saturation, Sensor};
use ftc_engine::integrator::PlantIntegrator;
use ftc_engine::metrics::MetricsAccumulator;
use ftc_engine::observer::Observer;
use ftc_engine::ode::Adaptive;
use ftc_engine::plant::{JointUncertainty, ManipulatorPlant, NoUncertainty, State, TimeLoad, Uncertainty};
use ftc_engine::sampled::simulate;
use ftc_engine::settings::SimSettings;
use ftc_engine::trace::{CsvTrace, Envelope};
use robodyn::catalog::{self, AnyModel};
use robodyn::{Manipulator, Vector};
use smc_ftc::reference::{Feng2002Trajectory, PaperTrajectory3, ReferenceSample, SetPoint, Sinusoid, Trajectory};
use smc_ftc::{AnyContinuousController, AnyController, ContinuousController, Controller};

use crate::error::{Result, ScenarioError};
use crate::result::{Provenance, RunId, RunResult};
use crate::spec::{ControlLoop, SaturationSpec, Scenario, TrajectorySpec, UncertaintySpec};

/// What a run records besides its result.
#[derive(Default)]
pub struct Recording<'a> {
    /// Write the trace (the scenario's `output` signals and stride) as CSV here.
    pub trace: Option<&'a mut dyn Write>,
    /// Keep a bounded envelope of `q`, `q_ref`, `e`, `τ` for figures.
    pub envelope: bool,
}

/// A run's result, and its envelope if one was asked for.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The typed result.
    pub result: RunResult,
    /// The figures' data.
    pub envelope: Option<Envelope>,
}

/// A setting that cannot be built: its key path and why (boxed: the build's `Result`s stay
/// small on the path that succeeds).
type Issue = Box<(String, ScenarioError)>;

fn issue(path: &str, e: impl Into<ScenarioError>) -> Issue {
    Box::new((path.to_owned(), e.into()))
}

fn scenario_issue(path: &str, message: String) -> Issue {
    Box::new((path.to_owned(), ScenarioError::Invalid(message)))
}

/// A model behind a pointer: the plant's and the nominal model's type in a built run.
pub type Model<const N: usize> = Box<dyn Manipulator<N> + Send + Sync>;

/// The controller and integrator of one kind of loop.
#[allow(clippy::large_enum_variant)]
pub enum LoopParts<const N: usize> {
    /// A sampled controller, the plant integrated between samples.
    Sampled {
        /// The controller.
        controller: AnyController<Model<N>, N>,
        /// The plant's integrator over one control period.
        integrator: PlantIntegrator,
    },
    /// A continuous controller integrated with the plant.
    Continuous {
        /// The controller.
        controller: AnyContinuousController<Model<N>, N>,
        /// The integrator of plant and controller together.
        solver: Adaptive,
    },
}

/// Every part of an `N`-joint run, built from its scenario.
pub struct Built<const N: usize> {
    /// The simulated arm: model, friction and load, faults, saturation.
    pub plant: ManipulatorPlant<Model<N>, Box<dyn Uncertainty<N>>, N>,
    /// Controller and integrator.
    pub parts: LoopParts<N>,
    /// The reference.
    pub trajectory: Box<dyn Trajectory<N> + Send + Sync>,
    /// The state at `t = 0`.
    pub x0: State<N>,
    /// What the controller measures (`None`: the exact state).
    pub sensor: Option<Sensor<N>>,
    /// Control period, horizon and bounds.
    pub settings: SimSettings,
    /// Control samples of the run.
    pub samples: u64,
    /// Physically impossible model parameters, found while building.
    pub warnings: Vec<String>,
}

/// A built run's parts, by joint count.
enum Joints {
    Two(Box<Built<2>>),
    Three(Box<Built<3>>),
    Six(Box<Built<6>>),
}

/// A scenario built into its closed loop: what [`Scenario::build`] returns, ready to
/// [`run`](Self::run) (or to be taken apart by [`with_parts`](Self::with_parts)).
pub struct BuiltRun {
    scenario: Scenario,
    joints: Joints,
}

/// Work on a built run's parts, generic in the joint count (the linearisation of the
/// sampled loop, say).
pub trait WithParts {
    /// What the work returns.
    type Out;
    /// Does the work on the parts of `scenario`.
    fn apply<const N: usize>(self, scenario: &Scenario, parts: Built<N>) -> Self::Out;
}

/// Builds so far in this process (see [`builds`]).
static BUILDS: AtomicU64 = AtomicU64::new(0);

/// How many times [`Scenario::build`] has built a run in this process: a counting hook for
/// the tests that show each run is built once.
pub fn builds() -> u64 {
    BUILDS.load(Ordering::Relaxed)
}

impl BuiltRun {
    /// The scenario it was built from.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The run's control samples.
    pub fn samples(&self) -> u64 {
        match &self.joints {
            Joints::Two(b) => b.samples,
            Joints::Three(b) => b.samples,
            Joints::Six(b) => b.samples,
        }
    }

    /// Runs it, recording what `recording` asks for.
    ///
    /// # Errors
    /// A trace write failure or a controller error that is not a divergence. A divergence is
    /// a result.
    pub fn run(self, recording: Recording<'_>) -> Result<RunOutput> {
        match self.joints {
            Joints::Two(b) => execute(&self.scenario, *b, recording),
            Joints::Three(b) => execute(&self.scenario, *b, recording),
            Joints::Six(b) => execute(&self.scenario, *b, recording),
        }
    }

    /// Hands the parts to `work`, with their joint count.
    pub fn with_parts<W: WithParts>(self, work: W) -> W::Out {
        match self.joints {
            Joints::Two(b) => work.apply(&self.scenario, *b),
            Joints::Three(b) => work.apply(&self.scenario, *b),
            Joints::Six(b) => work.apply(&self.scenario, *b),
        }
    }
}

fn vector<const N: usize>(path: &str, v: &[f64]) -> core::result::Result<Vector<N>, Issue> {
    if v.len() != N {
        return Err(scenario_issue(path, format!("has {} entries, the model has {N} joints", v.len())));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(scenario_issue(path, format!("{x:?} is not finite")));
    }
    Ok(Vector::<N>::from_column_slice(v))
}

/// A per-joint setting that must be finite and ≥ 0.
fn nonnegative<const N: usize>(path: &str, g: &smc_ftc::Gain) -> core::result::Result<Vector<N>, Issue> {
    let v = g.resolve::<N>("sensor").map_err(|e| issue(path, e))?;
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(scenario_issue(path, format!("{x:?} must be finite and ≥ 0")));
    }
    Ok(v)
}

/// An `M`-joint trajectory seen as one of `N` joints (built only when `N == M`).
struct Embed<const M: usize, T>(T);

impl<const M: usize, const N: usize, T: Trajectory<M>> Trajectory<N> for Embed<M, T> {
    fn sample(&self, t: f64) -> ReferenceSample<N> {
        let r = self.0.sample(t);
        let widen = |v: &Vector<M>| Vector::<N>::from_fn(|i, _| v[i]);
        ReferenceSample { q: widen(&r.q), qd: widen(&r.qd), qdd: widen(&r.qdd) }
    }
}

impl Scenario {
    /// The run's identity (see [`RunId`]).
    pub fn run_id(&self) -> RunId {
        RunId::of(self)
    }

    /// Builds every part of the run: the one build of a run, which checks every setting.
    ///
    /// # Errors
    /// [`ScenarioError::At`] naming the key path of a setting that cannot be built.
    pub fn build(&self) -> Result<BuiltRun> {
        BUILDS.fetch_add(1, Ordering::Relaxed);
        let joints = self.build_joints().map_err(|i| {
            let (path, source) = *i;
            ScenarioError::At { path, source: Box::new(source) }
        })?;
        Ok(BuiltRun { scenario: self.clone(), joints })
    }

    /// Builds the scenario and runs it (`build()?.run(recording)`).
    ///
    /// # Errors
    /// As [`build`](Self::build) and [`BuiltRun::run`].
    pub fn run(&self, recording: Recording<'_>) -> Result<RunOutput> {
        self.build()?.run(recording)
    }

    /// Builds the plant and nominal models and hands them to `job` with their joint count.
    fn build_joints(&self) -> core::result::Result<Joints, Issue> {
        let m = &self.model;
        match (&m.name, &m.urdf) {
            (Some(name), None) => {
                let plant = catalog::build(name, &m.plant).map_err(|e| issue("model.plant", e))?;
                let nominal = catalog::build(name, &m.nominal).map_err(|e| issue("model.nominal", e))?;
                match (plant, nominal) {
                    (AnyModel::Dof2(p), AnyModel::Dof2(n)) => Ok(Joints::Two(Box::new(self.parts::<2>(p, n)?))),
                    (AnyModel::Dof3(p), AnyModel::Dof3(n)) => Ok(Joints::Three(Box::new(self.parts::<3>(p, n)?))),
                    (AnyModel::Dof6(p), AnyModel::Dof6(n)) => Ok(Joints::Six(Box::new(self.parts::<6>(p, n)?))),
                    _ => Err(scenario_issue("model", "plant and nominal models differ in joints".into())),
                }
            }
            (None, Some(path)) => {
                let xml = crate::document::read_text(path, crate::document::MAX_DOCUMENT_BYTES)
                    .map_err(|e| issue("model.urdf", e))?;
                let dof = robodyn::urdf::urdf_dof(&xml).map_err(|e| issue("model.urdf", e))?;
                macro_rules! urdf {
                    ($n:literal) => {{
                        let chain = robodyn::urdf::chain_from_urdf::<$n>(&xml).map_err(|e| issue("model.urdf", e))?;
                        let p = catalog::adjust_chain(chain.clone(), &m.plant).map_err(|e| issue("model.plant", e))?;
                        let n = catalog::adjust_chain(chain, &m.nominal).map_err(|e| issue("model.nominal", e))?;
                        self.parts::<$n>(Box::new(p), Box::new(n))
                    }};
                }
                match dof {
                    2 => Ok(Joints::Two(Box::new(urdf!(2)?))),
                    3 => Ok(Joints::Three(Box::new(urdf!(3)?))),
                    6 => Ok(Joints::Six(Box::new(urdf!(6)?))),
                    other => Err(scenario_issue(
                        "model.urdf",
                        format!("{other} movable joints: scenarios run arms of 2, 3 or 6 joints"),
                    )),
                }
            }
            _ => {
                Err(scenario_issue("model", "give exactly one of `name` (a built-in model) and `urdf` (a file)".into()))
            }
        }
    }

    fn trajectory_for<const N: usize>(&self) -> core::result::Result<Box<dyn Trajectory<N> + Send + Sync>, Issue> {
        let path = "trajectory";
        let misfit = |what: &str, joints: usize| {
            scenario_issue(path, format!("the {what} trajectory is for {joints} joints, the model has {N}"))
        };
        Ok(match &self.trajectory {
            TrajectorySpec::Paper { time_scale } if N == 3 => {
                Box::new(Embed::<3, _>(PaperTrajectory3 { reading: *time_scale }))
            }
            TrajectorySpec::Paper { .. } => return Err(misfit("paper's", 3)),
            TrajectorySpec::Feng2002 if N == 2 => Box::new(Embed::<2, _>(Feng2002Trajectory)),
            TrajectorySpec::Feng2002 => return Err(misfit("Feng 2002", 2)),
            TrajectorySpec::Sinusoid { offset, amplitude, omega } => {
                if !(omega.is_finite() && *omega > 0.0) {
                    return Err(scenario_issue("trajectory.omega", format!("{omega:?} must be finite and > 0")));
                }
                Box::new(Sinusoid {
                    offset: vector::<N>("trajectory.offset", offset)?,
                    amplitude: vector::<N>("trajectory.amplitude", amplitude)?,
                    omega: *omega,
                })
            }
            TrajectorySpec::SetPoint { q } => Box::new(SetPoint(vector::<N>("trajectory.q", q)?)),
        })
    }

    fn uncertainty_for<const N: usize>(&self) -> core::result::Result<Box<dyn Uncertainty<N>>, Issue> {
        Ok(match &self.uncertainty {
            UncertaintySpec::None => Box::new(NoUncertainty),
            UncertaintySpec::Section61 { viscous, position_amplitude, position_frequency, load_amplitude } => {
                Box::new(JointUncertainty::<N> {
                    viscous: vector("uncertainty.viscous", viscous)?,
                    position_amplitude: vector("uncertainty.position_amplitude", position_amplitude)?,
                    position_frequency: vector("uncertainty.position_frequency", position_frequency)?,
                    load_amplitude: vector("uncertainty.load_amplitude", load_amplitude)?,
                })
            }
            UncertaintySpec::TimeSinusoids { joints } => {
                if joints.len() != N {
                    return Err(scenario_issue(
                        "uncertainty.joints",
                        format!("has {} entries, the model has {N} joints", joints.len()),
                    ));
                }
                for (i, terms) in joints.iter().enumerate() {
                    if terms.iter().any(|t| !(t.amplitude.is_finite() && t.omega.is_finite() && t.phase.is_finite())) {
                        return Err(scenario_issue(
                            &format!("uncertainty.joints[{i}]"),
                            "amplitude, omega and phase must be finite".into(),
                        ));
                    }
                }
                Box::new(TimeLoad::<N> { joints: core::array::from_fn(|i| joints[i].clone()) })
            }
        })
    }

    fn sensor_for<const N: usize>(&self) -> core::result::Result<Option<Sensor<N>>, Issue> {
        if self.sensors.is_exact() {
            return Ok(None);
        }
        let mut sensor = Sensor::<N>::ideal();
        if let Some(n) = &self.sensors.noise {
            sensor.q_std = nonnegative::<N>("sensors.noise.q_std", &n.q_std)?;
            sensor.qd_std = nonnegative::<N>("sensors.noise.qd_std", &n.qd_std)?;
            sensor.seed = n.seed;
        }
        if let Some(q) = &self.sensors.quantization {
            sensor.q_step = nonnegative::<N>("sensors.quantization.q_step", &q.q_step)?;
            sensor.qd_step = nonnegative::<N>("sensors.quantization.qd_step", &q.qd_step)?;
        }
        Ok(Some(sensor))
    }

    fn saturation_for<const N: usize>(&self) -> core::result::Result<Option<Saturation<N>>, Issue> {
        let path = "actuators.saturation";
        let limit = match &self.actuators.saturation {
            None => return Ok(None),
            Some(SaturationSpec::Model(_)) => {
                let limits = self.model.name.as_deref().and_then(catalog::torque_limits).ok_or_else(|| {
                    scenario_issue(
                        path,
                        "the model documents no torque limits (the built-in PUMA 560 models do): give them in N·m"
                            .into(),
                    )
                })?;
                vector::<N>(path, limits)?
            }
            Some(SaturationSpec::Limits(g)) => g.resolve::<N>("saturation").map_err(|e| issue(path, e))?,
        };
        if let Some(x) = limit.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
            return Err(scenario_issue(path, format!("{x:?}: a torque limit must be finite and > 0")));
        }
        Ok(Some(Saturation { limit }))
    }

    fn parts<const N: usize>(&self, plant: Model<N>, nominal: Model<N>) -> core::result::Result<Built<N>, Issue> {
        let settings = self.sim_settings();
        let samples = settings.samples().map_err(|e| match &e {
            ftc_engine::SimError::InvalidSetting { name, .. } => issue(name, e),
            _ => issue("simulation", e),
        })?;
        if samples > crate::spec::LONG_RUN_SAMPLES && !self.simulation.long_run {
            return Err(scenario_issue(
                "simulation.horizon",
                format!(
                    "horizon / ts = {:.3e} s / {:.3e} s is {samples} samples, more than {:e}: set `simulation.long_run = true` to run it",
                    self.simulation.horizon,
                    self.simulation.ts,
                    crate::spec::LONG_RUN_SAMPLES as f64
                ),
            ));
        }
        if self.output.trace_stride == 0 {
            return Err(scenario_issue(
                "output.trace_stride",
                "0: must be ≥ 1 (the trace writes every `trace_stride`-th sample)".into(),
            ));
        }
        let q0 = vector::<N>("initial_state.q", &self.initial_state.q)?;
        let qd0 = match &self.initial_state.qd {
            Some(qd) => vector::<N>("initial_state.qd", qd)?,
            None => Vector::zeros(),
        };
        for (i, f) in self.faults.iter().enumerate() {
            FaultSet::new(N, vec![f.clone()]).map_err(|e| issue(&format!("faults[{i}]"), e))?;
        }
        let faults = FaultSet::new(N, self.faults.clone()).map_err(|e| issue("faults", e))?;
        let mut warnings: Vec<String> =
            plant.physical_issues().iter().map(|i| format!("plant model `{}`: {i}", plant.name())).collect();
        if let Some(path) = &self.model.urdf {
            warnings.iter_mut().for_each(|w| w.push_str(&format!(" ({})", path.display())));
        }
        let parts = match self.simulation.control_loop {
            ControlLoop::Sampled => {
                if let Some(capacity) = self.controller.backend().and_then(|b| b.capacity())
                    && (capacity as u64) < samples
                {
                    return Err(scenario_issue(
                        "controller.backend.capacity",
                        format!("a full history of {capacity} samples cannot hold the run's {samples} samples"),
                    ));
                }
                if let Some(fracal::Backend::Soe { horizon, .. }) = self.controller.backend()
                    && horizon < samples
                {
                    return Err(scenario_issue(
                        "controller.backend.horizon",
                        format!(
                            "the sum-of-exponentials history meets its tolerance up to lag {horizon}, the run has {samples} samples: raise the horizon (2^30 = 12 days at 1 kHz)"
                        ),
                    ));
                }
                LoopParts::Sampled {
                    integrator: self
                        .simulation
                        .integrator
                        .build(settings.ts)
                        .map_err(|e| issue("simulation.integrator", e))?,
                    controller: self
                        .controller
                        .build::<_, N>(nominal, settings.ts)
                        .map_err(|e| controller_issue(&e, e.clone()))?,
                }
            }
            ControlLoop::Continuous => {
                let controller =
                    self.controller.build_continuous::<_, N>(nominal).map_err(|e| controller_issue(&e, e.clone()))?;
                let solver = self
                    .simulation
                    .integrator
                    .build_adaptive(2 * N + controller.state_len())
                    .map_err(|e| issue("simulation.integrator", e))?;
                LoopParts::Continuous { controller, solver }
            }
        };
        let sensor = self.sensor_for::<N>()?;
        if sensor.is_some() && matches!(parts, LoopParts::Continuous { .. }) {
            return Err(scenario_issue(
                "sensors",
                "sensor noise and quantisation act on the samples of the sampled loop".into(),
            ));
        }
        let plant = ManipulatorPlant::new(plant, self.uncertainty_for::<N>()?, faults)
            .map_err(|e| issue("faults", e))?
            .with_saturation(self.saturation_for::<N>()?);
        Ok(Built {
            plant,
            parts,
            trajectory: self.trajectory_for::<N>()?,
            x0: State { q: q0, qd: qd0 },
            sensor,
            settings,
            samples,
            warnings,
        })
    }
}

fn execute<const N: usize>(scenario: &Scenario, p: Built<N>, recording: Recording<'_>) -> Result<RunOutput> {
    let start = Instant::now();
    let Built { mut plant, parts, trajectory, x0, sensor, settings, samples, warnings } = p;
    let (name, estimate_names, has_surface) = match &parts {
        LoopParts::Sampled { controller, .. } => {
            (controller.name().to_owned(), controller.estimate_names(), controller.surface().is_some())
        }
        LoopParts::Continuous { controller, .. } => (
            controller.name().to_owned(),
            controller.estimate_names(),
            !matches!(controller, AnyContinuousController::ComputedTorque(_)),
        ),
    };
    let first_fault = scenario.faults.iter().map(|f| f.profile.onset()).min_by(f64::total_cmp);
    let mut metrics = MetricsAccumulator::<N>::new(settings.ts, first_fault)
        .with_fault_windows(scenario.faults.iter().map(|f| (f.joint, f.profile.onset())));
    let mut envelope = recording.envelope.then(|| Envelope::new(samples, N));
    let mut trace = recording
        .trace
        .map(|w| CsvTrace::new(w, &scenario.output.signals, scenario.output.trace_stride, estimate_names, has_surface));
    let outcome = {
        let mut observers: Vec<&mut dyn Observer<N>> = vec![&mut metrics];
        if let Some(e) = envelope.as_mut() {
            observers.push(e);
        }
        if let Some(t) = trace.as_mut() {
            observers.push(t);
        }
        match parts {
            LoopParts::Sampled { mut controller, mut integrator } => simulate(
                &mut plant,
                // Without `[sensors]` the ideal sensor: it passes the state through exactly.
                &mut Measured { inner: &mut controller, sensor: sensor.unwrap_or_else(Sensor::ideal) },
                trajectory.as_ref(),
                &mut integrator,
                x0,
                settings,
                &mut observers,
            )?,
            LoopParts::Continuous { controller, mut solver } => simulate_continuous(
                &mut plant,
                &controller,
                trajectory.as_ref(),
                &mut solver,
                x0,
                settings,
                &mut observers,
            )?,
        }
    };
    if let Some(t) = trace {
        t.finish().map_err(|source| ScenarioError::Io { path: "trace".into(), source })?;
    }
    if let Some(e) = envelope.as_mut() {
        e.finish();
    }
    let (metrics, diagnostics) = metrics.finish(&outcome);
    Ok(RunOutput {
        result: RunResult {
            id: scenario.run_id(),
            tag: None,
            point: None,
            scenario: scenario.clone(),
            controller: name,
            estimate_names: estimate_names.iter().map(|s| (*s).to_owned()).collect(),
            metrics,
            divergence: outcome.divergence,
            diagnostics,
            warnings,
            provenance: Provenance {
                generator: concat!("ftc-scenario ", env!("CARGO_PKG_VERSION")).to_owned(),
                wall_time_s: start.elapsed().as_secs_f64(),
            },
        },
        envelope,
    })
}

/// The key path of a controller error: `controller.<parameter>`.
fn controller_issue(e: &smc_ftc::ControlError, source: smc_ftc::ControlError) -> Issue {
    let path = match e {
        smc_ftc::ControlError::InvalidParameter { name, index, .. } => {
            format!("controller.{}", smc_ftc::ParameterName { name, index: *index })
        }
        smc_ftc::ControlError::DimensionMismatch { name, .. } => format!("controller.{name}"),
        smc_ftc::ControlError::Fractional(_) => "controller.backend".to_owned(),
        _ => "controller".to_owned(),
    };
    Box::new((path, source.into()))
}
