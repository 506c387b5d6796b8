//! The comparisons of the report: per comparison experiment the tuning table and the
//! metrics side by side; the claims table; the digital redesign. Everything is read from the
//! runs' typed tags (controller, setting, gains), tunings and scenarios.

use crate::table::{header, heading, row};
use std::fmt::Write;

use super::markdown::{cell, e3, mean, of_kind};
use super::verdict::{Floor, Side, Verdict, judge};
use ftc_engine::metrics::{MetricId, Metrics, Reduction, Scalar};
use ftc_studies::experiment::{ExperimentKind, GainsOrigin};
use ftc_studies::reproduce::{ExperimentRecord, RunRecord};
use ftc_studies::tuned::TunedGains;

/// What is known of a law's source, next to every baseline (REFERENCES.md).
pub(crate) fn law_note(law: &str) -> &'static str {
    match law {
        "fonftsm_ftc" => "the paper's law (eqs. 14, 18–23, NOTES.md readings)",
        "afontsm" => "reconstruction of [15] (REFERENCES.md §2.5): [15]'s body could not be read",
        "nftsmc_ftc" => {
            "assembled from standard blocks (REFERENCES.md §1.4): [19]'s body could not be read, its gains are not published"
        }
        "nftsm" => "integer-order NFTSM, the blocks of REFERENCES.md §1.4 without a fault estimate",
        "smc_boundary_layer" => "classic SMC with a boundary layer (Slotine & Li)",
        "computed_torque" => "classic computed-torque PD",
        _ => "",
    }
}

fn gains(r: &RunRecord) -> &'static str {
    match r.gains {
        Some(GainsOrigin::Paper) => "paper",
        Some(GainsOrigin::Unpublished) => "ours (not published)",
        Some(GainsOrigin::Tuned) => "tuned",
        None => "as given",
    }
}

fn name(r: &RunRecord) -> &str {
    r.controller.as_deref().unwrap_or(&r.label)
}

fn setting(r: &RunRecord) -> &str {
    r.setting.as_deref().unwrap_or("—")
}

/// The tuned gains of a run, as `key = value` (the keys' last segment).
fn tuned_values(r: &RunRecord) -> String {
    let Some(t) = &r.tuning else {
        return "—".into();
    };
    if let Some((e, l)) = &r.gains_from {
        return format!("those of `{e}/{l}`");
    }
    // In the order of the tuned parameters; one entry for the keys a parameter sets together.
    let mut seen: Vec<String> = Vec::new();
    for p in &t.parameters {
        let Some((path, v)) = p.paths.first().and_then(|k| Some((k, t.set.get(k)?))) else {
            continue;
        };
        let key = path.trim_start_matches("controller.");
        let key = key.split('[').next().unwrap_or(key);
        let entry = format!("{key} = {v:.4}");
        if !seen.contains(&entry) {
            seen.push(entry);
        }
    }
    seen.join(", ")
}

fn max_of(v: &[f64]) -> f64 {
    v.iter().copied().fold(0.0, f64::max)
}

fn settling(r: &RunRecord) -> String {
    let s = &r.metrics().settling_time;
    if s.is_empty() || s.iter().any(Option::is_none) {
        "not settled".into()
    } else {
        format!("{:.3}", s.iter().flatten().copied().fold(0.0, f64::max))
    }
}

fn comparison_table(out: &mut String, rec: &ExperimentRecord) {
    let _ = writeln!(
        out,
        "| controller | setting | gains | tuned values | diverged at (s) | RMSE mean (rad) | max\\|e\\| t≥2 s | max\\|e\\| after fault | settling, 1 mrad (s) | peak \\|τ\\| (N·m) | TV(τ)/T (N·m/s) | chattering (N·m) |\n|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for r in &rec.runs {
        let m = r.metrics();
        let horizon = r.scenario().simulation.horizon;
        row(
            out,
            &[
                &cell(name(r)),
                &cell(setting(r)),
                &gains(r),
                &tuned_values(r),
                &m.diverged_at.map_or("—".into(), |t| format!("{t:.4}")),
                &e3(mean(&m.rmse)),
                &m.max_abs_error_after_2s.as_ref().map_or("—".into(), |v| e3(max_of(v))),
                &m.max_abs_error_after_fault.as_ref().map_or("—".into(), |v| e3(max_of(v))),
                &if m.diverged { "—".into() } else { settling(r) },
                &e3(max_of(&m.peak_torque)),
                &e3(max_of(&m.control_tv) / horizon),
                &m.chattering.as_ref().map_or("—".into(), |v| e3(max_of(v))),
            ],
        );
    }
    out.push('\n');
}

