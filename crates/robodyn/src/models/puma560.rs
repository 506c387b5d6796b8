//! PUMA 560 link tables: the Robotics Toolbox "consensus" set (standard DH) and the
//! Armstrong–Khatib–Burdick set (modified DH). They are two different arms (REFERENCES.md
//! §3.1): every model name says which one it is.

/// The PUMA 560's maximum joint torques (N·m), joints 1–6: Armstrong, Khatib & Burdick,
/// "The explicit dynamic model and inertial parameters of the PUMA 560 arm", ICRA 1986,
/// Table 7 ("Maximum Torque"). The documented default of actuator saturation for every
/// PUMA 560 model of the catalog (the 3-joint models take the first three).
pub const TORQUE_LIMITS: [f64; 6] = [97.6, 186.4, 89.4, 24.2, 20.1, 21.3];

use alloc::vec;

use core::f64::consts::FRAC_PI_2;

use crate::chain::{DhConvention, DhLink, DhTable, SerialChain};
use crate::error::Result;

const DEG: f64 = core::f64::consts::PI / 180.0;

fn diag(x: f64, y: f64, z: f64) -> [[f64; 3]; 3] {
    [[x, 0.0, 0.0], [0.0, y, 0.0], [0.0, 0.0, z]]
}

/// The Robotics Toolbox `Puma560()` parameters (Corke & Armstrong-Hélouvry 1994 consensus of
/// AK&B 1986), standard DH, pedestal `d1 = 26.45 in`, motor inertia, gear ratios, viscous and
/// Coulomb friction, joint limits; gravity `−9.81 z₀`.
///
/// Not physically possible as published (see
/// [`SerialChain::physical_issues`](crate::chain::SerialChain::physical_issues)): link 1 is
/// massless (it carries only `Iyy = 0.35` about the column axis), and link 3's inertia about
/// its centre of mass has `Ixx + Izz = 0.0785 < Iyy = 0.086`, which no mass distribution has
/// (MuJoCo refuses to load it). The algorithms compute with it regardless.
pub fn rtb_consensus_table() -> DhTable {
    let l = |a, alpha, d| DhLink::revolute(a, alpha, d);
    DhTable {
        name: "puma560-rtb-6dof".into(),
        convention: DhConvention::Standard,
        gravity: [0.0, 0.0, -9.81],
        links: vec![
            l(0.0, FRAC_PI_2, 26.45 * 0.0254)
                .with_inertia(0.0, [0.0; 3], diag(0.0, 0.35, 0.0))
                .with_motor(200e-6, -62.6111, 1.48e-3, (0.395, -0.435))
                .with_limits(-160.0 * DEG, 160.0 * DEG),
            l(0.4318, 0.0, 0.0)
                .with_inertia(17.4, [-0.3638, 0.006, 0.2275], diag(0.13, 0.524, 0.539))
                .with_motor(200e-6, 107.815, 0.817e-3, (0.126, -0.071))
                .with_limits(-45.0 * DEG, 225.0 * DEG),
            l(0.0203, -FRAC_PI_2, 0.15005)
                .with_inertia(4.8, [-0.0203, -0.0141, 0.070], diag(0.066, 0.086, 0.0125))
                .with_motor(200e-6, -53.7063, 1.38e-3, (0.132, -0.105))
                .with_limits(-225.0 * DEG, 45.0 * DEG),
            l(0.0, FRAC_PI_2, 0.4318)
                .with_inertia(0.82, [0.0, 0.019, 0.0], diag(1.8e-3, 1.3e-3, 1.8e-3))
                .with_motor(33e-6, 76.0364, 71.2e-6, (11.2e-3, -16.9e-3))
                .with_limits(-110.0 * DEG, 170.0 * DEG),
            l(0.0, -FRAC_PI_2, 0.0)
                .with_inertia(0.34, [0.0; 3], diag(0.3e-3, 0.4e-3, 0.3e-3))
                .with_motor(33e-6, 71.923, 82.6e-6, (9.26e-3, -14.5e-3))
                .with_limits(-100.0 * DEG, 100.0 * DEG),
            l(0.0, 0.0, 0.0)
                .with_inertia(0.09, [0.0, 0.0, 0.032], diag(0.15e-3, 0.15e-3, 0.04e-3))
                .with_motor(33e-6, 76.686, 36.7e-6, (3.96e-3, -10.5e-3))
                .with_limits(-266.0 * DEG, 266.0 * DEG),
        ],
    }
}

