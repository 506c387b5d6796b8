//! Experiments as data: a manifest file (`scenarios/paper/reproduce.toml`) lists each
//! experiment, its typed kind, its figures, and its runs as scenario files with overrides.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

use crate::error::{Result, SimError, io_error};
use crate::scenario::{self, Override, Scenario};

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

/// One run of an experiment in the manifest: a scenario file and overrides.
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
    /// Its runs.
    #[serde(rename = "run")]
    pub runs: Vec<RunSpec>,
}

/// The manifest: every experiment, in report order.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    /// The experiments.
    #[serde(rename = "experiment")]
    pub experiments: Vec<ExperimentSpec>,
}

/// An experiment with its scenarios read.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// The manifest entry.
    pub spec: ExperimentSpec,
    /// `(label, scenario)` per run, in manifest order.
    pub runs: Vec<(String, Scenario)>,
}

impl Experiment {
    /// Identifier.
    pub fn id(&self) -> &str {
        &self.spec.id
    }

    /// Its figures, or the default pair (error and torque of every run).
    pub fn figures(&self) -> Vec<FigureSpec> {
        if !self.spec.figures.is_empty() {
            return self.spec.figures.clone();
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
    let mut out = Vec::with_capacity(manifest.experiments.len());
    for spec in manifest.experiments {
        let mut runs = Vec::with_capacity(spec.runs.len());
        for run in &spec.runs {
            if runs.iter().any(|(l, _): &(String, Scenario)| *l == run.label) {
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
            let scenario = scenario::read(&dir.join(&run.scenario), &overrides)
                .map_err(|e| SimError::Scenario(format!("experiment `{}`, run `{}`: {e}", spec.id, run.label)))?;
            runs.push((run.label.clone(), scenario));
        }
        for f in &spec.figures {
            if let Some(missing) = f.runs.iter().find(|l| !runs.iter().any(|(r, _)| r == *l)) {
                return Err(SimError::Scenario(format!(
                    "{file}: figure `{}` of experiment `{}` names run `{missing}`, which it does not have",
                    f.name, spec.id
                )));
            }
        }
        out.push(Experiment { spec, runs });
    }
    Ok(out)
}