fn tuning_table(out: &mut String, rec: &ExperimentRecord) {
    let tuned: Vec<&TunedGains> =
        rec.runs.iter().filter(|r| r.gains_from.is_none()).filter_map(|r| r.tuning.as_ref()).collect();
    let Some(first) = tuned.first() else {
        return;
    };
    let _ = writeln!(
        out,
        "Tuning (`cargo xtask tune`, committed in `scenarios/paper/tuned/`): every controller by the same particle \
         swarm (argmin) in log-gain space, {} seeds × {} cost evaluations each ({} particles × {} iterations and \
         the initial swarm, whose first point is the gains as given), minimising the row's objective plus 1 rad per \
         100 % over the limits on peak torque and control total variation (diverged runs cost 100–200); the result \
         is the best point over the seeds, or the gains as given if no seed beat them. The tuned gains are the \
         rows' `tuned values` below; each row's convergence figure shows the best cost of every seed against \
         its evaluations.\n",
        first.seeds.len(),
        first.search.budget(),
        first.search.particles,
        first.search.iterations,
    );
    out.push_str(&crate::tuning::table(&tuned, "figures/tuning/"));
    let _ = writeln!(out, "\n{}\n", crate::tuning::BOUNDS_NOTE);
}

/// Per comparison experiment: the laws and their sources, the tuning table and the metrics.
pub(crate) fn comparisons(out: &mut String, records: &[ExperimentRecord]) {
    for rec in of_kind(records, ExperimentKind::Comparison) {
        heading(out, "## Comparison ", &rec.experiment);
        let mut laws: Vec<(String, &str)> = Vec::new();
        for r in &rec.runs {
            let law = r.scenario().controller.law();
            let entry = (name(r).to_owned(), law);
            if !laws.contains(&entry) {
                laws.push(entry);
            }
        }
        for (n, law) in laws {
            let _ = writeln!(out, "- **{n}** (`{law}`): {}.", law_note(law));
        }
        out.push('\n');
        tuning_table(out, rec);
        comparison_table(out, rec);
        high_orders(out, rec);
    }
}

/// The fractional order from which the law diverges even started on the reference (the
/// finding of the α sweeps): a tuned run at such an order says whether any gain of the box
/// keeps it bounded.
const HIGH_ORDER: f64 = 0.4;

/// For each tuned FONFTSM-FTC run at α ≥ [`HIGH_ORDER`]: bounded or not with the best gains
/// of the search, and how many seeds' best points are.
fn high_orders(out: &mut String, rec: &ExperimentRecord) {
    for r in rec.runs.iter().filter(|r| r.gains_from.is_none()) {
        let (Some(g), Some(a)) = (&r.tuning, super::markdown::alpha(r)) else { continue };
        if a < HIGH_ORDER {
            continue;
        }
        let m = r.metrics();
        let outcome = match m.diverged_at {
            Some(t) => format!("the best point of the search still diverges, at {t:.4} s"),
            None => format!(
                "the best point stays bounded over the {} s run (RMSE, mean over joints, {})",
                r.scenario().simulation.horizon,
                e3(mean(&m.rmse))
            ),
        };
        let bounded = r.seeds.iter().filter(|(_, m)| !m.diverged).count();
        let _ = writeln!(
            out,
            "Tuned at α = {a} ({}): {outcome}; {bounded} of the {} seeds' best points stay bounded ({} evaluations \
             in all).\n",
            cell(setting(r)),
            r.seeds.len(),
            g.evaluations
        );
    }
}

/// The runs of comparisons tuned for `controller` in each setting, paired with `other`'s.
fn tuned_pairs<'a>(
    records: &'a [ExperimentRecord],
    controller: &str,
    other: &str,
) -> Vec<(&'a ExperimentRecord, &'a RunRecord, &'a RunRecord)> {
    let mut pairs = Vec::new();
    for rec in of_kind(records, ExperimentKind::Comparison) {
        for a in rec
            .runs
            .iter()
            .filter(|r| r.controller.as_deref() == Some(controller) && r.gains == Some(GainsOrigin::Tuned))
        {
            let b = rec.runs.iter().find(|r| {
                r.controller.as_deref() == Some(other)
                    && r.gains == Some(GainsOrigin::Tuned)
                    && r.setting == a.setting
                    && r.scenario().faults == a.scenario().faults
            });
            if let Some(b) = b {
                pairs.push((rec, a, b));
            }
        }
    }
    pairs
}

