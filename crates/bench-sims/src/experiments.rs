//! The experiments of the paper's §6 (and the checks around them), as lists of scenarios.

use smc_ftc::fonftsm::{ReachingLaw, SurfaceDerivative};

use crate::scenario::{ControllerKind, LossReading, Readings, Scenario, paper_faults, paper_q0, paper_q0_second};

/// One experiment: a set of labelled runs that make one or more paper figures.
#[derive(Debug, Clone)]
pub struct Experiment {
    /// Identifier (`alpha_sweep`, …), used in `metrics.json` and file names.
    pub id: &'static str,
    /// One-line title.
    pub title: &'static str,
    /// What in the paper the experiment reproduces.
    pub paper: &'static str,
    /// The labelled runs.
    pub runs: Vec<(String, Scenario)>,
    /// Whether non-diverging runs get the step-halving check.
    pub step_halving: bool,
}

/// Horizon of the runs without faults (s).
pub const HORIZON: f64 = 20.0;
/// Horizon of the runs with faults (s).
pub const FAULT_HORIZON: f64 = 30.0;
/// Horizon of the sampling study (s).
pub const SAMPLING_HORIZON: f64 = 3.0;
/// The α values of §6.2.
pub const ALPHAS: [f64; 3] = [0.1, 0.3, 0.6];
/// Control periods of the sampling study (s).
pub const SAMPLING_PERIODS: [f64; 5] = [1e-3, 5e-4, 2e-4, 1e-4, 5e-5];

fn alpha_label(alpha: f64) -> String {
    format!("alpha={alpha}")
}

fn with_faults(mut s: Scenario) -> Scenario {
    s.faults = paper_faults(LossReading::Loss);
    s.horizon = FAULT_HORIZON;
    s
}

/// Every experiment `cargo xtask reproduce` runs, in report order, with the controller's
/// fractional operators on `backend` and `model` as plant and nominal model (the `backends`
/// experiment runs both the full and the SOE history; the `models` experiment runs the
/// closed form and the two link-table PUMAs).
pub fn section6(backend: fracal::Backend, model: &str) -> Vec<Experiment> {
    let mut all = paper_experiments();
    for e in &mut all {
        for (_, s) in &mut e.runs {
            *s = s.with_backend(backend);
            s.model = model.to_owned();
        }
    }
    all.push(backends_experiment());
    all.push(models_experiment(backend));
    all
}

/// The models the paper's §6 plant could be: the AK&B closed form and the PUMA 560 built from
/// link tables through the general algorithms.
pub const PUMA_MODELS: [&str; 3] = [
    "puma560-akb-explicit",
    "puma560-akb-mdh-3dof-wrist-locked",
    "puma560-rtb-3dof-wrist-locked",
];

/// α = 0.1 from the reference (e(0) = 0), 20 s, on each PUMA model.
fn models_experiment(backend: fracal::Backend) -> Experiment {
    let runs = PUMA_MODELS
        .iter()
        .map(|&m| {
            let mut s = Scenario::paper(0.1, vec![0.0; 3], HORIZON).with_backend(backend);
            s.model = m.to_owned();
            (m.to_owned(), s)
        })
        .collect();
    Experiment {
        id: "models",
        title: "α = 0.1 started on the reference, on the closed-form and the link-table PUMA 560 models",
        paper: "not in the paper: how much the choice of PUMA model matters",
        runs,
        step_halving: false,
    }
}

/// Zero-initial-error runs with the full history and with the SOE history.
fn backends_experiment() -> Experiment {
    let zero = vec![0.0; 3];
    let mut runs = Vec::new();
    for (name, scenario) in [
        ("alpha=0.1", Scenario::paper(0.1, zero.clone(), HORIZON)),
        ("alpha=0.1+faults", with_faults(Scenario::paper(0.1, zero, HORIZON))),
    ] {
        runs.push((format!("{name},full"), scenario.with_backend(fracal::Backend::Full)));
        runs.push((
            format!("{name},soe"),
            scenario.with_backend(fracal::Backend::SOE_DEFAULT),
        ));
    }
    Experiment {
        id: "backends",
        title: "The same runs with the full (exact) history and the sum-of-exponentials history (ε = 1e-12)",
        paper: "not in the paper: the constant-cost history changes no metric",
        runs,
        step_halving: false,
    }
}

