//! Integrators on the continuous closed loop (FONFTSM-FTC, α = 0.1, e(0) = 0, §6.1 plant),
//! for docs/ode-solvers.md: the workspace's ROS34PW2 and Dormand–Prince against diffsol
//! (BDF with a finite-difference Jacobian-vector product; Tsit5(4)) and ode_solvers
//! (Dopri5). Accuracy is measured against ROS34PW2 at rtol 1e-11 on the same problem.

use std::time::Instant;

use bench_sims::continuous::ClosedLoop;
use bench_sims::ode::{Adaptive, Method, OdeSystem, Tolerances};
use bench_sims::plant::{JointUncertainty, ManipulatorPlant};
use faults::FaultSet;
use fracal::Representation;
use robodyn::Vector;
use robodyn::models::Puma560AkbExplicit;
use smc_ftc::ContinuousController;
use smc_ftc::fonftsm::{ContinuousFonftsm, FonftsmConfig};
use smc_ftc::reference::{PaperTrajectory3, Trajectory};

type Plant = ManipulatorPlant<Puma560AkbExplicit, JointUncertainty<3>, 3>;

struct Problem {
    plant: Plant,
    controller: ContinuousFonftsm<Puma560AkbExplicit, 3>,
    trajectory: PaperTrajectory3,
}

impl Problem {
    fn new(representation: Representation) -> Self {
        let mut config = FonftsmConfig::paper_section_6_2(0.1);
        config.continuous = representation;
        Self {
            plant: ManipulatorPlant::new(
                Puma560AkbExplicit::new(),
                JointUncertainty::paper_section_6_1(),
                FaultSet::new(3, vec![]).expect("no faults"),
            )
            .expect("plant"),
            controller: ContinuousFonftsm::new(config, Puma560AkbExplicit::new()).expect("controller"),
            trajectory: PaperTrajectory3::default(),
        }
    }

    fn system(&self) -> ClosedLoop<'_, Plant, ContinuousFonftsm<Puma560AkbExplicit, 3>, PaperTrajectory3, 3> {
        ClosedLoop {
            plant: &self.plant,
            controller: &self.controller,
            trajectory: &self.trajectory,
        }
    }

    fn x0(&self) -> Vec<f64> {
        let sys = self.system();
        let mut x = vec![0.0; sys.dim()];
        let r = self.trajectory.sample(0.0);
        self.controller
            .initial_state(&r.q, &Vector::<3>::zeros(), &r, &mut x[6..])
            .expect("initial state");
        x
    }
}

struct Row {
    solver: String,
    rtol: f64,
    seconds: f64,
    evaluations: u64,
    error: f64,
    note: String,
}

fn ours(p: &Problem, method: Method, rtol: f64, horizon: f64) -> (Vec<f64>, Row) {
    let sys = p.system();
    let tol = Tolerances {
        rtol,
        atol: rtol * 1e-2,
        h_max: 1e-3,
        h_min: 1e-14,
    };
    let mut ode = Adaptive::new(method, tol, sys.dim()).expect("tolerances");
    let mut x = p.x0();
    let start = Instant::now();
    let r = ode.integrate(&sys, (0.0, horizon), &mut x, &mut |_, _| Ok(()));
    let row = Row {
        solver: format!("bench-sims {method:?}"),
        rtol,
        seconds: start.elapsed().as_secs_f64(),
        evaluations: ode.stats.evaluations,
        error: f64::NAN,
        note: match r {
            Ok(()) => format!("{} steps, {} rejected", ode.stats.accepted, ode.stats.rejected),
            Err(e) => format!("failed: {e}"),
        },
    };
    (x, row)
}

fn diffsol_solve(p: &Problem, bdf: bool, rtol: f64, horizon: f64) -> (Vec<f64>, Row) {
    use diffsol::matrix::MatrixCommon;
    use diffsol::{NalgebraLU, NalgebraMat, OdeBuilder, OdeSolverMethod};
    let sys = p.system();
    let n = sys.dim();
    let x0 = p.x0();
    let evals = std::cell::Cell::new(0u64);
    let f = |x: &[f64], t: f64, y: &mut [f64]| {
        evals.set(evals.get() + 1);
        if sys.rhs(t, x, y).is_err() {
            y.fill(f64::NAN);
        }
    };
    let start = Instant::now();
    let builder = OdeBuilder::<NalgebraMat<f64>>::new()
        .rtol(rtol)
        .atol([rtol * 1e-2])
        .rhs_implicit(
            |x: &[f64], _p: &[f64], t: f64, y: &mut [f64]| f(x, t, y),
            |x: &[f64], _p: &[f64], t: f64, v: &[f64], y: &mut [f64]| {
                // (f(x + εv) − f(x)) / ε
                let norm = v.iter().map(|a| a * a).sum::<f64>().sqrt().max(1e-300);
                let eps = 1e-7 * (1.0 + x.iter().map(|a| a * a).sum::<f64>().sqrt()) / norm;
                let xp: Vec<f64> = x.iter().zip(v.iter()).map(|(a, b)| a + eps * b).collect();
                let mut fp = vec![0.0; x.len()];
                let mut f0 = vec![0.0; x.len()];
                f(&xp, t, &mut fp);
                f(x, t, &mut f0);
                for (i, out) in y.iter_mut().enumerate() {
                    *out = (fp[i] - f0[i]) / eps;
                }
            },
        )
        .init(
            |_p: &[f64], _t: f64, y: &mut [f64]| {
                y.copy_from_slice(&x0);
            },
            n,
        );
    let problem = match builder.build() {
        Ok(p) => p,
        Err(e) => {
            return (
                x0.clone(),
                Row {
                    solver: "diffsol".into(),
                    rtol,
                    seconds: 0.0,
                    evaluations: 0,
                    error: f64::NAN,
                    note: format!("build failed: {e}"),
                },
            );
        }
    };
    let solved = if bdf {
        problem.bdf::<NalgebraLU<f64>>().and_then(|mut s| s.solve(horizon))
    } else {
        problem.tsit45().and_then(|mut s| s.solve(horizon))
    };
    let (end, note) = match solved {
        Ok((ys, _, _)) => (ys.inner().column(ys.ncols() - 1).iter().copied().collect(), String::new()),
        Err(e) => (x0.clone(), format!("failed: {e}")),
    };
    let row = Row {
        solver: if bdf {
            "diffsol BDF (FD J·v)".into()
        } else {
            "diffsol Tsit5(4)".into()
        },
        rtol,
        seconds: start.elapsed().as_secs_f64(),
        evaluations: evals.get(),
        error: f64::NAN,
        note,
    };
    (end, row)
}

