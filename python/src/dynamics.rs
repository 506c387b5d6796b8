//! robodyn from Python: a model of the catalog or a URDF file; M(q), C(q, q̇) q̇ + g(q), g(q),
//! inverse and forward dynamics on numpy arrays, one state `(N,)` or a batch of rows `(n, N)`.

use numpy::{PyArray1, PyArray2, PyArray3, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use robodyn::catalog::{self, Adjustments, AnyModel};
use robodyn::{Manipulator, Vector};

use crate::convert::{FtcError, error};

/// A manipulator model: `Model("puma560-akb-explicit")` (`Model.names()` lists them) or
/// `Model.from_urdf(path)`.
#[pyclass(module = "fonftsm_ftc._native", frozen)]
pub struct Model {
    pub(crate) name: String,
    pub(crate) model: AnyModel,
}

/// The rows of a `(n, N)` or `(N,)` array as vectors of `N`.
fn rows<const N: usize>(a: &Bound<'_, PyAny>) -> PyResult<(Vec<Vector<N>>, bool)> {
    let np = a.py().import("numpy")?;
    let arr = np.call_method1("asarray", (a, "float64"))?;
    let single = arr.getattr("ndim")?.extract::<usize>()? == 1;
    let arr = if single { arr.call_method1("reshape", ((1, -1),))? } else { arr };
    let m: PyReadonlyArray2<'_, f64> = arr.extract()?;
    if m.shape()[1] != N {
        return Err(FtcError::new_err(format!("rows of {} entries for a model of {N} joints", m.shape()[1])));
    }
    let v = m.as_array().rows().into_iter().map(|r| Vector::<N>::from_iterator(r.iter().copied())).collect();
    Ok((v, single))
}

/// Refuses batches of different lengths.
fn same(n: usize, others: &[usize]) -> PyResult<()> {
    match others.iter().find(|&&m| m != n) {
        Some(m) => Err(FtcError::new_err(format!("{n} rows of q but {m} of another argument"))),
        None => Ok(()),
    }
}

/// Vectors out, with the input's shape.
fn vectors<'py, const N: usize>(py: Python<'py>, v: Vec<Vector<N>>, single: bool) -> PyResult<Bound<'py, PyAny>> {
    if single {
        return Ok(PyArray1::from_slice(py, v[0].as_slice()).into_any());
    }
    let rows: Vec<Vec<f64>> = v.iter().map(|x| x.as_slice().to_vec()).collect();
    Ok(PyArray2::from_vec2(py, &rows)?.into_any())
}

macro_rules! each_dof {
    ($model:expr, |$m:ident, $n:ident| $body:expr) => {
        match $model {
            AnyModel::Dof2($m) => {
                const $n: usize = 2;
                $body
            }
            AnyModel::Dof3($m) => {
                const $n: usize = 3;
                $body
            }
            AnyModel::Dof6($m) => {
                const $n: usize = 6;
                $body
            }
        }
    };
}

#[pymethods]
impl Model {
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        Ok(Self { name: name.to_owned(), model: catalog::build(name, &Adjustments::default()).map_err(error)? })
    }

    /// A model read from a URDF file (2, 3 or 6 movable joints).
    #[staticmethod]
    fn from_urdf(path: std::path::PathBuf) -> PyResult<Self> {
        let xml =
            ftc_scenario::document::read_text(&path, ftc_scenario::document::MAX_DOCUMENT_BYTES).map_err(error)?;
        let model = match robodyn::urdf::urdf_dof(&xml).map_err(error)? {
            2 => AnyModel::Dof2(Box::new(robodyn::urdf::chain_from_urdf::<2>(&xml).map_err(error)?)),
            3 => AnyModel::Dof3(Box::new(robodyn::urdf::chain_from_urdf::<3>(&xml).map_err(error)?)),
            6 => AnyModel::Dof6(Box::new(robodyn::urdf::chain_from_urdf::<6>(&xml).map_err(error)?)),
            n => return Err(FtcError::new_err(format!("{n} movable joints: models of 2, 3 or 6 joints"))),
        };
        Ok(Self { name: path.display().to_string(), model })
    }

    /// The catalog's model names.
    #[staticmethod]
    fn names() -> Vec<&'static str> {
        catalog::MODELS.iter().map(|m| m.name).collect()
    }

    /// Degrees of freedom.
    #[getter]
    fn dof(&self) -> usize {
        each_dof!(&self.model, |_m, N| N)
    }

    #[getter]
    fn name(&self) -> &str {
        &self.name
    }

    /// M(q) (kg·m²): `(N, N)` for `q` of shape `(N,)`, `(n, N, N)` for `(n, N)`.
    fn mass_matrix<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        each_dof!(&self.model, |m, N| {
            let (q, single) = rows::<N>(q)?;
            let ms: Vec<Vec<Vec<f64>>> = q
                .iter()
                .map(|q| {
                    let mm = m.mass_matrix(q);
                    (0..N).map(|i| (0..N).map(|j| mm[(i, j)]).collect()).collect()
                })
                .collect();
            if single {
                Ok(PyArray2::from_vec2(py, &ms[0])?.into_any())
            } else {
                Ok(PyArray3::from_vec3(py, &ms)?.into_any())
            }
        })
    }

    /// C(q, q̇) q̇ + g(q) (N·m).
    fn nonlinear_effects<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        each_dof!(&self.model, |m, N| {
            let ((q, single), (qd, _)) = (rows::<N>(q)?, rows::<N>(qd)?);
            same(q.len(), &[qd.len()])?;
            vectors::<N>(py, q.iter().zip(&qd).map(|(q, qd)| m.nonlinear_effects(q, qd)).collect(), single)
        })
    }

    /// g(q) (N·m).
    fn gravity<'py>(&self, py: Python<'py>, q: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        each_dof!(&self.model, |m, N| {
            let (q, single) = rows::<N>(q)?;
            vectors::<N>(py, q.iter().map(|q| m.gravity(q)).collect(), single)
        })
    }

    /// τ = M(q) q̈ + C(q, q̇) q̇ + g(q) (N·m).
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        qdd: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        each_dof!(&self.model, |m, N| {
            let ((q, single), (qd, _), (qdd, _)) = (rows::<N>(q)?, rows::<N>(qd)?, rows::<N>(qdd)?);
            same(q.len(), &[qd.len(), qdd.len()])?;
            let tau = q.iter().zip(&qd).zip(&qdd).map(|((q, qd), qdd)| m.inverse_dynamics(q, qd, qdd)).collect();
            vectors::<N>(py, tau, single)
        })
    }

    /// q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − g(q)) (rad/s²).
    fn forward_dynamics<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        tau: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyAny>> {
        each_dof!(&self.model, |m, N| {
            let ((q, single), (qd, _), (tau, _)) = (rows::<N>(q)?, rows::<N>(qd)?, rows::<N>(tau)?);
            same(q.len(), &[qd.len(), tau.len()])?;
            let qdd = q
                .iter()
                .zip(&qd)
                .zip(&tau)
                .map(|((q, qd), tau)| m.forward_dynamics(q, qd, tau))
                .collect::<robodyn::Result<Vec<_>>>()
                .map_err(error)?;
            vectors::<N>(py, qdd, single)
        })
    }
}
