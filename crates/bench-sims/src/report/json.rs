//! `metrics.json`: every run's metrics, settings and diagnostics.

use serde_json::{Map, Value, json};

use crate::reproduce::{ExperimentRecord, RunRecord};

fn run_json(run: &RunRecord) -> Value {
    let m = &run.trace.metrics;
    let mut obj = match serde_json::to_value(m) {
        Ok(Value::Object(o)) => o,
        _ => Map::new(),
    };
    let mut settings = match serde_json::to_value(&run.scenario) {
        Ok(Value::Object(o)) => o,
        _ => Map::new(),
    };
    settings.insert("integrator".into(), json!("rk4-fixed-step, zero-order hold"));
    settings.insert(
        "fractional".into(),
        json!({"method": "grunwald-letnikov", "backend": "full"}),
    );
    obj.insert("settings".into(), Value::Object(settings));
    obj.insert("estimate_names".into(), json!(run.trace.estimate_names));
    obj.insert(
        "diagnostics".into(),
        json!({
            "initial_surface": run.trace.initial_surface(),
            "estimates_after_first_sample": run.trace.estimates_after_first_sample(),
            "divergence": run.trace.divergence.as_ref().map(|d| json!({
                "t": d.t, "reason": d.reason, "q": d.q, "qd": d.qd,
            })),
            "samples": run.trace.t.len(),
            "wall_time_s": run.elapsed.as_secs_f64(),
        }),
    );
    obj.insert(
        "step_halving".into(),
        match &run.halving {
            None => Value::Null,
            Some(h) => json!({
                "max_relative_change": h.changes.iter().map(|(n, c)| (n.to_string(), json!(c))).collect::<Map<_, _>>(),
                "refined_diverged_at": h.refined_diverged_at,
                "passed": h.passed(),
            }),
        },
    );
    Value::Object(obj)
}

/// The `metrics.json` document.
pub fn metrics_document(records: &[ExperimentRecord]) -> Value {
    let experiments: Map<String, Value> = records
        .iter()
        .map(|rec| {
            let runs: Map<String, Value> = rec.runs.iter().map(|r| (r.label.clone(), run_json(r))).collect();
            (
                rec.experiment.id.to_owned(),
                json!({
                    "title": rec.experiment.title,
                    "paper": rec.experiment.paper,
                    "runs": runs,
                }),
            )
        })
        .collect();
    json!({
        "generator": concat!("bench-sims ", env!("CARGO_PKG_VERSION"), " (cargo xtask reproduce)"),
        "units": "SI: s, rad, rad/s, N m",
        "experiments": experiments,
    })
}
