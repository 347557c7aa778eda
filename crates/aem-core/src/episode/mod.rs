//! Episodes: each step reads the sensors, asks the controller, acts and marks zones.

mod memo;
mod noise_tree;
mod options;
mod pose_cache;
mod reader;
mod run;
mod state;
mod trace;
mod zero_bound;

pub(crate) use memo::RawMemo;
pub use options::{
    DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, MAX_ACTUATOR_NOISE, MAX_STEPS, MODEL_VERSION,
    RolloutOptions,
};
pub(crate) use run::simulate_with;
pub use run::{rollout, sense, simulate};
pub(crate) use state::EpisodeState;
pub use trace::{Episode, Outcome, Trace};
