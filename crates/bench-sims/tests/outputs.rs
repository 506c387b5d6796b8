//! `metrics.json`, `report.md`, figures and traces have the promised shape.

use bench_sims::experiments::Experiment;
use bench_sims::reproduce::{run_all, write_outputs};
use bench_sims::scenario::{LossReading, Scenario, paper_faults, paper_q0};
use serde_json::Value;

fn small_experiments() -> Vec<Experiment> {
    let mut faulty = Scenario::paper(0.1, vec![0.0; 3], 2.5);
    faulty.faults = paper_faults(LossReading::Loss);
    vec![
        Experiment {
            id: "alpha_sweep",
            title: "short paper-setting runs",
            paper: "test",
            runs: vec![("alpha=0.1".into(), Scenario::paper(0.1, paper_q0(), 0.05))],
            step_halving: true,
        },
        Experiment {
            id: "zero_initial_error",
            title: "short runs from the reference",
            paper: "test",
            runs: vec![
                ("alpha=0.1".into(), Scenario::paper(0.1, vec![0.0; 3], 2.5)),
                ("alpha=0.1+faults".into(), faulty),
            ],
            step_halving: true,
        },
    ]
}

#[test]
fn reproduce_outputs_have_the_documented_shape() {
    let out = std::env::temp_dir().join(format!("bench-sims-outputs-{}", std::process::id()));
    let records = run_all(small_experiments(), 2, &|_| {}).unwrap();
    let summary = write_outputs(&records, &out).unwrap();
    assert_eq!(summary.runs, 3);
    assert_eq!(summary.diverged, 1);
    assert_eq!(summary.halving.0, 2, "the two runs that did not diverge were halved");

    let doc: Value = serde_json::from_str(&std::fs::read_to_string(out.join("metrics.json")).unwrap()).unwrap();
    let run = &doc["experiments"]["zero_initial_error"]["runs"]["alpha=0.1"];
    for key in [
        "rmse",
        "rmse_after_2s",
        "max_abs_error_after_2s",
        "iae",
        "itae",
        "peak_torque",
        "control_tv",
    ] {
        let v = run[key].as_array().unwrap_or_else(|| panic!("{key} is an array"));
        assert_eq!(v.len(), 3, "{key} per joint");
        assert!(v.iter().all(|x| x.as_f64().is_some_and(f64::is_finite)));
    }
    assert_eq!(run["final_estimates"].as_array().unwrap().len(), 3);
    assert_eq!(run["diverged"], Value::Bool(false));
    assert!(run["diverged_at"].is_null());
    let settings = &run["settings"];
    for key in ["controller", "alpha", "ts", "h", "q0", "faults", "horizon"] {
        assert!(!settings[key].is_null(), "settings.{key}");
    }
    assert_eq!(settings["controller"], "fonftsm-ftc");
    assert!(run["step_halving"]["max_relative_change"]["rmse"].as_f64().is_some());

    let faulty = &doc["experiments"]["zero_initial_error"]["runs"]["alpha=0.1+faults"]["settings"]["faults"];
    assert_eq!(faulty.as_array().unwrap().len(), 2);

    let diverged = &doc["experiments"]["alpha_sweep"]["runs"]["alpha=0.1"];
    assert_eq!(diverged["diverged"], Value::Bool(true));
    let t = diverged["diverged_at"].as_f64().unwrap();
    assert!(t > 0.0 && t < 0.05);
    assert!(
        diverged["rmse_after_2s"].is_null(),
        "a window the run did not reach is null"
    );
    assert!(diverged["step_halving"].is_null());

    let report = std::fs::read_to_string(out.join("report.md")).unwrap();
    assert!(report.contains("## Which runs diverged, when and why"));
    assert!(
        report.contains(&format!("{t:.4}")),
        "the report gives the divergence time"
    );
    assert!(report.contains("## Step-halving check"));
    assert!(report.contains("figures/fig1_alpha_sweep.svg"));
    for fig in [
        "fig1_alpha_sweep",
        "fig2_alpha_sweep",
        "fig7_zero_initial_error",
        "fig9_zero_initial_error",
    ] {
        let svg = std::fs::read_to_string(out.join("figures").join(format!("{fig}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("t (s)"), "{fig}");
    }
    let csv = std::fs::read_to_string(out.join("traces/zero_initial_error/alpha_0.1.csv")).unwrap();
    let header = csv.lines().next().unwrap();
    assert!(
        header.starts_with("t,q1,q2,q3,qd1") && header.ends_with("beta0,beta1,beta_chi"),
        "{header}"
    );
    assert_eq!(csv.lines().count(), 1 + 2501, "one row per ms");
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn regression_check_detects_changes() {
    use bench_sims::regression::{check, reference_from};
    let metrics = serde_json::json!({"experiments": {"e": {"runs": {
        "stable": {"diverged": false, "diverged_at": null, "rmse": [1e-3, 2e-3], "max_abs_error_after_2s": [3e-3, 4e-3],
                   "peak_torque": [10.0, 20.0], "final_estimates": [1.5]},
        "blown": {"diverged": true, "diverged_at": 0.0042, "rmse": [0.2, 0.3]}
    }}}});
    let reference = reference_from(&metrics, 1e-6);
    assert!(check(&metrics, &reference).is_empty());
    assert!(
        reference["experiments"]["e"]["blown"].get("rmse").is_none(),
        "diverged runs keep only the divergence"
    );
    let mut changed = metrics.clone();
    changed["experiments"]["e"]["runs"]["stable"]["rmse"][1] = serde_json::json!(2.001e-3);
    changed["experiments"]["e"]["runs"]["blown"]["diverged_at"] = serde_json::json!(0.0043);
    let diffs = check(&changed, &reference);
    assert_eq!(diffs.len(), 2, "{diffs:?}");
    assert!(diffs[0].contains("rmse[1]") || diffs[1].contains("rmse[1]"));
    let mut missing = metrics.clone();
    missing["experiments"]["e"]["runs"]
        .as_object_mut()
        .unwrap()
        .remove("blown");
    assert_eq!(check(&missing, &reference), vec!["e/blown: missing".to_owned()]);
}
