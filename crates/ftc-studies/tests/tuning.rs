//! Tuning: the cost on a hand-computed case, the budget, determinism for a seed, and that the
//! search improves on a poor gain.

use std::collections::BTreeMap;

use ftc_engine::metrics::Metrics;
use ftc_runner::Runner;
use ftc_scenario::Scenario;
use ftc_scenario::build::Recording;
use ftc_scenario::document::{Format, Source, parse};
use ftc_scenario::spec::{TrajectorySpec, UncertaintySpec};
use ftc_studies::tuning::{Limits, Parameter, Search, TuningSpec, cost, tune};
use smc_ftc::{ComputedTorqueConfig, ControllerSpec};

fn metrics(rmse: Vec<f64>, peak: Vec<f64>, tv: Vec<f64>, diverged_at: Option<f64>) -> Metrics {
    let empty = ftc_engine::metrics::MetricsAccumulator::<2>::new(1.0, None)
        .finish(&ftc_engine::observer::Outcome { samples: 0, t_end: 0.0, divergence: None })
        .0;
    Metrics { rmse, peak_torque: peak, control_tv: tv, diverged: diverged_at.is_some(), diverged_at, ..empty }
}

#[test]
fn cost_by_hand() {
    let limits = Limits { peak_torque: vec![10.0, 20.0], control_tv_rate: vec![5.0, 5.0] };
    // Within the limits: the summed RMSE.
    let m = metrics(vec![1e-3, 2e-3], vec![9.0, 19.0], vec![40.0, 10.0], None);
    assert!((cost(&m, 10.0, &limits) - 3e-3).abs() < 1e-15);
    // Peak 50 % over on joint 1, TV rate 8 vs 5 (60 % over) on joint 2.
    let m = metrics(vec![1e-3, 2e-3], vec![15.0, 19.0], vec![40.0, 80.0], None);
    assert!((cost(&m, 10.0, &limits) - (3e-3 + 0.5 + 0.6)).abs() < 1e-12);
    // A divergence at a quarter of the run costs more than any bounded run.
    let m = metrics(vec![1e-3, 2e-3], vec![1.0, 1.0], vec![1.0, 1.0], Some(2.5));
    assert!((cost(&m, 10.0, &limits) - 175.0).abs() < 1e-12);
}

fn two_link_ctc(omega: f64) -> Scenario {
    let mut s = Scenario::paper(0.1, vec![0.0, 1.5], 1.0);
    s.model.name = Some("twolink-feng2002".into());
    s.trajectory = TrajectorySpec::Feng2002;
    s.uncertainty = UncertaintySpec::None;
    s.controller = ControllerSpec::ComputedTorque(ComputedTorqueConfig::critically_damped(omega));
    s
}

fn spec(seed: u64) -> TuningSpec {
    let mut parameters = BTreeMap::new();
    parameters.insert(
        "computed_torque".to_owned(),
        vec![
            Parameter { paths: vec!["controller.kp".into()], min: 1.0, max: 1e5 },
            Parameter { paths: vec!["controller.kd".into()], min: 1.0, max: 1e3 },
        ],
    );
    TuningSpec {
        search: Search { particles: 4, iterations: 3, seed },
        limits: Limits { peak_torque: vec![500.0, 500.0], control_tv_rate: vec![2000.0, 2000.0] },
        parameters,
    }
}

/// The scenario as the document of a file.
fn source(s: &Scenario) -> Source {
    parse(&s.to_toml().unwrap(), Format::Toml, "two-link.toml", &[]).unwrap().source.as_ref().clone()
}

#[test]
fn tuning_respects_its_budget_and_is_deterministic() {
    let base = source(&two_link_ctc(2.0));
    let runner = Runner::new(2).unwrap();
    let a = tune(&runner, ("test", "ctc"), ("t", &spec(7)), &base).unwrap();
    assert_eq!(a.evaluations, spec(7).search.budget(), "particles × (iterations + 1)");
    assert!(a.cost < a.initial_cost, "the search improves on ω = 2: {} vs {}", a.cost, a.initial_cost);
    assert_eq!(a.set.len(), 2);
    // Same seed, same result, on a fresh executor (nothing remembered) and on one thread.
    let b = tune(&Runner::new(1).unwrap(), ("test", "ctc"), ("t", &spec(7)), &base).unwrap();
    assert_eq!(a, b, "same seed, same result");
    // The tuned gains set on the document reproduce the tuned cost, and the file round trips.
    let tuned = base.parse_with(&a.overrides()).unwrap().scenario;
    let out = tuned.run(Recording::default()).unwrap();
    assert_eq!(cost(&out.result.metrics, 1.0, &spec(7).limits).to_bits(), a.cost.to_bits());
    let dir = std::env::temp_dir().join(format!("ftc-tuned-{}", std::process::id()));
    let path = ftc_studies::tuned::TunedGains::path(&dir, "test", "ctc");
    a.write(&path).unwrap();
    assert_eq!(ftc_studies::tuned::TunedGains::read(&path).unwrap(), a);
    let _ = std::fs::remove_dir_all(&dir);
    // The gains belong to this scenario and tuning only.
    assert!(a.stale(&spec(7), tuned.run_id()).is_some(), "another scenario");
    assert!(a.stale(&spec(8), two_link_ctc(2.0).run_id()).is_some(), "another search");
    assert!(a.stale(&spec(7), two_link_ctc(2.0).run_id()).is_none());
    // A law without parameters in the spec is an error, not an empty search.
    let mut fonftsm = two_link_ctc(2.0);
    fonftsm.controller = ControllerSpec::FonftsmFtc(smc_ftc::fonftsm::FonftsmConfig::paper_section_6_3(0.1));
    assert!(tune(&runner, ("test", "f"), ("t", &spec(7)), &source(&fonftsm)).is_err());
}