/// The Armstrong–Khatib–Burdick (1986) link table as in the toolbox's `mdl_puma560akb`:
/// modified DH, AK&B's rotor inertias and gear ratios, no friction data; gravity `−9.81 z₀`.
///
/// Link 1 is massless (only `Izz = 0.35` about its axis), which
/// [`SerialChain::physical_issues`](crate::chain::SerialChain::physical_issues) reports.
pub fn akb_table() -> DhTable {
    let l = |a, alpha, d| DhLink::revolute(a, alpha, d);
    let no_friction = (0.0, 0.0);
    DhTable {
        name: "puma560-akb-mdh-6dof".into(),
        convention: DhConvention::Modified,
        gravity: [0.0, 0.0, -9.81],
        links: vec![
            l(0.0, 0.0, 0.0).with_inertia(0.0, [0.0; 3], diag(0.0, 0.0, 0.35)).with_motor(
                291e-6,
                -62.6111,
                0.0,
                no_friction,
            ),
            l(0.0, -FRAC_PI_2, 0.2435).with_inertia(17.4, [0.068, 0.006, -0.016], diag(0.13, 0.524, 0.539)).with_motor(
                409e-6,
                107.815,
                0.0,
                no_friction,
            ),
            l(0.4318, 0.0, -0.0934).with_inertia(4.8, [0.0, -0.070, 0.014], diag(0.066, 0.0125, 0.066)).with_motor(
                299e-6,
                -53.7063,
                0.0,
                no_friction,
            ),
            l(-0.0203, FRAC_PI_2, 0.4331)
                .with_inertia(0.82, [0.0, 0.0, -0.019], diag(1.8e-3, 1.8e-3, 1.3e-3))
                .with_motor(35e-6, 76.0364, 0.0, no_friction),
            l(0.0, -FRAC_PI_2, 0.0).with_inertia(0.34, [0.0; 3], diag(0.3e-3, 0.3e-3, 0.4e-3)).with_motor(
                35e-6,
                71.923,
                0.0,
                no_friction,
            ),
            l(0.0, FRAC_PI_2, 0.0).with_inertia(0.09, [0.0, 0.0, 0.032], diag(0.15e-3, 0.15e-3, 0.04e-3)).with_motor(
                35e-6,
                76.686,
                0.0,
                no_friction,
            ),
        ],
    }
}

/// `puma560-rtb-6dof`: the consensus PUMA 560, 6 joints, armature and friction.
///
/// # Errors
/// Never for the built-in table (kept fallible as every model constructor).
pub fn rtb_6dof() -> Result<SerialChain<6>> {
    rtb_consensus_table().to_chain()
}

/// `puma560-rtb-3dof-links123`: links 1–3 of the consensus PUMA only (links 4–6 and their
/// masses removed).
///
/// # Errors
/// As [`rtb_6dof`].
pub fn rtb_3dof_links123() -> Result<SerialChain<3>> {
    SerialChain::truncated(&rtb_6dof()?, "puma560-rtb-3dof-links123")
}

/// `puma560-rtb-3dof-wrist-locked`: joints 1–3 of the consensus PUMA with the wrist locked
/// at `q4 = q5 = q6 = 0` and links 4–6 lumped into link 3 (their motors dropped).
///
/// # Errors
/// As [`rtb_6dof`].
pub fn rtb_3dof_wrist_locked() -> Result<SerialChain<3>> {
    SerialChain::locked(&rtb_6dof()?, &[0.0; 3], "puma560-rtb-3dof-wrist-locked")
}

/// `puma560-akb-mdh-6dof`: the AK&B link table, 6 joints, armature (no friction data).
///
/// # Errors
/// As [`rtb_6dof`].
pub fn akb_mdh_6dof() -> Result<SerialChain<6>> {
    akb_table().to_chain()
}

/// `puma560-akb-mdh-3dof-wrist-locked`: the AK&B link table, joints 1–3, wrist locked at 0.
///
/// # Errors
/// As [`rtb_6dof`].
pub fn akb_mdh_3dof_wrist_locked() -> Result<SerialChain<3>> {
    SerialChain::locked(&akb_mdh_6dof()?, &[0.0; 3], "puma560-akb-mdh-3dof-wrist-locked")
}
