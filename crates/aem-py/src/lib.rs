//! `aemrs._core`: thin PyO3 bindings of aem-core. Each function converts its arguments,
//! makes one call into the core with the GIL released, and converts the result.

use aem_core as core;
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use std::path::PathBuf;
use std::sync::Arc;

mod errors;
use errors::{argument_error, genome_error, to_py};

/// A validated room.
#[pyclass(frozen, name = "Room", module = "aemrs")]
struct PyRoom {
    inner: Arc<core::Room>,
}

fn new_room(
    py: Python<'_>,
    f: impl FnOnce() -> core::Result<core::Room> + Send,
) -> PyResult<PyRoom> {
    let room = py.detach(f).map_err(to_py)?;
    Ok(PyRoom {
        inner: Arc::new(room),
    })
}

fn f64_array<'py>(py: Python<'py>, v: Vec<f64>, shape: &[usize]) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape(shape)?.into_any())
}

/// A per-zone vector as an `(n, n)` array (row = y index from the bottom).
fn zone_array<T: numpy::Element>(
    py: Python<'_>,
    v: Vec<T>,
    n: usize,
) -> PyResult<Bound<'_, PyAny>> {
    Ok(PyArray1::from_vec(py, v).reshape([n, n])?.into_any())
}

#[pymethods]
impl PyRoom {
    #[staticmethod]
    fn load(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        new_room(py, move || core::Room::load(&path))
    }

    #[staticmethod]
    #[pyo3(signature = (text, *, source = "<string>".to_owned()), text_signature = "(text, *, source='<string>')")]
    fn from_toml(py: Python<'_>, text: String, source: String) -> PyResult<Self> {
        new_room(py, move || core::Room::from_toml(&text, &source))
    }

    #[staticmethod]
    #[pyo3(signature = (n, set = None), text_signature = "(n, set=None)")]
    fn bundled(py: Python<'_>, n: i64, set: Option<String>) -> PyResult<Self> {
        let set = set.unwrap_or_else(|| core::DEFAULT_ROOM_SET.to_owned());
        new_room(py, move || core::Room::bundled_in(&set, n))
    }

    #[getter]
    fn name(&self) -> &str {
        &self.inner.spec().name
    }

    #[getter]
    fn source(&self) -> &str {
        self.inner.source()
    }

    #[getter]
    fn size(&self) -> f64 {
        self.inner.spec().size
    }

    #[getter]
    fn zones(&self) -> usize {
        self.inner.spec().zones
    }

    #[getter]
    fn walls<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let w = self.inner.spec().all_walls();
        let n = w.len();
        f64_array(py, w.into_iter().flatten().collect(), &[n, 4])
    }

    #[getter]
    fn obstacles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let o = &self.inner.spec().obstacles;
        f64_array(py, o.iter().flatten().copied().collect(), &[o.len(), 3])
    }

    #[getter]
    fn start(&self) -> (f64, f64, f64) {
        let [x, y, h] = self.inner.spec().start;
        (x, y, h)
    }

    #[getter]
    fn max_zones(&self) -> usize {
        self.inner.max_zones()
    }

    #[getter]
    fn centre_zones(&self) -> usize {
        self.inner.reachability().centre_zones
    }

    #[pyo3(signature = (fitness = "footprint", steps = Steps(1000)), text_signature = "(self, fitness='footprint', steps=1000)")]
    fn max_zones_for(&self, fitness: &str, steps: Steps) -> PyResult<usize> {
        let rule = core::FitnessRule::by_name(fitness).map_err(to_py)?;
        Ok(self.inner.max_zones_for(rule, steps.0))
    }

    #[pyo3(signature = (fitness = "footprint"), text_signature = "(self, fitness='footprint')")]
    fn zone_map<'py>(&self, py: Python<'py>, fitness: &str) -> PyResult<Bound<'py, PyAny>> {
        let rule = core::FitnessRule::by_name(fitness).map_err(to_py)?;
        let map = self.inner.base_map(rule).to_vec();
        zone_array(py, map, self.inner.spec().zones)
    }

    fn to_toml(&self) -> String {
        self.inner.to_toml()
    }

    fn __repr__(&self) -> String {
        let s = self.inner.spec();
        format!(
            "Room({:?}, source={:?}, walls={}, obstacles={}, max_zones={})",
            s.name,
            self.inner.source(),
            s.walls.len() + 4,
            s.obstacles.len(),
            self.inner.max_zones()
        )
    }
}

