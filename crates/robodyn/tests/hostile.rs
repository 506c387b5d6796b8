//! Inputs `cargo xtask stress` found breaking robodyn, each now a typed error.

use robodyn::models::{Puma560AkbExplicit, twolink};
use robodyn::{Manipulator, RobodynError, Vector};

#[test]
fn forward_dynamics_that_overflows_is_an_error_not_nan() {
    // Case robodyn/286 of seed 2018: q = 1.8e308, q̇ = 1.8e308 gave q̈ = NaN as a success.
    let puma = Puma560AkbExplicit::new();
    let (q, qd, tau) = (Vector::<3>::new(0.1, -0.2, 0.3), Vector::<3>::new(1e300, 5.0, -4.4), Vector::<3>::zeros());
    for r in [puma.forward_dynamics(&q, &qd, &tau), puma.forward_dynamics_cholesky(&q, &qd, &tau)] {
        assert!(matches!(r, Err(RobodynError::NonFinite { what: "qdd", .. })), "{r:?}");
    }
    // The recursive (ABA) path of a chain too (case robodyn/251).
    let rods = twolink::planar_rods().unwrap();
    let r = rods.forward_dynamics(
        &Vector::<2>::new(1e-300, -2.0),
        &Vector::<2>::new(0.0, -1.7976931348623157e308),
        &Vector::<2>::zeros(),
    );
    assert!(matches!(r, Err(RobodynError::NonFinite { .. })), "{r:?}");
    // Ordinary states are unaffected.
    assert!(puma.forward_dynamics(&q, &Vector::<3>::new(1.0, 2.0, 3.0), &tau).is_ok());
}
