//! The continuous closed loop's pieces against closed forms: the energy balance of the plant
//! under the error-controlled integrators, and the loop's state layout.

use faults::FaultSet;
use ftc_engine::continuous::ClosedLoop;
use ftc_engine::ode::{Adaptive, Method, OdeSystem, Tolerances};
use ftc_engine::plant::{ManipulatorPlant, NoUncertainty, Plant, State};
use robodyn::{Manipulator, Vector};
use smc_ftc::reference::{ReferenceSample, Trajectory};
use smc_ftc::{ContinuousController, ContinuousOutput};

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
        let s = State { q: Vector::<2>::new(x[0], x[1]), qd: Vector::<2>::new(x[2], x[3]) };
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
        let tol = Tolerances { rtol: 1e-10, atol: 1e-12, h_max: 0.01, h_min: 1e-14 };
        let mut ode = Adaptive::new(method, tol, 5).unwrap();
        let mut x = vec![0.3, -0.2, 0.0, 0.5, 0.0];
        let e0 = energy(&x);
        ode.integrate(&sys, (0.0, 3.0), &mut x, &mut |_, _| Ok(())).unwrap();
        let balance = energy(&x) - e0 - x[4];
        assert!(balance.abs() < 1e-7 * (1.0 + x[4].abs()), "{method:?}: E − E0 − W = {balance:e}");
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
            Ok(ContinuousOutput { tau: Vector::<1>::new(-q[0] - x[0]), surface: None })
        }
        fn decay_rates(&self, out: &mut [f64]) -> smc_ftc::Result<()> {
            out[0] = 7.0;
            Ok(())
        }
    }
    struct Unit;
    impl Plant<1> for Unit {
        fn derivative(&self, _t: f64, x: &State<1>, tau: &Vector<1>) -> Result<State<1>, ftc_engine::PlantError> {
            Ok(State { q: x.qd, qd: *tau })
        }
        fn applied_torque(&self, _: f64, _: &State<1>, tau: &Vector<1>) -> Result<Vector<1>, ftc_engine::PlantError> {
            Ok(*tau)
        }
        fn next_breakpoint(&self, _: f64) -> Option<f64> {
            None
        }
    }
    struct Zero;
    impl Trajectory<1> for Zero {
        fn sample(&self, _: f64) -> ReferenceSample<1> {
            ReferenceSample { q: Vector::<1>::zeros(), qd: Vector::<1>::zeros(), qdd: Vector::<1>::zeros() }
        }
    }
    let lp = ClosedLoop::<_, _, _, 1> { plant: &Unit, controller: &Spring, trajectory: &Zero };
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
