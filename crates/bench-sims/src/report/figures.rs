//! The figures of the report, one SVG per paper figure and setting.

use std::path::Path;

use crate::error::{Result, io_error};
use crate::plot::{Figure, Panel, Series};
use crate::reproduce::{ExperimentRecord, RunRecord};

/// What a figure shows per joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Quantity {
    /// `q` with the reference `q_d` dashed.
    Tracking,
    /// `e = q − q_d`.
    Error,
    /// Commanded `τ`.
    Torque,
}

/// A written figure: its file name (relative to the output directory) and caption.
#[derive(Debug, Clone)]
pub struct FigureFile {
    /// Path relative to the output directory.
    pub file: String,
    /// Caption for the report.
    pub caption: String,
}

fn legend(run: &RunRecord) -> String {
    match run.trace.metrics.diverged_at {
        Some(t) => format!("{} (diverged at {:.4} s)", run.label, t),
        None => run.label.clone(),
    }
}

fn joint_figure(title: String, runs: &[&RunRecord], what: Quantity) -> Figure {
    let dof = runs.first().map_or(0, |r| r.trace.dof());
    let any_stable = runs.iter().any(|r| !r.trace.metrics.diverged);
    let panels = (0..dof)
        .map(|j| {
            let mut series: Vec<Series> = runs
                .iter()
                .map(|r| {
                    let y = match what {
                        Quantity::Tracking => r.trace.q[j].clone(),
                        Quantity::Error => r.trace.error(j),
                        Quantity::Torque => r.trace.tau[j].clone(),
                    };
                    // Diverged runs are cut where they leave the scale of the stable ones.
                    let diverged = r.trace.metrics.diverged;
                    let mut s = Series::line(legend(r), r.trace.t.clone(), y);
                    s.fit = !(diverged && any_stable);
                    if !s.fit {
                        s.label.push_str(", cut where it leaves the scale");
                    }
                    s
                })
                .collect();
            if what == Quantity::Tracking {
                if let Some(longest) = runs.iter().max_by_key(|r| r.trace.t.len()) {
                    let mut reference =
                        Series::line("reference q_d", longest.trace.t.clone(), longest.trace.q_ref[j].clone());
                    reference.dashed = true;
                    series.push(reference);
                }
            }
            let y_label = match what {
                Quantity::Tracking => format!("q{} (rad)", j + 1),
                Quantity::Error => format!("e{} = q{} − qd{} (rad)", j + 1, j + 1, j + 1),
                Quantity::Torque => format!("τ{} (N·m)", j + 1),
            };
            Panel {
                y_label,
                series,
                log_y: false,
            }
        })
        .collect();
    Figure {
        title,
        x_label: "t (s)".into(),
        log_x: false,
        panels,
    }
}

struct Writer<'a> {
    out: &'a Path,
    files: Vec<FigureFile>,
}

impl Writer<'_> {
    fn write(&mut self, name: &str, caption: String, figure: &Figure) -> Result<()> {
        let rel = format!("figures/{name}.svg");
        figure.write_svg(&self.out.join(&rel))?;
        self.files.push(FigureFile { file: rel, caption });
        Ok(())
    }

    fn paper_figures(
        &mut self,
        rec: &ExperimentRecord,
        runs: &[&RunRecord],
        figs: &[(u8, Quantity)],
        setting: &str,
    ) -> Result<()> {
        for &(n, what) in figs {
            let noun = match what {
                Quantity::Tracking => "position tracking",
                Quantity::Error => "tracking error",
                Quantity::Torque => "control input",
            };
            let title = format!("Figure {n} ({setting}): {noun}, {}", rec.experiment.id);
            let caption = format!("Figure {n}, {noun} — {setting} (experiment `{}`).", rec.experiment.id);
            self.write(
                &format!("fig{n}_{}", rec.experiment.id),
                caption,
                &joint_figure(title, runs, what),
            )?;
        }
        Ok(())
    }
}

fn pick<'a>(rec: &'a ExperimentRecord, labels: &[&str]) -> Vec<&'a RunRecord> {
    rec.runs
        .iter()
        .filter(|r| labels.is_empty() || labels.contains(&r.label.as_str()))
        .collect()
}

fn pick_containing<'a>(rec: &'a ExperimentRecord, needle: &str) -> Vec<&'a RunRecord> {
    rec.runs.iter().filter(|r| r.label.contains(needle)).collect()
}

