//! The pose cache: per position and heading, the readings, forward travel and proven action.

use crate::robot::{Action, HEADINGS, Robot};
use crate::sensor::SENSORS;
use parry2d_f64::math::Vector;

/// What the rollout knows about the robot's current position, per lattice heading: a robot
/// that is blocked or turning in place (most steps of evolved controllers) re-uses it.
///
/// - the noise-free readings ([`SensorArray::raw`]) and how many noise draws they take;
/// - whether the controller's action is the same for every noise draw
///   ([`Controller::act_in_box`] over [`SensorArray::bounds`]), worked out on the first
///   re-use: then a step that records nothing skips the readings and the controller, and
///   only advances the noise stream by the draws (the results are the same bit for bit);
/// - the forward move's travel ([`Geometry::sweep`] depends on the pose alone).
///
/// [`Controller::act_in_box`]: crate::controller::Controller::act_in_box
/// [`SensorArray::raw`]: crate::sensor::SensorArray::raw
/// [`SensorArray::bounds`]: crate::sensor::SensorArray::bounds
/// [`Geometry::sweep`]: crate::geometry::Geometry::sweep
#[derive(Debug, Clone)]
pub(super) struct PoseCache {
    at: Vector,
    /// Bit `k`: heading `k`'s entry holds this position's readings.
    valid: u16,
    entries: [Entry; HEADINGS],
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Entry {
    pub(super) raw: [f64; SENSORS],
    pub(super) draws: u64,
    pub(super) decision: Decision,
    /// The forward travel, mm; NaN until a forward move from here is swept.
    pub(super) travel: f64,
}

/// What is known of the controller's action over every noise draw at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Decision {
    /// The readings were used once: not worked out yet.
    Unknown,
    /// The action may depend on the draws.
    Open,
    /// The action for every draw.
    Fixed(Action),
}

impl PoseCache {
    pub(super) fn new(at: Vector) -> Self {
        let empty = Entry {
            raw: [0.0; SENSORS],
            draws: 0,
            decision: Decision::Unknown,
            travel: f64::NAN,
        };
        PoseCache {
            at,
            valid: 0,
            entries: [empty; HEADINGS],
        }
    }

    /// The entry of the robot's pose; `fresh` when its readings were just computed.
    #[inline]
    pub(super) fn get(
        &mut self,
        robot: &Robot,
        compute: impl FnOnce(&mut [f64; SENSORS]),
    ) -> (&mut Entry, bool) {
        let c = robot.centre();
        if c != self.at {
            self.at = c;
            self.valid = 0;
        }
        let k = robot.heading_index();
        let e = &mut self.entries[k];
        let fresh = self.valid & (1 << k) == 0;
        if fresh {
            compute(&mut e.raw);
            e.decision = Decision::Unknown;
            e.travel = f64::NAN;
            self.valid |= 1 << k;
        }
        (e, fresh)
    }

    /// The entry of the robot's pose, which [`PoseCache::get`] filled for this step.
    #[inline(always)]
    pub(super) fn current(&mut self, robot: &Robot) -> &mut Entry {
        debug_assert!(self.at == robot.centre() && self.valid & (1 << robot.heading_index()) != 0);
        &mut self.entries[robot.heading_index()]
    }
}
