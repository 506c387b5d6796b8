//! Shared helpers of the fracal tests.
#![allow(dead_code)]

use fracal::{Backend, Method, Operation, OperatorSpec, StreamingOperator};
use serde_json::Value;

/// Loads a reference file from the crate's `tests/data/` directory (shipped in the package).
pub fn reference(name: &str) -> Value {
    let path = format!("{}/tests/data/{name}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    serde_json::from_str(&text).expect("reference file is valid JSON")
}

/// Runs a one-channel operator over `f(t_k)`, `k = 0 ..= n`, and returns the last output.
pub fn last_value(op: Operation, method: Method, backend: Backend, f: &dyn Fn(f64) -> f64, t: f64, n: usize) -> f64 {
    let h = t / n as f64;
    let mut s = OperatorSpec::new(op, h, 1)
        .with_backend(Backend::full(n + 1))
        .with_method(method)
        .with_backend(backend)
        .build()
        .unwrap();
    let mut y = [0.0];
    for k in 0..=n {
        s.step(&[f(k as f64 * h)], &mut y).unwrap();
    }
    y[0]
}

/// Runs a multi-channel operator over a whole signal and returns every output.
pub fn run(spec: OperatorSpec, signal: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let mut s = spec.build().unwrap();
    signal
        .iter()
        .map(|x| {
            let mut y = vec![0.0; x.len()];
            s.step(x, &mut y).unwrap();
            y
        })
        .collect()
}
