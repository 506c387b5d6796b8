//! Experiments as data: a manifest file (`scenarios/paper/reproduce.toml`) lists each
//! experiment, its typed kind, its figures, and its runs as scenario files with overrides.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError, io_error};
use crate::scenario::{self, Override, Scenario};
use crate::tuning::TuningSpec;

/// What role an experiment plays in the report (the sections that read it).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum ExperimentKind {
    /// Metrics table and figures only.
    #[default]
    General,
    /// The paper's α sweep in the paper's setting ("is α = 0.1 the best order?").
    AlphaSweep,
    /// The α runs started on the reference (the same question where the method works).
    ZeroInitialError,
    /// Divergence time and error against the control period.
    SamplingStudy,
    /// The same runs with the full and the SOE history.
    Backends,
    /// The same run on several plant models.
    Models,
    /// Controllers compared in the same settings (tuning table, comparison table, claims).
    Comparison,
    /// A tuned controller at growing control periods: the largest that stays bounded.
    DigitalRedesign,
    /// A grid of runs over the experiment's axes (order, control period, readings, gains):
    /// bounded or not, divergence time, error reached; heat maps.
    StabilityMap,
    /// The sampled loop linearised along its trajectory (`linearize_at`): spectral radius of
    /// the one-sample map.
    Linearization,
    /// The paper's figures rerun in the continuous loop.
    ContinuousRerun,
    /// Rounding-level perturbations of the initial error and the first torques.
    Sensitivity,
}

/// One value of an axis: a label and the overrides it stands for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AxisValue {
    /// The value's label (a heat map's tick).
    pub label: String,
    /// Changes to the scenario: key path → value.
    pub set: BTreeMap<String, serde_json::Value>,
}

/// An axis of a grid experiment: every run is repeated for each of its values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Axis {
    /// The axis name (`alpha`, `period`, …).
    pub name: String,
    /// Its values, in order.
    pub values: Vec<AxisValue>,
}

/// Where a run's gains come from (a typed tag for the report).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainsOrigin {
    /// The paper's published gains.
    Paper,
    /// Gains of this project's choosing: the compared method's are not published.
    Unpublished,
    /// Found by the tuning of the manifest (set by the runner).
    Tuned,
}

/// What a figure shows per joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// `q` with the reference `q_d` dashed.
    Tracking,
    /// `e = q − q_d`.
    Error,
    /// Commanded `τ`.
    Torque,
    /// Divergence time, RMSE and peak torque against the control period (one panel each).
    SamplingSummary,
}

/// One figure of an experiment.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureSpec {
    /// File stem under `figures/`.
    pub name: String,
    /// The paper's figure number it reproduces, if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paper_figure: Option<u32>,
    /// What it shows.
    pub show: Quantity,
    /// The setting, for the caption (e.g. "paper setting").
    pub setting: String,
    /// The runs it shows, by label (default: all runs of the experiment).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub runs: Vec<String>,
}

/// One run of an experiment in the manifest: a scenario file and overrides, with the typed
/// tags the report reads (never the label).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSpec {
    /// The run's key within its experiment (in `metrics.json` and file names).
    pub label: String,
    /// The scenario file, relative to the manifest.
    pub scenario: PathBuf,
    /// Changes to the scenario: key path → value.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub set: BTreeMap<String, serde_json::Value>,
    /// The controller's display name (one colour per name across the report).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// The setting, for grouping (e.g. "paper initial state", "e(0) = 0").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub setting: Option<String>,
    /// Where the gains as given come from (for runs that are not tuned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<GainsOrigin>,
    /// Tune the controller by the manifest's tuning of this name before the run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<String>,
    /// Take the tuned gains of another run, then apply `set`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tuned_from: Option<RunRef>,
}

/// A run of the manifest: its label, in this experiment or another.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRef {
    /// The experiment's id (default: the same experiment).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub experiment: Option<String>,
    /// The run's label.
    pub run: String,
}

