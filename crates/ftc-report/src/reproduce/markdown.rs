//! `report.md`: what was run, what diverged and why, the figures, the metrics tables, the
//! step-halving check and the findings, all from the numbers of this run.

use crate::table::{header, heading, row};
use std::fmt::Write;

use smc_ftc::ControllerSpec;

use super::figures::FigureFile;
use ftc_engine::metrics::MetricId;
use ftc_engine::metrics::Metrics;
use ftc_scenario::spec::{Scenario, TrajectorySpec, UncertaintySpec};
use ftc_studies::experiment::ExperimentKind;
use ftc_studies::halving::{HALVING_TOLERANCE, HalvingCheck};
use ftc_studies::reproduce::{ExperimentRecord, RunRecord};

/// The experiments of one kind, in report order.
pub(super) fn of_kind(records: &[ExperimentRecord], kind: ExperimentKind) -> impl Iterator<Item = &ExperimentRecord> {
    records.iter().filter(move |e| e.experiment.spec.kind == kind)
}

/// A table cell: pipes escaped.
pub(super) fn cell(s: &str) -> String {
    s.replace('|', "\\|")
}

pub(super) fn e3(x: f64) -> String {
    format!("{x:.3e}")
}

fn list(v: &[f64]) -> String {
    let parts: Vec<String> = v.iter().map(|&x| short(x)).collect();
    format!("({})", parts.join(", "))
}

/// Four significant digits, scientific outside [1e-3, 1e5).
fn short(x: f64) -> String {
    let a = x.abs();
    if a < 1e-300 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

pub(super) fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

fn max(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

/// The runs of every experiment of the paper's reproduction except those of `skip`.
fn runs_except(records: &[ExperimentRecord], skip: ExperimentKind) -> impl Iterator<Item = &RunRecord> {
    records
        .iter()
        .filter(move |e| e.experiment.spec.kind != skip && !e.experiment.spec.kind.is_analysis())
        .flat_map(|e| e.runs.iter())
}

/// Every distinct value of `f` over `runs`, in order of appearance.
fn distinct<'a>(runs: impl Iterator<Item = &'a RunRecord>, f: impl Fn(&Scenario) -> Option<String>) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for r in runs {
        if let Some(v) = f(r.scenario())
            && !out.contains(&v)
        {
            out.push(v);
        }
    }
    out
}

fn fractional(s: &Scenario) -> Option<String> {
    let ControllerSpec::FonftsmFtc(c) = &s.controller else {
        return None;
    };
    let history = match c.backend {
        fracal::Backend::Full { .. } => "the full history (exact direct sum)".to_owned(),
        fracal::Backend::Soe { tolerance, window, .. } => format!(
            "the sum-of-exponentials history (relative tolerance {tolerance:e} on the weights, {window} recent samples exact)"
        ),
        other => format!("{other:?}"),
    };
    Some(format!("{:?} with {history}", c.method))
}

fn soe_horizon(s: &Scenario) -> Option<String> {
    match s.controller.backend()? {
        fracal::Backend::Soe { horizon, .. } => Some(horizon.to_string()),
        _ => None,
    }
}

fn gains(s: &Scenario) -> Option<String> {
    let ControllerSpec::FonftsmFtc(c) = &s.controller else {
        return None;
    };
    let g = |x: &smc_ftc::Gain| match x {
        smc_ftc::Gain::Uniform(v) => format!("{v} I"),
        smc_ftc::Gain::PerJoint(v) => format!("diag{v:?}"),
    };
    Some(format!(
        "k1 = {}, k2 = {}, r = l/q = {}, φ = {}, K = {}, μ = {}, Γ = {:?}, β̂(0) = {:?}",
        g(&c.k1),
        g(&c.k2),
        c.r,
        c.phi,
        g(&c.k),
        c.mu,
        c.gamma,
        c.beta_init
    ))
}

fn model_of(s: &Scenario) -> Option<String> {
    let name = s.model.name.as_deref()?;
    let d = robodyn::catalog::MODELS.iter().find(|i| i.name == name).map_or("", |i| i.description);
    Some(format!("`{name}` ({d})"))
}

