//! The report's "where the method works" sections: the stability map (tables and heat
//! maps), the linearisation of the sampled loop, the rounding sensitivity and the paper's
//! figures rerun in the continuous loop — each from the records' typed coordinates and
//! results, never from labels.

use crate::table::{header, row};
use std::fmt::Write;
use std::path::Path;

use plotters::style::RGBColor;

use ftc_engine::trace::Signal;
use ftc_scenario::spec::ControlLoop;
use ftc_studies::experiment::ExperimentKind;
use ftc_studies::reproduce::{ExperimentRecord, RunRecord};

use super::figures::FigureFile;
use super::markdown::{cell, e3, of_kind};
use crate::error::{ReportError, Result};
use crate::heatmap::{Cell, HeatMap, HeatPanel, blend};

/// A stability map's axes by their role: each axis's name and value labels.
struct MapAxes {
    panels: (String, Vec<String>),
    rows: (String, Vec<String>),
    columns: (String, Vec<String>),
}

/// The axes of a stability-map experiment by role; `None` for another kind.
///
/// # Errors
/// [`ReportError::Invalid`] if a role names an axis the experiment does not have.
fn map_axes(rec: &ExperimentRecord) -> Result<Option<MapAxes>> {
    let ExperimentKind::StabilityMap(roles) = &rec.experiment.spec.kind else {
        return Ok(None);
    };
    let labels = |name: &str| -> Result<(String, Vec<String>)> {
        let axis = rec.experiment.axis(name).ok_or_else(|| {
            ReportError::Invalid(format!(
                "experiment `{}`: its heat maps name the axis `{name}`, which it does not have",
                rec.experiment.id()
            ))
        })?;
        let values = (0..axis.len())
            .map(|i| axis.value(i).map(|v| v.label))
            .collect::<core::result::Result<Vec<_>, _>>()
            .map_err(|e| ReportError::Invalid(e.to_string()))?;
        Ok((name.to_owned(), values))
    };
    Ok(Some(MapAxes { panels: labels(&roles.panels)?, rows: labels(&roles.rows)?, columns: labels(&roles.columns)? }))
}

impl MapAxes {
    /// The run of base `base` at the given panel, row and column labels.
    fn run<'a>(&self, rec: &'a ExperimentRecord, base: &str, (p, r, c): (&str, &str, &str)) -> Option<&'a RunRecord> {
        rec.runs.iter().find(|x| {
            x.base == base
                && x.coordinate(&self.panels.0) == Some(p)
                && x.coordinate(&self.rows.0) == Some(r)
                && x.coordinate(&self.columns.0) == Some(c)
        })
    }
}

/// The distinct base runs, in manifest order.
fn bases(rec: &ExperimentRecord) -> Vec<&str> {
    let mut out: Vec<&str> = Vec::new();
    for r in &rec.runs {
        if !out.contains(&r.base.as_str()) {
            out.push(&r.base);
        }
    }
    out
}

/// `"4.2 ms"` / `"0.196 s"`.
fn time(t: f64) -> String {
    if t < 0.1 { format!("{:.1} ms", t * 1e3) } else { format!("{t:.3} s") }
}

/// The error a bounded run reached: `max_j |e_j|` at its last sample (rad).
fn reached(r: &RunRecord) -> f64 {
    r.metrics().final_abs_error.iter().copied().fold(0.0, f64::max)
}

const RED: RGBColor = RGBColor(215, 48, 39);
const PALE_RED: RGBColor = RGBColor(253, 219, 199);
const GREEN: RGBColor = RGBColor(26, 152, 80);
const PALE_GREEN: RGBColor = RGBColor(217, 239, 139);

