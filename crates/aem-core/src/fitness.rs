//! Fitness rules: which zones an episode visits and what Z_max is (docs/domain.md §3).
//!
//! The paper's fitness is `f = Z_v / Z_max`, "Z_max: maximum number of possible visited
//! zones". It can be read two ways, and an episode is scored under one of them:
//!
//! - [`FitnessRule::Footprint`] (the coverage reading): a move from `p0` to `p1`
//!   visits every zone whose interior the disc swept along it overlaps by more than the
//!   contact tolerance ε: `dist([p0, p1], zone) < R − ε`; the start disc counts. Z_max =
//!   the zones the body can overlap at some collision-free centre position connected to
//!   the start ([`crate::reach`]).
//! - [`FitnessRule::Centre`] (the per-step reading, the default:
//!   [`crate::DEFAULT_FITNESS`]): the zone holding the centre at the
//!   start and after each step is visited. A point on a zone edge belongs to the zone
//!   above / right (a centre within ε below an edge counts as on it), clamped inside the
//!   room. Z_max = `min(steps + 1, C)`, C = the zones that hold a collision-free centre
//!   position connected to the start: the most an episode of that length can visit.

use crate::error::{Error, Result};
use crate::zones::{ZoneGrid, ZoneState};
use parry2d_f64::math::Vector;
use std::fmt;

/// How an episode's visited zones and Z_max are counted (see the module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum FitnessRule {
    /// Zones overlapped by the swept body; Z_max = zones the body can reach.
    Footprint,
    /// The zone of the centre after each step; Z_max = min(steps + 1, reachable centre zones).
    Centre,
}

impl FitnessRule {
    /// Both rules, in the order the names are listed (`FITNESS_RULES`).
    pub const ALL: [FitnessRule; 2] = [FitnessRule::Footprint, FitnessRule::Centre];

    /// The rule's name: `"footprint"` or `"centre"`.
    pub const fn name(self) -> &'static str {
        match self {
            FitnessRule::Footprint => "footprint",
            FitnessRule::Centre => "centre",
        }
    }

    /// The rule called `name`.
    pub fn by_name(name: &str) -> Result<FitnessRule> {
        FitnessRule::ALL
            .into_iter()
            .find(|r| r.name() == name)
            .ok_or_else(|| {
                Error::argument(format!(
                    "fitness must be 'footprint' or 'centre', got {name:?}"
                ))
            })
    }

    /// Marks what the robot visits on a move from `p0` to `p1` (equal for the start pose
    /// and for turns) of a disc of radius `r`, at `step` (0 = the start).
    #[inline]
    pub fn mark(
        self,
        zones: &mut ZoneState,
        grid: &ZoneGrid,
        p0: Vector,
        p1: Vector,
        r: f64,
        step: i32,
    ) {
        match self {
            FitnessRule::Footprint => zones.sweep(grid, p0, p1, r, step),
            FitnessRule::Centre => zones.visit(grid.zone_of(p1), step),
        }
    }
}

impl fmt::Display for FitnessRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::zones::UNVISITED;

    #[test]
    fn names_round_trip_and_bad_names_are_errors() {
        for r in FitnessRule::ALL {
            assert_eq!(FitnessRule::by_name(r.name()), Ok(r));
        }
        let e = FitnessRule::by_name("area").unwrap_err().to_string();
        assert!(
            e.contains("'footprint' or 'centre'") && e.contains("area"),
            "{e}"
        );
    }

    #[test]
    fn centre_marks_one_zone_and_footprint_the_swept_ones() {
        let g = ZoneGrid::new(2750.0, 50);
        let v = Vector::new;
        let mut c = ZoneState::new(&vec![UNVISITED; g.len()]);
        // a move along row 1 from the middle of zone 1 to the middle of zone 2
        FitnessRule::Centre.mark(&mut c, &g, v(82.5, 82.5), v(137.5, 82.5), 27.5, 1);
        assert_eq!(c.visited, 1);
        assert_eq!(c.first_visit[50 + 2], 1);
        let mut f = ZoneState::new(&vec![UNVISITED; g.len()]);
        FitnessRule::Footprint.mark(&mut f, &g, v(82.5, 82.5), v(137.5, 82.5), 27.5, 1);
        assert_eq!(f.visited, 2);
    }
}
