//! The dynamics algorithms do not allocate (counted per thread by `allocation-counter`).

use robodyn::models::puma560;
use robodyn::{Manipulator, Vector};

#[test]
fn algorithms_do_not_allocate() {
    let arm = puma560::rtb_6dof().unwrap();
    let q = Vector::<6>::new(0.1, -0.4, 0.7, 0.2, -0.3, 0.5);
    let qd = Vector::<6>::new(0.5, 0.1, -0.3, 0.8, -0.2, 0.4);
    let qdd = Vector::<6>::new(-1.0, 2.0, 0.5, -0.7, 1.2, 0.3);
    let mut sink = 0.0;
    let counted = allocation_counter::measure(|| {
        for _ in 0..100 {
            let tau = arm.rnea(&q, &qd, &qdd);
            sink += arm.crba(&q)[(0, 0)] + arm.gravity_torque(&q)[1] + arm.nonlinear_effects(&q, &qd)[2];
            sink += arm.aba(&q, &qd, &tau).unwrap()[3] + arm.forward_dynamics_cholesky(&q, &qd, &tau).unwrap()[4];
            sink += arm.coriolis_matrix(&q, &qd)[(1, 2)] + arm.end_frame(&q).r.x;
        }
    });
    assert_eq!(counted.count_total, 0, "allocations during dynamics calls");
    assert!(sink.is_finite());
}