fn ode_solvers_dopri5(p: &Problem, rtol: f64, horizon: f64) -> (Vec<f64>, Row) {
    use ode_solvers::{DVector, Dopri5, System};
    struct S<'a>(&'a Problem, &'a std::cell::Cell<u64>);
    impl System<f64, DVector<f64>> for S<'_> {
        fn system(&self, t: f64, y: &DVector<f64>, dy: &mut DVector<f64>) {
            self.1.set(self.1.get() + 1);
            if self.0.system().rhs(t, y.as_slice(), dy.as_mut_slice()).is_err() {
                dy.fill(f64::NAN);
            }
        }
    }
    let x0 = DVector::from_vec(p.x0());
    let counter = std::cell::Cell::new(0);
    let s = S(p, &counter);
    let start = Instant::now();
    let mut stepper = Dopri5::new(s, 0.0, horizon, horizon / 100.0, x0.clone(), rtol, rtol * 1e-2);
    let (end, note) = match stepper.integrate() {
        Ok(stats) => (
            stepper
                .y_out()
                .last()
                .map_or(x0.as_slice().to_vec(), |y| y.as_slice().to_vec()),
            format!(
                "{}; last output at t = {:?}",
                format!("{stats}").replace('\n', " "),
                stepper.x_out().last()
            ),
        ),
        Err(e) => (x0.as_slice().to_vec(), format!("failed: {e}")),
    };
    let evals = counter.get();
    (
        end,
        Row {
            solver: "ode_solvers Dopri5".into(),
            rtol,
            seconds: start.elapsed().as_secs_f64(),
            evaluations: evals,
            error: f64::NAN,
            note,
        },
    )
}

fn error(x: &[f64], reference: &[f64]) -> f64 {
    // The plant's q, q̇ (rad, rad/s).
    x[..6]
        .iter()
        .zip(&reference[..6])
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max)
}

fn main() {
    let cases = [
        (
            "diffusive modes (1e-9, 1 µs): stiff, ω_max ≈ 4e7 /s",
            Representation::DIFFUSIVE_DEFAULT,
            1.0,
        ),
        (
            "Oustaloup [1e-3, 1e3] rad/s, N = 5: mild",
            Representation::Oustaloup {
                low: 1e-3,
                high: 1e3,
                order: 5,
            },
            1.0,
        ),
    ];
    for (name, representation, horizon) in cases {
        let p = Problem::new(representation);
        println!("\n### {name}; {} states, {horizon} s\n", p.system().dim());
        let (reference, _) = ours(&p, Method::RosenbrockW, 1e-11, horizon);
        println!(
            "| solver | rtol | wall (s) | f evaluations | max error q, q̇ at the end | note |\n|---|---|---|---|---|---|"
        );
        let stiff = matches!(representation, Representation::Diffusive { .. });
        let mut rows = Vec::new();
        for rtol in [1e-6, 1e-8] {
            rows.push(ours(&p, Method::RosenbrockW, rtol, horizon));
            rows.push(diffsol_solve(&p, true, rtol, horizon));
            if !stiff {
                rows.push(ours(&p, Method::Dopri5, rtol, horizon));
                rows.push(diffsol_solve(&p, false, rtol, horizon));
                rows.push(ode_solvers_dopri5(&p, rtol, horizon));
            }
        }
        if stiff {
            // The explicit ones on 1 ms of the stiff problem only (their step is bounded by
            // ≈ 3/ω_max whatever the tolerance).
            let short = 1e-3;
            let (r_short, _) = ours(&p, Method::RosenbrockW, 1e-11, short);
            for (mut x, mut row) in [
                ours(&p, Method::Dopri5, 1e-6, short),
                diffsol_solve(&p, false, 1e-6, short),
                ode_solvers_dopri5(&p, 1e-6, short),
            ] {
                row.error = error(&x, &r_short);
                row.note = format!("first {short} s only; {}", row.note);
                x.clear();
                println!(
                    "| {} | {:e} | {:.3} | {} | {:.2e} | {} |",
                    row.solver, row.rtol, row.seconds, row.evaluations, row.error, row.note
                );
            }
        }
        for (x, mut row) in rows {
            row.error = error(&x, &reference);
            println!(
                "| {} | {:e} | {:.3} | {} | {:.2e} | {} |",
                row.solver, row.rtol, row.seconds, row.evaluations, row.error, row.note
            );
        }
    }
}
