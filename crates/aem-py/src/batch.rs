//! `Batch`: N robots stepped together (the core of `aemrs.gym`), and what each call returns.

use crate::convert::{
    DEFAULT_NOISE_MODEL, Env, Index, RoomIndex, Seed, Steps, Threads, f64_array, float_array,
    zone_array,
};
use crate::errors::{argument_error, to_py};
use crate::room::PyRoom;
use aem_core as core;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::prelude::*;
use std::sync::Arc;

/// The actions of a batch step as Python gave them, one per environment: integers, or
/// floats (the core checks that each is a whole number 0..=3).
enum ActionArray {
    /// An int64 array, read without a copy through Python.
    Ints(Vec<i64>),
    /// Any other integer dtype (uint64 goes beyond int64).
    Wide(Vec<i128>),
    /// A float dtype.
    Floats(Vec<f64>),
}

/// `obj` as a 1-D array of actions: any integer or float dtype.
fn actions_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<ActionArray> {
    if let Ok(a) = obj.cast::<PyArray1<i64>>()
        && let Ok(r) = a.try_readonly()
        && let Ok(v) = r.as_slice()
    {
        return Ok(ActionArray::Ints(v.to_vec()));
    }
    let np = py.import("numpy")?;
    let arr = np
        .call_method1("asarray", (obj,))
        .map_err(|e| argument_error(format!("actions must be an array of integers: {e}")))?;
    let kind: String = arr.getattr("dtype")?.getattr("kind")?.extract()?;
    let shape: Vec<usize> = arr.getattr("shape")?.extract()?;
    if shape.len() != 1 {
        return Err(argument_error(format!(
            "actions must be 1-dimensional (one action per environment), got shape {shape:?}"
        )));
    }
    match kind.as_str() {
        "i" | "u" => Ok(ActionArray::Wide(arr.call_method0("tolist")?.extract()?)),
        "f" => {
            let (v, _) = float_array(py, &arr, "actions", 1, argument_error)?;
            Ok(ActionArray::Floats(v))
        }
        _ => {
            let dtype = arr.getattr("dtype")?.str()?.to_string();
            Err(argument_error(format!(
                "actions must be integers 0 to 3, got dtype {dtype}"
            )))
        }
    }
}

/// `(env, seed, index)` triples as the core's resets; a negative `env` is refused here.
fn resets_arg(resets: Option<Vec<(i64, Seed, Index)>>) -> PyResult<Vec<core::Reset>> {
    resets
        .unwrap_or_default()
        .into_iter()
        .map(|(env, seed, index)| {
            let env = usize::try_from(env).map_err(|_| {
                argument_error(format!("cannot reset environment {env}: not an index"))
            })?;
            Ok(core::Reset {
                env,
                seed: seed.0,
                index: index.0,
            })
        })
        .collect()
}

/// A fitness reading for every environment: one name for all, or one per environment.
fn fitness_arg(obj: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<core::FitnessRule>> {
    let names: Vec<String> = match obj.extract::<String>() {
        Ok(one) => vec![one; n],
        Err(_) => obj.extract().map_err(|_| {
            argument_error("fitness must be a rule name or one name per environment".into())
        })?,
    };
    if names.len() != n {
        return Err(argument_error(format!(
            "fitness must name one rule per environment ({n}), got {}",
            names.len()
        )));
    }
    names
        .iter()
        .map(|f| core::FitnessRule::by_name(f).map_err(to_py))
        .collect()
}

/// N robots stepped together, each in its own episode (`aem_core::batch`).
#[pyclass(name = "Batch", module = "aemrs")]
pub(crate) struct PyBatch {
    inner: core::Batch,
    /// Zones per side of each environment's room.
    zones: Vec<usize>,
}

/// What `Batch.reset` and `Batch.step` return, one row per environment.
#[pyclass(frozen, get_all, name = "BatchStep", module = "aemrs._core")]
pub struct BatchStep {
    /// (N, 8) float32: the readings at each robot's pose.
    observations: Py<PyAny>,
    /// (N,) float64: the zones first counted in the step over Z_max.
    rewards: Py<PyAny>,
    /// (N,) bool: the episode has visited all Z_max zones.
    terminated: Py<PyAny>,
    /// (N,) bool: the episode has taken all its steps.
    truncated: Py<PyAny>,
    /// (N,) int64: the zones first counted in the step.
    new_zones: Py<PyAny>,
    /// (N, 3) float64: each robot's pose (NaN before its first reset).
    poses: Py<PyAny>,
    /// (N,) int64: the zones visited so far, Z_v.
    visited: Py<PyAny>,
}

#[pymethods]
impl BatchStep {
    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        Ok(format!("BatchStep(envs={})", self.rewards.bind(py).len()?))
    }
}

