//! # fracal — streaming fractional calculus
//!
//! Fractional derivatives and integrals of order α > 0 with lower terminal 0, evaluated
//! sample by sample over vector signals, as a controller needs them: each new sample of the
//! signal gives the operator's value at that instant.
//!
//! * [`GrunwaldLetnikov`]: the Grünwald–Letnikov scheme with the full history (exact direct
//!   sum), first order in `h`, for the Riemann–Liouville derivative `D^α` and integral `D^-α`.
//! * [`StreamingOperator`]: the interface every method implements; [`OperatorSpec`] builds one
//!   from plain data, so that a caller (a controller, a CLI) can pick the method at run time.
//! * [`gl_weights`]: the Grünwald–Letnikov weights `(-1)^k binom(ν, k)`.
//!
//! ## Example
//!
//! The Riemann–Liouville derivative of order 1/2 of `f(t) = t` is `2 sqrt(t/π)`:
//!
//! ```
//! use fracal::{Operation, OperatorSpec};
//!
//! let h = 1e-3;
//! let mut op = OperatorSpec::new(Operation::Derivative(0.5), h, 1, 1001).build()?;
//! let mut y = [0.0];
//! for k in 0..=1000 {
//!     op.step(&[k as f64 * h], &mut y)?;
//! }
//! let exact = 2.0 * (1.0 / std::f64::consts::PI).sqrt();
//! assert!((y[0] - exact).abs() < 1e-3); // first order: error ≈ 0.3 h here
//! # Ok::<(), fracal::FracalError>(())
//! ```

mod error;
mod gl;
mod operator;
mod spec;
mod weights;

pub use error::{FracalError, Result};
pub use gl::GrunwaldLetnikov;
pub use operator::{Operation, StreamingOperator};
pub use spec::{Backend, Method, OperatorSpec};
pub use weights::gl_weights;

/// The README examples, compiled and run as doctests.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
struct ReadmeDoctests;
