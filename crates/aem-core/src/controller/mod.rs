//! Controllers: what picks the next action from the sensor readings (network, lists, baselines).

mod actions;
pub mod baseline;
mod network;

pub use actions::ActionList;
pub use baseline::{BASELINES, Baseline};
pub use network::{GENOME_SIZE, HIDDEN, INPUTS, Network, OUTPUTS, tanh};

use crate::rng::StreamRng;
use crate::robot::Action;
use crate::sensor::SENSORS;

/// Picks one action per step.
pub trait Controller {
    /// The action for the readings `inputs` (values in [0, 1]); `rng` is the controller's
    /// own random stream.
    fn act(&mut self, inputs: &[f64; SENSORS], rng: &mut StreamRng) -> Action;

    /// The action [`Controller::act`] takes for *every* reading between `lo` and `hi`
    /// (per input) without drawing from its stream or changing state, if the controller
    /// can prove one; `None` (the default) when it cannot. A rollout that records no
    /// readings uses it to skip the readings of a robot standing still ([`mod@crate::episode`]).
    fn act_in_box(&self, _lo: &[f64; SENSORS], _hi: &[f64; SENSORS]) -> Option<Action> {
        None
    }
}
