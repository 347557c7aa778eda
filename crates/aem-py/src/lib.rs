//! `aemrs._core`: thin PyO3 bindings of aem-core. Each function converts its arguments,
//! makes one call into the core with the GIL released, and converts the result.

mod batch;
mod constants;
mod convert;
mod episode;
mod errors;
mod evaluate;
mod rollout;
mod room;

use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    constants::add(m)?;
    m.add_class::<room::PyRoom>()?;
    m.add_class::<episode::PyEpisode>()?;
    m.add_class::<batch::PyBatch>()?;
    m.add_class::<batch::BatchStep>()?;
    m.add_class::<evaluate::PyEvaluation>()?;
    m.add_function(wrap_pyfunction!(rollout::sense, m)?)?;
    m.add_function(wrap_pyfunction!(rollout::rollout, m)?)?;
    m.add_function(wrap_pyfunction!(rollout::rollout_actions, m)?)?;
    m.add_function(wrap_pyfunction!(rollout::rollout_baseline, m)?)?;
    m.add_function(wrap_pyfunction!(evaluate::evaluate, m)?)?;
    Ok(())
}
