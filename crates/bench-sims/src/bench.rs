//! Micro-benchmarks behind `cargo xtask bench`: nanoseconds per operation, measured in one
//! run so that figures can be compared as ratios (the machine is shared and noisy).

use std::hint::black_box;
use std::time::Instant;

use fracal::{Backend, Method, Operation, Operator, OperatorSpec, StreamingOperator};
use serde::Serialize;

/// One benchmark result.
#[derive(Debug, Clone, Serialize)]
pub struct Row {
    /// `crate/backend-or-algorithm/operation-or-model`.
    pub name: String,
    /// Median wall time of one operation (ns).
    pub ns_per_op: f64,
    /// History length (samples) for the fractional rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub history: Option<usize>,
    /// Memory per channel (bytes) for the fractional rows.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bytes_per_channel: Option<usize>,
    /// Exponential modes of an SOE history.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub modes: Option<usize>,
}

/// Median of `repeats` timings of `ops` calls of `f`, in ns per call.
pub fn time_per_op(repeats: usize, ops: usize, mut f: impl FnMut()) -> f64 {
    let mut samples: Vec<f64> = (0..repeats.max(1))
        .map(|_| {
            let start = Instant::now();
            for _ in 0..ops {
                f();
            }
            start.elapsed().as_secs_f64() * 1e9 / ops.max(1) as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[samples.len() / 2]
}

/// The history lengths of the fractional benchmarks.
pub const HISTORIES: [usize; 4] = [1_000, 10_000, 100_000, 1_000_000];
/// Horizon (samples) the SOE history is fitted for: 10⁷ steps.
pub const SOE_HORIZON: usize = 10_000_000;

fn stream_row(
    backend_name: &str,
    op_name: &str,
    operation: Operation,
    backend: Backend,
    history: usize,
) -> Result<Row, String> {
    let capacity = if matches!(backend, Backend::Full) {
        history + 4096
    } else {
        SOE_HORIZON
    };
    let spec = OperatorSpec::new(operation, 1e-3, 1, capacity)
        .with_method(Method::GrunwaldLetnikov)
        .with_backend(backend);
    let Operator::Stream(mut s) = spec.build().map_err(|e| e.to_string())? else {
        return Err("not a stream".into());
    };
    for k in 0..history {
        s.push(&[(k as f64 * 1e-3).sin()]).map_err(|e| e.to_string())?;
    }
    // Steps at this history length: few for the O(n) backend, many for the O(1) one.
    let ops = if matches!(backend, Backend::Full) {
        (2_000_000 / history).clamp(4, 1000)
    } else {
        2000
    };
    let repeats = 5;
    // Each timing consumes `ops` samples; stay within the capacity.
    let mut y = [0.0];
    let mut k = history;
    let ns = time_per_op(repeats, ops, || {
        let x = [(k as f64 * 1e-3).sin()];
        k += 1;
        if s.step(black_box(&x), &mut y).is_ok() {
            black_box(y[0]);
        }
    });
    Ok(Row {
        name: format!("fracal/{backend_name}/{op_name}"),
        ns_per_op: ns,
        history: Some(history),
        bytes_per_channel: Some(if matches!(backend, Backend::Full) {
            8 * history
        } else {
            s.bytes_per_channel()
        }),
        modes: (!matches!(backend, Backend::Full)).then(|| s.modes()),
    })
}

/// The fracal benchmarks: ns per step per channel, full against SOE (ε = 1e-12, fitted for
/// 10⁷ steps), for the GL integral and derivative at each history length.
///
/// # Errors
/// A failure to build an operator (a bug).
pub fn fracal_rows() -> Result<Vec<Row>, String> {
    let mut rows = Vec::new();
    for (op_name, operation) in [
        ("integral", Operation::Integral(0.5)),
        ("derivative", Operation::Derivative(0.5)),
    ] {
        for &history in &HISTORIES {
            rows.push(stream_row("full", op_name, operation, Backend::Full, history)?);
            rows.push(stream_row("soe", op_name, operation, Backend::SOE_DEFAULT, history)?);
        }
    }
    Ok(rows)
}
