//! [`ActionList`]: a fixed list of actions replayed as a controller.

use super::Controller;
use crate::error::{Error, Result};
use crate::rng::StreamRng;
use crate::robot::{Action, ActionIndex};
use crate::sensor::SENSORS;

/// Replays a fixed list of actions (then keeps turning left if asked for more).
#[derive(Debug, Clone)]
pub struct ActionList {
    actions: Vec<Action>,
    next: usize,
}

impl ActionList {
    /// From action indices 0..=3 (at least one; integers, or floats that are whole numbers).
    pub fn new<A: ActionIndex>(indices: &[A]) -> Result<ActionList> {
        if indices.is_empty() {
            return Err(Error::genome(
                "actions must hold at least one action (0 to 3)",
            ));
        }
        let actions = indices
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                a.action().ok_or_else(|| {
                    Error::genome(format!("actions[{i}] is {a}, expected 0, 1, 2 or 3"))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(ActionList { actions, next: 0 })
    }

    /// Number of actions.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

impl Controller for ActionList {
    fn act(&mut self, _inputs: &[f64; SENSORS], _rng: &mut StreamRng) -> Action {
        let a = self.actions.get(self.next).copied().unwrap_or(Action::Left);
        self.next += 1;
        a
    }
}
