//! The all-zero box's linear bound ([`ZeroBound`]): open-space steps that the box's proof
//! leaves open decided without the controller where the bound allows.

use crate::controller::{Controller, Linear};
use crate::rng::StreamRng;
use crate::robot::Action;
use crate::sensor::{LevelBox, SENSORS, SensorArray};

/// The controller's [`Linear`] bound over the all-zero readings' noise box (under
/// `additive-all`, the readings of every pose that sees nothing), made when an episode's
/// step first needs it and kept for the episode.
///
/// A step at such a pose whose action the box's proof (the zero tree) leaves open draws
/// its readings as usual; the bound then gives the action wherever it decides, and the
/// controller is asked only where it does not: the same action either way
/// ([`Linear`]'s margin), one pair of dot products instead of the network.
#[derive(Debug, Clone, Default)]
pub(super) struct ZeroBound {
    linear: Option<Option<Linear>>,
    /// Steps the bound decided (for tests).
    #[cfg(test)]
    pub(super) steps: u32,
}

impl ZeroBound {
    /// The action for `readings` (drawn in the zero box `zero`) if the bound decides it;
    /// `own` is the controller's stream (debug builds check the action against `act`).
    #[inline]
    pub(super) fn decide<C: Controller>(
        &mut self,
        zero: &LevelBox,
        sensors: &SensorArray,
        controller: &mut C,
        readings: &[f64; SENSORS],
        own: &StreamRng,
    ) -> Option<Action> {
        let linear = self.linear.get_or_insert_with(|| {
            let value = |q: [u16; SENSORS]| q.map(|q| sensors.value(q));
            controller.linear(&value(zero.lo), &value(zero.hi))
        });
        let action = linear.as_ref()?.decide(readings)?;
        #[cfg(debug_assertions)]
        {
            let exact = controller.act(readings, &mut own.clone());
            assert_eq!(exact, action, "the linear bound at readings {readings:?}");
        }
        #[cfg(not(debug_assertions))]
        let _ = own;
        #[cfg(test)]
        {
            self.steps += 1;
        }
        Some(action)
    }
}
