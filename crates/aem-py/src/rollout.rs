//! One episode from Python: `sense`, `rollout`, `rollout_actions`, `rollout_baseline`.

use crate::convert::{
    DEFAULT_CONTACTS, DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, DEFAULT_START_HEADING, Index, Seed,
    Settings, Steps, float_array, genome_rows, options, pose3,
};
use crate::episode::{PyEpisode, episode};
use crate::errors::{genome_error, to_py};
use crate::room::PyRoom;
use aem_core as core;
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::Arc;

#[pyfunction]
#[pyo3(signature = (room, pose, *, noise = false, seed = Seed(0), noise_model = DEFAULT_NOISE_MODEL), text_signature = "(room, pose, *, noise=False, seed=0, noise_model='additive-all')")]
pub(crate) fn sense<'py>(
    py: Python<'py>,
    room: &PyRoom,
    pose: &Bound<'py, PyAny>,
    noise: bool,
    seed: Seed,
    noise_model: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let pose = pose3(py, pose, "pose")?;
    let model = core::NoiseModel::by_name(noise_model).map_err(to_py)?;
    let r = Arc::clone(&room.inner);
    let noisy = noise.then_some((seed.0, model));
    let out = py
        .detach(move || core::sense(&r, pose, noisy))
        .map_err(to_py)?;
    Ok(PyArray1::from_slice(py, &out).into_any())
}

#[pyfunction]
#[pyo3(signature = (genome, room, *, steps = Steps(1000), seed = Seed(0), index = Index(0), noise = true, noise_model = DEFAULT_NOISE_MODEL, fitness = DEFAULT_FITNESS, contacts = DEFAULT_CONTACTS, sensor_range = None, start_heading = DEFAULT_START_HEADING, actuator_noise = 0.0), text_signature = "(genome, room, *, steps=1000, seed=0, index=0, noise=True, noise_model='additive-all', fitness='centre', contacts='stop', sensor_range=None, start_heading='fixed', actuator_noise=0.0)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout(
    py: Python<'_>,
    genome: &Bound<'_, PyAny>,
    room: &PyRoom,
    steps: Steps,
    seed: Seed,
    index: Index,
    noise: bool,
    noise_model: &str,
    fitness: &str,
    contacts: &str,
    sensor_range: Option<f64>,
    start_heading: &str,
    actuator_noise: f64,
) -> PyResult<PyEpisode> {
    let g = genome_rows(py, genome, "genome", 1)?;
    let opts = options(Settings {
        steps,
        seed,
        index,
        noise,
        noise_model,
        fitness,
        contacts,
        sensor_range,
        start_heading,
        actuator_noise,
    })?;
    episode(py, room, move |r| {
        core::rollout(r, &mut core::Network::new(&g)?, &opts, None)
    })
}

#[pyfunction]
#[pyo3(signature = (actions, room, *, start = None, fitness = DEFAULT_FITNESS, contacts = DEFAULT_CONTACTS, sensor_range = None, start_heading = DEFAULT_START_HEADING, actuator_noise = 0.0), text_signature = "(actions, room, *, start=None, fitness='centre', contacts='stop', sensor_range=None, start_heading='fixed', actuator_noise=0.0)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout_actions(
    py: Python<'_>,
    actions: &Bound<'_, PyAny>,
    room: &PyRoom,
    start: Option<&Bound<'_, PyAny>>,
    fitness: &str,
    contacts: &str,
    sensor_range: Option<f64>,
    start_heading: &str,
    actuator_noise: f64,
) -> PyResult<PyEpisode> {
    // whole numbers 0..=3 become actions: the core checks each (`ActionList::new`)
    let (a, _) = float_array(py, actions, "actions", 1, genome_error)?;
    let start = start.map(|s| pose3(py, s, "start")).transpose()?;
    let opts = options(Settings {
        steps: Steps(a.len()),
        seed: Seed(0),
        index: Index(0),
        noise: false,
        noise_model: DEFAULT_NOISE_MODEL,
        fitness,
        contacts,
        sensor_range,
        start_heading,
        actuator_noise,
    })?;
    episode(py, room, move |r| {
        core::rollout(r, &mut core::ActionList::new(&a)?, &opts, start)
    })
}

#[pyfunction]
#[pyo3(signature = (name, room, *, steps = Steps(1000), seed = Seed(0), index = Index(0), noise = true, noise_model = DEFAULT_NOISE_MODEL, fitness = DEFAULT_FITNESS, contacts = DEFAULT_CONTACTS, sensor_range = None, start_heading = DEFAULT_START_HEADING, actuator_noise = 0.0), text_signature = "(name, room, *, steps=1000, seed=0, index=0, noise=True, noise_model='additive-all', fitness='centre', contacts='stop', sensor_range=None, start_heading='fixed', actuator_noise=0.0)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn rollout_baseline(
    py: Python<'_>,
    name: &str,
    room: &PyRoom,
    steps: Steps,
    seed: Seed,
    index: Index,
    noise: bool,
    noise_model: &str,
    fitness: &str,
    contacts: &str,
    sensor_range: Option<f64>,
    start_heading: &str,
    actuator_noise: f64,
) -> PyResult<PyEpisode> {
    let mut ctl = core::Baseline::by_name(name).map_err(to_py)?;
    let opts = options(Settings {
        steps,
        seed,
        index,
        noise,
        noise_model,
        fitness,
        contacts,
        sensor_range,
        start_heading,
        actuator_noise,
    })?;
    episode(py, room, move |r| core::rollout(r, &mut ctl, &opts, None))
}
