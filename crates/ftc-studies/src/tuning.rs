//! Fair tuning: every controller of a comparison searched by the same derivative-free
//! method (argmin's particle swarm, in log-gain space), for the same cost under the same
//! limits, with the same seeds and evaluation budget (NOTES.md, "Fair comparisons"). Each
//! seed is an independent search whose initial swarm holds the gains as given, so the
//! result is never worse than them; the spread of the seeds' best costs says how far the
//! search has converged. A
//! swarm's evaluations of one iteration are one batch of jobs on the executor, so the
//! particles run in parallel and a point evaluated before (in this invocation or, through
//! the cache, an earlier one) is not run again.

use std::collections::BTreeMap;
use std::sync::Mutex;

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use ftc_engine::metrics::Metrics;
use ftc_runner::{Job, Runner};
use ftc_scenario::document::Source;
use ftc_scenario::keypath::Override;
use rand::{Rng, SeedableRng};
use serde::{Deserialize, Serialize};

use crate::error::{Result, StudyError};
use crate::experiment::{Experiment, Tuning};
use crate::tuned::{BestPoint, SeedRun, TunedGains};

/// The search: for each seed, a particle swarm of `particles` for `iterations` iterations.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Search {
    /// Particles (≥ 2).
    pub particles: usize,
    /// Iterations after the initial swarm (≥ 1).
    pub iterations: u64,
    /// The seeds of the swarms' random numbers: one independent search each (≥ 1).
    pub seeds: Vec<u64>,
}

impl Search {
    /// Cost evaluations one seed's search makes: the initial swarm (the gains as given among
    /// it) and one per particle and iteration.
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

/// The tracking term of the cost: what a tuning minimises before the limits' penalties.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// `Σ_j RMSE_j` (rad): the tracking error over the run.
    #[default]
    SumRmse,
    /// `max_j max |e_j|` from the first fault onset on (rad): the metric of the §6.4 claim
    /// that the faults are compensated better.
    FaultError,
}

impl Objective {
    /// Its value for a bounded run (`None` if the run lacks the metric: no fault reached).
    pub fn value(self, metrics: &Metrics) -> Option<f64> {
        match self {
            Objective::SumRmse => Some(metrics.rmse.iter().sum()),
            Objective::FaultError => metrics.max_abs_error_after_fault.as_ref()?.iter().copied().reduce(f64::max),
        }
    }

    /// What it is, in a few words.
    pub fn describe(self) -> &'static str {
        match self {
            Objective::SumRmse => "Σ_j RMSE_j",
            Objective::FaultError => "max_j max|e_j| after the first fault",
        }
    }
}

/// How the controllers of a comparison are tuned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TuningSpec {
    /// The search, the same for every controller.
    pub search: Search,
    /// The tracking term minimised (default `Σ_j RMSE_j`).
    #[serde(default)]
    pub objective: Objective,
    /// The limits, the same for every controller.
    pub limits: Limits,
    /// The tuned parameters of each law, by its `controller.law` name.
    pub parameters: BTreeMap<String, Vec<Parameter>>,
}

/// The tracking cost of a run under the limits, the same for every controller (rad), with
/// the objective `Σ_j RMSE_j` ([`cost_of`] with [`Objective::SumRmse`]).
pub fn cost(metrics: &Metrics, horizon: f64, limits: &Limits) -> f64 {
    cost_of(Objective::SumRmse, metrics, horizon, limits)
}

