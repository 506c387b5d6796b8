//! `cargo xtask reproduce`: runs every experiment, checks step halving, writes the outputs.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::error::{Result, io_error};
use crate::experiments::Experiment;
use crate::metrics::Metrics;
use crate::scenario::Scenario;
use crate::trace::Trace;

/// Limit on the relative change of every metric under step halving.
pub const HALVING_TOLERANCE: f64 = 0.01;

/// The step-halving check of one run: `Ts` and `h` both halved.
#[derive(Debug, Clone)]
pub struct HalvingCheck {
    /// Per metric, the largest relative change over the joints, `|m½ − m| / |m|`.
    pub changes: Vec<(&'static str, f64)>,
    /// Divergence time of the refined run, if it diverged.
    pub refined_diverged_at: Option<f64>,
    /// For a run that fails the check: its metrics at `Ts`, `Ts/2`, `Ts/4`, `Ts/8` (control
    /// period, metrics), to show how the metrics converge.
    pub refinements: Vec<(f64, Metrics)>,
}

/// How one metric of one joint converges under refinement.
#[derive(Debug, Clone, PartialEq)]
pub struct Convergence {
    /// Metric name.
    pub metric: &'static str,
    /// Joint (0-based).
    pub joint: usize,
    /// The metric at `Ts`, `Ts/2`, `Ts/4`, `Ts/8`.
    pub values: Vec<f64>,
    /// Observed order `log2(|m_1 − m_2| / |m_2 − m_4|)` from the last three values.
    pub order: f64,
    /// Richardson estimate of the `Ts → 0` limit from the last two values and `order`.
    pub limit: f64,
}

impl HalvingCheck {
    /// Per failing metric (the joint with the largest change), how it converges.
    pub fn convergence(&self) -> Vec<Convergence> {
        if self.refinements.len() < 3 {
            return Vec::new();
        }
        let failing: Vec<&'static str> = self
            .changes
            .iter()
            .filter(|(_, c)| *c >= HALVING_TOLERANCE)
            .map(|(n, _)| *n)
            .collect();
        let series = |name: &str, j: usize| -> Option<Vec<f64>> {
            self.refinements
                .iter()
                .map(|(_, m)| m.named().into_iter().find(|(n, _)| *n == name).map(|(_, v)| v[j]))
                .collect()
        };
        failing
            .into_iter()
            .filter_map(|name| {
                let dof = self.refinements[0].1.rmse.len();
                let (joint, values) = (0..dof)
                    .filter_map(|j| series(name, j).map(|v| (j, v)))
                    .max_by(|a, b| {
                        let rel = |v: &Vec<f64>| (v[1] - v[0]).abs() / v[0].abs().max(1e-300);
                        rel(&a.1).total_cmp(&rel(&b.1))
                    })?;
                let k = values.len();
                let (a, b, c) = (values[k - 3], values[k - 2], values[k - 1]);
                let order = ((a - b).abs() / (b - c).abs().max(1e-300)).log2();
                let factor = 2f64.powf(order) - 1.0;
                let limit = if factor.abs() > 1e-6 && order.is_finite() {
                    c + (c - b) / factor
                } else {
                    c
                };
                Some(Convergence {
                    metric: name,
                    joint,
                    values,
                    order,
                    limit,
                })
            })
            .collect()
    }
}

impl HalvingCheck {
    /// Compares the metrics of a run with those of its refinement.
    pub fn compare(base: &Metrics, refined: &Metrics) -> Self {
        let refined_named = refined.named();
        let changes = base
            .named()
            .into_iter()
            .filter_map(|(name, a)| {
                let (_, b) = refined_named.iter().find(|(n, _)| *n == name)?;
                let worst = a
                    .iter()
                    .zip(b.iter())
                    .map(|(x, y)| (x - y).abs() / x.abs().max(1e-300))
                    .fold(0.0, f64::max);
                Some((name, worst))
            })
            .collect();
        Self {
            changes,
            refined_diverged_at: refined.diverged_at,
            refinements: Vec::new(),
        }
    }

    /// The largest change and the metric it belongs to.
    pub fn worst(&self) -> Option<(&'static str, f64)> {
        self.changes.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1))
    }

    /// `true` if the refined run did not diverge and every metric changed by less than 1 %.
    pub fn passed(&self) -> bool {
        self.refined_diverged_at.is_none() && self.changes.iter().all(|(_, c)| *c < HALVING_TOLERANCE)
    }
}

