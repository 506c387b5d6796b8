//! Fault models against their closed forms.

use approx::assert_abs_diff_eq;
use faults::{ActuatorFault, Basis, FaultEffect, FaultError, FaultSet, JointFault, Term, TimeProfile, Variable};
use proptest::prelude::*;

/// The §6.4 fault vector, written out here independently of the scenario crate's copy.
fn paper_fault_vector(loss: f64) -> FaultSet {
    let (q2, qd2) = (Variable::Position(1), Variable::Velocity(1));
    let terms = vec![
        Term::new(20.0, q2, Basis::Power(2)),
        Term::new(15.0, qd2, Basis::Power(2)),
        Term::new(25.0, q2, Basis::Cos),
    ];
    let abrupt = |onset| TimeProfile::Abrupt { onset };
    let faults = vec![
        JointFault { joint: 1, profile: abrupt(10.0), effect: FaultEffect::Additive { terms } },
        JointFault { joint: 2, profile: abrupt(20.0), effect: FaultEffect::LossOfEffectiveness { loss } },
    ];
    FaultSet::new(3, faults).unwrap()
}

#[test]
fn paper_fault_vector_at_each_phase() {
    let f = paper_fault_vector(0.75);
    let (q, qd, tau) = ([0.1, -0.4, 0.3], [1.0, 0.5, -2.0], [10.0, -30.0, 8.0]);
    let mut g = [9.0; 3];
    f.fault_torque(9.999, &q, &qd, &tau, &mut g).unwrap();
    assert_abs_diff_eq!(g.as_slice(), [0.0, 0.0, 0.0].as_slice());
    f.fault_torque(10.0, &q, &qd, &tau, &mut g).unwrap();
    let additive = 20.0 * 0.16 + 15.0 * 0.25 + 25.0 * (-0.4f64).cos();
    assert_abs_diff_eq!(g.as_slice(), [0.0, additive, 0.0].as_slice(), epsilon = 1e-12);
    f.fault_torque(20.0, &q, &qd, &tau, &mut g).unwrap();
    assert_abs_diff_eq!(g.as_slice(), [0.0, additive, -6.0].as_slice(), epsilon = 1e-12);
    assert_eq!(f.next_breakpoint(0.0), Some(10.0));
    assert_eq!(f.next_breakpoint(10.0), Some(20.0));
    assert_eq!(f.next_breakpoint(20.0), None);
}

#[test]
fn every_effect_matches_its_definition() {
    let (q, qd) = ([0.0; 2], [0.0; 2]);
    let cases = [
        (FaultEffect::Proportional { gain: 0.75 }, 4.0, 3.0),
        (FaultEffect::Bias { bias: -2.5 }, 4.0, -2.5),
        (FaultEffect::Stuck { value: 1.0 }, 4.0, -3.0),
        (FaultEffect::Saturation { limit: 3.0 }, 4.0, -1.0),
        (FaultEffect::Saturation { limit: 3.0 }, -5.0, 2.0),
        (FaultEffect::Saturation { limit: 3.0 }, 2.0, 0.0),
        (FaultEffect::LossOfEffectiveness { loss: 1.0 }, 4.0, -4.0),
        (FaultEffect::Float, 4.0, -4.0),
        (FaultEffect::Float, -2.5, 2.5),
        // 0.5 N·m/s for the 1 s since the onset at 0.
        (FaultEffect::Drift { rate: 0.5 }, 4.0, 0.5),
    ];
    for (effect, tau, expected) in cases {
        let set = FaultSet::new(
            2,
            vec![JointFault { joint: 0, profile: TimeProfile::Abrupt { onset: 0.0 }, effect: effect.clone() }],
        )
        .unwrap();
        let mut g = [0.0; 2];
        set.fault_torque(1.0, &q, &qd, &[tau, 0.0], &mut g).unwrap();
        assert_abs_diff_eq!(g[0], expected, epsilon = 1e-12);
        assert_abs_diff_eq!(g[1], 0.0);
    }
}

#[test]
fn faults_on_one_joint_compose_additively() {
    let profile = TimeProfile::Abrupt { onset: 0.0 };
    let set = FaultSet::new(
        1,
        vec![
            JointFault { joint: 0, profile, effect: FaultEffect::Bias { bias: 2.0 } },
            JointFault { joint: 0, profile, effect: FaultEffect::LossOfEffectiveness { loss: 0.5 } },
        ],
    )
    .unwrap();
    let mut g = [0.0];
    set.fault_torque(0.5, &[0.0], &[0.0], &[10.0], &mut g).unwrap();
    assert_abs_diff_eq!(g[0], 2.0 - 5.0, epsilon = 1e-12);
}

