//! The pose cache: per position and heading, the readings, forward travel and proven action.

use super::noise_tree::NoiseTree;
use crate::controller::{ANY_ACTION, ActionSet};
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
///   when no action is proven for the whole box, a [`NoiseTree`] over it (the cache's
///   `tree`, cleared when the robot moves) decides each step from the draws it needs;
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
    /// The noise trees of this position's entries.
    pub(super) tree: NoiseTree,
}

#[derive(Debug, Clone, Copy)]
pub(super) struct Entry {
    pub(super) raw: [f64; SENSORS],
    pub(super) draws: u64,
    /// Each reading's index among the step's draws (set with `draws`).
    pub(super) draw_at: [u8; SENSORS],
    pub(super) decision: Decision,
    /// The actions the controller may take here (set with an `Open` decision).
    pub(super) may: ActionSet,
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
    /// Decided per step by the noise tree rooted at this node of the cache's tree.
    Tree(u32),
    /// The readings are all 0 and every one takes a draw: decided per step by the
    /// episode's tree of that box, which every such pose shares.
    Zero,
}

impl PoseCache {
    pub(super) fn new(at: Vector) -> Self {
        let empty = Entry {
            raw: [0.0; SENSORS],
            draws: 0,
            draw_at: [0; SENSORS],
            decision: Decision::Unknown,
            may: ANY_ACTION,
            travel: f64::NAN,
        };
        PoseCache {
            at,
            valid: 0,
            entries: [empty; HEADINGS],
            tree: NoiseTree::default(),
        }
    }

    /// The entry of the robot's pose and the position's noise trees; `fresh` when its
    /// readings were just computed.
    #[inline]
    pub(super) fn get(
        &mut self,
        robot: &Robot,
        compute: impl FnOnce(&mut [f64; SENSORS]),
    ) -> (&mut Entry, &mut NoiseTree, bool) {
        let c = robot.centre();
        if c != self.at {
            self.at = c;
            self.valid = 0;
            self.tree.clear();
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
        (e, &mut self.tree, fresh)
    }

    /// The entry of the robot's pose, which [`PoseCache::get`] filled for this step.
    #[inline(always)]
    pub(super) fn current(&mut self, robot: &Robot) -> &mut Entry {
        debug_assert!(self.at == robot.centre() && self.valid & (1 << robot.heading_index()) != 0);
        &mut self.entries[robot.heading_index()]
    }
}
