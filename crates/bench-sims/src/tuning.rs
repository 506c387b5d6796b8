//! Fair tuning: every controller of a comparison searched by the same derivative-free
//! method (argmin's particle swarm, in log-gain space), for the same cost under the same
//! limits, with a fixed seed and evaluation budget (NOTES.md, "Fair comparisons").

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use argmin::core::{CostFunction, Error as ArgminError, Executor, State};
use argmin::solver::particleswarm::ParticleSwarm;
use rand::SeedableRng;
use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError};
use crate::metrics::Metrics;
use crate::scenario::{Override, Recording, Scenario, apply};

/// The search: a particle swarm of `particles` for `iterations` iterations, seeded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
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

/// What a tuning found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TuningOutcome {
    /// The best values, as overrides of the scenario (key path, value).
    pub overrides: Vec<(String, f64)>,
    /// Their cost.
    pub cost: f64,
    /// The cost of the scenario as given (its own gains).
    pub initial_cost: f64,
    /// Cost evaluations made (at most the search's budget).
    pub evaluations: usize,
}

impl TuningOutcome {
    /// The overrides in the form the scenario reader takes.
    pub fn as_overrides(&self) -> Vec<Override> {
        self.overrides
            .iter()
            .map(|(p, v)| Override::set(p.clone(), *v))
            .collect()
    }
}

/// The cost of one parameter vector (log10 values).
struct Problem<'a> {
    base: &'a Scenario,
    parameters: &'a [Parameter],
    limits: &'a Limits,
    evaluations: AtomicUsize,
}

impl Problem<'_> {
    fn overrides(&self, x: &[f64]) -> Vec<(String, f64)> {
        self.parameters
            .iter()
            .zip(x)
            .flat_map(|(p, &lx)| {
                let v = 10f64.powf(lx.clamp(p.min.log10(), p.max.log10()));
                p.paths.iter().map(move |path| (path.clone(), v))
            })
            .collect()
    }

    fn evaluate(&self, overrides: &[(String, f64)]) -> f64 {
        self.evaluations.fetch_add(1, Ordering::Relaxed);
        let sets: Vec<Override> = overrides.iter().map(|(p, v)| Override::set(p.clone(), *v)).collect();
        // Gains the law rejects are as bad as a divergence at t = 0.
        match apply(self.base, &sets).and_then(|s| s.run(Recording::default())) {
            Ok(out) => cost(&out.result.metrics, self.base.simulation.horizon, self.limits),
            Err(_) => 200.0,
        }
    }
}

impl CostFunction for Problem<'_> {
    type Param = Vec<f64>;
    type Output = f64;

    fn cost(&self, x: &Self::Param) -> core::result::Result<f64, ArgminError> {
        Ok(self.evaluate(&self.overrides(x)))
    }
}

/// Tunes the controller of `base` by `spec`: the parameters of its law are searched and the
/// best values returned (with the cost of `base` as given, for comparison).
///
/// # Errors
/// [`SimError::Scenario`] if the spec has no parameters for the law, a bound is not
/// `0 < min < max`, the search is smaller than 2 particles × 1 iteration, or the search
/// fails.
pub fn tune(base: &Scenario, spec: &TuningSpec) -> Result<TuningOutcome> {
    let law = base.controller.law();
    let parameters = spec
        .parameters
        .get(law)
        .filter(|p| !p.is_empty())
        .ok_or_else(|| SimError::Scenario(format!("tuning: no parameters for the law `{law}`")))?;
    for p in parameters {
        if !(p.min > 0.0 && p.max > p.min && p.max.is_finite()) || p.paths.is_empty() {
            return Err(SimError::Scenario(format!(
                "tuning `{law}`: parameter {:?} needs key paths and 0 < min < max",
                p.paths
            )));
        }
    }
    if spec.search.particles < 2 || spec.search.iterations < 1 {
        return Err(SimError::Scenario(
            "tuning: at least 2 particles and 1 iteration".into(),
        ));
    }
    let problem = Problem {
        base,
        parameters,
        limits: &spec.limits,
        evaluations: AtomicUsize::new(0),
    };
    let initial_cost = problem.evaluate(&[]);
    let lower: Vec<f64> = parameters.iter().map(|p| p.min.log10()).collect();
    let upper: Vec<f64> = parameters.iter().map(|p| p.max.log10()).collect();
    let solver = ParticleSwarm::new((lower, upper), spec.search.particles)
        .with_rng_generator(rand::rngs::StdRng::seed_from_u64(spec.search.seed));
    let result = Executor::new(problem, solver)
        .configure(|state| state.max_iters(spec.search.iterations))
        .run()
        .map_err(|e| SimError::Scenario(format!("tuning `{law}`: {e}")))?;
    let best = result
        .state()
        .get_best_param()
        .map(|p| p.position.clone())
        .ok_or_else(|| SimError::Scenario(format!("tuning `{law}`: the search found nothing")))?;
    let problem = &result.problem.problem;
    let problem = problem
        .as_ref()
        .ok_or_else(|| SimError::Scenario(format!("tuning `{law}`: the search lost its problem")))?;
    let overrides = problem.overrides(&best);
    Ok(TuningOutcome {
        cost: result.state().get_best_cost(),
        initial_cost,
        evaluations: problem.evaluations.load(Ordering::Relaxed) - 1,
        overrides,
    })
}