fn loop_of(s: &Scenario) -> Option<String> {
    use ftc_engine::integrator::IntegratorSpec;
    let integrator = match s.simulation.integrator {
        IntegratorSpec::Rk4 { substeps } => format!("RK4 with h = Ts/{substeps}"),
        IntegratorSpec::Dopri5(t) => {
            format!("Dormand–Prince 5(4), rtol {:e}, atol {:e}, h ≤ {} s", t.rtol, t.atol, short(t.h_max))
        }
        IntegratorSpec::RosenbrockW(t) => {
            format!("ROS34PW2, rtol {:e}, atol {:e}, h ≤ {} s", t.rtol, t.atol, short(t.h_max))
        }
        other => format!("{other:?}"),
    };
    let kind = match s.simulation.control_loop {
        ftc_scenario::spec::ControlLoop::Sampled => "sampled controller with zero-order hold",
        ftc_scenario::spec::ControlLoop::Continuous => "continuous controller (no sampling)",
    };
    Some(format!(
        "{kind}, {integrator}, divergence bounds |q_i| ≤ {} rad, |q̇_i| ≤ {} rad/s",
        short(s.simulation.bounds.q),
        short(s.simulation.bounds.qd)
    ))
}

fn period_of(s: &Scenario) -> Option<String> {
    Some(format!("{} ms", s.simulation.ts * 1e3))
}

fn trajectory_of(s: &Scenario) -> Option<String> {
    Some(match &s.trajectory {
        TrajectorySpec::Paper { time_scale } => format!(
            "the paper's q_d = [cos(ωt) − 1, cos(ωt + π/2), sin(ωt + π/2) − 1] with ω = {} rad/s ({time_scale:?})",
            time_scale.omega()
        ),
        other => format!("{other:?}"),
    })
}

fn uncertainty_of(s: &Scenario) -> Option<String> {
    Some(match &s.uncertainty {
        UncertaintySpec::None => "none".to_owned(),
        UncertaintySpec::Section61 { viscous, position_amplitude, position_frequency, load_amplitude } => format!(
            "F_i = b_i q̇_i + a_i sin(ω_i q_i), W_i = w_i sin(q̇_i) with b = {viscous:?}, a = {position_amplitude:?}, \
             ω = {position_frequency:?}, w = {load_amplitude:?}"
        ),
        UncertaintySpec::TimeSinusoids { joints } => {
            let terms: Vec<String> = joints
                .iter()
                .map(|t| {
                    t.iter()
                        .map(|s| format!("{} sin({} t + {:.3})", s.amplitude, s.omega, s.phase))
                        .collect::<Vec<_>>()
                        .join(" + ")
                })
                .collect();
            format!("W(t) = [{}]", terms.join("; "))
        }
        other => format!("{other:?}"),
    })
}

fn setup(out: &mut String, records: &[ExperimentRecord]) {
    let list = |v: Vec<String>| v.join("; ");
    let paper = || runs_except(records, ExperimentKind::Models);
    let _ = writeln!(
        out,
        "## Setup\n\n\
         Every setting below is read from the runs' scenarios (`settings` in `metrics.json`); the shipped \
         scenario files are in `scenarios/paper/`.\n\n\
         - **Plant and nominal model** (all experiments but `models`): {}. The controller's nominal model is the \
         same model; it does not know the friction and load.\n\
         - **Friction and load**: {}.\n\
         - **Controller gains** (FONFTSM-FTC, eqs. (14), (18)–(23) as NOTES.md reads them): {}. The estimates \
         are integrated by explicit Euler at the control period.\n\
         - **Fractional operators** (all experiments but `backends`): {}, fitted up to lag {} (the sampling \
         study fits each run's own length, see its experiment). The `backends` experiment shows the full and SOE \
         histories give the same metrics.\n\
         - **Loop**: the controller samples every Ts = {} and its torque is held (zero-order hold); the plant is \
         integrated with steps ending at fault onsets: {}. A run diverges when the state is \
         NaN/Inf or leaves the bounds, or the controller's numbers blow up; it then stops and keeps its metrics \
         so far.\n\
         - **Reference**: {}.\n\
         - **Metrics** (per joint, at the control samples): RMSE over the run and over t ≥ 2 s, \
         max |e| over t ≥ 2 s, IAE = Σ|e|Ts, ITAE = Σ t|e|Ts, peak |τ|, control total variation \
         Σ|τ_k − τ_{{k−1}}|, final estimates (β̂0, β̂1, β̂χ). Units: rad, s, N·m. A windowed metric \
         is '—' when the run did not reach the window.\n",
        list(distinct(paper(), model_of)),
        list(distinct(paper(), uncertainty_of)),
        list(distinct(paper(), gains)),
        list(distinct(runs_except(records, ExperimentKind::Backends), fractional)),
        list(distinct(runs_except(records, ExperimentKind::SamplingStudy), soe_horizon)),
        list(distinct(paper(), period_of)),
        list(distinct(paper(), loop_of)),
        list(distinct(paper(), trajectory_of)),
    );
    let mut warnings: Vec<&String> = Vec::new();
    for w in records.iter().flat_map(|e| e.runs.iter()).flat_map(|r| r.result.warnings.iter()) {
        if !warnings.contains(&w) {
            warnings.push(w);
        }
    }
    if !warnings.is_empty() {
        let _ = writeln!(out, "Model warnings (physically impossible parameters, computed regardless):\n");
        for w in warnings {
            let _ = writeln!(out, "- {w}");
        }
        out.push('\n');
    }
}

