//! Building a scenario into a closed loop and running it: the one place each setting of the
//! spec becomes an object.

use std::io::Write;
use std::time::Instant;

use faults::FaultSet;
use robodyn::catalog::{self, AnyModel};
use robodyn::{Manipulator, Vector};
use smc_ftc::reference::{Feng2002Trajectory, PaperTrajectory3, ReferenceSample, SetPoint, Sinusoid, Trajectory};
use smc_ftc::{AnyContinuousController, AnyController, ContinuousController, Controller};

use super::{ControlLoop, SaturationSpec, Scenario, TrajectorySpec, UncertaintySpec};
use crate::continuous::simulate_continuous;
use crate::error::{Result, SimError};
use crate::inloop::{Measured, Saturation, Sensor};
use crate::integrator::PlantIntegrator;
use crate::metrics::MetricsAccumulator;
use crate::ode::Adaptive;
use crate::plant::{JointUncertainty, ManipulatorPlant, NoUncertainty, State, TimeLoad, Uncertainty};
use crate::result::{Provenance, RunId, RunResult};
use crate::observer::Observer;
use crate::sampled::simulate;
use crate::settings::SimSettings;
use crate::trace::{CsvTrace, Envelope};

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

/// A setting that cannot be built: its key path and why.
type Issue = (String, SimError);

fn issue(path: &str, e: impl Into<SimError>) -> Issue {
    (path.to_owned(), e.into())
}

fn scenario_issue(path: &str, message: String) -> Issue {
    (path.to_owned(), SimError::Scenario(message))
}

type Model<const N: usize> = Box<dyn Manipulator<N> + Send + Sync>;

/// The controller and integrator of one kind of loop (built once per run).
#[allow(clippy::large_enum_variant)]
enum LoopParts<const N: usize> {
    /// A sampled controller, the plant integrated between samples.
    Sampled {
        controller: AnyController<Model<N>, N>,
        integrator: PlantIntegrator,
    },
    /// A continuous controller integrated with the plant.
    Continuous {
        controller: AnyContinuousController<Model<N>, N>,
        solver: Adaptive,
    },
}

/// Everything a run needs, built from the spec.
struct Prepared<const N: usize> {
    plant: ManipulatorPlant<Model<N>, Box<dyn Uncertainty<N>>, N>,
    parts: LoopParts<N>,
    trajectory: Box<dyn Trajectory<N>>,
    x0: State<N>,
    sensor: Option<Sensor<N>>,
    settings: SimSettings,
    samples: u64,
    warnings: Vec<String>,
}

/// Work to do once the number of joints is known.
trait ForJoints {
    type Out;
    fn apply<const N: usize>(
        self,
        s: &Scenario,
        plant: Model<N>,
        nominal: Model<N>,
    ) -> core::result::Result<Self::Out, Issue>;
}

fn vector<const N: usize>(path: &str, v: &[f64]) -> core::result::Result<Vector<N>, Issue> {
    if v.len() != N {
        return Err(scenario_issue(
            path,
            format!("has {} entries, the model has {N} joints", v.len()),
        ));
    }
    if let Some(x) = v.iter().find(|x| !x.is_finite()) {
        return Err(scenario_issue(path, format!("{x} is not finite")));
    }
    Ok(Vector::<N>::from_column_slice(v))
}

/// A per-joint setting that must be finite and ≥ 0.
fn nonnegative<const N: usize>(path: &str, g: &smc_ftc::Gain) -> core::result::Result<Vector<N>, Issue> {
    let v = g.resolve::<N>("sensor").map_err(|e| issue(path, e))?;
    if let Some(x) = v.iter().find(|x| !(x.is_finite() && **x >= 0.0)) {
        return Err(scenario_issue(path, format!("{x} must be finite and ≥ 0")));
    }
    Ok(v)
}

/// An `M`-joint trajectory seen as one of `N` joints (built only when `N == M`).
struct Embed<const M: usize, T>(T);

impl<const M: usize, const N: usize, T: Trajectory<M>> Trajectory<N> for Embed<M, T> {
    fn sample(&self, t: f64) -> ReferenceSample<N> {
        let r = self.0.sample(t);
        let widen = |v: &Vector<M>| Vector::<N>::from_fn(|i, _| v[i]);
        ReferenceSample {
            q: widen(&r.q),
            qd: widen(&r.qd),
            qdd: widen(&r.qdd),
        }
    }
}

