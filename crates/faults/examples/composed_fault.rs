//! Two faults composed on one actuator, applied to a commanded torque signal.
//!
//! Joint 0 of a 2-joint arm loses effectiveness incipiently (50 % at rate ς = 2 /s from 1 s:
//! η(t) = 1 − e^{−ς (t − 1)}) and, from 2 s, an intermittent 3 N·m bias comes and goes (0.5 s on,
//! 0.5 s off); joint 1 is healthy. Faults on one joint add: the delivered torque is
//! `τ + Σ η_i(t) φ_i(τ)`. The example prints the commanded and delivered torque of joint 0 and
//! checks them against that formula written out by hand.
//!
//! ```sh
//! cargo run -p faults --example composed_fault
//! ```
#![allow(clippy::print_stdout)] // an example prints its results

use faults::{ActuatorFault, FaultEffect, FaultSet, JointFault, TimeProfile};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let faults = FaultSet::new(
        2,
        vec![
            JointFault {
                joint: 0,
                profile: TimeProfile::Incipient { onset: 1.0, rate: 2.0 },
                effect: FaultEffect::LossOfEffectiveness { loss: 0.5 },
            },
            JointFault {
                joint: 0,
                profile: TimeProfile::Intermittent { onset: 2.0, on: 0.5, off: 0.5 },
                effect: FaultEffect::Bias { bias: 3.0 },
            },
        ],
    )?;
    let (q, qd) = ([0.1, -0.2], [0.0, 0.0]);
    println!("|   t (s) | commanded τ0 (N·m) | delivered τ0 (N·m) | by hand | τ1 delivered |");
    println!("|---|---|---|---|---|");
    let mut worst: f64 = 0.0;
    for k in 0..=16 {
        let t = 0.25 * f64::from(k);
        let tau = [10.0 * (std::f64::consts::PI * t).sin(), 4.0];
        let mut g = [0.0; 2];
        faults.fault_torque(t, &q, &qd, &tau, &mut g)?;
        let delivered = [tau[0] + g[0], tau[1] + g[1]];
        let eta_loss = if t >= 1.0 { 1.0 - (-2.0 * (t - 1.0)).exp() } else { 0.0 };
        let bias_on = t >= 2.0 && (t - 2.0) % 1.0 < 0.5;
        let by_hand = tau[0] * (1.0 - 0.5 * eta_loss) + if bias_on { 3.0 } else { 0.0 };
        worst = worst.max((delivered[0] - by_hand).abs()).max((delivered[1] - tau[1]).abs());
        println!("| {t:>7.2} | {:>18.6} | {:>18.6} | {by_hand:>7.4} | {:>12.6} |", tau[0], delivered[0], delivered[1]);
    }
    println!("largest |delivered − by hand| = {worst:.1e} N·m");
    if worst > 1e-12 {
        Err(format!("the composed fault differs from the formula by {worst:e} N·m").into())
    } else {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    /// `cargo test` runs the example (its `[[example]]` has `test = true`): CI checks it so.
    #[test]
    fn the_example_succeeds() {
        assert!(super::main().is_ok());
    }
}
