//! fracal from Python: a streaming operator on numpy arrays (many channels at once) and the
//! Mittag-Leffler function vectorised over real and complex arrays.

use fracal::num_complex::Complex64;
use fracal::{Backend, Method, Operation, OperatorSpec, StreamingOperator};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;

use crate::convert::{FtcError, error};

/// A streaming fractional operator (an `OperatorSpec` built): `step(x)` takes one sample of
/// every channel, `run(x)` a whole signal of shape `(n,)` or `(n, channels)`.
#[pyclass(module = "fonftsm_ftc._native", unsendable)]
pub struct Operator {
    op: fracal::Operator,
    channels: usize,
}

fn operation(kind: &str, alpha: f64) -> PyResult<Operation> {
    match kind {
        "integral" => Ok(Operation::Integral(alpha)),
        "derivative" => Ok(Operation::Derivative(alpha)),
        "caputo" => Ok(Operation::CaputoDerivative(alpha)),
        other => Err(FtcError::new_err(format!("operation `{other}`: one of integral, derivative, caputo"))),
    }
}

fn method(name: &str) -> PyResult<Method> {
    match name {
        "gl" | "grunwald_letnikov" => Ok(Method::GrunwaldLetnikov),
        "rectangle" => Ok(Method::Rectangle),
        "trapezoid" => Ok(Method::Trapezoid),
        "quadratic" => Ok(Method::Quadratic),
        other => Err(FtcError::new_err(format!("method `{other}`: one of gl, rectangle, trapezoid, quadratic"))),
    }
}

#[pymethods]
impl Operator {
    /// `operation` is `"integral"`, `"derivative"` (Riemann–Liouville) or `"caputo"`; `alpha` > 0
    /// the order; `h` > 0 the sampling period (s). `backend`: `"full"` (with `capacity`),
    /// `"soe"` (with `tolerance`, `window`, `horizon`), `"short"` (with `window`).
    #[new]
    #[pyo3(signature = (operation, alpha, h, channels=1, method="gl", backend="soe", capacity=1_000_000, tolerance=1e-12, window=64, horizon=Backend::SOE_HORIZON))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        operation: &str,
        alpha: f64,
        h: f64,
        channels: usize,
        method: &str,
        backend: &str,
        capacity: usize,
        tolerance: f64,
        window: usize,
        horizon: u64,
    ) -> PyResult<Self> {
        let backend = match backend {
            "full" => Backend::full(capacity),
            "soe" => Backend::Soe { tolerance, window, horizon },
            "short" => Backend::ShortMemory { window },
            other => return Err(FtcError::new_err(format!("backend `{other}`: one of full, soe, short"))),
        };
        let spec = OperatorSpec::new(self::operation(operation, alpha)?, h, channels)
            .with_method(self::method(method)?)
            .with_backend(backend);
        Ok(Self { op: spec.build().map_err(error)?, channels })
    }

    /// One sample of each channel in, the operator at that instant out.
    fn step<'py>(&mut self, py: Python<'py>, x: PyReadonlyArray1<'py, f64>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut y = vec![0.0; self.channels];
        self.op.step(x.as_slice()?, &mut y).map_err(error)?;
        Ok(PyArray1::from_vec(py, y))
    }

    /// A whole signal in (`(n,)` for one channel, `(n, channels)`), the operator at each sample
    /// out (same shape), computed without the GIL. The stream continues where it was.
    fn run<'py>(&mut self, py: Python<'py>, x: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        let channels = self.channels;
        if let Ok(a) = x.extract::<PyReadonlyArray1<'py, f64>>() {
            if channels != 1 {
                return Err(FtcError::new_err(format!("a 1-D signal for an operator of {channels} channels")));
            }
            let input = a.as_slice()?.to_vec();
            let out = py.detach(|| stream(&mut self.op, &input, 1)).map_err(error)?;
            return Ok(PyArray1::from_vec(py, out).into_any());
        }
        let a: PyReadonlyArray2<'py, f64> = x.extract()?;
        let (n, c) = (a.shape()[0], a.shape()[1]);
        if c != channels {
            return Err(FtcError::new_err(format!("{c} columns for an operator of {channels} channels")));
        }
        let input = a.as_array().as_standard_layout().iter().copied().collect::<Vec<f64>>();
        let out = py.detach(|| stream(&mut self.op, &input, channels)).map_err(error)?;
        let rows: Vec<Vec<f64>> = out.chunks(channels).map(<[f64]>::to_vec).collect();
        debug_assert_eq!(rows.len(), n);
        Ok(PyArray2::from_vec2(py, &rows)?.into_any())
    }
}

/// Steps `op` over `input` (rows of `channels`).
fn stream(op: &mut fracal::Operator, input: &[f64], channels: usize) -> fracal::Result<Vec<f64>> {
    let mut out = vec![0.0; input.len()];
    for (x, y) in input.chunks(channels).zip(out.chunks_mut(channels)) {
        op.step(x, y)?;
    }
    Ok(out)
}

/// `E_{α,β}(z)` for a number or an array, real or complex (the result has the input's shape
/// and is complex when the input is).
#[pyfunction]
pub fn mittag_leffler<'py>(
    py: Python<'py>,
    alpha: f64,
    beta: f64,
    z: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (z,))?;
    let complex = arr.getattr("dtype")?.getattr("kind")?.extract::<String>()? == "c";
    let flat = arr.call_method1("astype", (if complex { "complex128" } else { "float64" },))?.call_method0("ravel")?;
    let shape = arr.getattr("shape")?;
    let out = if complex {
        let v: Vec<Complex64> = flat.extract::<Vec<Complex64>>()?;
        let r = v
            .iter()
            .map(|&z| fracal::mittag_leffler(alpha, beta, z))
            .collect::<fracal::Result<Vec<_>>>()
            .map_err(error)?;
        PyArray1::from_vec(py, r).into_any()
    } else {
        let v: Vec<f64> = flat.extract()?;
        let r = v
            .iter()
            .map(|&x| fracal::mittag_leffler_real(alpha, beta, x))
            .collect::<fracal::Result<Vec<_>>>()
            .map_err(error)?;
        PyArray1::from_vec(py, r).into_any()
    };
    out.call_method1("reshape", (shape,))
}