/// The heat-map cell of a run: red (darker = earlier) if it diverged, green (darker =
/// smaller error) if it stayed bounded.
fn map_cell(r: Option<&RunRecord>) -> Cell {
    let Some(r) = r else {
        return Cell { color: RGBColor(220, 220, 220), text: "—".into() };
    };
    match r.metrics().diverged_at {
        Some(t) => Cell {
            // 1 ms → dark red, 1 s → pale.
            color: blend(RED, PALE_RED, (t.max(1e-3).log10() + 3.0) / 3.0),
            text: time(t),
        },
        None => {
            let e = reached(r);
            Cell {
                // 1e-6 rad → dark green, 1e-1 → pale.
                color: blend(GREEN, PALE_GREEN, (e.max(1e-6).log10() + 6.0) / 5.0),
                text: format!("{e:.0e}"),
            }
        }
    }
}

/// One heat map per base run of each stability-map experiment: a panel per value of its
/// `panels` axis, its `rows` axis down and its `columns` axis across.
///
/// # Errors
/// A role that names no axis; an I/O or plotting failure.
pub(super) fn stability_figures(records: &[ExperimentRecord], out: &Path) -> Result<Vec<(String, Vec<FigureFile>)>> {
    let mut all = Vec::new();
    for rec in records {
        let Some(axes) = map_axes(rec)? else { continue };
        let mut files = Vec::new();
        for base in bases(rec) {
            let panels = axes
                .panels
                .1
                .iter()
                .map(|p| HeatPanel {
                    title: format!("{} {p}", axes.panels.0),
                    rows: axes.rows.1.clone(),
                    columns: axes.columns.1.clone(),
                    cells: axes
                        .rows
                        .1
                        .iter()
                        .map(|r| axes.columns.1.iter().map(|c| map_cell(axes.run(rec, base, (p, r, c)))).collect())
                        .collect(),
                })
                .collect();
            let map = HeatMap {
                title: format!("{}: {base}", rec.experiment.id()),
                row_axis: axes.rows.0.clone(),
                column_axis: axes.columns.0.clone(),
                per_row: 2,
                panels,
                legend: "red: diverged at the time written (darker = earlier); green: bounded over the run, |e| (rad) at its end (darker = smaller)".into(),
            };
            let file = format!("figures/{}_{}.svg", rec.experiment.id(), ftc_studies::tuned::file_stem(base));
            map.write_svg(&out.join(&file))?;
            files.push(FigureFile {
                file,
                caption: format!(
                    "Stability map, {base}: a panel per {}, {} down, {} across",
                    axes.panels.0, axes.rows.0, axes.columns.0
                ),
            });
        }
        all.push((rec.experiment.id().to_owned(), files));
    }
    Ok(all)
}

/// The stability map in numbers: per base run, the first panel as a table and the bounded
/// cells per panel.
pub(super) fn stability_section(out: &mut String, records: &[ExperimentRecord]) {
    for rec in records {
        let axes = match map_axes(rec) {
            Ok(Some(a)) => a,
            Ok(None) => continue,
            Err(e) => {
                let _ = writeln!(out, "The stability map of `{}` cannot be shown: {e}.\n", rec.experiment.id());
                continue;
            }
        };
        let (pn, panels) = (&axes.panels.0, &axes.panels.1);
        let (rn, rows) = (&axes.rows.0, &axes.rows.1);
        let (cn, columns) = (&axes.columns.0, &axes.columns.1);
        let _ = writeln!(
            out,
            "## Where the method is bounded: the stability map (experiment `{}`)\n\n{} runs: {} base settings × {} {pn} × {} {rn} × {} {cn}, each {} s. A cell is the divergence time, or ✓ and the largest |e| at the end of a bounded run (rad). The heat maps are under the experiment below.\n",
            rec.experiment.id(),
            rec.runs.len(),
            bases(rec).len(),
            panels.len(),
            rows.len(),
            columns.len(),
            rec.runs.first().map_or(0.0, |r| r.scenario().simulation.horizon)
        );
        for base in bases(rec) {
            let Some(first) = panels.first() else { continue };
            let _ = writeln!(out, "**{base}**, {pn} {first}:\n");
            let _ = writeln!(out, "| {rn} | {} |\n|---|{}", columns.join(" | "), "---|".repeat(columns.len()));
            for r in rows {
                let cells: Vec<String> = columns
                    .iter()
                    .map(|c| match axes.run(rec, base, (first, r, c)) {
                        None => "—".into(),
                        Some(x) => match x.metrics().diverged_at {
                            Some(t) => time(t),
                            None => format!("✓ {:.0e}", reached(x)),
                        },
                    })
                    .collect();
                let _ = writeln!(out, "| {r} | {} |", cells.join(" | "));
            }
            let counts: Vec<String> = panels
                .iter()
                .map(|p| {
                    let n = rec
                        .runs
                        .iter()
                        .filter(|x| x.base == base && x.coordinate(pn) == Some(p.as_str()))
                        .filter(|x| !x.metrics().diverged)
                        .count();
                    format!("{p} {n}/{}", rows.len() * columns.len())
                })
                .collect();
            let _ = writeln!(out, "\nBounded cells per {pn}: {}.\n", counts.join(", "));
        }
    }
}