impl PyBatch {
    fn arrays(&self, py: Python<'_>) -> PyResult<BatchStep> {
        let b = &self.inner;
        let n = b.len();
        let sensors = core::sensor::SENSORS;
        let mut obs = Vec::with_capacity(n * sensors);
        let (mut reward, mut term, mut trunc, mut new) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        // an error before every environment has been reset (never after a `reset` or
        // `step` that succeeded: the first reset must start them all)
        for o in b.outputs().map_err(to_py)? {
            obs.extend(o.observation.iter().map(|&v| v as f32));
            reward.push(o.reward);
            term.push(o.terminated);
            trunc.push(o.truncated);
            new.push(o.new_zones as i64);
        }
        let mut poses = Vec::with_capacity(n * 3);
        let mut visited = Vec::with_capacity(n);
        for i in 0..n {
            poses.extend(b.pose(i).map_err(to_py)?);
            visited.push(b.zones(i).map_err(to_py)?.visited as i64);
        }
        Ok(BatchStep {
            observations: PyArray1::from_vec(py, obs)
                .reshape([n, sensors])?
                .into_any()
                .unbind(),
            rewards: PyArray1::from_vec(py, reward).into_any().unbind(),
            terminated: PyArray1::from_vec(py, term).into_any().unbind(),
            truncated: PyArray1::from_vec(py, trunc).into_any().unbind(),
            new_zones: PyArray1::from_vec(py, new).into_any().unbind(),
            poses: f64_array(py, poses, &[n, 3])?.unbind(),
            visited: PyArray1::from_vec(py, visited).into_any().unbind(),
        })
    }
}

#[pymethods]
impl PyBatch {
    #[new]
    #[pyo3(signature = (rooms, room_index, *, steps = Steps(1000), noise = true, noise_model = DEFAULT_NOISE_MODEL, fitness = None, threads = None), text_signature = "(rooms, room_index, *, steps=1000, noise=True, noise_model='additive-all', fitness='centre', threads=None)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rooms: Vec<PyRef<'_, PyRoom>>,
        room_index: Vec<RoomIndex>,
        steps: Steps,
        noise: bool,
        noise_model: &str,
        fitness: Option<&Bound<'_, PyAny>>,
        threads: Option<Threads>,
    ) -> PyResult<Self> {
        let n = room_index.len();
        let rules = match fitness {
            Some(f) => fitness_arg(f, n)?,
            None => vec![core::DEFAULT_FITNESS; n],
        };
        let noise_model = core::NoiseModel::by_name(noise_model).map_err(to_py)?;
        let envs: Vec<core::EnvSpec> = room_index
            .iter()
            .zip(rules)
            .map(|(&r, fitness)| core::EnvSpec {
                room: r.0,
                steps: steps.0,
                noise,
                noise_model,
                fitness,
            })
            .collect();
        // the core checks each room index; the zones per side of the rooms it accepts
        let zones = envs
            .iter()
            .map(|e| rooms.get(e.room).map_or(0, |r| r.inner.spec().zones))
            .collect();
        let rooms: Vec<Arc<core::Room>> = rooms.iter().map(|r| Arc::clone(&r.inner)).collect();
        let threads = threads.map(|t| t.0);
        let inner = py
            .detach(move || core::Batch::new(rooms, &envs, threads))
            .map_err(to_py)?;
        Ok(PyBatch { inner, zones })
    }

    fn __len__(&self) -> usize {
        self.inner.len()
    }

    #[getter]
    fn max_zones<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let n = self.inner.len();
        let z: Vec<i64> = (0..n)
            .map(|i| self.inner.max_zones(i).map_or(0, |z| z as i64))
            .collect();
        PyArray1::from_vec(py, z).into_any()
    }

    #[pyo3(signature = (resets), text_signature = "(self, resets)")]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        resets: Vec<(i64, Seed, Index)>,
    ) -> PyResult<BatchStep> {
        let resets = resets_arg(Some(resets))?;
        let inner = &mut self.inner;
        py.detach(move || inner.reset(&resets)).map_err(to_py)?;
        self.arrays(py)
    }

    #[pyo3(signature = (actions, resets = None), text_signature = "(self, actions, resets=None)")]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        actions: &Bound<'py, PyAny>,
        resets: Option<Vec<(i64, Seed, Index)>>,
    ) -> PyResult<BatchStep> {
        let actions = actions_arg(py, actions)?;
        let resets = resets_arg(resets)?;
        let inner = &mut self.inner;
        py.detach(move || match &actions {
            ActionArray::Ints(a) => inner.step(a, &resets),
            ActionArray::Wide(a) => inner.step(a, &resets),
            ActionArray::Floats(a) => inner.step(a, &resets),
        })
        .map_err(to_py)?;
        self.arrays(py)
    }

    fn zone_map<'py>(&self, py: Python<'py>, env: Env) -> PyResult<Bound<'py, PyAny>> {
        let e = env.0;
        let map = self.inner.zones(e).map(|z| z.map.clone()).map_err(to_py)?;
        zone_array(py, map, self.zones[e])
    }

    fn first_visit<'py>(&self, py: Python<'py>, env: Env) -> PyResult<Bound<'py, PyAny>> {
        let e = env.0;
        let v = self
            .inner
            .zones(e)
            .map(|z| z.first_visit.clone())
            .map_err(to_py)?;
        zone_array(py, v, self.zones[e])
    }

    fn __repr__(&self) -> String {
        format!("Batch(envs={})", self.inner.len())
    }
}
