//! The native module of the `fonftsm_ftc` Python package (see `python/README.md`): scenario
//! runs, fracal's operators and special functions, robodyn's models and smc-ftc's
//! controllers, on numpy arrays. The Python layer (`fonftsm_ftc/__init__.py`) wraps these
//! into dicts and arrays.

mod control;
mod convert;
mod dynamics;
mod fractional;
mod scenario;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("FtcError", m.py().get_type::<convert::FtcError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add_function(wrap_pyfunction!(scenario::run_file, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::run_text, m)?)?;
    m.add_function(wrap_pyfunction!(scenario::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(fractional::mittag_leffler, m)?)?;
    m.add_function(wrap_pyfunction!(control::reference_paper, m)?)?;
    m.add_class::<fractional::Operator>()?;
    m.add_class::<dynamics::Model>()?;
    m.add_class::<control::Controller>()?;
    Ok(())
}
