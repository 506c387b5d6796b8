//! The continuous closed loop: against the sampled loop in the limit Ts → 0, energy balance
//! of the plant under the error-controlled integrators, and the loop's bookkeeping.

use bench_sims::continuous::ClosedLoop;
use bench_sims::integrator::IntegratorSpec;
use bench_sims::ode::{Adaptive, Method, OdeSystem, Tolerances};
use bench_sims::plant::{ManipulatorPlant, NoUncertainty, Plant, State};
use bench_sims::scenario::{ControlLoop, Recording, Scenario};
use faults::FaultSet;
use robodyn::{Manipulator, Vector};
use smc_ftc::reference::{ReferenceSample, Trajectory};
use smc_ftc::{ContinuousController, ContinuousOutput};

fn continuous(mut s: Scenario, rtol: f64) -> Scenario {
    s.simulation.control_loop = ControlLoop::Continuous;
    s.simulation.integrator = IntegratorSpec::RosenbrockW(Tolerances {
        rtol,
        atol: rtol,
        h_max: 1e-3,
        h_min: 1e-14,
    });
    s
}

fn rmse(s: &Scenario) -> Vec<f64> {
    let run = s.run(Recording::default()).unwrap();
    assert!(!run.result.metrics.diverged, "{:?}", run.result.divergence);
    run.result.metrics.rmse.clone()
}

/// The sampled loop tends to the continuous one as Ts → 0 (a case where both are bounded:
/// α = 0.3, started on the reference, 1 s): the RMSE gap shrinks with Ts, and at 10 µs it
/// is below 0.1 % of the RMSE.
#[test]
fn sampled_loop_tends_to_the_continuous_loop() {
    let base = Scenario::paper(0.3, vec![0.0; 3], 1.0);
    let limit = rmse(&continuous(base.clone(), 1e-9));
    let mut gaps = Vec::new();
    for ts in [1e-3, 1e-4, 1e-5] {
        let mut s = base.clone();
        s.simulation.ts = ts;
        let r = rmse(&s);
        let gap = r.iter().zip(&limit).map(|(a, b)| (a - b).abs() / b).fold(0.0, f64::max);
        gaps.push(gap);
    }
    assert!(gaps[0] > gaps[1] && gaps[1] > gaps[2], "gaps {gaps:?}");
    assert!(gaps[2] < 1e-3, "gaps {gaps:?}");
}

/// Tightening the integrator's tolerances tenfold changes the continuous run's metrics by
/// far less than the metrics themselves.
#[test]
fn continuous_run_is_converged_in_the_tolerance() {
    let base = Scenario::paper(0.1, vec![0.0; 3], 1.0);
    let a = rmse(&continuous(base.clone(), 1e-7));
    let b = rmse(&continuous(base, 1e-8));
    for (x, y) in a.iter().zip(&b) {
        assert!((x - y).abs() < 1e-3 * y, "{a:?} vs {b:?}");
    }
}

/// The plant alone, driven by a known torque, with the work done `W = ∫ q̇ᵀτ dt` as one
/// more state: `E(t) − E(0) = W(t)` (no friction, no load, no fault).
struct Driven<P> {
    plant: P,
}

fn torque(t: f64) -> Vector<2> {
    Vector::<2>::new(5.0 * (3.0 * t).sin(), -2.0 + 4.0 * (1.7 * t).cos())
}

impl<P: Plant<2>> OdeSystem for Driven<P> {
    fn dim(&self) -> usize {
        5
    }
    fn rhs(&self, t: f64, x: &[f64], dx: &mut [f64]) -> Result<(), String> {
        let s = State {
            q: Vector::<2>::new(x[0], x[1]),
            qd: Vector::<2>::new(x[2], x[3]),
        };
        let tau = torque(t);
        let d = self.plant.derivative(t, &s, &tau).map_err(|e| e.to_string())?;
        dx[..2].copy_from_slice(d.q.as_slice());
        dx[2..4].copy_from_slice(d.qd.as_slice());
        dx[4] = s.qd.dot(&tau);
        Ok(())
    }
}

