//! Python values ↔ TOML values (the scenario's data model), and the package's exception.

use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};

pyo3::create_exception!(
    _native,
    FtcError,
    PyValueError,
    "A scenario, model, controller or operator that cannot be built or run; the message is the `ftc` command line's."
);

/// An error of the Rust crates as an [`FtcError`] with its message.
pub fn error(e: impl std::fmt::Display) -> PyErr {
    FtcError::new_err(e.to_string())
}

/// A Python value as a TOML value: bool, int, float, str, list/tuple, dict (str keys).
pub fn to_toml(v: &Bound<'_, PyAny>) -> PyResult<toml::Value> {
    if v.is_instance_of::<PyBool>() {
        return Ok(toml::Value::Boolean(v.extract()?));
    }
    if v.is_instance_of::<PyInt>() {
        return Ok(toml::Value::Integer(v.extract()?));
    }
    if v.is_instance_of::<PyFloat>() {
        return Ok(toml::Value::Float(v.extract()?));
    }
    if v.is_instance_of::<PyString>() {
        return Ok(toml::Value::String(v.extract()?));
    }
    if let Ok(d) = v.cast::<PyDict>() {
        let mut t = toml::Table::new();
        for (k, x) in d.iter() {
            t.insert(k.extract::<String>()?, to_toml(&x)?);
        }
        return Ok(toml::Value::Table(t));
    }
    if v.is_instance_of::<PyList>() || v.is_instance_of::<PyTuple>() {
        return v.try_iter()?.map(|x| to_toml(&x?)).collect::<PyResult<Vec<_>>>().map(toml::Value::Array);
    }
    // numpy scalars and arrays: through their Python equivalents.
    if v.hasattr("tolist")? {
        return to_toml(&v.call_method0("tolist")?);
    }
    Err(FtcError::new_err(format!("{} cannot be a scenario value", v.get_type().name()?)))
}
