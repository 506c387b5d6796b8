//! Experiments as data: a manifest (`scenarios/paper/reproduce.toml`) lists each experiment,
//! its typed kind, its figures, and its runs as scenario files with overrides, repeated over
//! its grid axes (the one [`Axis`] of `ftc-scenario`). Loading reads every scenario (nothing
//! is built: a run is built when it runs) and, for reproduce, the committed tuned gains of
//! the tuned runs ([`crate::tuned`]).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use ftc_scenario::campaign::Axis;
use ftc_scenario::document::{self, Source};
use ftc_scenario::keypath::{self, Override};
use ftc_scenario::{Scenario, ScenarioError};
use serde::{Deserialize, Serialize};

use crate::error::{Result, StudyError};
use crate::tuned::TunedGains;
use crate::tuning::TuningSpec;

/// Which axes of a stability map are the panels, rows and columns of its heat maps.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HeatMapAxes {
    /// The axis with one panel per value.
    pub panels: String,
    /// The axis down each panel.
    pub rows: String,
    /// The axis across each panel.
    pub columns: String,
}

impl HeatMapAxes {
    /// The three roles with their axis names.
    pub fn roles(&self) -> [(&'static str, &str); 3] {
        [("panels", &self.panels), ("rows", &self.rows), ("columns", &self.columns)]
    }
}

/// What role an experiment plays in the report (the sections that read it).
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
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
    /// A grid of runs: bounded or not, divergence time, error reached; heat maps whose
    /// panels, rows and columns are the named axes (`kind = { stability_map = { panels =
    /// "reading", rows = "alpha", columns = "period" } }`).
    StabilityMap(HeatMapAxes),
    /// The sampled loop linearised along its trajectory (`linearize_at`): spectral radius of
    /// the one-sample map.
    Linearization,
    /// The paper's figures rerun in the continuous loop.
    ContinuousRerun,
    /// Rounding-level perturbations of the initial error and the first torques.
    Sensitivity,
}

impl ExperimentKind {
    /// Whether it is one of "where the method works" (stability map, linearisation,
    /// sensitivity, continuous reruns), which have their own report sections and settings.
    pub fn is_analysis(&self) -> bool {
        matches!(
            self,
            ExperimentKind::StabilityMap(_)
                | ExperimentKind::Linearization
                | ExperimentKind::Sensitivity
                | ExperimentKind::ContinuousRerun
        )
    }
}

/// Where a run's gains come from (a typed tag for the report).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum GainsOrigin {
    /// The paper's published gains.
    Paper,
    /// Gains of this project's choosing: the compared method's are not published.
    Unpublished,
    /// Found by the tuning of the manifest.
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
    pub set: BTreeMap<String, toml::Value>,
    /// The controller's display name (one colour per name across the report).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub controller: Option<String>,
    /// The setting, for grouping (e.g. "paper initial state", "e(0) = 0").
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub setting: Option<String>,
    /// Where the gains as given come from (for runs that are not tuned).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gains: Option<GainsOrigin>,
    /// Tuned by the manifest's tuning of this name (`cargo xtask tune`); reproduce reads the
    /// gains from the committed file.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tune: Option<String>,
    /// Take the tuned gains of another run, after `set`.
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
    /// (its label extended by `,name=label` per axis, its overrides by the value's).
    #[serde(default, rename = "axis", skip_serializing_if = "Vec::is_empty")]
    pub axes: Vec<Axis>,
    /// Times (s) at which a `linearization` experiment linearises each run.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub linearize_at: Vec<f64>,
    /// Its runs.
    #[serde(rename = "run")]
    pub runs: Vec<RunSpec>,
}

/// A manifest: the tunings and every experiment, in report order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExperimentSet {
    /// Named tunings (the search, limits and parameters shared by a comparison).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub tuning: BTreeMap<String, TuningSpec>,
    /// The directory of the committed tuned gains, relative to the manifest.
    #[serde(default = "tuned_dir")]
    pub tuned: PathBuf,
    /// The experiments.
    #[serde(rename = "experiment")]
    pub experiments: Vec<ExperimentSpec>,
}

fn tuned_dir() -> PathBuf {
    PathBuf::from("tuned")
}

/// How a planned run gets its gains.
#[derive(Debug, Clone, PartialEq)]
pub enum Tuning {
    /// As the scenario says.
    AsGiven,
    /// Tuned by the named tuning: its spec, and the committed gains if they were read.
    Tune {
        /// The tuning's name in the manifest.
        name: String,
        /// Its spec.
        spec: TuningSpec,
        /// The committed gains (read for reproduce, not for tuning).
        gains: Option<TunedGains>,
    },
    /// The tuned gains of another run: `(experiment id, label)`, and those gains once read.
    From {
        /// The run's experiment.
        experiment: String,
        /// Its label.
        label: String,
        /// The gains taken.
        gains: Option<TunedGains>,
    },
}