fn readings(out: &mut String) {
    out.push_str(
        "## Readings of the ambiguous equations\n\n\
         | ambiguity (NOTES.md) | reading used in every figure unless labelled | alternative (named option) | compared in |\n\
         |---|---|---|---|\n\
         | D^α of the surface (14) | Riemann–Liouville (paper, def. 1b), GL-discretised | Caputo D^α(e − e(0)) | `readings` |\n\
         | reaching law of (19) | paper: K (S + sig(S)^μ) ∘ \\|S\\| | standard: K (S + sig(S)^μ) | `readings` |\n\
         | (15)/(19) `\\|q̇\\|^(φ−1) ∘ q̇` | `\\|e\\|^(φ−1) ∘ ė` (the proof's term) | — | — |\n\
         | `sgn(S)^μ` in (19) | sig(S)^μ | — | — |\n\
         | β1, βχ without hats in (20) | the estimates β̂1, β̂χ | — | — |\n\
         | adaptive laws (21)–(23) | as printed (estimates only grow) | σ-modification, dead zone | — (options of the crate) |\n\
         | `cos(t/5π)` | πt/5 (10 s period) | t/(5π) | — (option of the crate) |\n\
         | `0.75 τ3 (75 % loss)` | Gτ3 = −0.75 τ3 (joint delivers 0.25 τ3) | literal +0.75 τ3 | — (option of the crate) |\n\
         | fault rate ς | abrupt (step) | incipient 1 − e^(−ς(t − T_f)) | — (option of the crate) |\n\n",
    );
}

fn divergence_table(out: &mut String, records: &[ExperimentRecord]) {
    let all: Vec<(&ExperimentRecord, &RunRecord)> = records
        .iter()
        .filter(|e| !e.experiment.spec.kind.is_analysis())
        .flat_map(|e| e.runs.iter().map(move |r| (e, r)))
        .collect();
    let diverged: Vec<_> = all.iter().filter(|(_, r)| r.metrics().diverged).collect();
    let _ = writeln!(
        out,
        "## Which runs diverged, when and why\n\n{} of {} runs of the reproduction diverged (the stability map, the linearisation and the continuous reruns have their own sections). For each: the time, what was detected, the \
         sliding variable at t = 0, the adaptive estimates after the first sample (one Euler step of \
         Γ‖S(0)‖²), the largest joint acceleration in the first 5 ms (from the sampled velocities), \
         the peak commanded torque, and the estimates at the end.\n",
        diverged.len(),
        all.len()
    );
    out.push_str("| experiment | run | diverged at (s) | detected | S(0) | β̂ after 1st sample | peak \\|q̈\\|, first 5 ms (rad/s²) | peak \\|τ\\| (N·m) | β̂ at the end |\n|---|---|---|---|---|---|---|---|---|\n");
    for (e, r) in &diverged {
        let m = r.metrics();
        let d = r.result.divergence.as_ref();
        let diag = &r.result.diagnostics;
        row(
            out,
            &[
                &e.experiment.id(),
                &cell(&r.label),
                &format!("{:.4}", m.diverged_at.unwrap_or(f64::NAN)),
                &cell(d.map_or("", |d| d.reason.as_str())),
                &diag.initial_surface.as_ref().map_or("—".into(), |s| list(s)),
                &diag.estimates_after_first_sample.as_ref().map_or("—".into(), |s| list(s)),
                &diag.peak_acceleration_early.map_or("—".into(), e3),
                &list(&m.peak_torque),
                &list(&m.final_estimates),
            ],
        );
    }
    out.push('\n');
}

