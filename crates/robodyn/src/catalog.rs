//! Built-in models by name, for callers that choose a model at run time.

use crate::error::{Result, RobodynError};
use crate::manipulator::Manipulator;
use crate::models::Puma560AkbExplicit;

/// A boxed model of any of the supported joint counts.
pub enum AnyModel {
    /// A 3-joint model.
    Dof3(Box<dyn Manipulator<3> + Send + Sync>),
}

impl AnyModel {
    /// Degrees of freedom.
    pub fn dof(&self) -> usize {
        match self {
            AnyModel::Dof3(_) => 3,
        }
    }
}

impl core::fmt::Debug for AnyModel {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            AnyModel::Dof3(m) => write!(f, "AnyModel::Dof3({})", m.name()),
        }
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
pub const MODELS: &[ModelInfo] = &[ModelInfo {
    name: Puma560AkbExplicit::NAME,
    dof: 3,
    description: "PUMA 560 joints 1-3, Armstrong-Khatib-Burdick 1986 explicit closed form, \
                  published constants, armature included, wrist at zero",
}];

/// The built-in model called `name`.
///
/// # Errors
/// [`RobodynError::UnknownModel`] with the list of known names.
///
/// ```
/// let model = robodyn::catalog::model("puma560-akb-explicit")?;
/// assert_eq!(model.dof(), 3);
/// # Ok::<(), robodyn::RobodynError>(())
/// ```
pub fn model(name: &str) -> Result<AnyModel> {
    match name {
        Puma560AkbExplicit::NAME => Ok(AnyModel::Dof3(Box::new(Puma560AkbExplicit::new()))),
        _ => Err(RobodynError::UnknownModel {
            name: name.to_owned(),
            known: MODELS.iter().map(|m| m.name).collect::<Vec<_>>().join(", "),
        }),
    }
}
