//! The noise-off rollout of an action list, the tests' one way to drive the robot.
#![allow(dead_code, clippy::unwrap_used)]

use aem_core::{ActionList, Episode, FitnessRule, RolloutOptions, Room, rollout};

/// Runs `actions` (one step each) from `start` (the room's own start if `None`), noise
/// off, scored by `rule`.
pub fn run(room: &Room, actions: &[u8], start: Option<[f64; 3]>, rule: FitnessRule) -> Episode {
    let opts = RolloutOptions {
        steps: actions.len(),
        noise: false,
        fitness: rule,
        ..RolloutOptions::default()
    };
    rollout(room, &mut ActionList::new(actions).unwrap(), &opts, start).unwrap()
}