fn opt(v: Option<&Vec<f64>>, j: usize) -> String {
    v.map_or("—".into(), |v| e3(v[j]))
}

fn metrics_table(out: &mut String, rec: &ExperimentRecord) {
    out.push_str("| run | joint | RMSE | RMSE t≥2 s | max\\|e\\| t≥2 s | IAE | ITAE | peak \\|τ\\| | TV(τ) | end |\n|---|---|---|---|---|---|---|---|---|---|\n");
    for r in &rec.runs {
        let m = r.metrics();
        for j in 0..m.rmse.len() {
            let end = if j == 0 {
                match m.diverged_at {
                    Some(t) => format!("diverged at {t:.4} s"),
                    None => format!("ran {} s", m.t_end),
                }
            } else {
                String::new()
            };
            row(
                out,
                &[
                    &if j == 0 { cell(&r.label) } else { String::new() },
                    &(j + 1),
                    &e3(m.rmse[j]),
                    &opt(m.rmse_after_2s.as_ref(), j),
                    &opt(m.max_abs_error_after_2s.as_ref(), j),
                    &e3(m.iae[j]),
                    &e3(m.itae[j]),
                    &e3(m.peak_torque[j]),
                    &e3(m.control_tv[j]),
                    &end,
                ],
            );
        }
    }
    let est: Vec<String> = rec
        .runs
        .iter()
        .filter(|r| !r.metrics().final_estimates.is_empty())
        .map(|r| format!("{}: {}", r.label, list(&r.metrics().final_estimates)))
        .collect();
    if !est.is_empty() {
        let _ = writeln!(out, "\nFinal estimates (β̂0, β̂1, β̂χ): {}.\n", est.join("; "));
    }
}

fn halving_section(out: &mut String, records: &[ExperimentRecord]) {
    let _ = writeln!(
        out,
        "## Step-halving check\n\nEvery run that did not diverge was run again with the control period and the \
         integration step both halved (Ts/2, h/2). Each entry is the largest change of that metric over the \
         joints, relative to its largest joint's value (or a floor of 1e-9 in its unit for angles and estimates, \
         1e-6 N·m for torques, so that a joint at rounding level beside a loaded one does not fail the check), \
         in percent; a run passes when every metric changed by less than {:.0} % and the refined run did not \
         diverge.\n",
        HALVING_TOLERANCE * 100.0
    );
    let names = [
        MetricId::Rmse,
        MetricId::RmseAfter2s,
        MetricId::MaxAbsErrorAfter2s,
        MetricId::Iae,
        MetricId::Itae,
        MetricId::PeakTorque,
        MetricId::ControlTv,
    ];
    let header: Vec<&str> = names.iter().map(|m| m.name()).collect();
    let _ = writeln!(out, "| experiment | run | {} | passed |", header.join(" | "));
    let _ = writeln!(out, "|---|---|{}---|", "---|".repeat(names.len()));
    for e in records {
        for r in &e.runs {
            let Some(h) = &r.halving else { continue };
            let _ = write!(out, "| {} | {} |", e.experiment.id(), cell(&r.label));
            for name in names {
                let c = h.changes.iter().find(|(n, _)| *n == name).map(|(_, c)| *c);
                let _ = match c {
                    Some(c) if c >= HALVING_TOLERANCE => write!(out, " **{:.3}** |", c * 100.0),
                    Some(c) => write!(out, " {:.3} |", c * 100.0),
                    None => write!(out, " — |"),
                };
            }
            let verdict = match (h.passed(), h.refined_diverged_at) {
                (true, _) => "yes".to_owned(),
                (false, Some(t)) => format!("**no** (refined run diverged at {t:.4} s)"),
                (false, None) => "**no**".to_owned(),
            };
            let _ = writeln!(out, " {verdict} |");
        }
    }
    out.push('\n');
    out.push_str(
        "Runs that fail were refined further (Ts/4, Ts/8, h = Ts/10 each time). For each failing metric, at \
         the joint where it changed most: its values, the observed order of convergence \
         log2(|m(Ts/2) − m(Ts/4)| / |m(Ts/4) − m(Ts/8)|) from the three finest, and the Richardson estimate of \
         its Ts → 0 limit, with how far the value at Ts is from it.\n\n\
         | experiment | run | metric | joint | Ts, Ts/2, Ts/4, Ts/8 | observed order | limit | value at Ts vs limit |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for e in records {
        for r in &e.runs {
            let Some(h) = &r.halving else { continue };
            for c in h.convergence() {
                let vs_limit = (c.values[0] - c.limit) / c.limit.abs().max(1e-300) * 100.0;
                row(
                    out,
                    &[
                        &e.experiment.id(),
                        &cell(&r.label),
                        &c.metric,
                        &(c.joint + 1),
                        &list(&c.values),
                        &format!("{:.2}", c.order),
                        &short(c.limit),
                        &format!("{vs_limit:+.2} %"),
                    ],
                );
            }
        }
    }
    out.push('\n');
}

