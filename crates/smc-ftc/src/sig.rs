//! The signed power `sig(x)^p = |x|^p sgn(x)` and friends, element-wise.

#[cfg(not(feature = "std"))]
use num_traits::Float as _;

use robodyn::Vector;

/// `sig(x)^p = |x|^p · sgn(x)` for a scalar (±0 at 0 for `p > 0`).
#[inline]
pub fn sig(x: f64, p: f64) -> f64 {
    x.abs().powf(p).copysign(x)
}

/// Element-wise `sig(x)^p`.
#[inline]
pub fn sig_vec<const N: usize>(x: &Vector<N>, p: f64) -> Vector<N> {
    x.map(|v| sig(v, p))
}

/// Element-wise `|x|^p`.
#[inline]
pub fn abs_pow<const N: usize>(x: &Vector<N>, p: f64) -> Vector<N> {
    x.map(|v| v.abs().powf(p))
}
