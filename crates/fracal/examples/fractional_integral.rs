//! The half-integral of a sampled signal, streamed sample by sample, against its closed form.
//!
//! `f(t) = t³` has `D^{-α} f(t) = Γ(4) / Γ(4 + α) · t^{3+α}`. Each method of fracal streams it at
//! `h = 1e-3` over 2 s with a full history and with the constant-cost sum-of-exponentials
//! history; the example prints the error at `t = 2` and how it falls when `h` is halved (the
//! method's order), and fails if a method misses its order.
//!
//! ```sh
//! cargo run -p fracal --example fractional_integral
//! ```
#![allow(clippy::print_stdout)] // an example prints its results

use fracal::{Backend, FracalError, Method, Operation, OperatorSpec, StreamingOperator, gamma};

/// `D^{-α} t³` at `t`.
fn exact(alpha: f64, t: f64) -> f64 {
    gamma(4.0) / gamma(4.0 + alpha) * t.powf(3.0 + alpha)
}

/// The operator's value at `t_end` after streaming `f(k h)`, k = 0 … t_end / h.
fn streamed(method: Method, backend: Backend, alpha: f64, h: f64, t_end: f64) -> Result<f64, FracalError> {
    let mut op =
        OperatorSpec::new(Operation::Integral(alpha), h, 1).with_method(method).with_backend(backend).build()?;
    let n = (t_end / h).round() as u64;
    let mut y = [0.0];
    for k in 0..=n {
        let t = k as f64 * h;
        op.step(&[t * t * t], &mut y)?;
    }
    Ok(y[0])
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (alpha, t_end) = (0.5, 2.0);
    let want = exact(alpha, t_end);
    println!("D^-{alpha} t³ at t = {t_end}: exact {want:.12}");
    println!("| method | history | error (h = 1e-3) | error (h = 5e-4) | observed order | expected |");
    println!("|---|---|---|---|---|---|");
    // (method, the order it reaches on this smooth signal)
    let methods =
        [(Method::GrunwaldLetnikov, 1.0), (Method::Rectangle, 1.0), (Method::Trapezoid, 2.0), (Method::Quadratic, 3.0)];
    let mut missed = Vec::new();
    for (method, order) in methods {
        for (name, backend) in [("full", Backend::full(4_001)), ("SOE", Backend::SOE_DEFAULT)] {
            let e1 = (streamed(method, backend, alpha, 1e-3, t_end)? - want).abs();
            let e2 = (streamed(method, backend, alpha, 5e-4, t_end)? - want).abs();
            let observed = (e1 / e2).log2();
            println!("| {method:?} | {name} | {e1:.3e} | {e2:.3e} | {observed:.2} | {order} |");
            // The SOE history's own error (1e-12 relative) floors the third-order rule.
            if name == "full" && (observed - order).abs() > 0.3 {
                missed.push(format!("{method:?}: order {observed:.2}, expected {order}"));
            }
        }
    }
    if missed.is_empty() { Ok(()) } else { Err(missed.join("; ").into()) }
}

#[cfg(test)]
mod tests {
    /// `cargo test` runs the example (its `[[example]]` has `test = true`): CI checks it so.
    #[test]
    fn the_example_succeeds() {
        assert!(super::main().is_ok());
    }
}
