//! Two-link planar arms (joint axes along the base z, motion in the x–y plane, gravity
//! along −y).

use alloc::vec;

use crate::chain::{DhConvention, DhLink, DhTable, SerialChain};
use crate::error::Result;

/// `twolink-planar-rods`: uniform rods `l1 = 1.0 m`, `l2 = 0.8 m`, `m1 = 2.0 kg`,
/// `m2 = 1.5 kg`, centres at mid-rod, `I_zz = m l²/12`; no motors, no friction.
///
/// # Errors
/// Never for the built-in table.
pub fn planar_rods() -> Result<SerialChain<2>> {
    let rod = |l: f64, m: f64| {
        let i = m * l * l / 12.0;
        DhLink::revolute(l, 0.0, 0.0).with_inertia(
            m,
            [-l / 2.0, 0.0, 0.0],
            [[0.0, 0.0, 0.0], [0.0, i, 0.0], [0.0, 0.0, i]],
        )
    };
    DhTable {
        name: "twolink-planar-rods".into(),
        convention: DhConvention::Standard,
        gravity: [0.0, -9.81, 0.0],
        links: vec![rod(1.0, 2.0), rod(0.8, 1.5)],
    }
    .to_chain()
}

/// `twolink-feng2002`: the two-link benchmark of the NTSM/NFTSM lineage (Feng, Yu & Man
/// 2002; REFERENCES.md §2.4): point masses `m1 = 0.5 kg`, `m2 = 1.5 kg` at `r1 = 1 m`,
/// `r2 = 0.8 m`, and `J1 = J2 = 5 kg·m²` on the diagonal of `M` (as rotor inertias):
///
/// ```text
/// M = [(m1+m2) r1² + m2 r2² + 2 m2 r1 r2 c2 + J1,  m2 r2² + m2 r1 r2 c2;  ·,  m2 r2² + J2]
/// G = [(m1+m2) r1 g c1 + m2 r2 g c12,  m2 r2 g c12]
/// ```
///
/// # Errors
/// Never for the built-in table.
pub fn feng2002() -> Result<SerialChain<2>> {
    let point = |r: f64, m: f64, j: f64| {
        DhLink::revolute(r, 0.0, 0.0).with_inertia(m, [0.0; 3], [[0.0; 3]; 3]).with_motor(j, 1.0, 0.0, (0.0, 0.0))
    };
    DhTable {
        name: "twolink-feng2002".into(),
        convention: DhConvention::Standard,
        gravity: [0.0, -9.81, 0.0],
        links: vec![point(1.0, 0.5, 5.0), point(0.8, 1.5, 5.0)],
    }
    .to_chain()
}