impl Tuning {
    /// The gains the run took, if it took tuned ones.
    pub fn gains(&self) -> Option<&TunedGains> {
        match self {
            Tuning::AsGiven => None,
            Tuning::Tune { gains, .. } | Tuning::From { gains, .. } => gains.as_ref(),
        }
    }
}

/// One run of an experiment, read and ready.
#[derive(Debug, Clone)]
pub struct PlannedRun {
    /// The run's key within its experiment.
    pub label: String,
    /// The scenario (the run's `set`, the global overrides and its tuned gains applied).
    pub scenario: Scenario,
    /// Where it was read, to locate a build error.
    pub source: Arc<Source>,
    /// The same scenario without tuned gains (what a tuning starts from).
    pub untuned: Scenario,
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

impl PlannedRun {
    /// A run of `scenario` called `label`, with its gains as given, no tags and no axes (its
    /// source is the scenario's own document).
    ///
    /// # Errors
    /// A scenario that cannot be written as a document.
    pub fn new(label: impl Into<String>, scenario: Scenario) -> Result<Self> {
        let label = label.into();
        let doc = document::parse(&scenario.to_toml()?, document::Format::Toml, &format!("<{label}>"), &[])?;
        Ok(Self {
            base: label.clone(),
            label,
            scenario: doc.scenario.clone(),
            source: doc.source,
            untuned: doc.scenario,
            controller: None,
            setting: None,
            gains: None,
            tuning: Tuning::AsGiven,
            coordinates: Vec::new(),
        })
    }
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
            ExperimentKind::StabilityMap(_) | ExperimentKind::Linearization | ExperimentKind::Sensitivity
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

    /// The axis called `name`.
    pub fn axis(&self, name: &str) -> Option<&Axis> {
        self.spec.axes.iter().find(|a| a.name() == name)
    }
}

/// Where an expanded run sits: its manifest run, axis values and overrides.
struct Expanded {
    run: RunSpec,
    base: String,
    coordinates: Vec<(String, String)>,
    set: Vec<Override>,
}

/// The experiment's runs repeated over the product of its axes (the runs as they are when
/// there are none).
fn expand(spec: &ExperimentSpec) -> Result<Vec<Expanded>> {
    let mut out: Vec<Expanded> = spec
        .runs
        .iter()
        .map(|r| Expanded {
            run: r.clone(),
            base: r.label.clone(),
            coordinates: Vec::new(),
            set: r.set.iter().map(|(k, v)| Override::set(k.clone(), v.clone())).collect(),
        })
        .collect();
    for axis in &spec.axes {
        axis.check().map_err(|e| ScenarioError::At {
            path: format!("experiment `{}`, axis `{}`", spec.id, axis.name()),
            source: Box::new(e),
        })?;
        let values = (0..axis.len()).map(|i| axis.value(i)).collect::<ftc_scenario::Result<Vec<_>>>()?;
        out = out
            .into_iter()
            .flat_map(|e| {
                values.iter().map(move |v| {
                    let mut run = e.run.clone();
                    run.label = format!("{},{}={}", run.label, axis.name(), v.label);
                    let mut coordinates = e.coordinates.clone();
                    coordinates.push((axis.name().to_owned(), v.label.clone()));
                    let mut set = e.set.clone();
                    set.extend(v.set.iter().cloned());
                    Expanded { run, base: e.base.clone(), coordinates, set }
                })
            })
            .collect();
    }
    Ok(out)
}

/// Whether tuned gains are read (reproduce) or not (the tuning itself).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Gains {
    /// Read the committed gains of every tuned run; a missing or stale file is an error.
    Committed,
    /// Leave tuned runs untuned (`ftc tune` is about to find their gains).
    Untuned,
}

/// The manifest at `path`.
///
/// # Errors
/// A manifest that cannot be read, named by file, line and key path.
pub fn read_set(path: &Path) -> Result<ExperimentSet> {
    let text = document::read_text(path, document::MAX_DOCUMENT_BYTES)?;
    let file = path.display().to_string();
    let tree = document::table(&text, document::Format::Toml, &file)?;
    let set: ExperimentSet = toml::Value::Table(tree).try_into().map_err(|e: toml::de::Error| {
        StudyError::Scenario(ScenarioError::File {
            file: file.clone(),
            location: None,
            path: ".".into(),
            message: e.message().trim().to_owned(),
        })
    })?;
    Ok(set)
}

