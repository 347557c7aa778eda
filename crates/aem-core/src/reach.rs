//! Z_max: the zones the robot's body can reach from the start, and the zones its centre
//! can reach, by one flood fill over collision-free centre positions on a square lattice.

use crate::geometry::Geometry;
use crate::zones::{UNREACHABLE, UNVISITED, ZoneGrid, overlap_sq, point_box_distance_sq};
use parry2d_f64::math::Vector;

/// The result of the flood fill.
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
    /// Lattice points where the disc is collision-free.
    pub free_points: usize,
    /// Free lattice points connected to the start.
    pub reachable_points: usize,
}

/// Flood-fills disc-centre positions on a lattice of spacing `h` mm (4-neighbour steps),
/// starting from the lattice point nearest to `start` that the disc can slide to in a
/// straight line. A zone is reachable when the disc at some reached point — or at the start
/// itself — overlaps its interior; a zone holds a reachable centre when a reached point or
/// the start lies in it ([`ZoneGrid::zone_of`]). Two neighbouring free points are at most `h` apart and
/// both clear by more than `radius`, so the disc slides between them without a collision.
pub fn reachability(
    geometry: &Geometry,
    grid: &ZoneGrid,
    size: f64,
    start: Vector,
    radius: f64,
    h: f64,
) -> Reachability {
    let m = (size / h).floor() as usize + 1;
    let point = |i: usize, j: usize| Vector::new(i as f64 * h, j as f64 * h);
    let free: Vec<bool> = (0..m * m)
        .map(|k| geometry.disc_is_free(point(k % m, k / m)))
        .collect();
    let free_points = free.iter().filter(|&&f| f).count();

    let mut base_map = vec![UNREACHABLE; grid.len()];
    let mut centre_map = vec![UNREACHABLE; grid.len()];
    let mut mark = |p: Vector| {
        mark_disc(grid, &mut base_map, p, radius);
        centre_map[grid.zone_of(p)] = UNVISITED;
    };
    mark(start);

    let mut reached = vec![false; m * m];
    let mut stack = Vec::new();
    if let Some(k) = entry_point(geometry, &free, m, h, start) {
        reached[k] = true;
        stack.push(k);
    }
    let mut reachable_points = 0;
    while let Some(k) = stack.pop() {
        reachable_points += 1;
        let (i, j) = (k % m, k / m);
        mark(point(i, j));
        let mut visit = |n: usize| {
            if free[n] && !reached[n] {
                reached[n] = true;
                stack.push(n);
            }
        };
        if i > 0 {
            visit(k - 1);
        }
        if i + 1 < m {
            visit(k + 1);
        }
        if j > 0 {
            visit(k - m);
        }
        if j + 1 < m {
            visit(k + m);
        }
    }
    let count = |map: &[i8]| map.iter().filter(|&&z| z == UNVISITED).count();
    Reachability {
        max_zones: count(&base_map),
        centre_zones: count(&centre_map),
        base_map,
        centre_map,
        free_points,
        reachable_points,
    }
}

/// The nearest free lattice point (within two cells) that the disc reaches from `start`
/// in a straight, collision-free slide.
fn entry_point(
    geometry: &Geometry,
    free: &[bool],
    m: usize,
    h: f64,
    start: Vector,
) -> Option<usize> {
    let (ci, cj) = ((start.x / h).round() as i64, (start.y / h).round() as i64);
    let mut best: Option<(f64, usize)> = None;
    for j in cj - 2..=cj + 2 {
        for i in ci - 2..=ci + 2 {
            if i < 0 || j < 0 || i >= m as i64 || j >= m as i64 {
                continue;
            }
            let k = j as usize * m + i as usize;
            let p = Vector::new(i as f64 * h, j as f64 * h);
            let d = (p - start).length();
            if !free[k] || best.is_some_and(|(bd, _)| bd <= d) {
                continue;
            }
            let clear = d == 0.0 || geometry.sweep(start, (p - start) / d, d) >= d;
            if clear {
                best = Some((d, k));
            }
        }
    }
    best.map(|(_, k)| k)
}

/// Marks reachable every zone whose interior the disc at `p` overlaps (by more than the
/// contact tolerance, as in zone marking).
fn mark_disc(grid: &ZoneGrid, map: &mut [i8], p: Vector, r: f64) {
    let last = grid.n as f64 - 1.0;
    let idx = |v: f64| (v / grid.side).floor().clamp(0.0, last) as usize;
    for iy in idx(p.y - r)..=idx(p.y + r) {
        for ix in idx(p.x - r)..=idx(p.x + r) {
            let z = iy * grid.n + ix;
            if map[z] == UNVISITED {
                continue;
            }
            let lo = Vector::new(ix as f64 * grid.side, iy as f64 * grid.side);
            if point_box_distance_sq(p, lo, lo + Vector::splat(grid.side)) < overlap_sq(r) {
                map[z] = UNVISITED;
            }
        }
    }
}