/// A run as one side of a claim: its metrics and its step-halved metrics (the noise floor).
fn side(r: &RunRecord) -> Side<'_> {
    let halved = r.halving.as_ref().and_then(|h| match h.refined_diverged_at {
        Some(t) => Some(Err(t)),
        None => h.refinements.get(1).map(|(_, m)| Ok(m)),
    });
    Side { name: name(r), metrics: r.metrics(), halved, seeds: &r.seeds }
}

/// The claims of the paper, each reproduced, not reproduced or not judgeable, in which
/// setting, with the numbers.
pub(crate) fn claims(out: &mut String, records: &[ExperimentRecord], alpha: Vec<(String, Option<bool>, String)>) {
    out.push_str(
        "## The paper's claims\n\nEach claim in each setting where it can be checked; FONFTSM-FTC against the \
         comparator with both tuned by the same search for the same objective (Σ RMSE, unless the setting says it \
         was tuned for the error after the faults: the fault claim's own metric), each claim judged on the metric it \
         names. A diverged run is worse than any bounded one. A claim **cannot be judged** when the two \
         runs tie (neither settles), when both diverge, or when their gap is no larger than the noise floor: the \
         largest of the two runs' changes of that metric under step halving (Ts/2; infinite if a refined run \
         diverged) and of their spreads over the tuning's seeds (the metric of each seed's best point, highest − \
         lowest; infinite if a seed's best point diverged); the chattering measure, whose band grows as Ts \
         shrinks, is judged without the step-halving part. Chattering is the RMS of τ above 150 Hz after 2 s \
         (ftc_engine::chattering), shown with the \
         control total variation, which also counts the smooth torque that cancels a fast disturbance.\n\n\
         | claim | experiment | setting | evidence (FONFTSM-FTC vs comparator) | verdict |\n|---|---|---|---|---|\n",
    );
    for (setting, holds, evidence) in alpha {
        row(
            out,
            &[
                &"α = 0.1 is the best order (§6.2)",
                &"α sweeps, 1 kHz",
                &cell(&setting),
                &cell(&evidence),
                &Verdict::of(holds).label(),
            ],
        );
    }
    let worst_settling = |m: &Metrics| {
        let s = &m.settling_time;
        if s.iter().any(Option::is_none) {
            Some(f64::INFINITY)
        } else {
            Some(s.iter().flatten().copied().fold(0.0, f64::max))
        }
    };
    let of = |metric, reduction| move |m: &Metrics| Scalar::new(metric, reduction).of(m);
    let late_error = of(MetricId::MaxAbsErrorAfter2s, Reduction::Max);
    let fault_error = of(MetricId::MaxAbsErrorAfterFault, Reduction::Max);
    let fault_response = of(MetricId::FaultResponse, Reduction::Max);
    let tracking = of(MetricId::Rmse, Reduction::Mean);
    let chatter = of(MetricId::Chattering, Reduction::Max);
    let tv = of(MetricId::ControlTv, Reduction::MaxPerSecond);
    // One row: the claim, the experiment, the setting, the evidence, the verdict.
    let claim = |out: &mut String, text: &str, rec: &ExperimentRecord, setting: &str, evidence: String, v: Verdict| {
        row(out, &[&text, &format!("`{}`", rec.experiment.id()), &setting, &evidence, &v.label()]);
    };
    let chattering = |out: &mut String, rec, setting: &str, a: &RunRecord, b: &RunRecord| {
        let (v, e) = judge(&side(a), &side(b), Floor::SeedsOnly, chatter);
        let (_, e_tv) = judge(&side(a), &side(b), Floor::StepHalvingAndSeeds, tv);
        claim(
            out,
            "reduces chattering",
            rec,
            setting,
            format!("chattering, worst joint (N·m): {e}; TV(τ)/T, worst joint (N·m/s): {e_tv}"),
            v,
        );
    };
    for (rec, a, b) in tuned_pairs(records, "FONFTSM-FTC", "AFONTSM") {
        let (v1, e1) = judge(&side(a), &side(b), Floor::StepHalvingAndSeeds, worst_settling);
        let (v2, e2) = judge(&side(a), &side(b), Floor::StepHalvingAndSeeds, late_error);
        let evidence = format!("settling (1 mrad, s): {e1}; max\\|e\\| t≥2 s (rad): {e2}");
        claim(
            out,
            "converges faster and with smaller error than AFONTSM (§6.3; AFONTSM reconstructed as FONFTSM-FTC with \
             the standard reaching law and no β̂χ: a verdict on the reaching law)",
            rec,
            &cell(setting(a)),
            evidence,
            Verdict::all(&[v1, v2]),
        );
        chattering(out, rec, &cell(setting(a)), a, b);
    }
    for (rec, a, b) in tuned_pairs(records, "FONFTSM-FTC", "NFTSMC-FTC") {
        let incipient = a.scenario().faults.iter().any(|f| matches!(f.profile, faults::TimeProfile::Incipient { .. }));
        let setting = format!("{}{}", cell(setting(a)), if incipient { ", incipient fault" } else { "" });
        let (v, e) = judge(&side(a), &side(b), Floor::StepHalvingAndSeeds, tracking);
        claim(
            out,
            "smaller tracking error than NFTSMC-FTC (§6.4)",
            rec,
            &setting,
            format!("RMSE, mean over joints (rad): {e}"),
            v,
        );
        let (v, e) = judge(&side(a), &side(b), Floor::StepHalvingAndSeeds, fault_error);
        let evidence = format!("max\\|e\\| after the first fault (rad): {e}");
        claim(
            out,
            "compensates the faults better than NFTSMC-FTC (§6.4): the error after the faults",
            rec,
            &setting,
            evidence,
            v,
        );
        let (v, e) = judge(&side(a), &side(b), Floor::StepHalvingAndSeeds, fault_response);
        let evidence = format!(
            "fault response, worst fault (faulted joint's max\\|e\\| over {w} s after its onset / over {w} s before): {e}",
            w = ftc_engine::metrics::FAULT_WINDOW
        );
        claim(
            out,
            "compensates the faults better than NFTSMC-FTC (§6.4): each fault's effect on its joint",
            rec,
            &setting,
            evidence,
            v,
        );
        chattering(out, rec, &setting, a, b);
    }
    out.push('\n');
}

