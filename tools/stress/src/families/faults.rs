//! faults: every fault kind and profile from the shipped §6.4 set and its variations, with
//! hostile parameters, joints and states.

use faults::{ActuatorFault, FaultSet, JointFault};
use rand::Rng;
use rand::rngs::StdRng;

use crate::hostile::{f64_in, floats_around, len, mutate};
use crate::{Outcome, finite, rejected};

/// Every effect and profile kind, in scenario-file syntax.
const EXAMPLE: &str = include_str!("faults.toml");

#[derive(Debug)]
pub enum Input {
    Set { dof: usize, faults: toml::Value, calls: Vec<(f64, [Vec<f64>; 4])> },
}

#[derive(serde::Deserialize)]
struct Faults {
    faults: Vec<JointFault>,
}

pub fn generate(rng: &mut StdRng) -> Input {
    let mut doc: toml::Table = toml::from_str(EXAMPLE).unwrap_or_default();
    if let Some(toml::Value::Array(all)) = doc.get_mut("faults") {
        // A random subset, in a random order, each mutated.
        let keep = rng.random_range(0..=all.len());
        for _ in 0..all.len() {
            let (i, j) = (rng.random_range(0..all.len()), rng.random_range(0..all.len()));
            all.swap(i, j);
        }
        all.truncate(keep);
    }
    let mut v = toml::Value::Table(doc);
    if rng.random_bool(0.7) {
        mutate(rng, &mut v, 0.04);
    }
    let dof = [3, 3, 6, 6, 1, 2, 0][rng.random_range(0..7)];
    let mut t = 0.0;
    let calls = (0..rng.random_range(0..30))
        .map(|_| {
            t += f64_in(rng, 0.0, 0.3, 0.05);
            let n = dof;
            let q = floats_around(rng, n, -3.0, 3.0, 0.1);
            let qd = floats_around(rng, n, -10.0, 10.0, 0.1);
            let tau = floats_around(rng, n, -100.0, 100.0, 0.1);
            let out = vec![0.0; len(rng, n)];
            (t, [q, qd, tau, out])
        })
        .collect();
    Input::Set { dof, faults: v, calls }
}

pub fn execute(input: &Input) -> Outcome {
    let Input::Set { dof, faults, calls } = input;
    let list = match faults.clone().try_into::<Faults>() {
        Ok(f) => f.faults,
        Err(e) => return Outcome::Rejected(format!("toml::{}", crate::kind(&e))),
    };
    let mut set = match FaultSet::new(*dof, list) {
        Ok(s) => s,
        Err(e) => return rejected("faults", &e),
    };
    let mut last = Outcome::Accepted;
    for (t, [q, qd, tau, out]) in calls {
        let mut out = out.clone();
        let finite_in = t.is_finite() && q.iter().chain(qd).chain(tau).all(|x| x.is_finite());
        match set.fault_torque(*t, q, qd, tau, &mut out) {
            Ok(()) if finite_in => {
                if let o @ Outcome::Violation(_) = finite("fault torque", &out) {
                    return o;
                }
            }
            Ok(()) => {}
            Err(e) => last = rejected("faults", &e),
        }
        if let Err(e) = set.latch(*t, tau) {
            last = rejected("faults", &e);
        }
        let _ = set.next_breakpoint(*t);
    }
    last
}