impl Scenario {
    /// The run's identity (see [`RunId`]).
    pub fn run_id(&self) -> RunId {
        RunId::of(self)
    }

    /// Builds every part of the run once without running it; the error names the key path.
    pub(crate) fn check(&self) -> core::result::Result<(), (String, String)> {
        struct Check;
        impl ForJoints for Check {
            type Out = ();
            fn apply<const N: usize>(self, s: &Scenario, p: Model<N>, n: Model<N>) -> core::result::Result<(), Issue> {
                s.prepare::<N>(p, n).map(drop)
            }
        }
        self.for_joints(Check).map_err(|(path, e)| (path, e.to_string()))
    }

    /// Runs the scenario, recording what `recording` asks for.
    ///
    /// # Errors
    /// [`SimError::InScenario`] naming the key path of a setting that cannot be built; a
    /// trace write failure. A divergence is a result.
    pub fn run(&self, recording: Recording<'_>) -> Result<RunOutput> {
        struct Run<'a>(Recording<'a>);
        impl ForJoints for Run<'_> {
            type Out = Result<RunOutput>;
            fn apply<const N: usize>(
                self,
                s: &Scenario,
                p: Model<N>,
                n: Model<N>,
            ) -> core::result::Result<Self::Out, Issue> {
                let prepared = s.prepare::<N>(p, n)?;
                Ok(s.execute(prepared, self.0))
            }
        }
        self.for_joints(Run(recording))
            .map_err(|(path, source)| SimError::InScenario {
                path,
                source: Box::new(source),
            })?
    }

    /// Linearises the sampled loop along its trajectory at the samples nearest to `times`
    /// (s, increasing): the spectrum of the one-sample map there (see
    /// [`crate::linearize`]).
    ///
    /// # Errors
    /// [`SimError::InScenario`] for a setting that cannot be built or a continuous loop; the
    /// inner `Err` is a linearisation that failed (the loop diverged before a requested time,
    /// or the controller does not expose its memory): a result.
    pub fn linearize(&self, times: &[f64]) -> Result<core::result::Result<crate::linearize::Linearizations, String>> {
        struct Lin<'a>(&'a [f64]);
        impl ForJoints for Lin<'_> {
            type Out = core::result::Result<crate::linearize::Linearizations, String>;
            fn apply<const N: usize>(
                self,
                s: &Scenario,
                p: Model<N>,
                n: Model<N>,
            ) -> core::result::Result<Self::Out, Issue> {
                let prepared = s.prepare::<N>(p, n)?;
                let LoopParts::Sampled {
                    mut controller,
                    mut integrator,
                } = prepared.parts
                else {
                    return Err(scenario_issue(
                        "simulation.loop",
                        "the linearisation is of the sampled loop".into(),
                    ));
                };
                if prepared.sensor.is_some() {
                    return Err(scenario_issue(
                        "sensors",
                        "the linearisation is of the loop with exact measurements".into(),
                    ));
                }
                let ts = prepared.settings.ts;
                let samples: Vec<u64> = self.0.iter().map(|t| (t / ts).round().max(0.0) as u64).collect();
                let mut map = crate::linearize::OneSampleMap::<_, _, _, _, N> {
                    plant: &prepared.plant,
                    controller: &mut controller,
                    trajectory: prepared.trajectory.as_ref(),
                    integrator: &mut integrator,
                    ts,
                };
                Ok(map
                    .initial(&prepared.x0)
                    .and_then(|z0| crate::linearize::along_trajectory(&mut map, z0, &samples)))
            }
        }
        self.for_joints(Lin(times))
            .map_err(|(path, source)| SimError::InScenario {
                path,
                source: Box::new(source),
            })
    }

    /// Builds the plant and nominal models and hands them to `job` with their joint count.
    fn for_joints<J: ForJoints>(&self, job: J) -> core::result::Result<J::Out, Issue> {
        let m = &self.model;
        match (&m.name, &m.urdf) {
            (Some(name), None) => {
                let plant = catalog::build(name, &m.plant).map_err(|e| issue("model.plant", e))?;
                let nominal = catalog::build(name, &m.nominal).map_err(|e| issue("model.nominal", e))?;
                match (plant, nominal) {
                    (AnyModel::Dof2(p), AnyModel::Dof2(n)) => job.apply::<2>(self, p, n),
                    (AnyModel::Dof3(p), AnyModel::Dof3(n)) => job.apply::<3>(self, p, n),
                    (AnyModel::Dof6(p), AnyModel::Dof6(n)) => job.apply::<6>(self, p, n),
                    _ => Err(scenario_issue(
                        "model",
                        "plant and nominal models differ in joints".into(),
                    )),
                }
            }
            (None, Some(path)) => {
                let xml = std::fs::read_to_string(path).map_err(|e| {
                    issue(
                        "model.urdf",
                        SimError::Io {
                            path: path.display().to_string(),
                            source: e,
                        },
                    )
                })?;
                let dof = robodyn::urdf::urdf_dof(&xml).map_err(|e| issue("model.urdf", e))?;
                macro_rules! urdf {
                    ($n:literal) => {{
                        let chain = robodyn::urdf::chain_from_urdf::<$n>(&xml).map_err(|e| issue("model.urdf", e))?;
                        let p = catalog::adjust_chain(chain.clone(), &m.plant).map_err(|e| issue("model.plant", e))?;
                        let n = catalog::adjust_chain(chain, &m.nominal).map_err(|e| issue("model.nominal", e))?;
                        job.apply::<$n>(self, Box::new(p), Box::new(n))
                    }};
                }
                match dof {
                    2 => urdf!(2),
                    3 => urdf!(3),
                    6 => urdf!(6),
                    other => Err(scenario_issue(
                        "model.urdf",
                        format!("{other} movable joints: scenarios run arms of 2, 3 or 6 joints"),
                    )),
                }
            }
            _ => Err(scenario_issue(
                "model",
                "give exactly one of `name` (a built-in model) and `urdf` (a file)".into(),
            )),
        }
    }

    fn trajectory_for<const N: usize>(&self) -> core::result::Result<Box<dyn Trajectory<N>>, Issue> {
        let path = "trajectory";
        let misfit = |what: &str, joints: usize| {
            scenario_issue(
                path,
                format!("the {what} trajectory is for {joints} joints, the model has {N}"),
            )
        };
        Ok(match &self.trajectory {
            TrajectorySpec::Paper { time_scale } if N == 3 => {
                Box::new(Embed::<3, _>(PaperTrajectory3 { reading: *time_scale }))
            }
            TrajectorySpec::Paper { .. } => return Err(misfit("paper's", 3)),
            TrajectorySpec::Feng2002 if N == 2 => Box::new(Embed::<2, _>(Feng2002Trajectory)),
            TrajectorySpec::Feng2002 => return Err(misfit("Feng 2002", 2)),
            TrajectorySpec::Sinusoid {
                offset,
                amplitude,
                omega,
            } => {
                if !(omega.is_finite() && *omega > 0.0) {
                    return Err(scenario_issue(
                        "trajectory.omega",
                        format!("{omega} must be finite and > 0"),
                    ));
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
            UncertaintySpec::Section61 {
                viscous,
                position_amplitude,
                position_frequency,
                load_amplitude,
            } => Box::new(JointUncertainty::<N> {
                viscous: vector("uncertainty.viscous", viscous)?,
                position_amplitude: vector("uncertainty.position_amplitude", position_amplitude)?,
                position_frequency: vector("uncertainty.position_frequency", position_frequency)?,
                load_amplitude: vector("uncertainty.load_amplitude", load_amplitude)?,
            }),
            UncertaintySpec::TimeSinusoids { joints } => {
                if joints.len() != N {
                    return Err(scenario_issue(
                        "uncertainty.joints",
                        format!("has {} entries, the model has {N} joints", joints.len()),
                    ));
                }
                for (i, terms) in joints.iter().enumerate() {
                    if terms
                        .iter()
                        .any(|t| !(t.amplitude.is_finite() && t.omega.is_finite() && t.phase.is_finite()))
                    {
                        return Err(scenario_issue(
                            &format!("uncertainty.joints[{i}]"),
                            "amplitude, omega and phase must be finite".into(),
                        ));
                    }
                }
                Box::new(TimeLoad::<N> {
                    joints: core::array::from_fn(|i| joints[i].clone()),
                })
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
                let limits = self
                    .model
                    .name
                    .as_deref()
                    .and_then(catalog::torque_limits)
                    .ok_or_else(|| {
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
            return Err(scenario_issue(
                path,
                format!("{x}: a torque limit must be finite and > 0"),
            ));
        }
        Ok(Some(Saturation { limit }))
    }

    fn prepare<const N: usize>(&self, plant: Model<N>, nominal: Model<N>) -> core::result::Result<Prepared<N>, Issue> {
        let settings = self.sim_settings();
        let samples = settings.samples().map_err(|e| issue("simulation", e))?;
        let q0 = vector::<N>("initial_state.q", &self.initial_state.q)?;
        let qd0 = match &self.initial_state.qd {
            Some(qd) => vector::<N>("initial_state.qd", qd)?,
            None => Vector::zeros(),
        };
        for (i, f) in self.faults.iter().enumerate() {
            FaultSet::new(N, vec![f.clone()]).map_err(|e| issue(&format!("faults[{i}]"), e))?;
        }
        let faults = FaultSet::new(N, self.faults.clone()).map_err(|e| issue("faults", e))?;
        let mut warnings: Vec<String> = plant
            .physical_issues()
            .iter()
            .map(|i| format!("plant model `{}`: {i}", plant.name()))
            .collect();
        if let Some(path) = &self.model.urdf {
            warnings
                .iter_mut()
                .for_each(|w| w.push_str(&format!(" ({})", path.display())));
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
                let controller = self
                    .controller
                    .build_continuous::<_, N>(nominal)
                    .map_err(|e| controller_issue(&e, e.clone()))?;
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
        Ok(Prepared {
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

    fn execute<const N: usize>(&self, p: Prepared<N>, recording: Recording<'_>) -> Result<RunOutput> {
        let start = Instant::now();
        let Prepared {
            mut plant,
            parts,
            trajectory,
            x0,
            sensor,
            settings,
            samples,
            warnings,
        } = p;
        let (name, estimate_names, has_surface) = match &parts {
            LoopParts::Sampled { controller, .. } => (
                controller.name().to_owned(),
                controller.estimate_names(),
                controller.surface().is_some(),
            ),
            LoopParts::Continuous { controller, .. } => (
                controller.name().to_owned(),
                controller.estimate_names(),
                !matches!(controller, AnyContinuousController::ComputedTorque(_)),
            ),
        };
        let first_fault = self.faults.iter().map(|f| f.profile.onset()).min_by(f64::total_cmp);
        let mut metrics = MetricsAccumulator::<N>::new(settings.ts, first_fault);
        let mut envelope = recording.envelope.then(|| Envelope::new(samples, N));
        let mut trace = recording.trace.map(|w| {
            CsvTrace::new(
                w,
                &self.output.signals,
                self.output.trace_stride,
                estimate_names,
                has_surface,
            )
        });
        let outcome = {
            let mut observers: Vec<&mut dyn Observer<N>> = vec![&mut metrics];
            if let Some(e) = envelope.as_mut() {
                observers.push(e);
            }
            if let Some(t) = trace.as_mut() {
                observers.push(t);
            }
            match parts {
                LoopParts::Sampled {
                    mut controller,
                    mut integrator,
                } => simulate(
                    &mut plant,
                    // Without `[sensors]` the ideal sensor: it passes the state through exactly.
                    &mut Measured {
                        inner: &mut controller,
                        sensor: sensor.unwrap_or_else(Sensor::ideal),
                    },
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
            t.finish().map_err(|source| SimError::Io {
                path: "trace".into(),
                source,
            })?;
        }
        if let Some(e) = envelope.as_mut() {
            e.finish();
        }
        let (metrics, diagnostics) = metrics.finish(&outcome);
        Ok(RunOutput {
            result: RunResult {
                id: self.run_id(),
                tag: None,
                point: None,
                scenario: self.clone(),
                controller: name,
                estimate_names: estimate_names.iter().map(|s| (*s).to_owned()).collect(),
                metrics,
                divergence: outcome.divergence,
                diagnostics,
                warnings,
                provenance: Provenance {
                    generator: concat!("bench-sims ", env!("CARGO_PKG_VERSION")).to_owned(),
                    wall_time_s: start.elapsed().as_secs_f64(),
                },
            },
            envelope,
        })
    }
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
    (path, source.into())
}