/// The cost of a run under the limits for `objective` (rad):
///
/// * bounded: `objective + Σ_j [max(0, peak_j/limit_j − 1) + max(0, TV_j/(T limit_j) − 1)]`
///   (the penalty counts 1 rad per 100 % over a limit);
/// * diverged at `t_d`: `100 + 100 (1 − t_d/T)` (above every bounded run; surviving longer
///   is better); a bounded run without the objective's metric costs 100.
pub fn cost_of(objective: Objective, metrics: &Metrics, horizon: f64, limits: &Limits) -> f64 {
    if let Some(t) = metrics.diverged_at {
        return 100.0 + 100.0 * (1.0 - (t / horizon).clamp(0.0, 1.0));
    }
    let over = |value: f64, limit: f64| (value / limit - 1.0).max(0.0);
    let Some(mut c) = objective.value(metrics) else {
        return 100.0;
    };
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
    objective: Objective,
    horizon: f64,
    runner: &'a Runner<'p>,
    /// The best cost after each batch (the initial swarm, then one per iteration).
    trace: Mutex<Vec<f64>>,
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
                    (cost_of(self.objective, m, self.horizon, self.limits), Some(m.clone()))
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
        let costs: Vec<f64> =
            self.evaluate(&points).map_err(|e| ArgminError::msg(e.to_string()))?.into_iter().map(|(c, _)| c).collect();
        if let Ok(mut trace) = self.trace.lock() {
            let before = trace.last().copied().unwrap_or(f64::INFINITY);
            trace.push(costs.iter().copied().fold(before, f64::min));
        }
        Ok(costs)
    }
}

/// The gains as given: each parameter's value in the scenario, per key path.
fn given_values(base: &ftc_scenario::Scenario, parameters: &[Parameter], name: &str) -> Result<BTreeMap<String, f64>> {
    let tree = ftc_scenario::document::to_tree(base)?;
    let mut set = BTreeMap::new();
    for path in parameters.iter().flat_map(|p| &p.paths) {
        let value = ftc_scenario::keypath::get(&tree, path)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .ok_or_else(|| StudyError::Invalid(format!("tuning `{name}`: the scenario has no number at `{path}`")))?;
        set.insert(path.clone(), value);
    }
    Ok(set)
}

/// One seed's search: the initial swarm holds the gains as given (moved into the box) and
/// `particles − 1` random points; the best point, its cost and the running best after each
/// batch.
fn search_one(problem: Problem<'_, '_>, spec: &Search, seed: u64, given: &[f64]) -> Result<SeedRun> {
    let lower: Vec<f64> = problem.parameters.iter().map(|p| p.min.log10()).collect();
    let upper: Vec<f64> = problem.parameters.iter().map(|p| p.max.log10()).collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut positions = vec![given.iter().zip(lower.iter().zip(&upper)).map(|(&x, (&l, &u))| x.clamp(l, u)).collect()];
    let mut velocities = Vec::with_capacity(spec.particles);
    for i in 0..spec.particles {
        if i > 0 {
            positions.push(lower.iter().zip(&upper).map(|(&l, &u)| rng.random_range(l..=u)).collect::<Vec<f64>>());
        }
        velocities
            .push(lower.iter().zip(&upper).map(|(&l, &u)| rng.random_range(-(u - l)..=(u - l))).collect::<Vec<f64>>());
    }
    let costs = problem.bulk_cost(&positions).map_err(|e| StudyError::Invalid(e.to_string()))?;
    let swarm: Vec<Particle<Vec<f64>, f64>> =
        positions.into_iter().zip(velocities).zip(costs).map(|((p, v), c)| Particle::new(p, c, v)).collect();
    let solver = ParticleSwarm::new((lower, upper), spec.particles).with_rng_generator(rng);
    let result = Executor::new(problem, solver)
        .configure(|state| state.population(swarm).max_iters(spec.iterations))
        .run()
        .map_err(|e| StudyError::Invalid(format!("seed {seed}: {e}")))?;
    let best = result
        .state()
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or_else(|| StudyError::Invalid(format!("seed {seed}: the search found nothing")))?;
    let cost = result.state().get_best_cost();
    let problem = result
        .problem
        .problem
        .as_ref()
        .ok_or_else(|| StudyError::Invalid(format!("seed {seed}: the search lost its problem")))?;
    let trace = problem.trace.lock().map(|t| t.clone()).unwrap_or_default();
    Ok(SeedRun { seed, cost, set: problem.values(&best), trace })
}

