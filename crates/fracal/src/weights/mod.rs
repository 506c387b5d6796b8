//! Quadrature weights of the discrete operators.
//!
//! Every method in this crate computes `h^ν Σ_m ω_m f_{n−m}` (plus, for product-integration
//! rules, a correction on the first samples). This module computes the `ω_m` accurately for
//! every lag `m`, including `m = 10⁷` where textbook difference formulas cancel.

mod gl;
mod product;

pub(crate) use gl::{gl_soe_density, gl_weight_unchecked};
pub use gl::{gl_weight, gl_weights};
pub(crate) use product::{Interp, ProductRule};
