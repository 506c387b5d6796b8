//! Physical plausibility of a chain's bodies: what a simulator such as MuJoCo refuses, found
//! and reported rather than rejected (published parameter sets have such bodies).

use alloc::string::String;
use alloc::vec::Vec;

use super::SerialChain;

/// A body whose parameters are computable but not physically possible.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum PhysicalIssue {
    /// The body has zero mass (any inertia it carries is then not a rigid body's; link 1 of
    /// both PUMA 560 tables models only the rotating column about its axis this way).
    ZeroMass {
        /// Body name.
        body: String,
    },
    /// The principal moments about the centre of mass break the triangle inequality
    /// `I_a ≤ I_b + I_c` (no mass distribution has them).
    TriangleInequality {
        /// Body name.
        body: String,
        /// The principal moments (kg·m²), ascending.
        moments: [f64; 3],
    },
}

impl core::fmt::Display for PhysicalIssue {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            PhysicalIssue::ZeroMass { body } => write!(f, "body `{body}` has zero mass"),
            PhysicalIssue::TriangleInequality { body, moments } => write!(
                f,
                "body `{body}`: principal moments {moments:?} kg m² about the centre of mass break the triangle \
                 inequality ({} > {} + {})",
                moments[2], moments[0], moments[1]
            ),
        }
    }
}

impl<const N: usize> SerialChain<N> {
    /// Every physically impossible body of the chain: zero masses and rotational inertias
    /// about the centre of mass whose principal moments break the triangle inequality
    /// (tolerance 1e-9 of the body's inertia about its frame origin). The algorithms still work on such chains; a
    /// model built for simulation should have none.
    pub fn physical_issues(&self) -> Vec<PhysicalIssue> {
        let mut issues = Vec::new();
        for b in self.bodies() {
            if b.inertia.m <= 0.0 {
                issues.push(PhysicalIssue::ZeroMass { body: b.name.clone() });
                continue;
            }
            let ic = b.inertia.inertia_about_com();
            let mut m: Vec<f64> = ic.symmetric_eigenvalues().iter().copied().collect();
            m.sort_by(f64::total_cmp);
            let moments = [m[0], m[1], m[2]];
            // At the scale of the inertia about the body origin: a point mass has I_com = 0
            // up to the rounding of the parallel-axis terms.
            let scale = b.inertia.io.abs().max().max(moments[2].abs()).max(1e-12);
            if moments[2] > moments[0] + moments[1] + 1e-9 * scale {
                issues.push(PhysicalIssue::TriangleInequality { body: b.name.clone(), moments });
            }
        }
        issues
    }
}