/// The fractional order of a run's controller, if it has one.
pub(super) fn alpha(r: &RunRecord) -> Option<f64> {
    match &r.scenario().controller {
        ControllerSpec::FonftsmFtc(c) => Some(c.alpha),
        _ => None,
    }
}

/// Compares the α runs of the non-diverging setting metric by metric; returns, for the
/// claims table, per setting whether the paper's claim holds and the evidence.
fn alpha_finding(out: &mut String, records: &[ExperimentRecord]) -> Vec<(String, Option<bool>, String)> {
    let mut verdicts = Vec::new();
    out.push_str("## Is α = 0.1 the best order?\n\n");
    if let Some(p) = of_kind(records, ExperimentKind::AlphaSweep).next() {
        let times: Vec<String> = p
            .runs
            .iter()
            .map(|r| match r.metrics().diverged_at {
                Some(t) => format!("{} diverges at {:.4} s", r.label, t),
                None => format!("{} does not diverge", r.label),
            })
            .collect();
        let all_diverge = p.runs.iter().all(|r| r.metrics().diverged);
        verdicts.push((
            format!("paper setting (`{}`)", p.experiment.id()),
            all_diverge.then_some(false),
            times.join("; "),
        ));
        let _ = writeln!(out, "In the paper's setting (experiment `{}`): {}.\n", p.experiment.id(), times.join("; "));
    }
    for zero in of_kind(records, ExperimentKind::ZeroInitialError) {
        if let Some(v) = alpha_finding_on_reference(out, zero) {
            verdicts.push(v);
        }
    }
    verdicts
}

