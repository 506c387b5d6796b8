//! Committed tuned gains: one TOML file per tuned run of the manifest, written by
//! `cargo xtask tune` (`ftc tune`) and read by `cargo xtask reproduce`, with what it takes to
//! judge them — the search, its seeds and budget, the box, the cost found and the cost of the
//! gains as given, each seed's best point and convergence trace, the best point's metrics,
//! and the build that found them. A file whose
//! tuning or scenario no longer matches the manifest is stale: reproduce refuses it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use ftc_engine::metrics::Metrics;
use ftc_scenario::keypath::Override;
use ftc_scenario::result::RunId;
use serde::{Deserialize, Serialize};

use crate::error::{Result, StudyError, io_error};
use crate::experiment::{Experiment, Tuning};
use crate::tuning::{Limits, Objective, Parameter, Search, TuningSpec};

/// The best point's metrics, for judging a tuning without running it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BestPoint {
    /// RMSE per joint (rad).
    pub rmse: Vec<f64>,
    /// `max |e|` over `t ≥ 2 s` per joint (rad), if the run reached 2 s.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_abs_error_after_2s: Option<Vec<f64>>,
    /// Peak `|τ|` per joint (N·m).
    pub peak_torque: Vec<f64>,
    /// Control total variation per second per joint (N·m/s).
    pub control_tv_rate: Vec<f64>,
    /// Divergence time (s), if it diverged.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diverged_at: Option<f64>,
}

impl BestPoint {
    /// The best point's numbers from its run's metrics (`horizon`: the run's length, s).
    pub fn of(metrics: &Metrics, horizon: f64) -> Self {
        Self {
            rmse: metrics.rmse.clone(),
            max_abs_error_after_2s: metrics.max_abs_error_after_2s.clone(),
            peak_torque: metrics.peak_torque.clone(),
            control_tv_rate: metrics.control_tv.iter().map(|tv| tv / horizon).collect(),
            diverged_at: metrics.diverged_at,
        }
    }
}

/// One seed's search.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SeedRun {
    /// The seed.
    pub seed: u64,
    /// The best cost it found.
    pub cost: f64,
    /// The best cost after the initial swarm and after each iteration (its convergence: entry
    /// `i` after `(i + 1) × particles` evaluations).
    pub trace: Vec<f64>,
    /// Its best point: key path → value.
    pub set: BTreeMap<String, f64>,
}

/// Which bound of its box a tuned value sits on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// Within 1 % (of the box's decades) of the lower bound.
    Lower,
    /// Within 1 % of the upper bound.
    Upper,
}

/// The tuned gains of one run and how they were found.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TunedGains {
    /// The run's experiment.
    pub experiment: String,
    /// The run's label.
    pub run: String,
    /// The tuning of the manifest that found them.
    pub tuning: String,
    /// The law tuned (`controller.law`).
    pub law: String,
    /// The [`RunId`] of the scenario tuned (the run without its gains).
    pub scenario_id: String,
    /// The search (seeds, particles, iterations).
    pub search: Search,
    /// The limits of the cost.
    pub limits: Limits,
    /// The tracking term of the cost.
    #[serde(default, skip_serializing_if = "is_default")]
    pub objective: Objective,
    /// The box searched: the law's parameters.
    pub parameters: Vec<Parameter>,
    /// Cost evaluations made: the gains as given, then every seed's budget.
    pub evaluations: usize,
    /// The cost of the scenario's own gains (the gains as given).
    pub given_cost: f64,
    /// The cost of the best point (≤ `given_cost`).
    pub cost: f64,
    /// The seed whose search found the best point; none if no search beat the gains as
    /// given (the best point is then those gains).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub chosen_seed: Option<u64>,
    /// The best point's metrics.
    pub best: BestPoint,
    /// The identity of the build that tuned (`ftc-runner`'s build hash).
    pub build: String,
    /// The best point: key path → value.
    pub set: BTreeMap<String, f64>,
    /// Each seed's search, in the order of the search's seeds.
    pub seeds: Vec<SeedRun>,
}

impl TunedGains {
    /// The parameters whose best value lies on a bound of its box (within 1 % of the box's
    /// decades): `(the parameter's first key path, the bound)`.
    pub fn at_bounds(&self) -> Vec<(&str, Bound)> {
        self.parameters
            .iter()
            .filter_map(|p| {
                let path = p.paths.first()?;
                let x = self.set.get(path)?.log10();
                let (lo, hi) = (p.min.log10(), p.max.log10());
                let tol = 0.01 * (hi - lo);
                if x <= lo + tol {
                    Some((path.as_str(), Bound::Lower))
                } else if x >= hi - tol {
                    Some((path.as_str(), Bound::Upper))
                } else {
                    None
                }
            })
            .collect()
    }

    /// The seeds' best costs: `(lowest, highest)`.
    pub fn seed_spread(&self) -> Option<(f64, f64)> {
        let costs = self.seeds.iter().map(|s| s.cost);
        Some((costs.clone().reduce(f64::min)?, costs.reduce(f64::max)?))
    }

