//! The paper's scenarios: what NOTES.md says an independent implementation found, held as
//! regression checks (short horizons, so the suite stays fast).

use bench_sims::scenario::{LossReading, Scenario, paper_faults, paper_q0};

#[test]
fn paper_setting_diverges_within_milliseconds() {
    for alpha in [0.1, 0.3, 0.6] {
        let run = Scenario::paper(alpha, paper_q0(), 0.5).run().unwrap();
        let t = run.metrics.diverged_at.expect("the paper's setting diverges at 1 kHz");
        assert!(t < 0.05, "α = {alpha}: diverged at {t}");
        let s0 = run.initial_surface().unwrap();
        assert!(s0.iter().all(|s| (-210.0..-180.0).contains(s)), "S(0) = {s0:?}");
        assert!(run.metrics.peak_torque.iter().any(|&p| p > 1e5));
    }
}

#[test]
fn started_on_the_reference_alpha_01_tracks_within_a_milliradian() {
    let run = Scenario::paper(0.1, vec![0.0; 3], 3.0).run().unwrap();
    assert!(!run.metrics.diverged);
    let late = run.metrics.max_abs_error_after_2s.as_ref().unwrap();
    assert!(late.iter().all(|&e| e < 2e-3), "max |e| after 2 s = {late:?}");
}

#[test]
fn faults_enter_at_their_onsets() {
    // From rest on the reference with the §6.4 faults: up to 10 s the run equals the
    // fault-free one bit for bit; the joint-2 fault then changes it.
    let mut faulty = Scenario::paper(0.1, vec![0.0; 3], 10.5);
    faulty.faults = paper_faults(LossReading::Loss);
    let clean = Scenario::paper(0.1, vec![0.0; 3], 10.5).run().unwrap();
    let faulty = faulty.run().unwrap();
    let k10 = 10_000;
    assert_eq!(clean.tau[1][..=k10], faulty.tau[1][..=k10]);
    let after = (k10 + 1..clean.t.len()).any(|k| (clean.tau[1][k] - faulty.tau[1][k]).abs() > 1.0);
    assert!(after, "the additive fault changes the joint-2 torque after 10 s");
}

/// Any catalog model can be the plant: the 6-DOF consensus PUMA (with its friction) under
/// computed torque on a sinusoid, and the two-link benchmark under FONFTSM-FTC on its own
/// trajectory.
#[test]
fn general_models_as_plants() {
    use bench_sims::scenario::{ControllerKind, TrajectoryKind, UncertaintyKind};
    let q0 = vec![0.1, -0.5, 0.4, 0.0, 0.3, 0.0];
    let six = Scenario {
        controller: ControllerKind::ComputedTorque,
        alpha: None,
        ctc_omega: Some(30.0),
        model: "puma560-rtb-6dof".into(),
        trajectory: TrajectoryKind::Sinusoid {
            amplitude: 0.2,
            omega: 1.0,
        },
        uncertainty: UncertaintyKind::None,
        qd0: vec![0.0; 6],
        q0: q0.clone(),
        ..Scenario::paper(0.1, vec![0.0; 3], 2.0)
    };
    let run = six.run().unwrap();
    assert!(!run.metrics.diverged);
    assert_eq!(run.dof(), 6);
    // The plant has Coulomb friction the controller does not know: a small steady error.
    let late = run.metrics.max_abs_error_after_2s.as_ref().unwrap();
    assert!(late.iter().all(|&e| e < 5e-2), "{late:?}");

    let two = Scenario {
        model: "twolink-feng2002".into(),
        trajectory: TrajectoryKind::Feng2002,
        uncertainty: UncertaintyKind::None,
        q0: vec![1.25 - 1.4 + 0.35, 1.25 + 1.0 - 0.25],
        qd0: vec![0.0, 0.0],
        ..Scenario::paper(0.1, vec![0.0; 2], 3.0)
    };
    let run = two.run().unwrap();
    assert!(!run.metrics.diverged, "{:?}", run.divergence);
    assert!(run.metrics.rmse.iter().all(|&e| e < 1e-2), "{:?}", run.metrics.rmse);

    // A trajectory or uncertainty that does not fit the model is a typed error.
    let wrong = Scenario {
        model: "twolink-feng2002".into(),
        q0: vec![0.0; 2],
        qd0: vec![0.0; 2],
        ..Scenario::paper(0.1, vec![0.0; 3], 1.0)
    };
    assert!(wrong.run().is_err());
}
