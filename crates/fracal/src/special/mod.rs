//! Special functions: Gamma, log-Gamma and Mittag-Leffler.

mod gamma;
mod mittag_leffler;

pub(crate) use gamma::stirling_correction;
pub use gamma::{gamma, ln_gamma};
pub use mittag_leffler::{mittag_leffler, mittag_leffler_real};
