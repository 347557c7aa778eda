//! The one mapping of core errors to the Python exception tree:
//! `AemrsError(Exception)`, `RoomError(AemrsError, ValueError)`,
//! `GenomeError(AemrsError, ValueError)`, `ArgumentError(AemrsError, ValueError)`.

use aem_core as core;
use pyo3::exceptions::{PyException, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

static ROOM_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static GENOME_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();
static ARGUMENT_ERROR: PyOnceLock<Py<PyType>> = PyOnceLock::new();

fn make(py: Python<'_>, name: &str, bases: Bound<'_, PyTuple>, doc: &str) -> PyResult<Py<PyType>> {
    let dict = PyDict::new(py);
    dict.set_item("__doc__", doc)?;
    dict.set_item("__module__", "aemrs")?;
    let ty = py.get_type::<PyType>().call1((name, bases, dict))?;
    Ok(ty.cast_into::<PyType>()?.unbind())
}

/// Creates the exception classes and adds them to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let base = make(
        py,
        "AemrsError",
        PyTuple::new(py, [py.get_type::<PyException>()])?,
        "Base of every error aemrs raises for bad input.",
    )?;
    let sub = |name: &str, doc: &str| -> PyResult<Py<PyType>> {
        let bases = PyTuple::new(py, [base.bind(py).clone(), py.get_type::<PyValueError>()])?;
        make(py, name, bases, doc)
    };
    let room = sub("RoomError", "A room file or room description is invalid.")?;
    let genome = sub(
        "GenomeError",
        "A genome, population or action list is invalid.",
    )?;
    let argument = sub(
        "ArgumentError",
        "A rollout or evaluate argument is invalid: steps, threads, seed, pose, option name.",
    )?;
    m.add("AemrsError", base.bind(py))?;
    m.add("RoomError", room.bind(py))?;
    m.add("GenomeError", genome.bind(py))?;
    m.add("ArgumentError", argument.bind(py))?;
    let _ = ROOM_ERROR.set(py, room);
    let _ = GENOME_ERROR.set(py, genome);
    let _ = ARGUMENT_ERROR.set(py, argument);
    Ok(())
}

fn raise(cell: &PyOnceLock<Py<PyType>>, message: String) -> PyErr {
    Python::attach(|py| match cell.get(py) {
        Some(ty) => PyErr::from_type(ty.bind(py).clone(), message),
        None => PyValueError::new_err(message),
    })
}

/// A genome, population or action list that cannot be converted (shape, dtype):
/// `GenomeError`.
pub fn genome_error(message: String) -> PyErr {
    raise(&GENOME_ERROR, message)
}

/// An argument that cannot be converted (type, sign, shape of a pose): `ArgumentError`.
pub fn argument_error(message: String) -> PyErr {
    raise(&ARGUMENT_ERROR, message)
}

/// Maps a core error to its Python class.
pub fn to_py(e: core::Error) -> PyErr {
    match e {
        core::Error::Room { .. } => raise(&ROOM_ERROR, e.to_string()),
        core::Error::Genome(m) => raise(&GENOME_ERROR, m),
        core::Error::Argument(m) => raise(&ARGUMENT_ERROR, m),
        core::Error::Cancelled => {
            pyo3::exceptions::PyKeyboardInterrupt::new_err("evaluation cancelled")
        }
    }
}