/// The linearisation tables.
pub(super) fn linearization_section(out: &mut String, records: &[ExperimentRecord]) {
    let mut first = true;
    for rec in of_kind(records, ExperimentKind::Linearization) {
        if first {
            out.push_str(
                "## Why the sampled loop diverges: the one-sample map, linearised\n\n\
                 The state is the plant's (q, q̇) and the controller's whole memory (the exact window and the \
                 exponential modes of the three fractional operators, the estimates); the Jacobian of one \
                 control period is taken by central differences along the run's own trajectory, its spectrum by \
                 faer's dense eigensolver. ρ > 1 means a perturbation grows by ρ per sample; ln ρ is the loop's \
                 growth per sample period (the sample period measured in the loop's own e-folding time \
                 Ts/ln ρ). FD agreement: relative change of ρ when the difference step is divided by 10 \
                 (large where the map is not smooth at that point).\n\n",
            );
            first = false;
        }
        let _ = writeln!(out, "### `{}`: {}\n", rec.experiment.id(), rec.experiment.spec.title);
        header(
            out,
            "run | t (s) | dim | ρ | unstable eigenvalues | ln ρ per sample | e-folding time | FD agreement | max\\|e\\| (rad)",
        );
        for r in &rec.runs {
            match &r.linearization {
                Some(Ok(lins)) => {
                    for l in &lins.points {
                        let ln = l.spectral_radius.ln();
                        row(
                            out,
                            &[
                                &cell(&r.label),
                                &format!("{:.4}", l.t),
                                &l.dim,
                                &format!("{:.4}", l.spectral_radius),
                                &l.unstable,
                                &format!("{:.3}", ln),
                                &if ln > 1e-6 { time(r.scenario().simulation.ts / ln) } else { "—".into() },
                                &format!("{:.1e}", l.fd_agreement),
                                &e3(l.error_norm),
                            ],
                        );
                    }
                    if let Some(why) = &lins.stopped {
                        stopped(out, &r.label, why);
                    }
                }
                Some(Err(e)) => stopped(out, &r.label, e),
                None => {}
            }
        }
        out.push('\n');
    }
}

/// A linearisation row without a point: the run's label and why (the other cells are dashes).
fn stopped(out: &mut String, label: &str, why: &str) {
    let _ = writeln!(out, "| {} | — | — | — | — | — | — | — | {} |", cell(label), cell(why));
}