/// The α runs of one experiment started on the reference compared metric by metric: the
/// claims-table row, if any run stayed bounded.
fn alpha_finding_on_reference(out: &mut String, zero: &ExperimentRecord) -> Option<(String, Option<bool>, String)> {
    let _ = writeln!(out, "{} (experiment `{}`):\n", zero.experiment.spec.title, zero.experiment.id());
    let sweep: Vec<&RunRecord> =
        zero.runs.iter().filter(|r| r.scenario().faults.is_empty() && alpha(r).is_some()).collect();
    let stable: Vec<&RunRecord> = sweep.iter().copied().filter(|r| !r.metrics().diverged).collect();
    for r in sweep.iter().filter(|r| r.metrics().diverged) {
        let _ = writeln!(out, "- {} diverges at {:.4} s.", r.label, r.metrics().diverged_at.unwrap_or(f64::NAN));
    }
    if stable.is_empty() {
        return None;
    }
    out.push_str("\nAmong the runs started on the reference that do not diverge, the mean over the joints of each metric:\n\n| metric |");
    for r in &stable {
        let _ = write!(out, " {} |", r.label);
    }
    out.push_str(" lowest |\n|---|");
    out.push_str(&"---|".repeat(stable.len() + 1));
    out.push('\n');
    let names: Vec<MetricId> = stable[0].metrics().compared().into_iter().map(|(n, _)| n).collect();
    let mut wins = vec![0usize; stable.len()];
    for name in names {
        let values: Vec<f64> = stable.iter().map(|r| metric_mean(r.metrics(), name)).collect();
        let best = values.iter().enumerate().min_by(|a, b| a.1.total_cmp(b.1)).map_or(0, |(i, _)| i);
        // A lowest value another run equals (to 1e-9 relative) is a tie: no run wins it.
        let tied = values.iter().enumerate().any(|(i, v)| i != best && (v - values[best]).abs() <= 1e-9 * v.abs());
        if !tied {
            wins[best] += 1;
        }
        let _ = write!(out, "| {name} |");
        for v in &values {
            let _ = write!(out, " {} |", e3(*v));
        }
        let _ = writeln!(out, " {} |", if tied { "a tie" } else { stable[best].label.as_str() });
    }
    let verdict: Vec<String> = stable.iter().zip(&wins).map(|(r, w)| format!("{} lowest in {w}", r.label)).collect();
    let is_tenth = |r: &RunRecord| alpha(r).is_some_and(|a| (a - 0.1).abs() < 1e-12);
    let winner = stable.iter().zip(&wins).max_by_key(|(_, w)| **w);
    let holds = winner.is_some_and(|(r, _)| is_tenth(r) && wins.iter().filter(|&&w| w == max_wins(&wins)).count() == 1);
    let _ = writeln!(
        out,
        "\nCount of metrics: {}. The paper's claim that α = 0.1 is best {}.\n",
        verdict.join(", "),
        match winner {
            Some(_) if holds => "holds here in the count of metrics, in this non-paper setting only".to_owned(),
            Some((r, _)) => format!("does not hold as a clear win here: {} wins the most metrics (or ties)", r.label),
            None => "cannot be judged".to_owned(),
        }
    );
    let diverged: Vec<String> =
        sweep.iter().filter(|r| r.metrics().diverged).map(|r| format!("{} diverges", r.label)).collect();
    Some((
        format!("{} (`{}`)", zero.experiment.spec.title, zero.experiment.id()),
        Some(holds),
        format!(
            "lowest of the mean-over-joints metrics: {}{}",
            verdict.join(", "),
            if diverged.is_empty() { String::new() } else { format!("; {}", diverged.join(", ")) }
        ),
    ))
}

fn max_wins(w: &[usize]) -> usize {
    w.iter().copied().max().unwrap_or(0)
}

fn metric_mean(m: &Metrics, name: MetricId) -> f64 {
    m.get(name).map_or(f64::NAN, mean)
}

fn sampling_finding(out: &mut String, records: &[ExperimentRecord]) {
    let Some(rec) = of_kind(records, ExperimentKind::SamplingStudy).next() else {
        return;
    };
    let _ = writeln!(out, "## Where the method works: control period (experiment `{}`)\n", rec.experiment.id());
    header(
        out,
        "run | Ts (ms) | h (ms) | diverged at (s) | RMSE mean (rad) | peak \\|τ\\| (N·m) | max\\|e\\| t≥2 s (rad)",
    );
    for r in &rec.runs {
        let m = r.metrics();
        let sim = &r.scenario().simulation;
        let h = sim.integrator.fixed_step(sim.ts).unwrap_or(f64::NAN);
        row(
            out,
            &[
                &cell(&r.label),
                &(sim.ts * 1e3),
                &(h * 1e3),
                &m.diverged_at.map_or("—".into(), |t| format!("{t:.4}")),
                &e3(mean(&m.rmse)),
                &e3(max(&m.peak_torque)),
                &m.max_abs_error_after_2s.as_ref().map_or("—".into(), |v| e3(max(v))),
            ],
        );
    }
    out.push('\n');
    // Runs of one setting that differ only in the fit of their SOE history (weights equal
    // to the tolerance): how much a 1e-12-level change of the operators moves the results.
    for (i, a) in rec.runs.iter().enumerate() {
        let base = without_backend(a.scenario());
        for b in rec.runs[i + 1..].iter().filter(|b| without_backend(b.scenario()) == base) {
            let check = HalvingCheck::compare(a.metrics(), b.metrics());
            let (name, worst) = check.worst().map_or(("—", 0.0), |(m, w)| (m.name(), w));
            let _ = writeln!(
                out,
                "Sensitivity: `{}` and `{}` differ only in the fit of their SOE history (both exact to 1e-12 on \
                 the weights); their metrics differ by up to {} relative (in {name}), their divergence times are {} \
                 and {}. A run this sensitive is chaotic at this setting: its digits beyond that are not results.\n",
                a.label,
                b.label,
                e3(worst),
                a.metrics().diverged_at.map_or("none".into(), |t| format!("{t:.5} s")),
                b.metrics().diverged_at.map_or("none".into(), |t| format!("{t:.5} s")),
            );
        }
    }
}

