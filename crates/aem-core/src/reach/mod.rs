//! Z_max: the zones the robot's body can reach from the start, and the zones its centre
//! can reach, from the exact set of positions the robot's centre can take.
//!
//! The free set is every centre position `c` in the room whose disc overlaps no shape:
//! `dist(c, shape) ≥ R` for every wall and obstacle (contact allowed — a robot stopped at a
//! wall is at exact contact). Its boundary is made of *contact curves*: the outlines of the
//! shapes grown by R (for a wall, two sides and two half circles; for an obstacle, a circle).
//! The free set is computed exactly (to rounding) on
//!
//! - *scan lines*: the rows and columns `y = j·h`, `x = i·h` of a square lattice of spacing
//!   `h` ([`spacing`]), each split into free intervals, and
//! - the contact curves themselves, split into free portions,
//!
//! and connected by union-find: a row and a column interval are joined where they cross,
//! an interval and a contact portion where the interval ends on it, two portions where they
//! meet at a corner. The start is joined to whatever it slides to along ±x, ±y.
//!
//! A zone is reachable by the body (footprint rule) when the disc at some position of a
//! reached interval or portion — or at the start — overlaps its interior by more than the
//! contact tolerance; it holds a reachable centre (centre rule) when a reached interval or
//! portion or the start passes through it ([`ZoneGrid::zone_of`]).
//!
//! Why this is complete: every free position lies in a cell of the scan-line lattice (side
//! `h < 2R`); the part of a zone's reach (`dist < R − ε`) that meets the cell's free part
//! either crosses the cell's edges (scan lines) or a contact curve, since a zone's reach is
//! wider than a cell. So a zone the robot can overlap or enter is found unless the robot got
//! there through a gap the union-find did not join: a pinch of zero width (two contact
//! curves touching), or a free pocket smaller than a lattice cell that no scan line crosses.

mod curve;
mod free_set;
mod join;
mod marks;
mod spans;
mod union_find;

use crate::geometry::{CONTACT_TOLERANCE, Geometry};
use crate::zones::ZoneGrid;
use free_set::FreeSet;
use join::Portions;
use parry2d_f64::math::Vector;
use union_find::UnionFind;

/// The most scan lines per axis for the model's lattice: beyond `size / MAX_LINES`, the
/// lattice spacing grows with the room (a 2750 mm room keeps the default 2.5 mm).
pub const MAX_LINES: usize = 1100;

/// Two computed points closer than this (mm) are the same corner of the free set.
const SAME_POINT: f64 = CONTACT_TOLERANCE;

/// The result of the reachability computation.
#[derive(Debug, Clone)]
pub struct Reachability {
    /// Per zone: `-1` unreachable, `0` reachable by the body (the footprint rule).
    pub base_map: Vec<i8>,
    /// Z_max of the footprint rule, the number of zones the body can reach.
    pub max_zones: usize,
    /// Per zone: `-1` unless the zone holds a reachable centre position (the centre rule).
    pub centre_map: Vec<i8>,
    /// The number of zones that hold a reachable centre position.
    pub centre_zones: usize,
    /// Lattice points (crossings of scan lines) where the disc overlaps no shape.
    pub free_points: usize,
    /// Free lattice points connected to the start.
    pub reachable_points: usize,
    /// The scan-line spacing used, mm.
    pub spacing: f64,
}

/// The scan-line spacing for a room of side `size` with zones of side `zone_side` and a
/// robot of `radius`: the model's `lattice`, coarsened to `size / MAX_LINES` in rooms
/// larger than `MAX_LINES · lattice`, and at most the radius and the zone side (so that a
/// zone's reach never fits between two lines, and every zone is crossed by lines).
pub fn spacing(size: f64, lattice: f64, radius: f64, zone_side: f64) -> f64 {
    lattice
        .max(size / MAX_LINES as f64)
        .min(radius)
        .min(zone_side)
}

/// Computes the reachability maps of a room of side `size` (see the module doc), with
/// scan lines `h` mm apart ([`spacing`]) and a robot of `radius` starting at `start`.
pub fn reachability(
    geometry: &Geometry,
    grid: &ZoneGrid,
    size: f64,
    start: Vector,
    radius: f64,
    h: f64,
) -> Reachability {
    let free = FreeSet::new(geometry.shapes(), size, radius, h);
    let mut sets = UnionFind::new(free.nodes as usize + 1);
    let crossings = join::lattice(&free, &mut sets);
    let mut portions = Portions::new(&free);
    join::line_ends(&free, &mut portions, &mut sets);
    join::corners(&free, &mut portions, &mut sets);
    let slides = join::start(&free, &mut portions, &mut sets, geometry, start);
    marks::reached(&free, &mut sets, &crossings, grid, start, &slides)
}
