//! `fracal` against the 50-digit values of `reference/fractional_truth.json`.

use fracal::{GrunwaldLetnikov, Operation, StreamingOperator, gl_weights};
use serde_json::Value;

fn truth() -> Value {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../reference/fractional_truth.json"
    );
    let text = std::fs::read_to_string(path).expect("reference file is part of the repository");
    serde_json::from_str(&text).expect("reference file is valid JSON")
}

/// The test signals of the reference table, by name.
fn signal(name: &str) -> fn(f64) -> f64 {
    match name {
        "t^0" => |_| 1.0,
        "t^1" => |t| t,
        "t^2" => |t| t * t,
        "t^0.5" => f64::sqrt,
        "exp(-t)" => |t| (-t).exp(),
        "sin(t)" => f64::sin,
        "sin(pi*t/5)" => |t| (std::f64::consts::PI * t / 5.0).sin(),
        other => panic!("unknown reference signal {other}"),
    }
}

/// Exponent β if the signal is the power t^β.
fn power(name: &str) -> Option<f64> {
    name.strip_prefix("t^")
        .map(|b| b.parse().expect("numeric exponent"))
}

/// GL value at `t` with `n` steps; `caputo` subtracts f(0) first.
fn gl_at(op: Operation, f: fn(f64) -> f64, t: f64, n: usize, caputo: bool) -> f64 {
    let h = t / n as f64;
    let mut gl = GrunwaldLetnikov::new(op, h, 1, n + 1).unwrap();
    let f0 = if caputo { f(0.0) } else { 0.0 };
    let mut y = [0.0];
    for k in 0..=n {
        gl.step(&[f(k as f64 * h) - f0], &mut y).unwrap();
    }
    y[0]
}

#[test]
fn gl_weights_match_reference() {
    let truth = truth();
    let cases = truth["gl_weights"].as_array().unwrap();
    assert!(!cases.is_empty());
    for case in cases {
        let order = case["order"].as_f64().unwrap();
        let k = case["k"].as_u64().unwrap() as usize;
        let exact = case["w_f64"].as_f64().unwrap();
        let mut w = vec![0.0; k + 1];
        gl_weights(order, &mut w).unwrap();
        let rel = ((w[k] - exact) / exact).abs();
        assert!(
            rel < 1e-12,
            "order {order} k {k}: {} vs {exact} (rel {rel:e})",
            w[k]
        );
    }
}

/// Every RL integral, RL derivative and Caputo derivative of the table converges to its
/// 50-digit value with the order the Grünwald–Letnikov scheme has: 1, except where the
/// leading error term `(ν/2) h D^(ν+1) f` vanishes identically (f = t^β with β − ν a
/// non-positive integer), where the next term, `O(h^(1+β))`, leads.
#[test]
fn operators_converge_at_the_theoretical_order() {
    let truth = truth();
    let mut checked = 0;
    for case in truth["fractional_ops"].as_array().unwrap() {
        let name = case["f"].as_str().unwrap();
        let alpha = case["alpha"].as_f64().unwrap();
        let t = case["t"].as_f64().unwrap();
        let exact = case["value_f64"].as_f64().unwrap();
        let (op, caputo) = match case["op"].as_str().unwrap() {
            "rl_integral" => (Operation::Integral(alpha), false),
            "rl_derivative" => (Operation::Derivative(alpha), false),
            "caputo_derivative" => (Operation::Derivative(alpha), true),
            other => panic!("unknown op {other}"),
        };
        let f = signal(name);
        // Caputo of f: GL of f - f(0); for a power t^β with β > 0 it equals the RL value.
        let beta = power(name);
        if caputo && beta == Some(0.0) {
            // D^α of the zero signal is exactly zero.
            assert!(gl_at(op, f, t, 1000, true).abs() < 1e-15);
            assert!(exact.abs() < 1e-15);
            checked += 1;
            continue;
        }
        let nu = op.signed_order();
        let theory = match beta {
            Some(b) if (b - nu) <= 1e-12 && ((b - nu) - (b - nu).round()).abs() < 1e-12 => 1.0 + b,
            _ => 1.0,
        };
        let errors: Vec<f64> = [800usize, 1600, 3200]
            .iter()
            .map(|&n| (gl_at(op, f, t, n, caputo) - exact).abs())
            .collect();
        let observed = (errors[1] / errors[2]).log2();
        assert!(
            (observed - theory).abs() < 0.1,
            "{} of {name}, α = {alpha}, t = {t}: observed order {observed:.3}, theory {theory}, errors {errors:?}",
            case["op"]
        );
        // And the value itself is right to what first order allows at this h.
        assert!(
            errors[2] < 2e-3 * exact.abs().max(1.0),
            "{name}: error {}",
            errors[2]
        );
        checked += 1;
    }
    assert_eq!(checked, truth["fractional_ops"].as_array().unwrap().len());
}
