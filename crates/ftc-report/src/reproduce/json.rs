//! `metrics.json`: every run's metrics, settings (its whole scenario) and diagnostics, keyed
//! by experiment and run label.

use serde_json::{Map, Value, json};

use ftc_studies::reproduce::{ExperimentRecord, RunRecord};

fn run_json(run: &RunRecord) -> Value {
    let r = &run.result;
    let mut obj = match serde_json::to_value(&r.metrics) {
        Ok(Value::Object(o)) => o,
        _ => Map::new(),
    };
    obj.insert("id".into(), json!(r.id.to_string()));
    obj.insert("settings".into(), serde_json::to_value(&r.scenario).unwrap_or(Value::Null));
    obj.insert("controller".into(), json!(r.controller));
    if !run.coordinates.is_empty() {
        obj.insert(
            "coordinates".into(),
            run.coordinates.iter().map(|(a, v)| (a.clone(), json!(v))).collect::<Map<_, _>>().into(),
        );
    }
    if let Some(lin) = &run.linearization {
        obj.insert(
            "linearization".into(),
            match lin {
                Ok(l) => serde_json::to_value(l).unwrap_or(Value::Null),
                Err(e) => json!({ "failed": e }),
            },
        );
    }
    obj.insert("estimate_names".into(), json!(r.estimate_names));
    obj.insert(
        "diagnostics".into(),
        json!({
            "initial_surface": r.diagnostics.initial_surface,
            "estimates_after_first_sample": r.diagnostics.estimates_after_first_sample,
            "peak_acceleration_early": r.diagnostics.peak_acceleration_early,
            "divergence": r.divergence,
            "samples": r.diagnostics.samples,
            "wall_time_s": r.provenance.wall_time_s,
            "warnings": r.warnings,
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
                rec.experiment.id().to_owned(),
                json!({
                    "title": rec.experiment.spec.title,
                    "paper": rec.experiment.spec.paper,
                    "kind": rec.experiment.spec.kind,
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