fn paper_experiments() -> Vec<Experiment> {
    let zero = vec![0.0; 3];
    vec![
        Experiment {
            id: "alpha_sweep",
            title: "FONFTSM-FTC for α ∈ {0.1, 0.3, 0.6}, no fault, q(0) = −π/16",
            paper: "§6.2, Figures 1–2",
            runs: ALPHAS
                .iter()
                .map(|&a| (alpha_label(a), Scenario::paper(a, paper_q0(), HORIZON)))
                .collect(),
            step_halving: true,
        },
        Experiment {
            id: "initial_conditions",
            title: "FONFTSM-FTC, α = 0.1, at both initial states of §6.2",
            paper: "§6.2, Figures 3–4",
            runs: vec![
                ("q0=-pi/16".into(), Scenario::paper(0.1, paper_q0(), HORIZON)),
                (
                    "q0=(-pi/12,-pi/9,pi/12)".into(),
                    Scenario::paper(0.1, paper_q0_second(), HORIZON),
                ),
            ],
            step_halving: true,
        },
        Experiment {
            id: "faults",
            title: "FONFTSM-FTC, α = 0.1, with the §6.4 fault vector (30 s)",
            paper: "§6.4, Figures 7–9 (FONFTSM-FTC alone)",
            runs: vec![(
                "alpha=0.1".into(),
                with_faults(Scenario::paper(0.1, paper_q0(), HORIZON)),
            )],
            step_halving: true,
        },
        Experiment {
            id: "zero_initial_error",
            title: "The same runs started at rest on the reference's initial point (e(0) = 0)",
            paper: "nearest non-diverging setting of Figures 1–4 and 7–9",
            runs: ALPHAS
                .iter()
                .map(|&a| (alpha_label(a), Scenario::paper(a, zero.clone(), HORIZON)))
                .chain([(
                    "alpha=0.1+faults".into(),
                    with_faults(Scenario::paper(0.1, zero.clone(), HORIZON)),
                )])
                .collect(),
            step_halving: true,
        },
        Experiment {
            id: "sampling_study",
            title: "α = 0.1 from q(0) = −π/16 at control periods 1 … 0.05 ms (h = Ts/10), 3 s",
            paper: "where the method works: divergence time against the sampling period",
            runs: SAMPLING_PERIODS
                .iter()
                .map(|&ts| {
                    let base = Scenario::paper(0.1, paper_q0(), SAMPLING_HORIZON);
                    (format!("ts={}ms", ts * 1e3), base.refined(base.ts / ts))
                })
                .collect(),
            step_halving: true,
        },
        Experiment {
            id: "alpha_0_6_sampling",
            title: "α = 0.6 started on the reference (e(0) = 0) at control periods 1, 0.2 and 0.05 ms, 1 s",
            paper: "is the α = 0.6 instability a sampling effect?",
            runs: [1e-3, 2e-4, 5e-5]
                .iter()
                .map(|&ts| {
                    let base = Scenario::paper(0.6, vec![0.0; 3], 1.0);
                    (format!("ts={}ms", ts * 1e3), base.refined(base.ts / ts))
                })
                .collect(),
            step_halving: true,
        },
        Experiment {
            id: "readings",
            title: "The alternative readings of NOTES.md at α = 0.1: reaching law and surface derivative",
            paper: "NOTES.md (eqs. 14, 19): paper reading against the named variants",
            runs: readings_runs(),
            step_halving: true,
        },
        Experiment {
            id: "harness_check",
            title: "Computed-torque PD (ω = 20 rad/s) on the same plant, faults and initial state",
            paper: "not in the paper: shows the plant and the harness are well behaved",
            runs: vec![(
                "ctc,omega=20".into(),
                Scenario {
                    controller: ControllerKind::ComputedTorque,
                    alpha: None,
                    ctc_omega: Some(20.0),
                    ..with_faults(Scenario::paper(0.1, paper_q0(), HORIZON))
                },
            )],
            step_halving: true,
        },
    ]
}

fn readings_runs() -> Vec<(String, Scenario)> {
    let variants = [
        ("paper-law", ReachingLaw::Paper, SurfaceDerivative::RiemannLiouville),
        (
            "standard-law",
            ReachingLaw::Standard,
            SurfaceDerivative::RiemannLiouville,
        ),
        ("caputo", ReachingLaw::Paper, SurfaceDerivative::Caputo),
        ("standard-law+caputo", ReachingLaw::Standard, SurfaceDerivative::Caputo),
    ];
    let mut runs = Vec::new();
    for (name, reaching_law, surface) in variants {
        let readings = Readings {
            reaching_law,
            surface,
            ..Readings::default()
        };
        runs.push((
            format!("{name},q0=-pi/16"),
            Scenario {
                readings,
                ..Scenario::paper(0.1, paper_q0(), HORIZON)
            },
        ));
    }
    for (name, reaching_law) in [
        ("paper-law", ReachingLaw::Paper),
        ("standard-law", ReachingLaw::Standard),
    ] {
        runs.push((
            format!("{name},e(0)=0"),
            Scenario {
                readings: Readings {
                    reaching_law,
                    ..Readings::default()
                },
                ..Scenario::paper(0.1, vec![0.0; 3], HORIZON)
            },
        ));
    }
    runs
}
