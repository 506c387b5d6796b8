//! The harness against closed forms: integrator, breakpoints, divergence, metrics.

use approx::assert_relative_eq;
use bench_sims::metrics::Metrics;
use bench_sims::plant::{ManipulatorPlant, NoUncertainty, Plant, State};
use bench_sims::sim::{RunOutcome, Sample, SimSettings, simulate};
use faults::FaultSet;
use robodyn::models::Puma560AkbExplicit;
use robodyn::{RobodynError, Vector};
use smc_ftc::reference::{PaperTrajectory3, ReferenceSample, SetPoint, Trajectory};
use smc_ftc::{ComputedTorque, Controller};

/// A unit mass, `q̈ = τ + b·1(t ≥ onset)`: a bias step that can fall inside an RK4 step.
struct Mass {
    onset: f64,
    bias: f64,
}

impl Plant<1> for Mass {
    fn derivative(&self, t: f64, x: &State<1>, tau: &Vector<1>) -> Result<State<1>, RobodynError> {
        Ok(State {
            q: x.qd,
            qd: self.applied_torque(t, x, tau),
        })
    }
    fn applied_torque(&self, t: f64, _x: &State<1>, tau: &Vector<1>) -> Vector<1> {
        tau + Vector::<1>::repeat(if t >= self.onset { self.bias } else { 0.0 })
    }
    fn breakpoints(&self) -> Vec<f64> {
        vec![self.onset]
    }
}

/// Commands a constant torque.
struct Constant {
    tau: f64,
    ts: f64,
}

impl Controller<1> for Constant {
    fn name(&self) -> &str {
        "constant"
    }
    fn sample_period(&self) -> f64 {
        self.ts
    }
    fn control(
        &mut self,
        _t: f64,
        _q: &Vector<1>,
        _qd: &Vector<1>,
        _r: &ReferenceSample<1>,
    ) -> smc_ftc::Result<Vector<1>> {
        Ok(Vector::<1>::repeat(self.tau))
    }
    fn reset(&mut self) {}
}

#[test]
fn breakpoints_inside_a_step_are_integrated_exactly() {
    // q(t) = ½ τ t² + ½ b (t − T_f)² for t ≥ T_f: piecewise quadratic, which RK4 integrates
    // exactly when a step ends at T_f: inside a step, on a step end, on a control sample.
    for onset in [0.123_45, 0.207, 0.31] {
        let plant = Mass { onset, bias: 2.0 };
        let mut ctrl = Constant { tau: 1.0, ts: 1e-2 };
        let settings = SimSettings {
            ts: 1e-2,
            h: 1e-3,
            ..SimSettings::new(0.5)
        };
        let x0 = State {
            q: Vector::<1>::zeros(),
            qd: Vector::<1>::zeros(),
        };
        let run = simulate(&plant, &mut ctrl, &SetPoint(Vector::<1>::zeros()), x0, settings).unwrap();
        let last = run.samples.last().unwrap();
        let t = last.t;
        assert_relative_eq!(t, 0.5, epsilon = 1e-12);
        let exact = 0.5 * t * t + (t - onset).powi(2);
        assert_relative_eq!(last.state.q[0], exact, max_relative = 1e-12);
        assert_relative_eq!(last.state.qd[0], t + 2.0 * (t - onset), max_relative = 1e-12);
    }
}

#[test]
fn divergence_stops_the_run_and_names_time_and_state() {
    let plant = Mass { onset: 0.0, bias: 0.0 };
    let mut ctrl = Constant { tau: 1e6, ts: 1e-3 };
    let settings = SimSettings::new(1.0);
    let x0 = State {
        q: Vector::<1>::zeros(),
        qd: Vector::<1>::zeros(),
    };
    let run = simulate(&plant, &mut ctrl, &SetPoint(Vector::<1>::zeros()), x0, settings).unwrap();
    let d = run.divergence.clone().expect("diverges");
    // |q̇| = 1e6 t passes 1000 rad/s at t = 1 ms, detected at the end of the first RK4 step beyond it.
    assert!(d.t > 1e-3 - 1e-12 && d.t < 1.2e-3, "t = {}", d.t);
    assert!(d.reason.contains("q̇1"), "{}", d.reason);
    assert!(d.qd[0] > 1e3);
    let text = d.to_string();
    assert!(
        text.contains("diverged at t = 0.0011") && text.contains("q̇ ="),
        "{text}"
    );
    let m = Metrics::of(&run);
    assert!(m.diverged && m.rmse_after_2s.is_none() && m.max_abs_error_after_2s.is_none());
    assert_eq!(run.into_result().unwrap_err(), d);
}