/// One recorded episode.
#[pyclass(frozen, name = "Episode", module = "aemrs")]
struct PyEpisode {
    inner: core::Episode,
    zones: usize,
}

#[pymethods]
impl PyEpisode {
    #[getter]
    fn poses<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let p = &self.inner.trace.poses;
        f64_array(py, p.iter().flatten().copied().collect(), &[p.len(), 3])
    }

    #[getter]
    fn actions<'py>(&self, py: Python<'py>) -> Bound<'py, PyAny> {
        let a: Vec<i8> = self.inner.trace.actions.iter().map(|&a| a as i8).collect();
        PyArray1::from_vec(py, a).into_any()
    }

    #[getter]
    fn sensors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let s = &self.inner.trace.sensors;
        f64_array(
            py,
            s.iter().flatten().copied().collect(),
            &[s.len(), core::sensor::SENSORS],
        )
    }

    #[getter]
    fn zone_map<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        zone_array(py, self.inner.zones.map.clone(), self.zones)
    }

    #[getter]
    fn first_visit<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        zone_array(py, self.inner.zones.first_visit.clone(), self.zones)
    }

    #[getter]
    fn visited(&self) -> usize {
        self.inner.outcome.visited
    }

    #[getter]
    fn max_zones(&self) -> usize {
        self.inner.outcome.max_zones
    }

    #[getter]
    fn fitness(&self) -> f64 {
        self.inner.outcome.fitness
    }

    #[getter]
    fn fitness_rule(&self) -> &'static str {
        self.inner.outcome.rule.name()
    }

    #[getter]
    fn steps(&self) -> usize {
        self.inner.trace.actions.len()
    }

    fn __repr__(&self) -> String {
        format!(
            "Episode(steps={}, visited={}, max_zones={}, fitness={:.4}, fitness_rule={:?})",
            self.steps(),
            self.visited(),
            self.max_zones(),
            self.fitness(),
            self.fitness_rule()
        )
    }
}

/// `obj` as a C-contiguous float64 array with `ndim` dimensions; returns data and shape.
/// A failed conversion is `err(message naming the argument)`.
fn float_array(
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

fn genome_rows(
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
        struct $name($t);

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
}

/// The episode settings every rollout entry point takes, as Python passes them.
struct Settings<'a> {
    steps: Steps,
    seed: Seed,
    index: Index,
    noise: bool,
    noise_model: &'a str,
    fitness: &'a str,
}

/// The core's options; the core checks them when it runs the episode.
fn options(set: Settings<'_>) -> PyResult<core::RolloutOptions> {
    Ok(core::RolloutOptions {
        steps: set.steps.0,
        seed: set.seed.0,
        index: set.index.0,
        noise: set.noise,
        noise_model: core::NoiseModel::by_name(set.noise_model).map_err(to_py)?,
        fitness: core::FitnessRule::by_name(set.fitness).map_err(to_py)?,
    })
}

fn episode(
    py: Python<'_>,
    room: &PyRoom,
    f: impl FnOnce(&core::Room) -> core::Result<core::Episode> + Send,
) -> PyResult<PyEpisode> {
    let r = Arc::clone(&room.inner);
    let inner = py.detach(move || f(&r)).map_err(to_py)?;
    Ok(PyEpisode {
        inner,
        zones: room.inner.spec().zones,
    })
}

