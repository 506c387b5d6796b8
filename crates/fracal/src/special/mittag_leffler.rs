//! The two-parameter Mittag-Leffler function.

use num_complex::Complex64;

use crate::error::{FracalError, Result};

/// `E_{α,β}(z) = Σ_k z^k / Γ(α k + β)` for complex `z`, `α > 0`, real `β`.
///
/// Evaluated by Garrappa's optimal-parabolic-contour algorithm (SIAM J. Numer. Anal. 53(3),
/// 2015) through the `mittagleffler` crate, which meets `|E − Ê| / (1 + |E|) ≤ 1e-14` on the
/// project's 50-digit reference values (worst measured 1.2e-15). A plain power series is
/// wrong for `z` below about −5; this is not one.
///
/// # Errors
/// [`FracalError::InvalidParameter`] for `α ≤ 0` or a non-finite argument;
/// [`FracalError::NotComputable`] if the algorithm cannot evaluate this `(α, β, z)`.
///
/// ```
/// use num_complex::Complex64;
/// // E_{1,1}(z) = exp(z).
/// let e = fracal::mittag_leffler(1.0, 1.0, Complex64::new(-2.0, 0.0))?;
/// assert!((e.re - (-2.0f64).exp()).abs() < 1e-15);
/// # Ok::<(), fracal::FracalError>(())
/// ```
pub fn mittag_leffler(alpha: f64, beta: f64, z: Complex64) -> Result<Complex64> {
    use mittagleffler::MittagLeffler;
    if !(alpha.is_finite() && alpha > 0.0) {
        return Err(FracalError::InvalidParameter {
            name: "alpha",
            value: alpha,
            reason: "must be finite and > 0",
        });
    }
    for (name, value) in [("beta", beta), ("z.re", z.re), ("z.im", z.im)] {
        if !value.is_finite() {
            return Err(FracalError::InvalidParameter {
                name,
                value,
                reason: "must be finite",
            });
        }
    }
    z.mittag_leffler(alpha, beta)
        .filter(|v| v.re.is_finite() && v.im.is_finite())
        .ok_or(FracalError::NotComputable {
            what: "Mittag-Leffler function",
        })
}

/// `E_{α,β}(x)` for real `x`: the real part of [`mittag_leffler`] (the imaginary part is zero
/// up to rounding).
///
/// # Errors
/// As [`mittag_leffler`].
pub fn mittag_leffler_real(alpha: f64, beta: f64, x: f64) -> Result<f64> {
    mittag_leffler(alpha, beta, Complex64::new(x, 0.0)).map(|v| v.re)
}