/// The first torques of each sensitivity run against the first run's.
pub(super) fn sensitivity_section(out: &mut String, records: &[ExperimentRecord]) {
    for rec in of_kind(records, ExperimentKind::Sensitivity) {
        let Some(base) = rec.runs.first() else { continue };
        let torques = |r: &RunRecord| -> Vec<Vec<f64>> {
            let Some(env) = &r.envelope else { return Vec::new() };
            (0..env.dof()).map(|j| env.series(Signal::Tau, j).map(|s| s.y.clone()).unwrap_or_default()).collect()
        };
        let reference = torques(base);
        let _ = writeln!(
            out,
            "## Rounding-level sensitivity (experiment `{}`)\n\n{}. The law's rate term k2 r |e|^(r−1) ė has r − 1 = 0.05: its derivative in e is infinite at e = 0, so an initial error at the level of rounding changes the torque by a finite amount. τ at t = 0 per joint, and the largest change of any torque over the first samples against the first run:\n",
            rec.experiment.id(),
            rec.experiment.spec.title
        );
        header(out, "run | τ(0) (N·m) | max\\|Δτ\\| first samples (N·m)");
        for r in &rec.runs {
            let t = torques(r);
            let tau0: Vec<String> = t.iter().map(|s| s.first().map_or("—".into(), |v| format!("{v:.4}"))).collect();
            let delta = t
                .iter()
                .zip(&reference)
                .flat_map(|(a, b)| a.iter().zip(b).map(|(x, y)| (x - y).abs()))
                .fold(0.0, f64::max);
            let run = format!("{} ({})", cell(&r.label), cell(r.setting.as_deref().unwrap_or("")));
            row(out, &[&run, &format!("({})", tau0.join(", ")), &e3(delta)]);
        }
        out.push('\n');
    }
}

/// The paper's figures in the continuous loop: a table and the claims in numbers.
pub(super) fn continuous_section(out: &mut String, records: &[ExperimentRecord]) {
    for rec in of_kind(records, ExperimentKind::ContinuousRerun) {
        let _ = writeln!(
            out,
            "## The paper's figures in the continuous loop (experiment `{}`)\n\nThe law evaluated inside the ODE (no sampling): its fractional operators as diffusive exponential modes, its estimates as states, plant and controller integrated together by ROS34PW2 with error control (the figures are under the experiment below). The check column tightens the tolerances tenfold.\n",
            rec.experiment.id()
        );
        header(
            out,
            "run | setting | diverged at | RMSE mean (rad) | max\\|e\\| t≥2 s (rad) | settling (s) | peak \\|τ\\| (N·m) | tenfold tighter: max change",
        );
        for r in &rec.runs {
            let m = r.metrics();
            let settle = m.settling_time.iter().map(|s| s.map_or(f64::INFINITY, |v| v)).fold(0.0, f64::max);
            let check = r.halving.as_ref().map_or("—".into(), |h| {
                let c = h.changes.iter().map(|(_, c)| *c).fold(0.0, f64::max);
                format!("{c:.1e}{}", if h.passed() { "" } else { " (not converged)" })
            });
            row(
                out,
                &[
                    &cell(&r.label),
                    &cell(r.setting.as_deref().unwrap_or("")),
                    &m.diverged_at.map_or("—".into(), time),
                    &e3(super::markdown::mean(&m.rmse)),
                    &m.max_abs_error_after_2s
                        .as_ref()
                        .map_or("—".into(), |v| e3(v.iter().copied().fold(0.0, f64::max))),
                    &if settle.is_finite() { format!("{settle:.3}") } else { "—".into() },
                    &e3(m.peak_torque.iter().copied().fold(0.0, f64::max)),
                    &check,
                ],
            );
        }
        out.push('\n');
        continuous_claims(out, rec);
    }
}

/// The representation of a run's fractional operators, for grouping.
fn representation(r: &RunRecord) -> Option<String> {
    match &r.scenario().controller {
        smc_ftc::ControllerSpec::FonftsmFtc(c) => Some(match c.continuous {
            fracal::Representation::Diffusive { resolution, .. } => {
                format!("diffusive modes (resolution {resolution:e} s)")
            }
            fracal::Representation::Oustaloup { low, high, order } => {
                format!("Oustaloup filters [{low:e}, {high:e}] rad/s, N = {order}")
            }
            _ => "another representation".into(),
        }),
        _ => None,
    }
}

