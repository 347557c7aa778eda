//! What an episode leaves: its score ([`Outcome`]) and, when recorded, its [`Trace`].

use crate::fitness::FitnessRule;
use crate::sensor::SENSORS;
use crate::zones::ZoneState;

/// How well an episode explored: fitness `f = Z_v / Z_max` under `rule`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The fitness rule the zones were counted by.
    pub rule: FitnessRule,
    /// Z_v, visited zones.
    pub visited: usize,
    /// Z_max under the rule for the episode's length.
    pub max_zones: usize,
    /// `visited / max_zones`.
    pub fitness: f64,
}

/// What happened in each step of a recorded episode.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// `[x, y, heading]` before each step and after the last (steps + 1 rows).
    pub poses: Vec<[f64; 3]>,
    /// The action of each step (0..=3).
    pub actions: Vec<u8>,
    /// The readings each action was chosen from.
    pub sensors: Vec<[f64; SENSORS]>,
}

/// A recorded episode.
#[derive(Debug, Clone)]
pub struct Episode {
    /// Per-step record.
    pub trace: Trace,
    /// Final zone map and first-visit steps.
    pub zones: ZoneState,
    /// The score.
    pub outcome: Outcome,
}