#[test]
fn plant_energy_balance_under_both_integrators() {
    let chain = robodyn::models::twolink::feng2002().unwrap();
    let energy = |x: &[f64]| {
        let q = Vector::<2>::new(x[0], x[1]);
        let qd = Vector::<2>::new(x[2], x[3]);
        0.5 * qd.dot(&(chain.mass_matrix(&q) * qd)) + chain.potential_energy(&q)
    };
    let plant = ManipulatorPlant::new(chain.clone(), NoUncertainty, FaultSet::new(2, vec![]).unwrap()).unwrap();
    let sys = Driven { plant };
    for method in [Method::Dopri5, Method::RosenbrockW] {
        let tol = Tolerances {
            rtol: 1e-10,
            atol: 1e-12,
            h_max: 0.01,
            h_min: 1e-14,
        };
        let mut ode = Adaptive::new(method, tol, 5).unwrap();
        let mut x = vec![0.3, -0.2, 0.0, 0.5, 0.0];
        let e0 = energy(&x);
        ode.integrate(&sys, (0.0, 3.0), &mut x, &mut |_, _| Ok(())).unwrap();
        let balance = energy(&x) - e0 - x[4];
        assert!(
            balance.abs() < 1e-7 * (1.0 + x[4].abs()),
            "{method:?}: E − E0 − W = {balance:e}"
        );
    }
}

/// A continuous controller's state and the loop's state layout: `[q, q̇, controller]`,
/// with the controller's decay rates after the plant's zeros.
#[test]
fn closed_loop_layout() {
    struct Spring;
    impl ContinuousController<1> for Spring {
        fn name(&self) -> &str {
            "spring"
        }
        fn state_len(&self) -> usize {
            1
        }
        fn initial_state(
            &self,
            _: &Vector<1>,
            _: &Vector<1>,
            _: &ReferenceSample<1>,
            x: &mut [f64],
        ) -> smc_ftc::Result<()> {
            x[0] = 0.0;
            Ok(())
        }
        fn evaluate(
            &self,
            _t: f64,
            (q, _qd): (&Vector<1>, &Vector<1>),
            _r: &ReferenceSample<1>,
            x: &[f64],
            dx: &mut [f64],
        ) -> smc_ftc::Result<ContinuousOutput<1>> {
            // τ = −q − z, ż = q − 7 z (a first-order filter with decay 7/s).
            dx[0] = q[0] - 7.0 * x[0];
            Ok(ContinuousOutput {
                tau: Vector::<1>::new(-q[0] - x[0]),
                surface: None,
            })
        }
        fn decay_rates(&self, out: &mut [f64]) -> smc_ftc::Result<()> {
            out[0] = 7.0;
            Ok(())
        }
    }
    struct Unit;
    impl Plant<1> for Unit {
        fn derivative(&self, _t: f64, x: &State<1>, tau: &Vector<1>) -> Result<State<1>, bench_sims::PlantError> {
            Ok(State { q: x.qd, qd: *tau })
        }
        fn applied_torque(&self, _: f64, _: &State<1>, tau: &Vector<1>) -> Result<Vector<1>, bench_sims::PlantError> {
            Ok(*tau)
        }
        fn next_breakpoint(&self, _: f64) -> Option<f64> {
            None
        }
    }
    struct Zero;
    impl Trajectory<1> for Zero {
        fn sample(&self, _: f64) -> ReferenceSample<1> {
            ReferenceSample {
                q: Vector::<1>::zeros(),
                qd: Vector::<1>::zeros(),
                qdd: Vector::<1>::zeros(),
            }
        }
    }
    let lp = ClosedLoop::<_, _, _, 1> {
        plant: &Unit,
        controller: &Spring,
        trajectory: &Zero,
    };
    assert_eq!(lp.dim(), 3);
    let mut rates = [1.0; 3];
    lp.decay_rates(&mut rates);
    assert!(rates[0].abs() + rates[1].abs() < 1e-300 && (rates[2] - 7.0).abs() < 1e-15);
    let mut dx = [0.0; 3];
    lp.rhs(0.0, &[2.0, 3.0, 0.5], &mut dx).unwrap();
    // q̇ = 3, q̈ = τ = −2 − 0.5, ż = 2 − 3.5.
    for (got, want) in dx.iter().zip([3.0, -2.5, -1.5]) {
        assert!((got - want).abs() < 1e-15, "{dx:?}");
    }
}

/// NFTSMC-FTC (time-delay estimation) has no continuous form: a located scenario error.
#[test]
fn time_delay_estimation_is_not_continuous() {
    let mut s = continuous(Scenario::paper(0.1, vec![0.0; 3], 0.1), 1e-6);
    s.controller = smc_ftc::ControllerSpec::NftsmcFtc(smc_ftc::NftsmConfig::default_gains());
    let err = s.run(Recording::default()).unwrap_err().to_string();
    assert!(err.contains("controller") && err.contains("continuous"), "{err}");
}
