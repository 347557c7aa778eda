//! `Room`: a validated room, loaded from a file, TOML text or the bundled sets.

use crate::convert::{DEFAULT_FITNESS, Steps, f64_array, zone_array};
use crate::errors::to_py;
use aem_core as core;
use pyo3::prelude::*;
use std::path::PathBuf;
use std::sync::Arc;

/// A validated room.
#[pyclass(frozen, name = "Room", module = "aemrs")]
pub(crate) struct PyRoom {
    pub(crate) inner: Arc<core::Room>,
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

    #[pyo3(signature = (fitness = DEFAULT_FITNESS, steps = Steps(1000)), text_signature = "(self, fitness='centre', steps=1000)")]
    fn max_zones_for(&self, fitness: &str, steps: Steps) -> PyResult<usize> {
        let rule = core::FitnessRule::by_name(fitness).map_err(to_py)?;
        Ok(self.inner.max_zones_for(rule, steps.0))
    }

    #[pyo3(signature = (fitness = DEFAULT_FITNESS), text_signature = "(self, fitness='centre')")]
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
