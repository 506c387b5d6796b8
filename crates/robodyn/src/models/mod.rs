//! Built-in manipulator models, each named after its parameter set.

pub mod puma560;
mod puma560_akb_explicit;
pub mod twolink;

pub use puma560_akb_explicit::{AkbConstants, Puma560AkbExplicit};
