//! Fair tuning: every controller of a comparison searched by the same derivative-free
//! method (argmin's particle swarm, in log-gain space), for the same cost under the same
//! limits, with a fixed seed and evaluation budget (NOTES.md, "Fair comparisons"). A
//! swarm's evaluations of one iteration are one batch of jobs on the executor, so the
//! particles run in parallel and a point evaluated before (in this invocation or, through
//! the cache, an earlier one) is not run again.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::particleswarm::ParticleSwarm;
use ftc_engine::metrics::Metrics;
use ftc_runner::{Job, Runner};
use ftc_scenario::document::Source;
use ftc_scenario::keypath::Override;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, StudyError};
use crate::experiment::{Experiment, Tuning};
use crate::tuned::{BestPoint, TunedGains};

/// The search: a particle swarm of `particles` for `iterations` iterations, seeded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Search {
    /// Particles (≥ 2).
    pub particles: usize,
    /// Iterations after the initial swarm (≥ 1).
    pub iterations: u64,
    /// Seed of the swarm's random numbers.
    pub seed: u64,
}

impl Search {
    /// Cost evaluations the search makes: the initial swarm and one per particle and
    /// iteration.
    pub fn budget(&self) -> usize {
        self.particles * (self.iterations as usize + 1)
    }
}

/// Limits every controller of a comparison is held to (per joint).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Peak `|τ_j|` (N·m).
    pub peak_torque: Vec<f64>,
    /// Control total variation per second of run, `TV(τ_j) / T` (N·m/s): the chattering bound.
    pub control_tv_rate: Vec<f64>,
}

/// One tuned parameter: a value searched log-uniformly in `[min, max]` and written to
/// every key of `paths` (so that, e.g., three adaptation gains move together).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Parameter {
    /// Scenario key paths set to the value (`controller.k1`, `controller.gamma[0]`, …).
    pub paths: Vec<String>,
    /// Lower bound (> 0).
    pub min: f64,
    /// Upper bound (> min).
    pub max: f64,
}

/// How the controllers of a comparison are tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningSpec {
    /// The search, the same for every controller.
    pub search: Search,
    /// The limits, the same for every controller.
    pub limits: Limits,
    /// The tuned parameters of each law, by its `controller.law` name.
    pub parameters: BTreeMap<String, Vec<Parameter>>,
}

/// The tracking cost of a run under the limits, the same for every controller (rad):
///
/// * bounded: `Σ_j RMSE_j + Σ_j [max(0, peak_j/limit_j − 1) + max(0, TV_j/(T limit_j) − 1)]`
///   (the penalty counts 1 rad per 100 % over a limit);
/// * diverged at `t_d`: `100 + 100 (1 − t_d/T)` (above every bounded run; surviving longer
///   is better).
pub fn cost(metrics: &Metrics, horizon: f64, limits: &Limits) -> f64 {
    if let Some(t) = metrics.diverged_at {
        return 100.0 + 100.0 * (1.0 - (t / horizon).clamp(0.0, 1.0));
    }
    let over = |value: f64, limit: f64| (value / limit - 1.0).max(0.0);
    let mut c: f64 = metrics.rmse.iter().sum();
    for (j, (&peak, &tv)) in metrics.peak_torque.iter().zip(&metrics.control_tv).enumerate() {
        if let Some(&limit) = limits.peak_torque.get(j) {
            c += over(peak, limit);
        }
        if let Some(&limit) = limits.control_tv_rate.get(j) {
            c += over(tv / horizon, limit);
        }
    }
    c
}

/// The cost of gains the law refuses: as bad as a divergence at `t = 0`.
pub const REFUSED: f64 = 200.0;

/// The cost of one parameter vector (log10 values): a batch of such vectors is one batch of
/// jobs on the executor.
struct Problem<'a, 'p> {
    source: &'a Source,
    label: &'a str,
    parameters: &'a [Parameter],
    limits: &'a Limits,
    horizon: f64,
    runner: &'a Runner<'p>,
    evaluations: AtomicUsize,
}