/// The largest control period at which each redesign experiment's runs stay bounded.
pub(crate) fn redesign(out: &mut String, records: &[ExperimentRecord]) {
    for rec in of_kind(records, ExperimentKind::DigitalRedesign) {
        let _ = writeln!(
            out,
            "## Digital redesign (experiment `{}`)\n\n{}.\n",
            rec.experiment.id(),
            rec.experiment.spec.title
        );
        header(out, "run | setting | Ts (ms) | diverged at (s) | max\\|e\\| after fault (rad) | peak \\|τ\\| (N·m)");
        for r in &rec.runs {
            let m = r.metrics();
            row(
                out,
                &[
                    &cell(&r.label),
                    &cell(setting(r)),
                    &(r.scenario().simulation.ts * 1e3),
                    &m.diverged_at.map_or("—".into(), |t| format!("{t:.4}")),
                    &m.max_abs_error_after_fault.as_ref().map_or("—".into(), |v| e3(max_of(v))),
                    &e3(max_of(&m.peak_torque)),
                ],
            );
        }
        let mut settings: Vec<Option<&str>> = Vec::new();
        for r in &rec.runs {
            if !settings.contains(&r.setting.as_deref()) {
                settings.push(r.setting.as_deref());
            }
        }
        for s in settings {
            let bounded = rec
                .runs
                .iter()
                .filter(|r| r.setting.as_deref() == s && !r.metrics().diverged)
                .map(|r| r.scenario().simulation.ts)
                .fold(None, |acc: Option<f64>, ts| Some(acc.map_or(ts, |a| a.max(ts))));
            let _ = writeln!(
                out,
                "\nLargest control period that stays bounded through the §6.4 faults ({}): {}.",
                s.unwrap_or("—"),
                bounded.map_or("none of those tried".into(), |ts| format!("{} ms", ts * 1e3))
            );
        }
        out.push('\n');
    }
}