fn sampling_figure(rec: &ExperimentRecord) -> Figure {
    let ts: Vec<f64> = rec.runs.iter().map(|r| r.scenario.ts).collect();
    let horizon = rec.runs.first().map_or(0.0, |r| r.scenario.horizon);
    let reached: Vec<f64> = rec
        .runs
        .iter()
        .map(|r| r.trace.metrics.diverged_at.unwrap_or(horizon))
        .collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len().max(1) as f64;
    let rmse: Vec<f64> = rec.runs.iter().map(|r| mean(&r.trace.metrics.rmse)).collect();
    let peak: Vec<f64> = rec
        .runs
        .iter()
        .map(|r| r.trace.metrics.peak_torque.iter().copied().fold(0.0, f64::max))
        .collect();
    let points = |label: &str, y: Vec<f64>| {
        let mut s = Series::line(label, ts.clone(), y);
        s.markers = true;
        s
    };
    Figure {
        title: format!("Sampling study: α = 0.1 from q(0) = −π/16, h = Ts/10, {horizon} s"),
        x_label: "control period Ts (s)".into(),
        log_x: true,
        panels: vec![
            Panel {
                y_label: "time reached (s)".into(),
                series: vec![points(&format!("divergence time ({horizon} s = survived)"), reached)],
                log_y: true,
            },
            Panel {
                y_label: "RMSE, mean of joints (rad)".into(),
                series: vec![points("RMSE up to the end or divergence", rmse)],
                log_y: true,
            },
            Panel {
                y_label: "peak |τ| (N·m)".into(),
                series: vec![points("peak commanded torque", peak)],
                log_y: true,
            },
        ],
    }
}

/// Writes every figure into `out/figures/` and returns them per experiment id.
///
/// # Errors
/// An I/O or plotting failure, naming the file.
pub fn write_figures(records: &[ExperimentRecord], out: &Path) -> Result<Vec<(&'static str, Vec<FigureFile>)>> {
    let dir = out.join("figures");
    std::fs::create_dir_all(&dir).map_err(io_error(&dir))?;
    let mut all = Vec::new();
    use Quantity::{Error, Torque, Tracking};
    for rec in records {
        let mut w = Writer { out, files: Vec::new() };
        let paper = "paper setting";
        let nearest = "nearest non-diverging setting: started on the reference, e(0) = 0";
        match rec.experiment.id {
            "alpha_sweep" => w.paper_figures(rec, &pick(rec, &[]), &[(1, Error), (2, Torque)], paper)?,
            "initial_conditions" => w.paper_figures(rec, &pick(rec, &[]), &[(3, Tracking), (4, Error)], paper)?,
            "faults" => w.paper_figures(rec, &pick(rec, &[]), &[(7, Tracking), (8, Error), (9, Torque)], paper)?,
            "zero_initial_error" => {
                let sweep = pick(rec, &["alpha=0.1", "alpha=0.3", "alpha=0.6"]);
                w.paper_figures(rec, &sweep, &[(1, Error), (2, Torque)], nearest)?;
                w.paper_figures(rec, &pick(rec, &["alpha=0.1"]), &[(3, Tracking), (4, Error)], nearest)?;
                w.paper_figures(
                    rec,
                    &pick(rec, &["alpha=0.1+faults"]),
                    &[(7, Tracking), (8, Error), (9, Torque)],
                    nearest,
                )?;
            }
            "sampling_study" => {
                w.write(
                    "sampling_study",
                    "Divergence time, RMSE and peak torque against the control period.".into(),
                    &sampling_figure(rec),
                )?;
                let title = "Sampling study: tracking error at each control period".to_owned();
                w.write(
                    "sampling_study_error",
                    "Tracking error of each run of the sampling study.".into(),
                    &joint_figure(title, &pick(rec, &[]), Error),
                )?;
            }
            "readings" => {
                for (suffix, runs) in [
                    ("paper_ic", pick_containing(rec, "q0=")),
                    ("zero_ic", pick_containing(rec, "e(0)=0")),
                ] {
                    let title = format!("Readings of eqs. (14) and (19), α = 0.1 ({suffix}): tracking error");
                    let caption = format!(
                        "Tracking error under each reading ({}).",
                        if suffix == "paper_ic" {
                            "q(0) = −π/16"
                        } else {
                            "e(0) = 0"
                        }
                    );
                    w.write(
                        &format!("readings_{suffix}_error"),
                        caption,
                        &joint_figure(title, &runs, Error),
                    )?;
                }
            }
            id => {
                let title = format!("{}: tracking error", rec.experiment.id);
                w.write(
                    &format!("{id}_error"),
                    format!("Tracking error, experiment `{id}`."),
                    &joint_figure(title, &pick(rec, &[]), Error),
                )?;
                let title = format!("{}: control input", rec.experiment.id);
                w.write(
                    &format!("{id}_torque"),
                    format!("Control input, experiment `{id}`."),
                    &joint_figure(title, &pick(rec, &[]), Torque),
                )?;
            }
        }
        all.push((rec.experiment.id, w.files));
    }
    Ok(all)
}