impl Problem<'_, '_> {
    fn values(&self, x: &[f64]) -> BTreeMap<String, f64> {
        self.parameters
            .iter()
            .zip(x)
            .flat_map(|(p, &lx)| {
                let v = 10f64.powf(lx.clamp(p.min.log10(), p.max.log10()));
                p.paths.iter().map(move |path| (path.clone(), v))
            })
            .collect()
    }

    /// The costs (and metrics) of points given as key path → value maps.
    fn evaluate(&self, points: &[BTreeMap<String, f64>]) -> Result<Vec<(f64, Option<Metrics>)>> {
        self.evaluations.fetch_add(points.len(), Ordering::Relaxed);
        let mut jobs = Vec::with_capacity(points.len());
        let mut slots = Vec::with_capacity(points.len());
        for point in points {
            let overrides: Vec<Override> = point.iter().map(|(k, v)| Override::set(k.clone(), *v)).collect();
            // Gains the law refuses (when read or built) are as bad as a divergence at t = 0.
            match self.source.parse_with(&overrides) {
                Ok(doc) => {
                    slots.push(Some(jobs.len()));
                    jobs.push(Job::new(format!("tuning {}", self.label), doc.scenario));
                }
                Err(_) => slots.push(None),
            }
        }
        let entries = self.runner.run_each("tuning", jobs)?;
        Ok(slots
            .into_iter()
            .map(|s| match s.map(|j| &entries[j]) {
                Some(Ok(entry)) => {
                    let m = &entry.result.metrics;
                    (cost(m, self.horizon, self.limits), Some(m.clone()))
                }
                _ => (REFUSED, None),
            })
            .collect())
    }
}

impl CostFunction for Problem<'_, '_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> core::result::Result<f64, ArgminError> {
        self.bulk_cost(std::slice::from_ref(x)).map(|c| c[0])
    }

    fn bulk_cost<P>(&self, params: &[P]) -> core::result::Result<Vec<f64>, ArgminError>
    where
        P: std::borrow::Borrow<Self::Param> + argmin::core::SyncAlias,
        f64: argmin::core::SendAlias,
        Self: argmin::core::SyncAlias,
    {
        let points: Vec<BTreeMap<String, f64>> = params.iter().map(|p| self.values(p.borrow())).collect();
        let costs = self.evaluate(&points).map_err(|e| ArgminError::msg(e.to_string()))?;
        Ok(costs.into_iter().map(|(c, _)| c).collect())
    }
}

/// Tunes the controller of a run read from `source` by `spec`: the parameters of its law are
/// searched and the best values returned with their provenance.
///
/// # Errors
/// [`StudyError::Invalid`] if the spec has no parameters for the law, a bound is not
/// `0 < min < max`, the search is smaller than 2 particles × 1 iteration, or the search
/// fails.
pub fn tune(
    runner: &Runner<'_>,
    (experiment, run): (&str, &str),
    (name, spec): (&str, &TuningSpec),
    source: &Source,
) -> Result<TunedGains> {
    let base = source.parse_with(&[])?.scenario;
    let law = base.controller.law();
    let parameters = spec
        .parameters
        .get(law)
        .filter(|p| !p.is_empty())
        .ok_or_else(|| StudyError::Invalid(format!("tuning `{name}`: no parameters for the law `{law}`")))?;
    for p in parameters {
        if !(p.min > 0.0 && p.max > p.min && p.max.is_finite()) || p.paths.is_empty() {
            return Err(StudyError::Invalid(format!(
                "tuning `{name}`, `{law}`: parameter {:?} needs key paths and 0 < min < max",
                p.paths
            )));
        }
    }
    if spec.search.particles < 2 || spec.search.iterations < 1 {
        return Err(StudyError::Invalid(format!("tuning `{name}`: at least 2 particles and 1 iteration")));
    }
    let label = format!("{experiment}/{run}");
    let problem = Problem {
        source,
        label: &label,
        parameters,
        limits: &spec.limits,
        horizon: base.simulation.horizon,
        runner,
        evaluations: AtomicUsize::new(0),
    };
    let initial_cost = problem.evaluate(&[BTreeMap::new()])?[0].0;
    let lower: Vec<f64> = parameters.iter().map(|p| p.min.log10()).collect();
    let upper: Vec<f64> = parameters.iter().map(|p| p.max.log10()).collect();
    let solver = ParticleSwarm::new((lower, upper), spec.search.particles)
        .with_rng_generator(rand::rngs::StdRng::seed_from_u64(spec.search.seed));
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(spec.search.iterations))
        .run()
        .map_err(|e| StudyError::Invalid(format!("tuning `{name}` of {label}: {e}")))?;
    let best = result
        .state()
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or_else(|| StudyError::Invalid(format!("tuning `{name}` of {label}: the search found nothing")))?;
    let cost = result.state().get_best_cost();
    let problem = result
        .problem
        .problem
        .as_ref()
        .ok_or_else(|| StudyError::Invalid(format!("tuning `{name}` of {label}: the search lost its problem")))?;
    let set = problem.values(&best);
    let (_, metrics) = problem.evaluate(std::slice::from_ref(&set))?.remove(0);
    let metrics = metrics
        .ok_or_else(|| StudyError::Invalid(format!("tuning `{name}` of {label}: the best point does not build")))?;
    Ok(TunedGains {
        experiment: experiment.to_owned(),
        run: run.to_owned(),
        tuning: name.to_owned(),
        law: law.to_owned(),
        scenario_id: base.run_id().to_string(),
        search: spec.search,
        limits: spec.limits.clone(),
        parameters: parameters.clone(),
        evaluations: problem.evaluations.load(Ordering::Relaxed) - 2,
        initial_cost,
        cost,
        best: BestPoint {
            rmse: metrics.rmse.clone(),
            max_abs_error_after_2s: metrics.max_abs_error_after_2s.clone(),
            peak_torque: metrics.peak_torque.clone(),
            control_tv_rate: metrics.control_tv.iter().map(|tv| tv / base.simulation.horizon).collect(),
            diverged_at: metrics.diverged_at,
        },
        build: ftc_runner::cache::current_build().unwrap_or_else(|_| "unknown".into()),
        set,
    })
}

