//! Grünwald–Letnikov weights.
//!
//! The Grünwald–Letnikov approximation of the operator of order `ν` (a derivative for
//! `ν > 0`, an integral for `ν < 0`) with lower terminal 0 at `t_n = n h` is
//!
//! ```text
//! D^ν f(t_n) ≈ h^-ν Σ_{k=0}^{n} w_k f(t_{n-k}),   w_k = (-1)^k binom(ν, k)
//! ```
//!
//! The weights obey `w_0 = 1`, `w_k = w_{k-1} (1 - (ν + 1)/k)`, which this module uses.

use crate::error::{FracalError, Result};

/// Fills `out` with the first `out.len()` Grünwald–Letnikov weights of order `order`.
///
/// `order` is signed: `+α` for the derivative of order α, `-α` for the integral. The
/// recurrence loses about one ulp per step; at `k = 1e5` the relative error stays near 1e-13.
///
/// # Errors
/// [`FracalError::InvalidParameter`] if `order` is not finite.
///
/// ```
/// let mut w = [0.0; 4];
/// fracal::gl_weights(0.5, &mut w)?;
/// assert!((w[1] + 0.5).abs() < 1e-15);   // -ν
/// assert!((w[2] + 0.125).abs() < 1e-15); // ν(ν-1)/2
/// # Ok::<(), fracal::FracalError>(())
/// ```
pub fn gl_weights(order: f64, out: &mut [f64]) -> Result<()> {
    if !order.is_finite() {
        return Err(FracalError::InvalidParameter {
            name: "order",
            value: order,
            reason: "must be finite",
        });
    }
    let mut w = 1.0;
    for (k, slot) in out.iter_mut().enumerate() {
        if k > 0 {
            w *= 1.0 - (order + 1.0) / k as f64;
        }
        *slot = w;
    }
    Ok(())
}