fn pose3(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<[f64; 3]> {
    let (v, shape) = float_array(py, obj, name, 1, argument_error)?;
    <[f64; 3]>::try_from(v).map_err(|_| {
        argument_error(format!(
            "{name} must be (x, y, heading), got shape {shape:?}"
        ))
    })
}

#[pyfunction]
#[pyo3(signature = (room, pose, *, noise = false, seed = Seed(0), noise_model = "multiplicative"), text_signature = "(room, pose, *, noise=False, seed=0, noise_model='multiplicative')")]
fn sense<'py>(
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
#[pyo3(signature = (genome, room, *, steps = Steps(1000), seed = Seed(0), index = Index(0), noise = true, noise_model = "multiplicative", fitness = "footprint"), text_signature = "(genome, room, *, steps=1000, seed=0, index=0, noise=True, noise_model='multiplicative', fitness='footprint')")]
#[allow(clippy::too_many_arguments)]
fn rollout(
    py: Python<'_>,
    genome: &Bound<'_, PyAny>,
    room: &PyRoom,
    steps: Steps,
    seed: Seed,
    index: Index,
    noise: bool,
    noise_model: &str,
    fitness: &str,
) -> PyResult<PyEpisode> {
    let g = genome_rows(py, genome, "genome", 1)?;
    let opts = options(Settings {
        steps,
        seed,
        index,
        noise,
        noise_model,
        fitness,
    })?;
    episode(py, room, move |r| {
        core::rollout(r, &mut core::Network::new(&g)?, &opts, None)
    })
}

#[pyfunction]
#[pyo3(signature = (actions, room, *, start = None, fitness = "footprint"), text_signature = "(actions, room, *, start=None, fitness='footprint')")]
fn rollout_actions(
    py: Python<'_>,
    actions: &Bound<'_, PyAny>,
    room: &PyRoom,
    start: Option<&Bound<'_, PyAny>>,
    fitness: &str,
) -> PyResult<PyEpisode> {
    let (a, _) = float_array(py, actions, "actions", 1, genome_error)?;
    // whole numbers become action indices (the core checks 0..=3); others are refused here
    let idx = a
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            if v == v.trunc() && (0.0..=255.0).contains(&v) {
                Ok(v as u8)
            } else {
                Err(genome_error(format!(
                    "actions[{i}] is {v}, expected 0, 1, 2 or 3"
                )))
            }
        })
        .collect::<PyResult<Vec<u8>>>()?;
    let start = start.map(|s| pose3(py, s, "start")).transpose()?;
    let opts = options(Settings {
        steps: Steps(idx.len()),
        seed: Seed(0),
        index: Index(0),
        noise: false,
        noise_model: "multiplicative",
        fitness,
    })?;
    episode(py, room, move |r| {
        core::rollout(r, &mut core::ActionList::new(&idx)?, &opts, start)
    })
}

#[pyfunction]
#[pyo3(signature = (name, room, *, steps = Steps(1000), seed = Seed(0), index = Index(0), noise = true, noise_model = "multiplicative", fitness = "footprint"), text_signature = "(name, room, *, steps=1000, seed=0, index=0, noise=True, noise_model='multiplicative', fitness='footprint')")]
#[allow(clippy::too_many_arguments)]
fn rollout_baseline(
    py: Python<'_>,
    name: &str,
    room: &PyRoom,
    steps: Steps,
    seed: Seed,
    index: Index,
    noise: bool,
    noise_model: &str,
    fitness: &str,
) -> PyResult<PyEpisode> {
    let mut ctl = core::Baseline::by_name(name).map_err(to_py)?;
    let opts = options(Settings {
        steps,
        seed,
        index,
        noise,
        noise_model,
        fitness,
    })?;
    episode(py, room, move |r| core::rollout(r, &mut ctl, &opts, None))
}

