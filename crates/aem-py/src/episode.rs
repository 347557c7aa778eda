//! `Episode`: one recorded episode (poses, actions, readings, zones, score).

use crate::convert::{f64_array, zone_array};
use crate::errors::to_py;
use crate::room::PyRoom;
use aem_core as core;
use numpy::PyArray1;
use pyo3::prelude::*;
use std::sync::Arc;

/// One recorded episode.
#[pyclass(frozen, name = "Episode", module = "aemrs")]
pub(crate) struct PyEpisode {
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

pub(crate) fn episode(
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