/// The paper's qualitative claims, checked on the continuous runs, per representation of
/// the fractional operators.
fn continuous_claims(out: &mut String, rec: &ExperimentRecord) {
    let continuous: Vec<&RunRecord> =
        rec.runs.iter().filter(|r| r.scenario().simulation.control_loop == ControlLoop::Continuous).collect();
    let mut kinds: Vec<String> = Vec::new();
    for r in &continuous {
        if let Some(k) = representation(r)
            && !kinds.contains(&k)
        {
            kinds.push(k);
        }
    }
    let alpha_of = |r: &RunRecord| match &r.scenario().controller {
        smc_ftc::ControllerSpec::FonftsmFtc(c) => Some(c.alpha),
        _ => None,
    };
    let max = |v: &[f64]| v.iter().copied().fold(0.0, f64::max);
    let _ = writeln!(out, "What the continuous runs say about the paper's claims:\n");
    for kind in kinds {
        let runs: Vec<&RunRecord> =
            continuous.iter().copied().filter(|r| representation(r).as_deref() == Some(kind.as_str())).collect();
        // The α sweep: the paper's initial state (every joint at the same offset), no fault.
        let mut sweep: Vec<(f64, &RunRecord)> = runs
            .iter()
            .filter(|r| {
                let q = &r.scenario().initial_state.q;
                r.scenario().faults.is_empty() && q[0].abs() > 1e-9 && q.iter().all(|v| (v - q[0]).abs() < 1e-12)
            })
            .filter_map(|r| alpha_of(r).map(|a| (a, *r)))
            .collect();
        sweep.sort_by(|a, b| a.0.total_cmp(&b.0));
        let bounded: Vec<f64> = sweep.iter().filter(|(_, r)| !r.metrics().diverged).map(|(a, _)| *a).collect();
        let diverged: Vec<String> = sweep
            .iter()
            .filter_map(|(a, r)| r.metrics().diverged_at.map(|t| format!("α = {a} at {}", time(t))))
            .collect();
        let _ = writeln!(out, "*{kind}:*\n");
        let _ = writeln!(
            out,
            "- **α = 0.1 is the best order** (paper IC): bounded for α ∈ {bounded:?}; diverged: {}.{}",
            if diverged.is_empty() { "none".into() } else { diverged.join(", ") },
            if bounded.len() == 1 && (bounded[0] - 0.1).abs() < 1e-12 {
                " Only α = 0.1 stays bounded: the paper's ranking, but because the other orders do not survive the initial transient, not because they track worse (the paper's Figure 1 shows all three converging)."
            } else {
                ""
            }
        );
        for (a, r) in &sweep {
            let m = r.metrics();
            if m.diverged || (a - 0.1).abs() > 1e-12 {
                continue;
            }
            let settle = m.settling_time.iter().map(|s| s.unwrap_or(f64::INFINITY)).fold(0.0, f64::max);
            let _ = writeln!(
                out,
                "- **Fast convergence** (α = 0.1, paper IC): the error stays within 1 mrad from {} s on, max|e| after 2 s {}; the transient commands a peak |τ| of {} N·m (the PUMA's actuators give about 100–200 N·m).",
                if settle.is_finite() { format!("{settle:.3}") } else { "never".into() },
                m.max_abs_error_after_2s.as_ref().map_or("—".into(), |v| e3(max(v))),
                e3(max(&m.peak_torque))
            );
        }
        if let Some(r) = runs.iter().find(|r| !r.scenario().faults.is_empty()) {
            let m = r.metrics();
            let onset = r.scenario().faults.iter().map(|f| f.profile.onset()).fold(f64::INFINITY, f64::min);
            let _ = writeln!(
                out,
                "- **Faults compensated** (§6.4 faults from {onset} s, paper IC): {}",
                match m.diverged_at {
                    Some(t) if t < onset =>
                        format!("no — the run diverges at {} s, before the first fault.", format_args!("{t:.3}")),
                    Some(t) => format!(
                        "no — the run diverges at {t:.3} s, after the faults; the estimates had grown to {:?}.",
                        m.final_estimates.iter().map(|v| v.round()).collect::<Vec<_>>()
                    ),
                    None => format!(
                        "bounded; max|e| after the first fault {}, final estimates {:?}.",
                        m.max_abs_error_after_fault.as_ref().map_or("—".into(), |v| e3(max(v))),
                        m.final_estimates.iter().map(|v| (v * 100.0).round() / 100.0).collect::<Vec<_>>()
                    ),
                }
            );
        }
        out.push('\n');
    }
}
