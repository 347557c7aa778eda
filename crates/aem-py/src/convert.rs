//! Argument and result conversion: arrays, integers by name, the episode settings.

use crate::errors::{argument_error, genome_error, to_py};
use aem_core as core;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub(crate) fn f64_array<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape(shape)?.into_any())
}

/// A per-zone vector as an `(n, n)` array (row = y index from the bottom).
pub(crate) fn zone_array<T: numpy::Element>(
    py: Python<'_>,
    v: Vec<T>,
    n: usize,
) -> PyResult<Bound<'_, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape([n, n])?.into_any())
}

/// `obj` as a C-contiguous float64 array with `ndim` dimensions; returns data and shape.
/// A failed conversion is `err(message naming the argument)`.
pub(crate) fn float_array(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    name: &str,
    ndim: usize,
    err: fn(String) -> PyErr,
) -> PyResult<(Vec<f64>, Vec<usize>)> {
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| err(format!("{name} must be an array of numbers: {e}")))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    if !matches!(kind.as_str(), "f" | "i" | "u") {
        let dtype = arr.getattr("dtype")?.str()?.to_string();
        return Err(err(format!(
            "{name} must hold real numbers, got dtype {dtype}"
        )));
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let arr = np.call_method("ascontiguousarray", (arr,), Some(&kwargs))?;
    let arr: PyReadonlyArrayDyn<'_, f64> = arr.extract()?;
    if arr.ndim() != ndim {
        return Err(err(format!(
            "{name} must be {ndim}-dimensional, got shape {:?}",
            arr.shape()
        )));
    }
    let data = arr
        .as_slice()
        .map_err(|e| err(format!("{name}: {e}")))?
        .to_vec();
    Ok((data, arr.shape().to_vec()))
}

pub(crate) fn genome_rows(
    py: Python<'_>,
    obj: &Bound<'_, PyAny>,
    name: &str,
    ndim: usize,
) -> PyResult<Vec<f64>> {
    let (data, shape) = float_array(py, obj, name, ndim, genome_error)?;
    let g = core::GENOME_SIZE;
    if shape.last() != Some(&g) || shape.iter().product::<usize>() == 0 {
        let want = if ndim == 1 {
            format!("({g},)")
        } else {
            format!("(P, {g}) with P >= 1")
        };
        return Err(genome_error(format!(
            "{name} must have shape {want}, got {shape:?}"
        )));
    }
    // finiteness is the core's to check (`Network::new`, `evaluate`), with the same message
    Ok(data)
}

/// An integer argument of the core's type `T` (unsigned), converted without range checks
/// of its own (the core checks steps and threads): else an `ArgumentError` naming it.
fn uint<T: TryFrom<i128>>(obj: Borrowed<'_, '_, PyAny>, name: &str) -> PyResult<T> {
    let wide: i128 = obj.extract().map_err(|_| {
        let shown = obj
            .repr()
            .map_or_else(|_| "?".to_owned(), |r| r.to_string());
        argument_error(format!("{name} must be an integer, got {shown}"))
    })?;
    T::try_from(wide).map_err(|_| {
        let bits = 8 * std::mem::size_of::<T>();
        argument_error(format!("{name} must be in [0, 2**{bits}), got {wide}"))
    })
}

/// Integer arguments as Python passes them, each converted by [`uint`] under its name.
macro_rules! int_argument {
    ($(#[$doc:meta] $name:ident($t:ty) = $arg:literal;)*) => {$(
        #[$doc]
        #[derive(Clone, Copy)]
        pub(crate) struct $name(pub(crate) $t);

        impl<'a, 'py> FromPyObject<'a, 'py> for $name {
            type Error = PyErr;

            fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
                uint(obj, $arg).map($name)
            }
        }
    )*};
}

int_argument! {
    /// A run seed: any int in [0, 2**64).
    Seed(u64) = "seed";
    /// An individual's index: any int in [0, 2**64).
    Index(u64) = "index";
    /// Episode steps (the core checks 1..=MAX_STEPS).
    Steps(usize) = "steps";
    /// Worker threads (the core checks >= 1).
    Threads(usize) = "threads";
    /// An environment of a batch (the core checks it is one).
    Env(usize) = "env";
    /// The room of an environment of a batch (the core checks it is one of the rooms).
    RoomIndex(usize) = "room_index";
}

/// The core's default fitness reading by name: every signature's `fitness` default.
pub(crate) const DEFAULT_FITNESS: &str = core::DEFAULT_FITNESS.name();
/// The core's default noise model by name: every signature's `noise_model` default.
pub(crate) const DEFAULT_NOISE_MODEL: &str = core::DEFAULT_NOISE_MODEL.name();
/// The core's default contacts by name (`stop`): every signature's `contacts` default.
pub(crate) const DEFAULT_CONTACTS: &str = core::Contacts::Stop.name();
/// The core's default start heading by name (`fixed`): every signature's default.
pub(crate) const DEFAULT_START_HEADING: &str = core::StartHeading::Fixed.name();

/// The episode settings every rollout entry point takes, as Python passes them.
pub(crate) struct Settings<'a> {
    pub(crate) steps: Steps,
    pub(crate) seed: Seed,
    pub(crate) index: Index,
    pub(crate) noise: bool,
    pub(crate) noise_model: &'a str,
    pub(crate) fitness: &'a str,
    pub(crate) contacts: &'a str,
    pub(crate) sensor_range: Option<f64>,
    pub(crate) start_heading: &'a str,
    pub(crate) actuator_noise: f64,
}

/// The core's options; the core checks them when it runs the episode.
pub(crate) fn options(set: Settings<'_>) -> PyResult<core::RolloutOptions> {
    Ok(core::RolloutOptions {
        steps: set.steps.0,
        seed: set.seed.0,
        index: set.index.0,
        noise: set.noise,
        noise_model: core::NoiseModel::by_name(set.noise_model).map_err(to_py)?,
        fitness: core::FitnessRule::by_name(set.fitness).map_err(to_py)?,
        contacts: core::Contacts::by_name(set.contacts).map_err(to_py)?,
        sensor_range: set.sensor_range,
        start_heading: core::StartHeading::by_name(set.start_heading).map_err(to_py)?,
        actuator_noise: set.actuator_noise,
    })
}

pub(crate) fn pose3(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let (v, shape) = float_array(py, obj, name, 1, argument_error)?;
    <[f64; 3]>::try_from(v).map_err(|_| {
        argument_error(format!(
            "{name} must be (x, y, heading), got shape {shape:?}"
        ))
    })
}
