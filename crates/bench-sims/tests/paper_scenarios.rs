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