/// Tunes the controller of a run read from `source` by `spec`: for each seed of the search an
/// independent swarm whose initial points include the gains as given; the result is the best
/// point over the seeds, or the gains as given if no search found better (so tuning is never
/// worse than them).
///
/// # Errors
/// [`StudyError::Invalid`] if the spec has no parameters for the law, a bound is not
/// `0 < min < max`, the search is smaller than 2 particles × 1 iteration or has no seed, the
/// scenario has no number at a tuned path, or a search fails.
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
    if spec.search.particles < 2 || spec.search.iterations < 1 || spec.search.seeds.is_empty() {
        return Err(StudyError::Invalid(format!("tuning `{name}`: at least 2 particles, 1 iteration and one seed")));
    }
    let label = format!("{experiment}/{run}");
    let problem = || Problem {
        source,
        label: &label,
        parameters,
        limits: &spec.limits,
        objective: spec.objective,
        horizon: base.simulation.horizon,
        runner,
        trace: Mutex::new(Vec::new()),
    };
    let given_set = given_values(&base, parameters, name)?;
    // The swarm's copy of the gains as given: log10 of each parameter's first path (a
    // non-positive value sits on the lower bound).
    let given: Vec<f64> = parameters
        .iter()
        .map(|p| given_set.get(&p.paths[0]).copied().filter(|v| *v > 0.0).map_or(p.min.log10(), f64::log10))
        .collect();
    let given_cost = problem().evaluate(&[BTreeMap::new()])?[0].0;
    let seeds = runner.map(
        "tuning seeds",
        &spec.search.seeds,
        |seed| format!("{label} seed {seed}"),
        |&seed| search_one(problem(), &spec.search, seed, &given),
    );
    let seeds = seeds
        .into_iter()
        .collect::<Result<Vec<SeedRun>>>()
        .map_err(|e| StudyError::Invalid(format!("tuning `{name}` of {label}: {e}")))?;
    // The best seed (the first of equals), unless the gains as given are better still.
    let chosen = seeds.iter().min_by(|a, b| a.cost.total_cmp(&b.cost)).filter(|s| s.cost <= given_cost);
    let (cost, chosen_seed, set) = match chosen {
        Some(s) => (s.cost, Some(s.seed), s.set.clone()),
        None => (given_cost, None, given_set),
    };
    let (_, metrics) = problem().evaluate(std::slice::from_ref(&set))?.remove(0);
    let metrics = metrics
        .ok_or_else(|| StudyError::Invalid(format!("tuning `{name}` of {label}: the best point does not build")))?;
    Ok(TunedGains {
        experiment: experiment.to_owned(),
        run: run.to_owned(),
        tuning: name.to_owned(),
        law: law.to_owned(),
        scenario_id: base.run_id().to_string(),
        search: spec.search.clone(),
        limits: spec.limits.clone(),
        objective: spec.objective,
        parameters: parameters.clone(),
        evaluations: 1 + spec.search.budget() * seeds.len(),
        given_cost,
        cost,
        chosen_seed,
        best: BestPoint::of(&metrics, base.simulation.horizon),
        build: ftc_runner::cache::current_build().unwrap_or_else(|_| "unknown".into()),
        set,
        seeds,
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
                    (g.objective, g.limits.clone()),
                    r.scenario.simulation.horizon,
                ));
            }
        }
    }
    let entries = runner.run("tuning check", jobs)?;
    Ok(entries
        .iter()
        .zip(recorded)
        .filter_map(|(entry, (label, want, (objective, limits), horizon))| {
            let got = cost_of(objective, &entry.result.metrics, horizon, &limits);
            ((got - want).abs() > tolerance * want.abs().max(1e-300)).then_some((label, want, got))
        })
        .collect())
}