/// One experiment in the manifest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSpec {
    /// Identifier (`alpha_sweep`, …), used in `metrics.json` and file names.
    pub id: String,
    /// Its role in the report.
    #[serde(default)]
    pub kind: ExperimentKind,
    /// One-line title.
    pub title: String,
    /// What in the paper it reproduces.
    pub paper: String,
    /// Whether runs that do not diverge get the step-halving check.
    #[serde(default)]
    pub step_halving: bool,
    /// Key paths that command-line overrides (`--backend`, `--model`, `--set`) must not
    /// change in this experiment (what the experiment compares).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub fixed: Vec<String>,
    /// Its figures (a tracking-error and a torque figure of all runs if none are given).
    #[serde(default, rename = "figure", skip_serializing_if = "Vec::is_empty")]
    pub figures: Vec<FigureSpec>,
    /// Grid axes: each run below is repeated over the Cartesian product of their values
    /// (its label extended by `,name=value` per axis, its overrides by the value's).
    #[serde(default, rename = "axis", skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<Axis>,
    /// Times (s) at which a `linearization` experiment linearises each run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub linearize_at: Vec<f64>,
    /// Its runs.
    #[serde(rename = "run")]
    pub runs: Vec<RunSpec>,
}

/// The manifest: the tunings and every experiment, in report order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// Named tunings (the search, limits and parameters shared by a comparison).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub tuning: BTreeMap<String, TuningSpec>,
    /// The experiments.
    #[serde(rename = "experiment")]
    pub experiments: Vec<ExperimentSpec>,
}

/// How a planned run gets its gains.
#[derive(Debug, Clone, PartialEq)]
pub enum Tuning {
    /// As the scenario says.
    AsGiven,
    /// Tuned by this spec first.
    Tune(TuningSpec),
    /// The tuned gains of another run: `(experiment id, label)`.
    From(String, String),
}

/// One run of an experiment, read and ready (its tuning, if any, still to do).
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// The run's key within its experiment.
    pub label: String,
    /// The scenario (with the run's `set` overrides and the global ones).
    pub scenario: Scenario,
    /// The controller's display name.
    pub controller: Option<String>,
    /// The setting.
    pub setting: Option<String>,
    /// Where its gains come from.
    pub gains: Option<GainsOrigin>,
    /// How it gets its gains.
    pub tuning: Tuning,
    /// The manifest run it was expanded from (its own label without axes).
    pub base: String,
    /// Its position on the experiment's axes: `(axis name, value label)`, in axis order.
    pub coordinates: Vec<(String, String)>,
}

/// An experiment with its scenarios read.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The manifest entry.
    pub spec: ExperimentSpec,
    /// The runs, in manifest order.
    pub runs: Vec<PlannedRun>,
}

impl Experiment {
    /// Identifier.
    pub fn id(&self) -> &str {
        &self.spec.id
    }

    /// Its figures, or the default pair (error and torque of every run); none by default
    /// for the grid, linearisation and sensitivity kinds (their report sections draw their
    /// own).
    pub fn figures(&self) -> Vec<FigureSpec> {
        if !self.spec.figures.is_empty() {
            return self.spec.figures.clone();
        }
        if matches!(
            self.spec.kind,
            ExperimentKind::StabilityMap | ExperimentKind::Linearization | ExperimentKind::Sensitivity
        ) {
            return Vec::new();
        }
        [("error", Quantity::Error), ("torque", Quantity::Torque)]
            .into_iter()
            .map(|(suffix, show)| FigureSpec {
                name: format!("{}_{suffix}", self.spec.id),
                paper_figure: None,
                show,
                setting: self.spec.title.clone(),
                runs: Vec::new(),
            })
            .collect()
    }
}

/// Where an expanded run sits: its manifest run and axis values.
struct Coordinates {
    base: String,
    values: Vec<(String, String)>,
}

/// The experiment's runs repeated over the product of its axes (the runs as they are when
/// there are none).
fn expand(spec: &ExperimentSpec) -> Vec<(RunSpec, Coordinates)> {
    let mut out: Vec<(RunSpec, Coordinates)> = spec
        .runs
        .iter()
        .map(|r| {
            (
                r.clone(),
                Coordinates {
                    base: r.label.clone(),
                    values: Vec::new(),
                },
            )
        })
        .collect();
    for axis in &spec.axes {
        out = out
            .into_iter()
            .flat_map(|(run, c)| {
                axis.values.iter().map(move |v| {
                    let mut r = run.clone();
                    r.label = format!("{},{}={}", r.label, axis.name, v.label);
                    r.set.extend(v.set.iter().map(|(k, x)| (k.clone(), x.clone())));
                    let mut values = c.values.clone();
                    values.push((axis.name.clone(), v.label.clone()));
                    (
                        r,
                        Coordinates {
                            base: c.base.clone(),
                            values,
                        },
                    )
                })
            })
            .collect();
    }
    out
}

