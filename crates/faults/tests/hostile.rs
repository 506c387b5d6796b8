//! Inputs `cargo xtask stress` found breaking the faults crate, each now a typed error.

use faults::{ActuatorFault, Basis, FaultEffect, FaultError, FaultSet, JointFault, Term, TimeProfile, Variable};

#[test]
fn a_latch_back_in_time_is_an_error_not_a_panic() {
    // Case faults/2824 of seed 2018: a rate limit latched at a decreasing time panicked in
    // `f64::clamp` (min > max).
    let fault = JointFault {
        joint: 0,
        profile: TimeProfile::Abrupt { onset: 0.0 },
        effect: FaultEffect::RateLimit { rate: 100.0 },
    };
    let mut set = FaultSet::new(1, vec![fault]).unwrap();
    set.latch(1.0, &[5.0]).unwrap();
    assert!(matches!(set.latch(0.5, &[5.0]), Err(FaultError::TimeOrder { .. })));
    assert!(matches!(set.latch(f64::NAN, &[5.0]), Err(FaultError::TimeOrder { .. })));
    set.latch(1.0, &[5.0]).unwrap(); // the same time again is fine
}

#[test]
fn a_fault_torque_that_overflows_is_an_error_not_inf() {
    // Case faults/1039: 20 q² with q = 1e300 gave +inf as a success.
    let fault = JointFault {
        joint: 1,
        profile: TimeProfile::Abrupt { onset: 0.0 },
        effect: FaultEffect::Additive { terms: vec![Term::new(20.0, Variable::Position(1), Basis::Power(2))] },
    };
    let set = FaultSet::new(2, vec![fault]).unwrap();
    let mut out = [0.0; 2];
    let r = set.fault_torque(1.0, &[0.0, 1e300], &[0.0, 0.0], &[0.0, 0.0], &mut out);
    assert!(matches!(r, Err(FaultError::NonFiniteTorque { joint: 1, .. })), "{r:?}");
    set.fault_torque(1.0, &[0.0, 2.0], &[0.0, 0.0], &[0.0, 0.0], &mut out).unwrap();
    assert!((out[1] - 80.0).abs() < 1e-12);
}