/// One run of an experiment and what became of it.
#[derive(Debug, Clone)]
pub struct RunRecord {
    /// Label within the experiment.
    pub label: String,
    /// The scenario.
    pub scenario: Scenario,
    /// The recorded run.
    pub trace: Trace,
    /// The step-halving check (for runs that did not diverge).
    pub halving: Option<HalvingCheck>,
    /// Wall time of the run.
    pub elapsed: Duration,
}

/// An experiment with its runs.
#[derive(Debug, Clone)]
pub struct ExperimentRecord {
    /// The definition.
    pub experiment: Experiment,
    /// The runs, in definition order.
    pub runs: Vec<RunRecord>,
}

/// What a progress callback is told after each run.
#[derive(Debug, Clone)]
pub struct Progress<'a> {
    /// Runs finished so far in this phase (1-based).
    pub done: usize,
    /// Runs in this phase.
    pub total: usize,
    /// `"run"` or `"step-halving"`.
    pub phase: &'static str,
    /// Experiment id.
    pub experiment: &'a str,
    /// Run label.
    pub label: &'a str,
    /// Divergence time, if the run diverged.
    pub diverged_at: Option<f64>,
    /// Wall time of the run.
    pub elapsed: Duration,
}

struct Job<'a> {
    experiment: &'a str,
    label: &'a str,
    scenario: Scenario,
}

fn cost(s: &Scenario) -> f64 {
    let n = s.horizon / s.ts;
    n * n
}

