//! Built-in manipulator models, each named after its parameter set.

mod puma560_akb_explicit;

pub use puma560_akb_explicit::{AkbConstants, Puma560AkbExplicit};