/// The scenario with its fractional backend replaced by a marker, to pair runs that differ
/// only in the backend.
fn without_backend(s: &Scenario) -> Scenario {
    let mut s = s.clone();
    if let ControllerSpec::FonftsmFtc(c) = &mut s.controller {
        c.backend = fracal::Backend::ShortMemory { window: 1 };
    }
    s
}

/// Full history against SOE history: the largest relative difference of any metric, for
/// every pair of runs whose scenarios differ only in the backend.
fn backends_section(out: &mut String, records: &[ExperimentRecord]) {
    let Some(rec) = of_kind(records, ExperimentKind::Backends).next() else {
        return;
    };
    let _ =
        writeln!(out, "## Full history against sum-of-exponentials history (experiment `{}`)\n", rec.experiment.id());
    header(out, "full-history run | SOE run | largest relative difference of any metric | in metric");
    let backend = |r: &RunRecord| r.scenario().controller.backend();
    for full in rec.runs.iter().filter(|r| matches!(backend(r), Some(fracal::Backend::Full { .. }))) {
        let base = without_backend(full.scenario());
        for soe in rec.runs.iter().filter(|r| {
            matches!(backend(r), Some(fracal::Backend::Soe { .. })) && without_backend(r.scenario()) == base
        }) {
            let check = HalvingCheck::compare(full.metrics(), soe.metrics());
            let (name, worst) = check.worst().map_or(("—", 0.0), |(m, w)| (m.name(), w));
            row(out, &[&cell(&full.label), &cell(&soe.label), &e3(worst), &name]);
        }
    }
    out.push('\n');
}

/// The whole report.
pub fn report_markdown(records: &[ExperimentRecord], figures: &[(String, Vec<FigureFile>)]) -> String {
    let mut out = String::new();
    out.push_str(
        "# FONFTSM-FTC: reproduction of the paper's Section 6\n\n\
         Generated by `cargo xtask reproduce`. Every number and figure below was computed in this run by \
         the workspace's dynamics (`robodyn`), fractional operators (`fracal`), fault models (`faults`), \
         controller (`smc-ftc`) and harness (`bench-sims`); the raw numbers are in `metrics.json` (and one \
         result per line in `results.jsonl`).\n\n",
    );
    setup(&mut out, records);
    backends_section(&mut out, records);
    readings(&mut out);
    divergence_table(&mut out, records);
    let alpha = alpha_finding(&mut out, records);
    super::comparison::claims(&mut out, records, alpha);
    super::comparison::comparisons(&mut out, records);
    super::comparison::redesign(&mut out, records);
    sampling_finding(&mut out, records);
    super::stability::continuous_section(&mut out, records);
    super::stability::stability_section(&mut out, records);
    super::sliding::sliding_section(&mut out, records);
    super::stability::linearization_section(&mut out, records);
    super::stability::sensitivity_section(&mut out, records);
    out.push_str("## Experiments\n\n");
    for rec in records {
        heading(&mut out, "### ", &rec.experiment);
        super::setup::setup_table(&mut out, rec);
        if let Some((_, files)) = figures.iter().find(|(id, _)| id == rec.experiment.id()) {
            for f in files {
                let _ = writeln!(out, "![{}]({})\n\n*{}*\n", f.caption, f.file, f.caption);
            }
        }
        let diverged = rec.runs.iter().filter(|r| r.metrics().diverged).count();
        if diverged == rec.runs.len() && !rec.runs.is_empty() {
            let _ = writeln!(
                out,
                "Every run of this experiment diverges; where this is a paper figure's setting, the figure in the \
                 nearest setting that does not diverge is under `zero_initial_error`, labelled as such.\n"
            );
        } else if diverged > 0 {
            let _ = writeln!(
                out,
                "{diverged} of {} runs diverge; their curves end at the divergence time.\n",
                rec.runs.len()
            );
        }
        if matches!(rec.experiment.spec.kind, ExperimentKind::StabilityMap(_)) {
            let _ = writeln!(
                out,
                "The {} runs' metrics are in `metrics.json`; the map is summarised above.\n",
                rec.runs.len()
            );
        } else {
            metrics_table(&mut out, rec);
        }
        out.push('\n');
    }
    halving_section(&mut out, records);
    out
}