/// An intermittent fault: on for 2 s, off for 3 s, from 10 s; its breakpoints are every
/// switch.
#[test]
fn intermittent_profile_by_hand() {
    let p = TimeProfile::Intermittent { onset: 10.0, on: 2.0, off: 3.0 };
    for (t, eta) in [
        (9.99, 0.0),
        (10.0, 1.0),
        (11.9, 1.0),
        (12.0, 0.0),
        (14.9, 0.0),
        (15.0, 1.0),
        (16.5, 1.0),
        (17.2, 0.0),
        (1010.5, 1.0),
        (1013.0, 0.0),
    ] {
        assert_eq!(p.eta(t), eta, "η({t})");
    }
    let mut switches = Vec::new();
    let mut t = 0.0;
    while let Some(b) = p.next_breakpoint(t).filter(|&b| b < 30.0) {
        switches.push(b);
        t = b;
    }
    assert_eq!(switches, vec![10.0, 12.0, 15.0, 17.0, 20.0, 22.0, 25.0, 27.0]);
    assert_eq!(TimeProfile::Abrupt { onset: 3.0 }.next_breakpoint(3.0), None);
    // A drift from an intermittent onset: the bias grows with the time since the onset, and is
    // present only in the on periods.
    let set =
        FaultSet::new(1, vec![JointFault { joint: 0, profile: p, effect: FaultEffect::Drift { rate: 2.0 } }]).unwrap();
    let mut g = [0.0];
    set.fault_torque(15.5, &[0.0], &[0.0], &[1.0], &mut g).unwrap();
    assert_abs_diff_eq!(g[0], 2.0 * 5.5, epsilon = 1e-12);
    set.fault_torque(13.0, &[0.0], &[0.0], &[1.0], &mut g).unwrap();
    assert_eq!(g[0], 0.0);
}

/// A rate limit of 10 N·m/s from t = 0.2 s, latched every 0.1 s: the delivered torque
/// follows a command step of 5 N·m by 1 N·m per sample.
#[test]
fn rate_limit_by_hand() {
    let mut set = FaultSet::new(
        2,
        vec![JointFault {
            joint: 1,
            profile: TimeProfile::Abrupt { onset: 0.2 },
            effect: FaultEffect::RateLimit { rate: 10.0 },
        }],
    )
    .unwrap();
    let commands = [0.0, 0.0, 0.0, 5.0, 5.0, 5.0, -1.0, -1.0];
    let delivered = [0.0, 0.0, 0.0, 1.0, 2.0, 3.0, 2.0, 1.0];
    let mut g = [0.0; 2];
    for (k, (&c, &u)) in commands.iter().zip(&delivered).enumerate() {
        let t = k as f64 * 0.1;
        set.latch(t, &[7.0, c]).unwrap();
        // Anywhere in the sample's interval the joint gets the latched torque.
        set.fault_torque(t + 0.05, &[0.0; 2], &[0.0; 2], &[7.0, c], &mut g).unwrap();
        assert_abs_diff_eq!(c + g[1], u, epsilon = 1e-12);
        assert_eq!(g[0], 0.0, "joint 1 has no fault");
    }
    assert!(set.latch(1.0, &[0.0]).is_err(), "one command per joint");
    let bad = FaultSet::new(
        1,
        vec![JointFault {
            joint: 0,
            profile: TimeProfile::Abrupt { onset: 0.0 },
            effect: FaultEffect::RateLimit { rate: 0.0 },
        }],
    );
    assert!(matches!(bad, Err(FaultError::InvalidParameter { name: "rate", .. })));
    let bad = FaultSet::new(
        1,
        vec![JointFault {
            joint: 0,
            profile: TimeProfile::Intermittent { onset: 0.0, on: 1.0, off: f64::NAN },
            effect: FaultEffect::Float,
        }],
    );
    assert!(matches!(bad, Err(FaultError::InvalidParameter { name: "off", .. })));
}

