//! Regression checks: key numbers of a `metrics.json` held against committed reference values.
//!
//! For every run the reference keeps `diverged`, `diverged_at`, and — for runs that do not
//! diverge — `rmse`, `max_abs_error_after_2s`, `peak_torque` and `final_estimates`. A check
//! passes when booleans and nulls are equal and every number agrees to a relative tolerance
//! of at most [`MAX_TOLERANCE`]. A check cannot pass vacuously: an empty reference, or a
//! metrics document with an experiment the reference does not hold, fails.

use ftc_engine::metrics::MetricId;
use serde_json::{Map, Value, json};

/// The largest relative tolerance a reference may carry.
pub const MAX_TOLERANCE: f64 = 1e-3;

/// The metrics held for runs that do not diverge.
pub const HELD: [MetricId; 4] =
    [MetricId::Rmse, MetricId::MaxAbsErrorAfter2s, MetricId::PeakTorque, MetricId::FinalEstimates];

/// Builds the reference document from a `metrics.json` document.
pub fn reference_from(metrics: &Value, tolerance: f64) -> Value {
    let mut experiments = Map::new();
    if let Some(exps) = metrics["experiments"].as_object() {
        for (id, e) in exps {
            let mut runs = Map::new();
            for (label, r) in e["runs"].as_object().into_iter().flatten() {
                let mut kept = Map::new();
                kept.insert("diverged".into(), r["diverged"].clone());
                kept.insert("diverged_at".into(), r["diverged_at"].clone());
                if r["diverged"] == Value::Bool(false) {
                    for m in HELD {
                        kept.insert(m.name().into(), r[m.name()].clone());
                    }
                }
                runs.insert(label.clone(), Value::Object(kept));
            }
            experiments.insert(id.clone(), Value::Object(runs));
        }
    }
    json!({ "tolerance_rel": tolerance, "experiments": experiments })
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * a.abs().max(b.abs()) || (a - b).abs() <= 1e-300
}

fn compare(path: &str, want: &Value, got: &Value, tol: f64, out: &mut Vec<String>) {
    match (want, got) {
        (Value::Number(a), Value::Number(b)) => {
            let (a, b) = (a.as_f64().unwrap_or(f64::NAN), b.as_f64().unwrap_or(f64::NAN));
            if !close(a, b, tol) {
                out.push(format!("{path}: {b} (reference {a})"));
            }
        }
        (Value::Array(a), Value::Array(b)) if a.len() == b.len() => {
            for (i, (x, y)) in a.iter().zip(b).enumerate() {
                compare(&format!("{path}[{i}]"), x, y, tol, out);
            }
        }
        (a, b) if a == b => {}
        (a, b) => out.push(format!("{path}: {b} (reference {a})")),
    }
}

/// The differences between a `metrics.json` document and the reference (empty: passes).
/// Experiments or runs in the reference but missing from the metrics are differences, and so
/// are experiments of the metrics that the reference does not hold (new runs inside a held
/// experiment are not). An empty reference, or a tolerance that is missing, not finite, or
/// above [`MAX_TOLERANCE`], is a difference too.
pub fn check(metrics: &Value, reference: &Value) -> Vec<String> {
    let mut out = Vec::new();
    let tol = match reference["tolerance_rel"].as_f64() {
        Some(t) if t.is_finite() && (0.0..=MAX_TOLERANCE).contains(&t) => t,
        other => {
            out.push(format!("reference tolerance_rel = {other:?}: must be a number in [0, {MAX_TOLERANCE:e}]"));
            return out;
        }
    };
    let held = reference["experiments"].as_object();
    let run_count: usize = held.into_iter().flatten().map(|(_, runs)| runs.as_object().map_or(0, Map::len)).sum();
    if run_count == 0 {
        out.push("the reference holds no runs: nothing would be checked".to_owned());
        return out;
    }
    for id in metrics["experiments"].as_object().into_iter().flatten().map(|(id, _)| id) {
        if held.is_none_or(|h| !h.contains_key(id)) {
            out.push(format!("{id}: in the metrics but not in the reference (write the reference again)"));
        }
    }
    for (id, runs) in held.into_iter().flatten() {
        for (label, fields) in runs.as_object().into_iter().flatten() {
            let got = &metrics["experiments"][id]["runs"][label];
            if got.is_null() {
                out.push(format!("{id}/{label}: missing"));
                continue;
            }
            for (field, want) in fields.as_object().into_iter().flatten() {
                compare(&format!("{id}/{label}/{field}"), want, &got[field], tol, &mut out);
            }
        }
    }
    out
}