/// Reads the manifest at `path` and every scenario it names, each run with its own
/// overrides, then `global` (except on the experiment's `fixed` keys), then its tuned gains
/// (with [`Gains::Committed`]).
///
/// # Errors
/// The manifest or a scenario cannot be read (naming the file, key and line); a figure names
/// a run that does not exist; two runs of an experiment share a label; a heat map role names
/// no axis; a tuned run's committed gains are missing or stale.
pub fn load(path: &Path, global: &[Override], gains: Gains) -> Result<Vec<Experiment>> {
    let set = read_set(path)?;
    let file = path.display().to_string();
    let dir = path.parent().unwrap_or(Path::new("."));
    let tuned_dir = dir.join(&set.tuned);
    let mut out: Vec<Experiment> = Vec::with_capacity(set.experiments.len());
    for spec in &set.experiments {
        if let ExperimentKind::StabilityMap(roles) = &spec.kind {
            for (role, name) in roles.roles() {
                if !spec.axes.iter().any(|a| a.name() == name) {
                    return Err(StudyError::Invalid(format!(
                        "{file}: experiment `{}`: its heat maps' {role} are the axis `{name}`, which it does not have",
                        spec.id
                    )));
                }
            }
        }
        let mut runs: Vec<PlannedRun> = Vec::with_capacity(spec.runs.len());
        for e in expand(spec)? {
            if runs.iter().any(|r| r.label == e.run.label) {
                return Err(StudyError::Invalid(format!(
                    "{file}: experiment `{}` has two runs labelled `{}`",
                    spec.id, e.run.label
                )));
            }
            let mut overrides = e.set;
            overrides
                .extend(global.iter().filter(|o| !spec.fixed.iter().any(|f| keypath::within(&o.path, f))).cloned());
            let at = |err: ScenarioError| {
                StudyError::Scenario(ScenarioError::At {
                    path: format!("{file}: experiment `{}`, run `{}`", spec.id, e.run.label),
                    source: Box::new(err),
                })
            };
            let untuned = document::read(&dir.join(&e.run.scenario), &overrides).map_err(at)?;
            let tuning = match (&e.run.tune, &e.run.tuned_from) {
                (None, None) => Tuning::AsGiven,
                (Some(name), None) => Tuning::Tune {
                    name: name.clone(),
                    spec: set.tuning.get(name).cloned().ok_or_else(|| {
                        StudyError::Invalid(format!(
                            "{file}: run `{}` of `{}` names the tuning `{name}`, which the manifest does not have",
                            e.run.label, spec.id
                        ))
                    })?,
                    gains: None,
                },
                (None, Some(from)) => Tuning::From {
                    experiment: from.experiment.clone().unwrap_or_else(|| spec.id.clone()),
                    label: from.run.clone(),
                    gains: None,
                },
                (Some(_), Some(_)) => {
                    return Err(StudyError::Invalid(format!(
                        "{file}: run `{}` of `{}` has both `tune` and `tuned_from`",
                        e.run.label, spec.id
                    )));
                }
            };
            runs.push(PlannedRun {
                label: e.run.label.clone(),
                scenario: untuned.scenario.clone(),
                source: untuned.source.clone(),
                untuned: untuned.scenario,
                controller: e.run.controller.clone(),
                setting: e.run.setting.clone(),
                gains: if matches!(tuning, Tuning::AsGiven) { e.run.gains } else { Some(GainsOrigin::Tuned) },
                tuning,
                base: e.base,
                coordinates: e.coordinates,
            });
        }
        for f in &spec.figures {
            if let Some(missing) = f.runs.iter().find(|l| !runs.iter().any(|r| r.label == **l)) {
                return Err(StudyError::Invalid(format!(
                    "{file}: figure `{}` of experiment `{}` names run `{missing}`, which it does not have",
                    f.name, spec.id
                )));
            }
        }
        out.push(Experiment { spec: spec.clone(), runs });
    }
    // Every `tuned_from` names a tuned run.
    for e in &out {
        for r in &e.runs {
            if let Tuning::From { experiment, label, .. } = &r.tuning {
                let source =
                    out.iter().find(|x| x.id() == experiment).and_then(|x| x.runs.iter().find(|s| s.label == *label));
                if !matches!(source.map(|s| &s.tuning), Some(Tuning::Tune { .. })) {
                    return Err(StudyError::Invalid(format!(
                        "{file}: run `{}` of `{}` takes its gains from `{experiment}/{label}`, which is not a tuned run",
                        r.label,
                        e.id()
                    )));
                }
            }
        }
    }
    if gains == Gains::Committed {
        crate::tuned::apply_committed(&mut out, &tuned_dir)?;
    }
    Ok(out)
}