fn run_jobs(
    jobs: &[Job<'_>],
    phase: &'static str,
    threads: usize,
    progress: &(dyn Fn(&Progress<'_>) + Sync),
) -> Vec<Result<(Trace, Duration)>> {
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by(|&a, &b| cost(&jobs[b].scenario).total_cmp(&cost(&jobs[a].scenario)));
    let done = std::sync::atomic::AtomicUsize::new(0);
    crate::parallel::map_ordered(jobs, &order, threads, |_, job| {
        let start = Instant::now();
        let result = job.scenario.run();
        let elapsed = start.elapsed();
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        progress(&Progress {
            done: n,
            total: jobs.len(),
            phase,
            experiment: job.experiment,
            label: job.label,
            diverged_at: result.as_ref().ok().and_then(|t| t.metrics.diverged_at),
            elapsed,
        });
        result.map(|t| (t, elapsed))
    })
}

/// Runs every run of `experiments` on `threads` threads, then the step-halving check of
/// every run that did not diverge.
///
/// # Errors
/// The first run that failed to run (an invalid scenario); divergences are results.
pub fn run_all(
    experiments: Vec<Experiment>,
    threads: usize,
    progress: &(dyn Fn(&Progress<'_>) + Sync),
) -> Result<Vec<ExperimentRecord>> {
    let jobs: Vec<Job<'_>> = experiments
        .iter()
        .flat_map(|e| {
            e.runs.iter().map(move |(label, s)| Job {
                experiment: e.id,
                label,
                scenario: s.clone(),
            })
        })
        .collect();
    let results = run_jobs(&jobs, "run", threads, progress);
    let mut traces = Vec::with_capacity(results.len());
    for r in results {
        traces.push(r?);
    }

    let halving_flags: Vec<bool> = experiments
        .iter()
        .flat_map(|e| e.runs.iter().map(move |_| e.step_halving))
        .collect();
    let refine: Vec<usize> = (0..jobs.len())
        .filter(|&i| halving_flags[i] && !traces[i].0.metrics.diverged)
        .collect();
    let refined_jobs: Vec<Job<'_>> = refine
        .iter()
        .map(|&i| Job {
            experiment: jobs[i].experiment,
            label: jobs[i].label,
            scenario: jobs[i].scenario.refined(2.0),
        })
        .collect();
    let refined = run_jobs(&refined_jobs, "step-halving", threads, progress);
    let mut checks: Vec<Option<HalvingCheck>> = vec![None; jobs.len()];
    for (&i, r) in refine.iter().zip(refined) {
        let (t, _) = r?;
        let mut check = HalvingCheck::compare(&traces[i].0.metrics, &t.metrics);
        check.refinements = vec![
            (jobs[i].scenario.ts, traces[i].0.metrics.clone()),
            (jobs[i].scenario.ts / 2.0, t.metrics),
        ];
        checks[i] = Some(check);
    }

    // Runs that fail the check: Ts/4 and Ts/8 too, to see how their metrics converge.
    let failed: Vec<usize> = (0..jobs.len())
        .filter(|&i| {
            checks[i]
                .as_ref()
                .is_some_and(|c| !c.passed() && c.refined_diverged_at.is_none())
        })
        .collect();
    let finer_jobs: Vec<Job<'_>> = failed
        .iter()
        .flat_map(|&i| {
            [4.0, 8.0].map(|f| Job {
                experiment: jobs[i].experiment,
                label: jobs[i].label,
                scenario: jobs[i].scenario.refined(f),
            })
        })
        .collect();
    let finer = run_jobs(&finer_jobs, "convergence", threads, progress);
    let mut finer = finer.into_iter();
    for &i in &failed {
        for f in [4.0, 8.0] {
            if let Some(r) = finer.next() {
                let (t, _) = r?;
                if let Some(c) = checks[i].as_mut() {
                    c.refinements.push((jobs[i].scenario.ts / f, t.metrics));
                }
            }
        }
    }

    let mut flat = traces.into_iter().zip(checks);
    let mut records = Vec::with_capacity(experiments.len());
    for experiment in experiments {
        let runs = experiment
            .runs
            .iter()
            .filter_map(|(label, scenario)| {
                let ((trace, elapsed), halving) = flat.next()?;
                Some(RunRecord {
                    label: label.clone(),
                    scenario: scenario.clone(),
                    trace,
                    halving,
                    elapsed,
                })
            })
            .collect();
        records.push(ExperimentRecord { experiment, runs });
    }
    Ok(records)
}

/// File-name form of a label.
pub fn file_stem(label: &str) -> String {
    label
        .chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '.' || c == '-' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// Writes `traces/<experiment>/<label>.csv` for every run (at most one row per ms).
///
/// # Errors
/// An I/O failure, naming the path.
pub fn write_traces(records: &[ExperimentRecord], out: &Path) -> Result<()> {
    for rec in records {
        let dir = out.join("traces").join(rec.experiment.id);
        std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
        for run in &rec.runs {
            let stride = (1e-3 / run.scenario.ts).round().max(1.0) as usize;
            run.trace
                .write_csv(&dir.join(format!("{}.csv", file_stem(&run.label))), stride)?;
        }
    }
    Ok(())
}

/// Summary of what [`write_outputs`] wrote.
#[derive(Debug, Clone)]
pub struct Summary {
    /// Runs in total.
    pub runs: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// Runs that got the step-halving check, and how many passed.
    pub halving: (usize, usize),
    /// Figures written.
    pub figures: usize,
}

/// Writes `metrics.json`, `report.md`, `figures/*.svg` and `traces/**.csv` into `out`.
///
/// # Errors
/// An I/O or plotting failure, naming the path.
pub fn write_outputs(records: &[ExperimentRecord], out: &Path) -> Result<Summary> {
    std::fs::create_dir_all(out).map_err(io_error(out))?;
    let figures = crate::report::write_figures(records, out)?;
    write_traces(records, out)?;
    let doc = crate::report::metrics_document(records);
    let path = out.join("metrics.json");
    let text = serde_json::to_string_pretty(&doc).map_err(|e| crate::SimError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e),
    })?;
    std::fs::write(&path, text).map_err(io_error(&path))?;
    let path = out.join("report.md");
    std::fs::write(&path, crate::report::report_markdown(records, &figures)).map_err(io_error(&path))?;
    let runs: Vec<&RunRecord> = records.iter().flat_map(|r| r.runs.iter()).collect();
    let checked: Vec<&HalvingCheck> = runs.iter().filter_map(|r| r.halving.as_ref()).collect();
    Ok(Summary {
        runs: runs.len(),
        diverged: runs.iter().filter(|r| r.trace.metrics.diverged).count(),
        halving: (checked.len(), checked.iter().filter(|h| h.passed()).count()),
        figures: figures.iter().map(|(_, f)| f.len()).sum(),
    })
}
