//! FONFTSM-FTC closing the loop around a plant of your own.
//!
//! The plant is written here: a two-link arm in a vertical plane with point masses at the link
//! ends (its closed-form M(q), C(q, q̇) and g(q) implement `robodyn::Manipulator`), viscous
//! friction the controller does not know, and an actuator that starts pushing 5 N·m of bias
//! on joint 1 at 2 s. The controller is the paper's with its §6.2 gains (α = 0.1), sampled at
//! 1 kHz with its torque held between samples; the plant is integrated at 0.1 ms. The example
//! prints the tracking error before and after the fault and fails if the loop does not track.
//!
//! ```sh
//! cargo run -p smc-ftc --example own_plant
//! ```
#![allow(clippy::print_stdout)] // an example prints its results

use robodyn::{Manipulator, Matrix, Vector};
use smc_ftc::Controller;
use smc_ftc::fonftsm::{FonftsmConfig, FonftsmFtc};
use smc_ftc::reference::ReferenceSample;

/// Point masses `m1`, `m2` at the ends of links of length `l1`, `l2`; joint angles from the
/// horizontal; gravity 9.81 m/s² downwards.
#[derive(Clone, Copy)]
struct PointMassArm {
    m1: f64,
    m2: f64,
    l1: f64,
    l2: f64,
}

impl Manipulator<2> for PointMassArm {
    fn name(&self) -> &str {
        "point-mass two-link arm"
    }

    fn mass_matrix(&self, q: &Vector<2>) -> Matrix<2> {
        let Self { m1, m2, l1, l2 } = *self;
        let c2 = q[1].cos();
        let m11 = (m1 + m2) * l1 * l1 + m2 * l2 * l2 + 2.0 * m2 * l1 * l2 * c2;
        let m12 = m2 * l2 * l2 + m2 * l1 * l2 * c2;
        Matrix::<2>::new(m11, m12, m12, m2 * l2 * l2)
    }

    fn coriolis_matrix(&self, q: &Vector<2>, qd: &Vector<2>) -> Matrix<2> {
        // Christoffel form: h = m2 l1 l2 sin q2.
        let h = self.m2 * self.l1 * self.l2 * q[1].sin();
        Matrix::<2>::new(-h * qd[1], -h * (qd[0] + qd[1]), h * qd[0], 0.0)
    }

    fn gravity(&self, q: &Vector<2>) -> Vector<2> {
        let Self { m1, m2, l1, l2 } = *self;
        let g = 9.81;
        let c12 = (q[0] + q[1]).cos();
        Vector::<2>::new((m1 + m2) * g * l1 * q[0].cos() + m2 * g * l2 * c12, m2 * g * l2 * c12)
    }
}

/// The desired motion: q_d = [0.5 sin t, 0.3 (1 − cos t)] rad.
fn reference(t: f64) -> ReferenceSample<2> {
    ReferenceSample {
        q: Vector::<2>::new(0.5 * t.sin(), 0.3 * (1.0 - t.cos())),
        qd: Vector::<2>::new(0.5 * t.cos(), 0.3 * t.sin()),
        qdd: Vector::<2>::new(-0.5 * t.sin(), 0.3 * t.cos()),
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let arm = PointMassArm { m1: 1.0, m2: 0.8, l1: 0.5, l2: 0.4 };
    let ts = 1e-3;
    let mut controller = FonftsmFtc::<_, 2>::new(FonftsmConfig::paper_section_6_2(0.1), arm, ts)?;
    let friction = Vector::<2>::new(0.4, 0.3); // N·m·s/rad, unknown to the controller
    let r0 = reference(0.0);
    let (mut q, mut qd) = (r0.q, r0.qd);
    let (mut before, mut after) = (0.0_f64, 0.0_f64);
    let substeps = 10;
    for k in 0..5000u64 {
        let t = k as f64 * ts;
        let r = reference(t);
        let e = (q - r.q).amax();
        if (1.0..2.0).contains(&t) {
            before = before.max(e);
        } else if t >= 3.0 {
            after = after.max(e);
        }
        let tau = controller.control(k, &q, &qd, &r)?;
        let bias = if t >= 2.0 { Vector::<2>::new(0.0, 5.0) } else { Vector::zeros() };
        // The plant between samples: M q̈ = τ + fault − C q̇ − g − friction, semi-implicit Euler.
        for _ in 0..substeps {
            let rhs = tau + bias - arm.nonlinear_effects(&q, &qd) - friction.component_mul(&qd);
            let qdd = arm.mass_matrix(&q).lu().solve(&rhs).ok_or("singular mass matrix")?;
            qd += qdd * (ts / f64::from(substeps));
            q += qd * (ts / f64::from(substeps));
        }
    }
    println!("{}: max |e| over 1–2 s (healthy) = {before:.2e} rad", controller.name());
    println!("max |e| over 3–5 s (5 N·m bias on joint 1 since 2 s) = {after:.2e} rad");
    if !(before < 1e-2 && after < 1e-2) {
        return Err(format!("the loop does not track: {before:e}, {after:e} rad").into());
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    /// `cargo test` runs the example (its `[[example]]` has `test = true`): CI checks it so.
    #[test]
    fn the_example_succeeds() {
        assert!(super::main().is_ok());
    }
}
