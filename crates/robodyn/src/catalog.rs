//! Built-in models by name, for callers that choose a model at run time.

use crate::error::{Result, RobodynError};
use crate::manipulator::Manipulator;
use crate::models::{AkbConstants, Puma560AkbExplicit, puma560, twolink};

/// A boxed model of any of the supported joint counts.
pub enum AnyModel {
    /// A 2-joint model.
    Dof2(Box<dyn Manipulator<2> + Send + Sync>),
    /// A 3-joint model.
    Dof3(Box<dyn Manipulator<3> + Send + Sync>),
    /// A 6-joint model.
    Dof6(Box<dyn Manipulator<6> + Send + Sync>),
}

impl AnyModel {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        match self {
            AnyModel::Dof2(_) => 2,
            AnyModel::Dof3(_) => 3,
            AnyModel::Dof6(_) => 6,
        }
    }

    /// The model's name.
    pub fn name(&self) -> &str {
        match self {
            AnyModel::Dof2(m) => m.name(),
            AnyModel::Dof3(m) => m.name(),
            AnyModel::Dof6(m) => m.name(),
        }
    }
}

impl core::fmt::Debug for AnyModel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "AnyModel({}, {} joints)", self.name(), self.dof())
    }
}

/// One entry of the catalog.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelInfo {
    /// Name accepted by [`model`].
    pub name: &'static str,
    /// Degrees of freedom.
    pub dof: usize,
    /// What the model is and which parameter set it uses.
    pub description: &'static str,
}

/// Every built-in model.
pub const MODELS: &[ModelInfo] = &[
    ModelInfo {
        name: Puma560AkbExplicit::NAME,
        dof: 3,
        description: "PUMA 560 joints 1-3, Armstrong-Khatib-Burdick 1986 explicit closed form, published constants, \
                      armature included, wrist at zero",
    },
    ModelInfo {
        name: "puma560-akb-explicit-toolbox-constants",
        dof: 3,
        description: "the same closed form with the constants fitted from the toolbox AK&B link table (I1, I3 differ)",
    },
    ModelInfo {
        name: "puma560-akb-mdh-6dof",
        dof: 6,
        description: "PUMA 560, AK&B 1986 link table (toolbox mdl_puma560akb), modified DH, armature, no friction data",
    },
    ModelInfo {
        name: "puma560-akb-mdh-3dof-wrist-locked",
        dof: 3,
        description: "the AK&B link table, joints 1-3, wrist locked at zero and lumped into link 3",
    },
    ModelInfo {
        name: "puma560-rtb-6dof",
        dof: 6,
        description: "PUMA 560, Robotics Toolbox Puma560() consensus parameters (Corke & Armstrong-Helouvry 1994), \
                      standard DH, armature, viscous and Coulomb friction",
    },
    ModelInfo {
        name: "puma560-rtb-3dof-links123",
        dof: 3,
        description: "the consensus PUMA 560, links 1-3 only (links 4-6 and their masses removed)",
    },
    ModelInfo {
        name: "puma560-rtb-3dof-wrist-locked",
        dof: 3,
        description: "the consensus PUMA 560, joints 1-3, wrist locked at zero and lumped into link 3",
    },
    ModelInfo {
        name: "twolink-planar-rods",
        dof: 2,
        description: "planar RR arm of uniform rods, l = (1.0, 0.8) m, m = (2.0, 1.5) kg, gravity -y",
    },
    ModelInfo {
        name: "twolink-feng2002",
        dof: 2,
        description: "the two-link benchmark of the NTSM/NFTSM lineage (Feng, Yu & Man 2002): point masses (0.5, 1.5) kg \
                      at (1.0, 0.8) m, rotor inertias 5 kg m^2, gravity -y",
    },
];

fn unknown(name: &str) -> RobodynError {
    RobodynError::UnknownModel {
        name: name.to_owned(),
        known: MODELS.iter().map(|m| m.name).collect::<Vec<_>>().join(", "),
    }
}

/// The built-in model called `name`, with its armature and friction.
///
/// # Errors
/// [`RobodynError::UnknownModel`] with the list of known names.
///
/// ```
/// let model = robodyn::catalog::model("puma560-rtb-6dof")?;
/// assert_eq!(model.dof(), 6);
/// # Ok::<(), robodyn::RobodynError>(())
/// ```
pub fn model(name: &str) -> Result<AnyModel> {
    model_with(name, false)
}

/// The built-in model called `name`; with `rigid`, its armature (reflected rotor inertia)
/// and friction are dropped.
///
/// # Errors
/// [`RobodynError::UnknownModel`] with the list of known names.
pub fn model_with(name: &str, rigid: bool) -> Result<AnyModel> {
    use puma560::{akb_mdh_3dof_wrist_locked, akb_mdh_6dof, rtb_3dof_links123, rtb_3dof_wrist_locked, rtb_6dof};
    let explicit = |constants: AkbConstants| {
        let constants = if rigid { constants.rigid() } else { constants };
        Puma560AkbExplicit { constants }
    };
    macro_rules! chain {
        ($variant:ident, $e:expr) => {{
            let c = $e?;
            Ok(AnyModel::$variant(Box::new(if rigid { c.rigid() } else { c })))
        }};
    }
    match name {
        Puma560AkbExplicit::NAME => Ok(AnyModel::Dof3(Box::new(explicit(AkbConstants::default())))),
        "puma560-akb-explicit-toolbox-constants" => {
            Ok(AnyModel::Dof3(Box::new(explicit(AkbConstants::toolbox_link_table()))))
        }
        "puma560-akb-mdh-6dof" => chain!(Dof6, akb_mdh_6dof()),
        "puma560-akb-mdh-3dof-wrist-locked" => chain!(Dof3, akb_mdh_3dof_wrist_locked()),
        "puma560-rtb-6dof" => chain!(Dof6, rtb_6dof()),
        "puma560-rtb-3dof-links123" => chain!(Dof3, rtb_3dof_links123()),
        "puma560-rtb-3dof-wrist-locked" => chain!(Dof3, rtb_3dof_wrist_locked()),
        "twolink-planar-rods" => chain!(Dof2, twolink::planar_rods()),
        "twolink-feng2002" => chain!(Dof2, twolink::feng2002()),
        _ => Err(unknown(name)),
    }
}