/// Reads the manifest at `path` and every scenario it names, each run with its own
/// overrides and then `global` (except on the experiment's `fixed` keys).
///
/// # Errors
/// The manifest or a scenario cannot be read or is invalid (naming the file, key and line);
/// a figure names a run that does not exist; two runs of an experiment share a label.
pub fn load(path: &Path, global: &[Override]) -> Result<Vec<Experiment>> {
    let text = std::fs::read_to_string(path).map_err(io_error(path))?;
    let file = path.display().to_string();
    let de = toml::de::Deserializer::parse(&text).map_err(|e| SimError::ScenarioFile {
        file: file.clone(),
        location: None,
        path: ".".into(),
        message: e.message().to_owned(),
    })?;
    let manifest: Manifest = serde_path_to_error::deserialize(de).map_err(|e| SimError::ScenarioFile {
        file: file.clone(),
        location: None,
        path: e.path().to_string(),
        message: e.into_inner().message().to_owned(),
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut out: Vec<Experiment> = Vec::with_capacity(manifest.experiments.len());
    for spec in manifest.experiments {
        let mut runs: Vec<PlannedRun> = Vec::with_capacity(spec.runs.len());
        for (run, coordinates) in expand(&spec) {
            if runs.iter().any(|r| r.label == run.label) {
                return Err(SimError::Scenario(format!(
                    "{file}: experiment `{}` has two runs labelled `{}`",
                    spec.id, run.label
                )));
            }
            let mut overrides: Vec<Override> = run
                .set
                .iter()
                .map(|(k, v)| Override::set(k.clone(), v.clone()))
                .collect();
            overrides.extend(
                global
                    .iter()
                    .filter(|o| {
                        !spec
                            .fixed
                            .iter()
                            .any(|f| o.path == *f || o.path.starts_with(&format!("{f}.")))
                    })
                    .cloned(),
            );
            let scenario = scenario::read(&dir.join(&run.scenario), &overrides).map_err(|e| SimError::InScenario {
                path: format!("{file}: experiment `{}`, run `{}`", spec.id, run.label),
                source: Box::new(e),
            })?;
            let tuning = match (&run.tune, &run.tuned_from) {
                (None, None) => Tuning::AsGiven,
                (Some(name), None) => Tuning::Tune(manifest.tuning.get(name).cloned().ok_or_else(|| {
                    SimError::Scenario(format!(
                        "{file}: run `{}` of `{}` names the tuning `{name}`, which the manifest does not have",
                        run.label, spec.id
                    ))
                })?),
                (None, Some(from)) => Tuning::From(
                    from.experiment.clone().unwrap_or_else(|| spec.id.clone()),
                    from.run.clone(),
                ),
                (Some(_), Some(_)) => {
                    return Err(SimError::Scenario(format!(
                        "{file}: run `{}` of `{}` has both `tune` and `tuned_from`",
                        run.label, spec.id
                    )));
                }
            };
            runs.push(PlannedRun {
                label: run.label.clone(),
                scenario,
                controller: run.controller.clone(),
                setting: run.setting.clone(),
                gains: if matches!(tuning, Tuning::AsGiven) {
                    run.gains
                } else {
                    Some(GainsOrigin::Tuned)
                },
                tuning,
                base: coordinates.base,
                coordinates: coordinates.values,
            });
        }
        for f in &spec.figures {
            if let Some(missing) = f.runs.iter().find(|l| !runs.iter().any(|r| r.label == **l)) {
                return Err(SimError::Scenario(format!(
                    "{file}: figure `{}` of experiment `{}` names run `{missing}`, which it does not have",
                    f.name, spec.id
                )));
            }
        }
        out.push(Experiment { spec, runs });
    }
    // Every `tuned_from` names a tuned run.
    for e in &out {
        for r in &e.runs {
            if let Tuning::From(exp, label) = &r.tuning {
                let source = out
                    .iter()
                    .find(|x| x.id() == exp)
                    .and_then(|x| x.runs.iter().find(|s| s.label == *label));
                if !matches!(source.map(|s| &s.tuning), Some(Tuning::Tune(_))) {
                    return Err(SimError::Scenario(format!(
                        "{file}: run `{}` of `{}` takes its gains from `{exp}/{label}`, which is not a tuned run",
                        r.label,
                        e.id()
                    )));
                }
            }
        }
    }
    Ok(out)
}
