//! The module's constants: limits, the robot model, the option names.

use crate::convert::f64_array;
use aem_core as core;
use pyo3::prelude::*;
use pyo3::types::PyTuple;

/// The CPU features beyond the target's baseline that the core was compiled for (from
/// `RUSTFLAGS`' `target-cpu`; `make install` builds for the machine's own CPU).
fn cpu_features() -> Vec<&'static str> {
    [
        ("sse4.2", cfg!(target_feature = "sse4.2")),
        ("avx", cfg!(target_feature = "avx")),
        ("avx2", cfg!(target_feature = "avx2")),
        ("fma", cfg!(target_feature = "fma")),
        ("bmi2", cfg!(target_feature = "bmi2")),
        ("avx512f", cfg!(target_feature = "avx512f")),
    ]
    .into_iter()
    .filter_map(|(name, on)| on.then_some(name))
    .collect()
}

/// Adds every constant to the module.
pub fn add(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("GENOME_SIZE", core::GENOME_SIZE)?;
    m.add("MODEL_VERSION", core::MODEL_VERSION)?;
    m.add("MAX_STEPS", core::MAX_STEPS)?;
    m.add("MAX_ACTUATOR_NOISE", core::MAX_ACTUATOR_NOISE)?;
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
    m.add("CPU_FEATURES", PyTuple::new(py, cpu_features())?)?;
    let model = core::Model::default();
    m.add("ROBOT_RADIUS", model.robot.radius)?;
    m.add("CONTACT_TOLERANCE", core::geometry::CONTACT_TOLERANCE)?;
    m.add("SENSOR_RANGE", model.sensors.range)?;
    m.add("MAX_SENSOR_RANGE", core::MAX_SENSOR_RANGE)?;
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
    m.add("DEFAULT_FITNESS", core::DEFAULT_FITNESS.name())?;
    m.add("DEFAULT_NOISE_MODEL", core::DEFAULT_NOISE_MODEL.name())?;
    let contacts = core::Contacts::ALL.map(core::Contacts::name);
    m.add("CONTACTS", PyTuple::new(py, contacts)?)?;
    let headings = core::StartHeading::ALL.map(core::StartHeading::name);
    m.add("START_HEADINGS", PyTuple::new(py, headings)?)?;
    Ok(())
}
