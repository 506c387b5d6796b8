//! smc-ftc from Python: a controller of any law from its `[controller]` table (a dict or TOML
//! text), on a catalog model, stepped with numpy arrays: close the loop around your own plant.

use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use robodyn::catalog::{self, Adjustments, AnyModel};
use robodyn::{Manipulator, Vector};
use serde::Deserialize;
use smc_ftc::reference::ReferenceSample;
use smc_ftc::{AnyController, Controller as _, ControllerSpec};

use crate::convert::{FtcError, error, to_toml};

type Boxed<const N: usize> = Box<dyn Manipulator<N> + Send + Sync>;

enum Any {
    Two(Box<AnyController<Boxed<2>, 2>>),
    Three(Box<AnyController<Boxed<3>, 3>>),
    Six(Box<AnyController<Boxed<6>, 6>>),
}

/// A sampled controller: `Controller(spec, model, ts)` with `spec` the `[controller]` table of a
/// scenario (a dict, or TOML text), `model` a catalog name (its nominal model), `ts` the
/// control period (s). `control(k, q, qd, q_ref, qd_ref, qdd_ref)` is the torque of sample `k`
/// (allocation-free in Rust; the same bits as the Rust controller).
#[pyclass(module = "fonftsm_ftc._native", unsendable)]
pub struct Controller {
    any: Any,
}

/// The entries of a 1-D float64 array as a vector of `N`.
fn vector<const N: usize>(a: &Bound<'_, PyArray1<f64>>, what: &str) -> PyResult<Vector<N>> {
    // SAFETY: the GIL is held and the entries are copied out at once, before any Python code
    // (or another thread of this module) can run; this skips the borrow registry of
    // `PyReadonlyArray`, most of a call's overhead.
    let s = unsafe { a.as_slice() }.map_err(|e| FtcError::new_err(format!("`{what}`: {e}")))?;
    if s.len() != N {
        return Err(FtcError::new_err(format!("`{what}` has {} entries, the controller {N} joints", s.len())));
    }
    Ok(Vector::<N>::from_column_slice(s))
}

#[pymethods]
impl Controller {
    #[new]
    fn new(spec: &Bound<'_, PyAny>, model: &str, ts: f64) -> PyResult<Self> {
        let table = match spec.extract::<String>() {
            Ok(text) => toml::from_str::<toml::Value>(&text).map_err(error)?,
            Err(_) => to_toml(spec)?,
        };
        let spec = ControllerSpec::deserialize(table).map_err(error)?;
        let any = match catalog::build(model, &Adjustments::default()).map_err(error)? {
            AnyModel::Dof2(m) => Any::Two(Box::new(spec.build::<_, 2>(m, ts).map_err(error)?)),
            AnyModel::Dof3(m) => Any::Three(Box::new(spec.build::<_, 3>(m, ts).map_err(error)?)),
            AnyModel::Dof6(m) => Any::Six(Box::new(spec.build::<_, 6>(m, ts).map_err(error)?)),
        };
        Ok(Self { any })
    }

    /// The law's name with its configuration.
    #[getter]
    fn name(&self) -> String {
        match &self.any {
            Any::Two(c) => c.name().to_owned(),
            Any::Three(c) => c.name().to_owned(),
            Any::Six(c) => c.name().to_owned(),
        }
    }

    /// The torque (N·m) of sample `k` at the measured `q`, `qd` and the reference.
    #[allow(clippy::too_many_arguments)]
    fn control<'py>(
        &mut self,
        py: Python<'py>,
        k: u64,
        q: &Bound<'py, PyArray1<f64>>,
        qd: &Bound<'py, PyArray1<f64>>,
        q_ref: &Bound<'py, PyArray1<f64>>,
        qd_ref: &Bound<'py, PyArray1<f64>>,
        qdd_ref: &Bound<'py, PyArray1<f64>>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        macro_rules! step {
            ($c:expr, $n:literal) => {{
                let r = ReferenceSample::<$n> {
                    q: vector(q_ref, "q_ref")?,
                    qd: vector(qd_ref, "qd_ref")?,
                    qdd: vector(qdd_ref, "qdd_ref")?,
                };
                let tau = $c.control(k, &vector(q, "q")?, &vector(qd, "qd")?, &r).map_err(error)?;
                PyArray1::from_slice(py, tau.as_slice())
            }};
        }
        Ok(match &mut self.any {
            Any::Two(c) => step!(c, 2),
            Any::Three(c) => step!(c, 3),
            Any::Six(c) => step!(c, 6),
        })
    }
}

/// Three arrays: a reference's `(q_d, q̇_d, q̈_d)`.
type Sample<'py> = (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>);

/// The paper's 3-joint reference (§6.1) at `t` (s): `(q_d, q̇_d, q̈_d)`.
#[pyfunction]
pub fn reference_paper<'py>(py: Python<'py>, t: f64) -> PyResult<Sample<'py>> {
    use smc_ftc::reference::{PaperTrajectory3, Trajectory};
    if !t.is_finite() {
        return Err(FtcError::new_err(format!("t = {t:?}: must be finite")));
    }
    let r = PaperTrajectory3::default().sample(t);
    Ok((
        PyArray1::from_slice(py, r.q.as_slice()),
        PyArray1::from_slice(py, r.qd.as_slice()),
        PyArray1::from_slice(py, r.qdd.as_slice()),
    ))
}
