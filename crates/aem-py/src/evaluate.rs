//! A population's fitness: `evaluate`, and `Evaluation` (started now, joined later).

use crate::convert::{
    DEFAULT_CONTACTS, DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, DEFAULT_START_HEADING, Index, Seed,
    Settings, Steps, Threads, genome_rows, options,
};
use crate::errors::{argument_error, to_py};
use crate::room::PyRoom;
use aem_core as core;
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::Arc;

#[pyfunction]
#[pyo3(signature = (genomes, room, *, steps = Steps(1000), seed = Seed(0), noise = true, threads = None, noise_model = DEFAULT_NOISE_MODEL, fitness = DEFAULT_FITNESS, contacts = DEFAULT_CONTACTS, sensor_range = None, start_heading = DEFAULT_START_HEADING, actuator_noise = 0.0), text_signature = "(genomes, room, *, steps=1000, seed=0, noise=True, threads=None, noise_model='additive-all', fitness='centre', contacts='stop', sensor_range=None, start_heading='fixed', actuator_noise=0.0)")]
#[allow(clippy::too_many_arguments)]
pub(crate) fn evaluate<'py>(
    py: Python<'py>,
    genomes: &Bound<'py, PyAny>,
    room: &PyRoom,
    steps: Steps,
    seed: Seed,
    noise: bool,
    threads: Option<Threads>,
    noise_model: &str,
    fitness: &str,
    contacts: &str,
    sensor_range: Option<f64>,
    start_heading: &str,
    actuator_noise: f64,
) -> PyResult<Bound<'py, PyAny>> {
    let g = genome_rows(py, genomes, "genomes", 2)?;
    let opts = options(Settings {
        steps,
        seed,
        index: Index(0),
        noise,
        noise_model,
        fitness,
        contacts,
        sensor_range,
        start_heading,
        actuator_noise,
    })?;
    let threads = threads.map(|t| t.0);
    let fit = interruptible(py, |interrupt| {
        core::evaluate_interruptible(&room.inner, &g, &opts, threads, interrupt)
    })?;
    Ok(PyArray1::from_vec(py, fit).into_any())
}

/// Runs `f` with the GIL released; the interrupt it gets checks Python's signals (the
/// core asks every `core::POLL`), and a signal's exception (Ctrl-C) is returned.
fn interruptible<T: Send>(
    py: Python<'_>,
    f: impl FnOnce(&mut dyn FnMut() -> bool) -> core::Result<T> + Send,
) -> PyResult<T> {
    let mut signal = None;
    let out = py.detach(|| {
        f(&mut || {
            if signal.is_none() {
                signal = Python::attach(|py| py.check_signals()).err();
            }
            signal.is_some()
        })
    });
    match signal {
        Some(e) => Err(e),
        None => out.map_err(to_py),
    }
}

/// A population's evaluation started on the pool's threads (`threads - 1` of them) while
/// Python goes on; `join()` evaluates the rest with the calling thread too and returns the
/// mean fitness of each row over `seeds`. Row `r` is individual `first_index + r`.
#[pyclass(name = "Evaluation", module = "aemrs._core")]
pub(crate) struct PyEvaluation {
    inner: Option<core::Evaluation>,
}

#[pymethods]
impl PyEvaluation {
    #[new]
    #[pyo3(signature = (genomes, room, *, seeds, first_index = Index(0), steps = Steps(1000), noise = true, threads = None, noise_model = DEFAULT_NOISE_MODEL, fitness = DEFAULT_FITNESS, contacts = DEFAULT_CONTACTS, sensor_range = None, start_heading = DEFAULT_START_HEADING, actuator_noise = 0.0), text_signature = "(genomes, room, *, seeds, first_index=0, steps=1000, noise=True, threads=None, noise_model='additive-all', fitness='centre', contacts='stop', sensor_range=None, start_heading='fixed', actuator_noise=0.0)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        genomes: &Bound<'_, PyAny>,
        room: &PyRoom,
        seeds: Vec<Seed>,
        first_index: Index,
        steps: Steps,
        noise: bool,
        threads: Option<Threads>,
        noise_model: &str,
        fitness: &str,
        contacts: &str,
        sensor_range: Option<f64>,
        start_heading: &str,
        actuator_noise: f64,
    ) -> PyResult<Self> {
        let g = genome_rows(py, genomes, "genomes", 2)?;
        let opts = options(Settings {
            steps,
            seed: Seed(0),
            index: Index(0),
            noise,
            noise_model,
            fitness,
            contacts,
            sensor_range,
            start_heading,
            actuator_noise,
        })?;
        let seeds = seeds.into_iter().map(|s| s.0).collect();
        let threads = threads.map(|t| t.0);
        let room = Arc::clone(&room.inner);
        let inner = core::Evaluation::start(room, g, &opts, first_index.0, seeds, threads);
        Ok(PyEvaluation {
            inner: Some(inner.map_err(to_py)?),
        })
    }

    /// The mean fitness of each row (once; Ctrl-C stops it as it stops `evaluate`).
    fn join<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let job = self
            .inner
            .take()
            .ok_or_else(|| argument_error("this evaluation was joined already".to_owned()))?;
        let fit = interruptible(py, |interrupt| job.join(interrupt))?;
        Ok(PyArray1::from_vec(py, fit))
    }
}
