//! The signed power `sig(x)^p = |x|^p sgn(x)` and friends, element-wise.

use nalgebra::SVector;
use num_traits::Float;

/// `sig(x)^p = |x|^p · sgn(x)` for a scalar (±0 at 0 for `p > 0`), in `f64` or `f32`.
#[inline]
pub fn sig<T: Float>(x: T, p: T) -> T {
    x.abs().powf(p).copysign(x)
}

/// Element-wise `sig(x)^p`.
#[inline]
pub fn sig_vec<T: Float + nalgebra::Scalar, const N: usize>(x: &SVector<T, N>, p: T) -> SVector<T, N> {
    x.map(|v| sig(v, p))
}

/// Element-wise `|x|^p`.
#[inline]
pub fn abs_pow<T: Float + nalgebra::Scalar, const N: usize>(x: &SVector<T, N>, p: T) -> SVector<T, N> {
    x.map(|v| v.abs().powf(p))
}
