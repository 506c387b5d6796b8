//! FONFTSM-FTC: fractional-order non-singular fast terminal sliding mode fault-tolerant
//! control (the paper's §4), as NOTES.md reads eqs. (14) and (18)–(23).

mod adaptive;
mod config;
mod law;

pub use config::{AdaptiveModification, FonftsmConfig, ReachingLaw, SurfaceDerivative};
pub use law::FonftsmFtc;
