//! Sum-of-exponentials (SOE) approximation of a weight sequence for old lags.
//!
//! Every weight sequence this crate compresses has an integral representation
//! `ω_m = ∫ a(s) e^{−e^s m} ds` over the real line (Beylkin–Monzón style): for the product
//! rules it comes from `u^p = (1/Γ(−p)) ∫ e^{−p s − e^s u} ds`, for Grünwald–Letnikov from the
//! Beta-integral form of `Γ(k − ν)/Γ(k + 1)`. The trapezoidal rule in `s` converges
//! geometrically for such integrands, so
//!
//! ```text
//! ω_m ≈ c_0 + Σ_i c_i e^{−λ_i m},   λ_i = e^{s_i},  s_i = s' + i Δs,   m ≥ n0
//! ```
//!
//! The nodes below `s'` (where `λ N ≲ ε^{1/(1−p)}`) are lumped into one constant mode `c_0`
//! (their `e^{−λ m}` is 1 to within ε over the horizon `N`); the nodes above
//! `s_hi = ln((ln(1/ε) + 10)/n0)` are dropped (they have decayed before lag `n0`). `Δs` is
//! reduced until the approximation meets the tolerance at every tested lag.

use crate::error::{FracalError, Result};

/// A fitted sum of exponentials for lags `m ≥ n0`.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Modes {
    /// Constant mode `c_0` (λ = 0).
    pub constant: f64,
    /// Rates `λ_i` (per lag).
    pub lambda: Vec<f64>,
    /// Coefficients `c_i`.
    pub coef: Vec<f64>,
    /// Largest relative error measured on the test lags.
    pub achieved: f64,
}

impl Modes {
    /// `c_0 + Σ c_i e^{−λ_i m}`.
    pub(crate) fn eval(&self, m: f64) -> f64 {
        self.constant
            + self
                .lambda
                .iter()
                .zip(&self.coef)
                .map(|(l, c)| c * (-l * m).exp())
                .sum::<f64>()
    }
}

/// What to fit: the density `a(s)`, its decay exponent `p` (`a(s) ~ e^{−p s}` as
/// `s → −∞`, `p < 0`) and the exact weights for verification.
pub(crate) struct Target<'a> {
    pub density: &'a dyn Fn(f64) -> f64,
    pub exponent: f64,
    pub exact: &'a dyn Fn(usize) -> f64,
}

fn test_lags(n0: usize, horizon: u64) -> Vec<usize> {
    // The horizon is at most 2^53 (checked by the caller), so it fits usize and f64 exactly.
    let horizon = usize::try_from(horizon).unwrap_or(usize::MAX);
    let mut lags: Vec<usize> = (n0..(n0 + 64).min(horizon.saturating_add(1))).collect();
    if horizon > n0 {
        let (a, b) = ((n0 as f64).ln(), (horizon as f64).ln());
        for i in 0..=240 {
            lags.push(((a + (b - a) * f64::from(i) / 240.0).exp().round() as usize).clamp(n0, horizon));
        }
    }
    lags.sort_unstable();
    lags.dedup();
    lags
}

fn build(target: &Target<'_>, n0: usize, horizon: u64, tol: f64, ds: f64) -> Modes {
    let p = target.exponent;
    let delta = (0.1 * tol).powf(1.0 / (1.0 - p));
    let s_lump = (delta / horizon.max(1) as f64).ln();
    let s_hi = (((1.0 / tol).ln() + 10.0) / n0 as f64).ln();
    // Lumped nodes s' − j Δs, j = 1, 2, …: geometric decay like e^{−p s}.
    let mut constant = 0.0;
    for j in 1..100_000 {
        let a = ds * (target.density)(s_lump - f64::from(j) * ds);
        constant += a;
        if a.abs() <= 1e-20 * constant.abs() {
            break;
        }
    }
    let mut lambda = Vec::new();
    let mut coef = Vec::new();
    let mut s = s_lump;
    while s <= s_hi {
        lambda.push(s.exp());
        coef.push(ds * (target.density)(s));
        s += ds;
    }
    Modes {
        constant,
        lambda,
        coef,
        achieved: f64::INFINITY,
    }
}

/// Fits the weights of lags `n0 ..= horizon` to relative tolerance `tol`.
///
/// # Errors
/// [`FracalError::SoeTolerance`] if even a fine node spacing does not reach `tol` (for
/// instance a tolerance near machine precision).
pub(crate) fn fit(target: &Target<'_>, n0: usize, horizon: u64, tol: f64) -> Result<Modes> {
    let lags = test_lags(n0, horizon);
    let exact: Vec<f64> = lags.iter().map(|&m| (target.exact)(m)).collect();
    let mut best = f64::INFINITY;
    let mut ds = 0.6;
    while ds > 0.04 {
        let mut modes = build(target, n0, horizon, tol, ds);
        let worst = lags
            .iter()
            .zip(&exact)
            .map(|(&m, &w)| ((modes.eval(m as f64) - w) / w).abs())
            .fold(0.0, f64::max);
        best = best.min(worst);
        if worst <= tol {
            modes.achieved = worst;
            return Ok(modes);
        }
        ds *= 0.85;
    }
    Err(FracalError::SoeTolerance {
        tolerance: tol,
        achieved: best,
    })
}
