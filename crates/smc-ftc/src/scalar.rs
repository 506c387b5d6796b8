//! The float type a law computes in: `f64` (the default) or `f32`, for a single-precision
//! FPU (a Cortex-M4F, where every `f64` operation is a library call).
//!
//! A law generic over [`Scalar`] keeps the [`Controller`](crate::Controller) interface in
//! `f64` (states, references and torques) and computes its surface, fractional operators and
//! torque in `T`; slow integrators (the adaptive estimates) and the nominal model stay `f64`.

use nalgebra::SVector;

mod sealed {
    pub trait Sealed {}
    impl Sealed for f32 {}
    impl Sealed for f64 {}
}

/// The float type of a law's control path, as a configuration names it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "snake_case"))]
pub enum Precision {
    /// Double precision (the default).
    #[default]
    F64,
    /// Single precision: for an FPU without `f64` (measured in `docs/embedded.md`).
    F32,
}

impl Precision {
    /// `true` for the default, [`Precision::F64`] (a configuration leaves it out).
    pub fn is_default(&self) -> bool {
        *self == Precision::F64
    }
}

/// A float type of a law's control path: `f64` or `f32` (sealed).
pub trait Scalar: fracal::Real + nalgebra::RealField + sealed::Sealed {
    /// The configuration's name of this type.
    const PRECISION: Precision;

    /// `x` as a slice of this type, when it is one (`f64`): a law's memory is exposed as
    /// `f64` only in double precision.
    fn memory(x: &[f64]) -> Option<&[Self]>;

    /// [`memory`](Self::memory), to overwrite.
    fn memory_mut(x: &mut [f64]) -> Option<&mut [Self]>;
}

impl Scalar for f64 {
    const PRECISION: Precision = Precision::F64;

    fn memory(x: &[f64]) -> Option<&[f64]> {
        Some(x)
    }

    fn memory_mut(x: &mut [f64]) -> Option<&mut [f64]> {
        Some(x)
    }
}

impl Scalar for f32 {
    const PRECISION: Precision = Precision::F32;

    fn memory(_: &[f64]) -> Option<&[f32]> {
        None
    }

    fn memory_mut(_: &mut [f64]) -> Option<&mut [f32]> {
        None
    }
}

/// `v` rounded to `T` entry by entry.
pub(crate) fn narrow<T: Scalar, const N: usize>(v: &SVector<f64, N>) -> SVector<T, N> {
    v.map(T::narrow)
}

/// `v` in `f64` (exact).
pub(crate) fn widen<T: Scalar, const N: usize>(v: &SVector<T, N>) -> SVector<f64, N> {
    v.map(fracal::Real::widen)
}