    /// The gains as overrides of the scenario.
    pub fn overrides(&self) -> Vec<Override> {
        self.set.iter().map(|(k, v)| Override::set(k.clone(), *v)).collect()
    }

    /// Why these gains do not belong to `spec`'s tuning of a scenario with id `scenario`,
    /// if they do not.
    pub fn stale(&self, spec: &TuningSpec, scenario: RunId) -> Option<String> {
        if self.scenario_id != scenario.to_string() {
            return Some(format!(
                "the committed gains were tuned for scenario {}, the run is now {scenario}",
                self.scenario_id
            ));
        }
        if self.search != spec.search || self.limits != spec.limits || self.objective != spec.objective {
            return Some("the tuning's search, limits or objective changed since the gains were committed".into());
        }
        if spec.parameters.get(&self.law) != Some(&self.parameters) {
            return Some(format!("the tuned parameters of `{}` changed since the gains were committed", self.law));
        }
        None
    }

    /// The file of `experiment`/`run` under the tuned-gains directory.
    pub fn path(dir: &Path, experiment: &str, run: &str) -> PathBuf {
        dir.join(experiment).join(format!("{}.toml", file_stem(run)))
    }

    /// Reads a gains file.
    ///
    /// # Errors
    /// A file that cannot be read or is not a gains file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = ftc_scenario::document::read_text(path, ftc_scenario::document::MAX_DOCUMENT_BYTES)?;
        toml::from_str(&text).map_err(|e| {
            StudyError::Invalid(format!("{}: not a tuned-gains file: {}", path.display(), e.message().trim()))
        })
    }

    /// Writes the gains file (creating its directory).
    ///
    /// # Errors
    /// I/O.
    pub fn write(&self, path: &Path) -> Result<()> {
        if let Some(d) = path.parent() {
            std::fs::create_dir_all(d).map_err(io_error(d))?;
        }
        let body = toml::to_string(self).map_err(|e| StudyError::Invalid(format!("{}: {e}", path.display())))?;
        let text = format!(
            "# The tuned gains of `{}/{}` (tuning `{}`), written by `cargo xtask tune`; \
             `cargo xtask reproduce` reads them.\n{body}",
            self.experiment, self.run, self.tuning
        );
        std::fs::write(path, text).map_err(io_error(path))
    }
}

fn is_default(o: &Objective) -> bool {
    *o == Objective::default()
}

/// File-name form of a label.
pub fn file_stem(label: &str) -> String {
    label.chars().map(|c| if c.is_ascii_alphanumeric() || c == '.' || c == '-' { c } else { '_' }).collect()
}

/// Reads the committed gains of every tuned run of `experiments` from `dir` (refusing a
/// missing or stale file) and [`apply`]s them.
///
/// # Errors
/// [`StudyError::Stale`] for a missing or stale file; gains that do not fit their run.
pub(crate) fn apply_committed(experiments: &mut [Experiment], dir: &Path) -> Result<()> {
    let mut found = Vec::new();
    for e in experiments.iter() {
        for r in &e.runs {
            if let Tuning::Tune { spec, .. } = &r.tuning {
                let run = format!("{}/{}", e.id(), r.label);
                let path = TunedGains::path(dir, e.id(), &r.label);
                if !path.exists() {
                    return Err(StudyError::Stale { run, why: format!("no tuned gains at {}", path.display()) });
                }
                let g = TunedGains::read(&path)?;
                if let Some(why) = g.stale(spec, r.untuned.run_id()) {
                    return Err(StudyError::Stale { run, why: format!("{why} ({})", path.display()) });
                }
                found.push(g);
            }
        }
    }
    apply(experiments, &found)
}

/// Gives every tuned run of `experiments` its gains from `gains` (by experiment and run), and
/// every run that takes another's gains those of that run: each such run is read again with
/// the gains set on its document.
///
/// # Errors
/// [`StudyError::Stale`] for a tuned run without gains in `gains`; gains that do not fit.
pub fn apply(experiments: &mut [Experiment], gains: &[TunedGains]) -> Result<()> {
    for e in experiments.iter_mut() {
        let id = e.id().to_owned();
        for r in &mut e.runs {
            let (exp, label) = match &r.tuning {
                Tuning::AsGiven => continue,
                Tuning::Tune { .. } => (id.clone(), r.label.clone()),
                Tuning::From { experiment, label, .. } => (experiment.clone(), label.clone()),
            };
            let g = gains.iter().find(|g| g.experiment == exp && g.run == label).cloned().ok_or_else(|| {
                StudyError::Stale {
                    run: format!("{id}/{}", r.label),
                    why: format!(
                        "no tuned gains for `{exp}/{label}` (if it is another experiment's run, select it too)"
                    ),
                }
            })?;
            let doc = r.source.parse_with(&g.overrides()).map_err(|err| StudyError::Stale {
                run: format!("{id}/{}", r.label),
                why: format!("the tuned gains do not fit the run: {err}"),
            })?;
            r.scenario = doc.scenario;
            r.source = doc.source;
            match &mut r.tuning {
                Tuning::Tune { gains, .. } | Tuning::From { gains, .. } => *gains = Some(g),
                Tuning::AsGiven => {}
            }
        }
    }
    Ok(())
}