/// Computed torque on the exact model: the error obeys ë + 2ω ė + ω² e = 0, so from
/// e(0) = e0, ė(0) = 0 it is e0 (1 + ωt) e^{−ωt}. Sampling at 0.1 ms puts the sampled loop
/// within a fraction of a percent of the continuous one.
#[test]
fn computed_torque_follows_the_critically_damped_error_law() {
    let arm = Puma560AkbExplicit::new();
    let plant = ManipulatorPlant::new(arm, NoUncertainty, FaultSet::none(3)).unwrap();
    let omega = 10.0;
    let ts = 1e-4;
    let mut ctrl = ComputedTorque::critically_damped(arm, omega, ts).unwrap();
    let target = Vector::<3>::new(0.3, -0.5, 0.8);
    let e0 = Vector::<3>::new(-0.1, 0.05, 0.2);
    let x0 = State {
        q: target + e0,
        qd: Vector::zeros(),
    };
    let settings = SimSettings {
        ts,
        h: ts / 4.0,
        ..SimSettings::new(0.6)
    };
    let run = simulate(&plant, &mut ctrl, &SetPoint(target), x0, settings).unwrap();
    assert!(run.divergence.is_none());
    for s in run.samples.iter().step_by(500) {
        let decay = (1.0 + omega * s.t) * (-omega * s.t).exp();
        let err = s.error();
        for j in 0..3 {
            assert!(
                (err[j] - e0[j] * decay).abs() < 2e-3 * e0[j].abs(),
                "t {} joint {j}: {} vs {}",
                s.t,
                err[j],
                e0[j] * decay
            );
        }
    }
}

#[test]
fn metrics_of_a_known_trace() {
    // e = (0.1, −0.2, …) alternating, τ = 0, 1, 0, 1 …, Ts = 1 s, four samples.
    let samples = (0..4)
        .map(|k| Sample::<1> {
            t: k as f64,
            state: State {
                q: Vector::<1>::repeat(if k % 2 == 0 { 0.1 } else { -0.2 }),
                qd: Vector::zeros(),
            },
            q_ref: Vector::zeros(),
            tau: Vector::<1>::repeat((k % 2) as f64),
            surface: None,
            estimates: vec![k as f64],
        })
        .collect();
    let run = RunOutcome {
        samples,
        divergence: None,
        settings: SimSettings {
            ts: 1.0,
            h: 0.5,
            ..SimSettings::new(3.0)
        },
    };
    let m = Metrics::of(&run);
    assert_relative_eq!(
        m.rmse[0],
        ((0.01 + 0.04 + 0.01 + 0.04) / 4.0f64).sqrt(),
        epsilon = 1e-15
    );
    assert_relative_eq!(m.iae[0], 0.6, epsilon = 1e-15);
    assert_relative_eq!(
        m.itae[0],
        0.0 * 0.1 + 1.0 * 0.2 + 2.0 * 0.1 + 3.0 * 0.2,
        epsilon = 1e-15
    );
    assert_relative_eq!(m.control_tv[0], 3.0, epsilon = 1e-15);
    assert_relative_eq!(m.peak_torque[0], 1.0, epsilon = 1e-15);
    // Window t ≥ 2 s: samples 2 and 3.
    assert_relative_eq!(
        m.rmse_after_2s.as_ref().unwrap()[0],
        (0.05f64 / 2.0).sqrt(),
        epsilon = 1e-15
    );
    assert_relative_eq!(m.max_abs_error_after_2s.as_ref().unwrap()[0], 0.2, epsilon = 1e-15);
    assert_eq!(m.final_estimates, vec![3.0]);
    assert!(!m.diverged && m.diverged_at.is_none());
}

#[test]
fn invalid_settings_are_rejected() {
    let plant = Mass { onset: 0.0, bias: 0.0 };
    let x0 = State {
        q: Vector::<1>::zeros(),
        qd: Vector::zeros(),
    };
    let r = SetPoint(Vector::<1>::zeros());
    let bad = |settings, ts| simulate(&plant, &mut Constant { tau: 0.0, ts }, &r, x0, settings).is_err();
    assert!(
        bad(
            SimSettings {
                h: 3e-4,
                ..SimSettings::new(1.0)
            },
            1e-3
        ),
        "Ts/h not an integer"
    );
    assert!(bad(
        SimSettings {
            horizon: -1.0,
            ..SimSettings::new(1.0)
        },
        1e-3
    ));
    assert!(bad(SimSettings::new(1.0), 2e-3), "controller period differs");
}

/// The paper's trajectory has the derivatives it claims (central differences).
#[test]
fn paper_trajectory_derivatives() {
    let traj = PaperTrajectory3::default();
    let d = 1e-5;
    for t in [0.0, 1.3, 7.7, 12.0] {
        let (a, b, c) = (traj.sample(t - d), traj.sample(t), traj.sample(t + d));
        assert!(((c.q - a.q) / (2.0 * d) - b.qd).norm() < 1e-9);
        assert!(((c.qd - a.qd) / (2.0 * d) - b.qdd).norm() < 1e-9);
    }
    assert!(traj.sample(0.0).q.norm() < 1e-15);
}