#[pyfunction]
#[pyo3(signature = (genomes, room, *, steps = Steps(1000), seed = Seed(0), noise = true, threads = None, noise_model = "multiplicative", fitness = "footprint"), text_signature = "(genomes, room, *, steps=1000, seed=0, noise=True, threads=None, noise_model='multiplicative', fitness='footprint')")]
#[allow(clippy::too_many_arguments)]
fn evaluate<'py>(
    py: Python<'py>,
    genomes: &Bound<'py, PyAny>,
    room: &PyRoom,
    steps: Steps,
    seed: Seed,
    noise: bool,
    threads: Option<Threads>,
    noise_model: &str,
    fitness: &str,
) -> PyResult<Bound<'py, PyAny>> {
    let g = genome_rows(py, genomes, "genomes", 2)?;
    let opts = options(Settings {
        steps,
        seed,
        index: Index(0),
        noise,
        noise_model,
        fitness,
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
struct PyEvaluation {
    inner: Option<core::Evaluation>,
}

#[pymethods]
impl PyEvaluation {
    #[new]
    #[pyo3(signature = (genomes, room, *, seeds, first_index = Index(0), steps = Steps(1000), noise = true, threads = None, noise_model = "multiplicative", fitness = "footprint"), text_signature = "(genomes, room, *, seeds, first_index=0, steps=1000, noise=True, threads=None, noise_model='multiplicative', fitness='footprint')")]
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
    ) -> PyResult<Self> {
        let g = genome_rows(py, genomes, "genomes", 2)?;
        let opts = options(Settings {
            steps,
            seed: Seed(0),
            index: Index(0),
            noise,
            noise_model,
            fitness,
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

/// The action of each environment of a batch step: a 1-D array of whole numbers (any
/// integer or float dtype); the core checks that each is 0..=3.
fn actions_arg(py: Python<'_>, obj: &Bound<'_, PyAny>) -> PyResult<Vec<i64>> {
    if let Ok(a) = obj.cast::<PyArray1<i64>>()
        && let Ok(r) = a.try_readonly()
        && let Ok(v) = r.as_slice()
    {
        return Ok(v.to_vec());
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
    let bad = |i: usize, v: &dyn std::fmt::Display| {
        argument_error(format!("actions[{i}] is {v}, expected 0, 1, 2 or 3"))
    };
    match kind.as_str() {
        "i" | "u" => {
            let ints: Vec<i128> = arr.call_method0("tolist")?.extract()?;
            ints.iter()
                .enumerate()
                .map(|(i, &v)| i64::try_from(v).map_err(|_| bad(i, &v)))
                .collect()
        }
        "f" => {
            let (v, _) = float_array(py, &arr, "actions", 1, argument_error)?;
            v.iter()
                .enumerate()
                .map(|(i, &x)| {
                    // whole numbers in i64's range become actions (the core checks 0..=3)
                    if x == x.trunc() && x.abs() < 9.0e18 {
                        Ok(x as i64)
                    } else {
                        Err(bad(i, &x))
                    }
                })
                .collect()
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
struct PyBatch {
    inner: core::Batch,
    /// Zones per side of each environment's room.
    zones: Vec<usize>,
}

/// What a batch call returns: observations (N, 8) float32, rewards (N,), terminated (N,),
/// truncated (N,), new zones (N,), poses (N, 3), visited (N,).
type StepArrays<'py> = (
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
);

impl PyBatch {
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<StepArrays<'py>> {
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
        Ok((
            PyArray1::from_vec(py, obs)
                .reshape([n, sensors])?
                .into_any(),
            PyArray1::from_vec(py, reward).into_any(),
            PyArray1::from_vec(py, term).into_any(),
            PyArray1::from_vec(py, trunc).into_any(),
            PyArray1::from_vec(py, new).into_any(),
            f64_array(py, poses, &[n, 3])?,
            PyArray1::from_vec(py, visited).into_any(),
        ))
    }

    fn env(&self, env: i64) -> PyResult<usize> {
        usize::try_from(env)
            .ok()
            .filter(|&e| e < self.inner.len())
            .ok_or_else(|| {
                argument_error(format!(
                    "env must be from 0 to {}, got {env}",
                    self.inner.len() - 1
                ))
            })
    }
}

#[pymethods]
impl PyBatch {
    #[new]
    #[pyo3(signature = (rooms, room_index, *, steps = Steps(1000), noise = true, noise_model = "multiplicative", fitness = None, threads = None), text_signature = "(rooms, room_index, *, steps=1000, noise=True, noise_model='multiplicative', fitness='footprint', threads=None)")]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        rooms: Vec<PyRef<'_, PyRoom>>,
        room_index: Vec<i64>,
        steps: Steps,
        noise: bool,
        noise_model: &str,
        fitness: Option<&Bound<'_, PyAny>>,
        threads: Option<Threads>,
    ) -> PyResult<Self> {
        let n = room_index.len();
        let rules = match fitness {
            Some(f) => fitness_arg(f, n)?,
            None => vec![core::FitnessRule::default(); n],
        };
        let noise_model = core::NoiseModel::by_name(noise_model).map_err(to_py)?;
        let mut zones = Vec::with_capacity(n);
        let envs = room_index
            .iter()
            .zip(rules)
            .enumerate()
            .map(|(i, (&r, fitness))| {
                let room = usize::try_from(r)
                    .ok()
                    .filter(|&r| r < rooms.len())
                    .ok_or_else(|| {
                        argument_error(format!(
                            "room_index[{i}] is {r}, expected 0 to {} (one of the rooms)",
                            rooms.len() as i64 - 1
                        ))
                    })?;
                zones.push(rooms[room].inner.spec().zones);
                Ok(core::EnvSpec {
                    room,
                    steps: steps.0,
                    noise,
                    noise_model,
                    fitness,
                })
            })
            .collect::<PyResult<Vec<_>>>()?;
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
    ) -> PyResult<StepArrays<'py>> {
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
    ) -> PyResult<StepArrays<'py>> {
        let actions = actions_arg(py, actions)?;
        let resets = resets_arg(resets)?;
        let inner = &mut self.inner;
        py.detach(move || inner.step(&actions, &resets))
            .map_err(to_py)?;
        self.arrays(py)
    }

    fn zone_map<'py>(&self, py: Python<'py>, env: i64) -> PyResult<Bound<'py, PyAny>> {
        let e = self.env(env)?;
        let map = self.inner.zones(e).map(|z| z.map.clone()).map_err(to_py)?;
        zone_array(py, map, self.zones[e])
    }

    fn first_visit<'py>(&self, py: Python<'py>, env: i64) -> PyResult<Bound<'py, PyAny>> {
        let e = self.env(env)?;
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

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    errors::register(m)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GENOME_SIZE", core::GENOME_SIZE)?;
    m.add("MODEL_VERSION", core::MODEL_VERSION)?;
    m.add("MAX_STEPS", core::MAX_STEPS)?;
    m.add("MAX_THREADS", core::MAX_THREADS)?;
    m.add("MAX_POPULATION", core::MAX_POPULATION)?;
    m.add("MAX_TRIALS", core::MAX_TRIALS)?;
    // a test's trials are the rows of one evaluate call (aemrs.evaluation)
    m.add("MAX_TEST_TRIALS", core::MAX_POPULATION)?;
    m.add("MAX_ENVS", core::MAX_ENVS)?;
    m.add("BUNDLED_ROOMS", core::BUNDLED_ROOMS)?;
    let sets = core::ROOM_SETS.map(|s| s.name);
    m.add("ROOM_SETS", PyTuple::new(py, sets)?)?;
    m.add("DEFAULT_ROOM_SET", core::DEFAULT_ROOM_SET)?;
    m.add("DEBUG_BUILD", cfg!(debug_assertions))?;
    let model = core::Model::default();
    m.add("ROBOT_RADIUS", model.robot.radius)?;
    m.add("CONTACT_TOLERANCE", core::geometry::CONTACT_TOLERANCE)?;
    m.add("SENSOR_RANGE", model.sensors.range)?;
    m.add("SENSOR_SPREAD", model.sensors.spread)?;
    let layout: Vec<f64> = model
        .sensors
        .layout
        .iter()
        .flat_map(|s| [s.x, s.y, s.direction])
        .collect();
    let layout = f64_array(py, layout, &[core::sensor::SENSORS, 3])?;
    layout.getattr("flags")?.setattr("writeable", false)?;
    m.add("SENSOR_LAYOUT", layout)?;
    m.add("BASELINES", PyTuple::new(py, core::BASELINES)?)?;
    let rules = core::FitnessRule::ALL.map(core::FitnessRule::name);
    m.add("FITNESS_RULES", PyTuple::new(py, rules)?)?;
    let noise = core::NoiseModel::ALL.map(core::NoiseModel::name);
    m.add("NOISE_MODELS", PyTuple::new(py, noise)?)?;
    m.add_class::<PyRoom>()?;
    m.add_class::<PyEpisode>()?;
    m.add_class::<PyBatch>()?;
    m.add_class::<PyEvaluation>()?;
    m.add_function(wrap_pyfunction!(sense, m)?)?;
    m.add_function(wrap_pyfunction!(rollout, m)?)?;
    m.add_function(wrap_pyfunction!(rollout_actions, m)?)?;
    m.add_function(wrap_pyfunction!(rollout_baseline, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate, m)?)?;
    Ok(())
}
