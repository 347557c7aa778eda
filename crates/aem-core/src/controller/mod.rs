//! Controllers: what picks the next action from the sensor readings (network, lists, baselines).

mod actions;
pub mod baseline;
mod network;

pub use actions::ActionList;
pub use baseline::{BASELINES, Baseline};
pub use network::{GENOME_SIZE, HIDDEN, INPUTS, Linear, Network, OUTPUTS, tanh};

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

    /// [`Controller::act_in_box`], and when no action is proven, the input whose range
    /// matters most for the proof (the one to split the box on), if the controller knows
    /// one.
    fn prove_box(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> BoxProof {
        self.act_in_box(lo, hi)
            .map_or(BoxProof::Open, BoxProof::Action)
    }

    /// A set holding every action [`Controller::act`] may take for a reading between `lo`
    /// and `hi`, whatever its state and stream ([`ANY_ACTION`], the default, when the
    /// controller cannot say).
    fn may_act(&self, _lo: &[f64; SENSORS], _hi: &[f64; SENSORS]) -> ActionSet {
        ANY_ACTION
    }

    /// A [`Linear`] bound that gives [`Controller::act`]'s action for many readings between
    /// `lo` and `hi` from two dot products, if the controller has one (`None`, the
    /// default). Only for a controller whose `act` neither draws from its stream nor
    /// changes state: a step the bound decides does not call `act`.
    fn linear(&self, _lo: &[f64; SENSORS], _hi: &[f64; SENSORS]) -> Option<Linear> {
        None
    }
}

/// A set of actions, bit `a as u8` for action `a` ([`Controller::may_act`]).
pub type ActionSet = u8;

/// Every action.
pub const ANY_ACTION: ActionSet = 0b1111;

/// What [`Controller::prove_box`] proves of a box of readings.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BoxProof {
    /// The action for every reading in the box.
    Action(Action),
    /// No action proven; splitting the box on this input may prove one for each part.
    Split(usize),
    /// No action proven, and no input to split on.
    Open,
}