proptest! {
    /// Incipient η is 1 − e^{−ς(t−T_f)}: in [0, 1), increasing, and tends to the abrupt step
    /// as ς grows.
    #[test]
    fn incipient_profile(onset in 0.0f64..20.0, rate in 0.01f64..100.0, dt in 0.0f64..50.0) {
        let p = TimeProfile::Incipient { onset, rate };
        let eta = p.eta(onset + dt);
        // (onset + dt) − onset differs from dt by rounding (~1e-15 · onset); |dη/dt| ≤ ς ≤ 100.
        prop_assert!((eta - (1.0 - (-rate * dt).exp())).abs() < 1e-12);
        prop_assert!((0.0..=1.0).contains(&eta));
        prop_assert!(p.eta(onset + dt + 0.1) >= eta);
        prop_assert!(p.eta(onset - 1e-9).abs() < 1e-300);
        let fast = TimeProfile::Incipient { onset, rate: 1e6 };
        let step = TimeProfile::Abrupt { onset };
        prop_assert!((fast.eta(onset + dt + 1e-4) - step.eta(onset + dt + 1e-4)).abs() < 1e-12);
    }
}

#[test]
fn invalid_faults_are_rejected() {
    let abrupt = TimeProfile::Abrupt { onset: 1.0 };
    let bad = |faults| FaultSet::new(3, faults).unwrap_err();
    assert_eq!(
        bad(vec![JointFault { joint: 3, profile: abrupt, effect: FaultEffect::Bias { bias: 1.0 } }]),
        FaultError::JointOutOfRange { joint: 3, dof: 3 }
    );
    assert!(matches!(
        bad(vec![JointFault { joint: 0, profile: abrupt, effect: FaultEffect::LossOfEffectiveness { loss: 1.5 } }]),
        FaultError::InvalidParameter { name: "loss", .. }
    ));
    assert!(matches!(
        bad(vec![JointFault {
            joint: 0,
            profile: TimeProfile::Incipient { onset: 1.0, rate: 0.0 },
            effect: FaultEffect::Bias { bias: 1.0 }
        }]),
        FaultError::InvalidParameter { name: "rate", .. }
    ));
    assert!(matches!(
        bad(vec![JointFault {
            joint: 0,
            profile: TimeProfile::Abrupt { onset: -1.0 },
            effect: FaultEffect::Bias { bias: 1.0 }
        }]),
        FaultError::InvalidParameter { name: "onset", .. }
    ));
    assert_eq!(
        bad(vec![JointFault {
            joint: 0,
            profile: abrupt,
            effect: FaultEffect::Additive { terms: vec![Term::new(1.0, Variable::Velocity(7), Basis::Sin)] }
        }]),
        FaultError::JointOutOfRange { joint: 7, dof: 3 }
    );
    let set = FaultSet::none(3);
    let mut g = [0.0; 2];
    assert!(matches!(
        set.fault_torque(0.0, &[0.0; 3], &[0.0; 3], &[0.0; 3], &mut g),
        Err(FaultError::DimensionMismatch { what: "out", dof: 3, got: 2 })
    ));
}

/// Fault descriptions survive a JSON round trip (feature `serde`), so scenario files can
/// carry them.
#[cfg(feature = "serde")]
#[test]
fn serde_round_trip() {
    let set = paper_fault_vector(0.75);
    let text = serde_json::to_string(set.faults()).unwrap();
    assert!(text.contains("loss_of_effectiveness") && text.contains("additive"), "{text}");
    let back: Vec<JointFault> = serde_json::from_str(&text).unwrap();
    assert_eq!(back, set.faults());
    let incipient = JointFault {
        joint: 0,
        profile: TimeProfile::Incipient { onset: 1.0, rate: 2.0 },
        effect: FaultEffect::Bias { bias: 0.5 },
    };
    let text = serde_json::to_string(&incipient).unwrap();
    assert_eq!(serde_json::from_str::<JointFault>(&text).unwrap(), incipient);
    let intermittent = JointFault {
        joint: 1,
        profile: TimeProfile::Intermittent { onset: 1.0, on: 0.5, off: 0.25 },
        effect: FaultEffect::RateLimit { rate: 3.0 },
    };
    let text = serde_json::to_string(&intermittent).unwrap();
    assert_eq!(serde_json::from_str::<JointFault>(&text).unwrap(), intermittent);
    assert!(
        serde_json::from_str::<JointFault>(
            r#"{"joint": 0, "profile": {"kind": "abrupt", "onset": 1, "rate": 2}, "effect": {"kind": "float"}}"#
        )
        .is_err(),
        "unknown keys are rejected"
    );
}