/// Tunes every run of `experiments` that asks for it, the tunings in parallel on the
/// executor (their evaluations too).
///
/// # Errors
/// The first tuning that failed.
pub fn tune_all(runner: &Runner<'_>, experiments: &[Experiment]) -> Result<Vec<TunedGains>> {
    struct Task<'a> {
        experiment: &'a str,
        run: &'a str,
        name: &'a str,
        spec: &'a TuningSpec,
        source: &'a Source,
    }
    let tasks: Vec<Task<'_>> = experiments
        .iter()
        .flat_map(|e| {
            e.runs.iter().filter_map(move |r| match &r.tuning {
                Tuning::Tune { name, spec, .. } => {
                    Some(Task { experiment: e.id(), run: &r.label, name, spec, source: &r.source })
                }
                _ => None,
            })
        })
        .collect();
    runner
        .map(
            "tunings",
            &tasks,
            |t| format!("{}/{}", t.experiment, t.run),
            |t| tune(runner, (t.experiment, t.run), (t.name, t.spec), t.source),
        )
        .into_iter()
        .collect()
}

/// Runs each committed best point again and compares its cost with the recorded one: the
/// runs whose cost moved by more than `tolerance` (relative), with both costs.
///
/// # Errors
/// A run that cannot be built.
pub fn check(runner: &Runner<'_>, experiments: &[Experiment], tolerance: f64) -> Result<Vec<(String, f64, f64)>> {
    let mut jobs = Vec::new();
    let mut recorded = Vec::new();
    for e in experiments {
        for r in &e.runs {
            if let Tuning::Tune { gains: Some(g), .. } = &r.tuning {
                jobs.push(
                    Job::new(format!("{}/{}", e.id(), r.label), r.scenario.clone())
                        .with_source(Some(r.source.as_ref().clone())),
                );
                recorded.push((
                    format!("{}/{}", e.id(), r.label),
                    g.cost,
                    g.limits.clone(),
                    r.scenario.simulation.horizon,
                ));
            }
        }
    }
    let entries = runner.run("tuning check", jobs)?;
    Ok(entries
        .iter()
        .zip(recorded)
        .filter_map(|(entry, (label, want, limits, horizon))| {
            let got = cost(&entry.result.metrics, horizon, &limits);
            ((got - want).abs() > tolerance * want.abs().max(1e-300)).then_some((label, want, got))
        })
        .collect())
}
