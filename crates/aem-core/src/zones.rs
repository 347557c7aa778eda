//! Zones: the room's square grid and the swept-footprint rule that marks them visited.
//!
//! Zone `(ix, iy)` is the square `[ix·s, (ix+1)·s] × [iy·s, (iy+1)·s]` (s = side, mm),
//! stored at `iy · n + ix` (row = y index from the bottom). A move of the robot disc
//! (radius R) from `p0` to `p1` sweeps the stadium `{q : dist(q, [p0, p1]) ≤ R}`; it visits
//! every zone whose open interior that stadium overlaps by more than the contact tolerance
//! ε, i.e. every zone with `dist([p0, p1], square) < R − ε` (touching an edge does not
//! count, nor does a sliver of rounding noise). A disc at rest is the stadium with
//! `p0 = p1`.

use crate::geometry::CONTACT_TOLERANCE;
use parry2d_f64::math::Vector;

/// Map value of a zone the robot's body cannot reach.
pub const UNREACHABLE: i8 = -1;
/// Map value of a reachable zone not visited yet.
pub const UNVISITED: i8 = 0;
/// Map value of a visited zone.
pub const VISITED: i8 = 1;

/// The zone grid of a square room: `n × n` zones of side `side` mm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ZoneGrid {
    /// Zones per side.
    pub n: usize,
    /// Side of a zone, mm.
    pub side: f64,
}

impl ZoneGrid {
    /// The grid of a room of side `size` split into `n × n` zones.
    pub fn new(size: f64, n: usize) -> Self {
        ZoneGrid {
            n,
            side: size / n as f64,
        }
    }

    /// Number of zones.
    pub fn len(&self) -> usize {
        self.n * self.n
    }

    /// Whether the grid has no zones.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Indices `lo..=hi` (clamped) of the zones spanning the interval `[a, b]` on one axis.
    #[inline]
    fn span(&self, a: f64, b: f64) -> (usize, usize) {
        (self.index(a / self.side), self.index(b / self.side))
    }

    /// `⌊u⌋` clamped to `0..n` (NaN: 0), by truncation: for u ≥ 0 it is the floor, and
    /// every u < 0 clamps to 0 either way (one instruction instead of a libm call).
    #[inline]
    fn index(&self, u: f64) -> usize {
        (u as i64).clamp(0, self.n as i64 - 1) as usize
    }

    /// The zone holding the point `p` under the centre rule: a point on a zone edge, or
    /// within the contact tolerance below it, belongs to the zone above / right; points
    /// outside the grid are clamped to it.
    #[inline]
    pub fn zone_of(&self, p: Vector) -> usize {
        let idx = |v: f64| self.index((v + CONTACT_TOLERANCE) / self.side);
        idx(p.y) * self.n + idx(p.x)
    }

    /// Calls `f(zone index)` for every zone overlapped by the stadium of radius `r` around
    /// the segment `[p0, p1]` (see the module doc).
    #[inline]
    pub fn for_each_swept(&self, p0: Vector, p1: Vector, r: f64, mut f: impl FnMut(usize)) {
        self.for_each_swept_of(p0, p1, r, &mut (), |_, _| true, |z, _| f(z));
    }

    /// [`ZoneGrid::for_each_swept`] over the zones `z` with `candidate(z, data)` only,
    /// tested before the geometry (which it skips for the others); `f(z, data)` gets the
    /// same `data`, so that both may look at (and `f` change) one zone map.
    #[inline]
    pub fn for_each_swept_of<D: ?Sized>(
        &self,
        p0: Vector,
        p1: Vector,
        r: f64,
        data: &mut D,
        candidate: impl Fn(usize, &D) -> bool,
        mut f: impl FnMut(usize, &mut D),
    ) {
        let lo = p0.min(p1) - Vector::splat(r);
        let hi = p0.max(p1) + Vector::splat(r);
        let (x0, x1) = self.span(lo.x, hi.x);
        let (y0, y1) = self.span(lo.y, hi.y);
        let r2 = overlap_sq(r);
        for iy in y0..=y1 {
            for ix in x0..=x1 {
                let z = iy * self.n + ix;
                if !candidate(z, data) {
                    continue;
                }
                let zlo = Vector::new(ix as f64 * self.side, iy as f64 * self.side);
                let zhi = zlo + Vector::splat(self.side);
                if segment_box_distance_sq(p0, p1, zlo, zhi) < r2 {
                    f(z, data);
                }
            }
        }
    }
}

/// The squared distance below which a disc of radius `r` overlaps a zone's interior by
/// more than the contact tolerance: `(r − ε)²`.
#[inline]
pub fn overlap_sq(r: f64) -> f64 {
    let reach = r - CONTACT_TOLERANCE;
    reach * reach
}

/// Squared distance from point `p` to the closed box `[lo, hi]`.
#[inline]
pub fn point_box_distance_sq(p: Vector, lo: Vector, hi: Vector) -> f64 {
    let d = (lo - p).max(Vector::ZERO).max(p - hi);
    d.length_squared()
}

/// Squared distance from point `p` to the segment `[a, b]`.
#[inline]
fn point_segment_distance_sq(p: Vector, a: Vector, b: Vector) -> f64 {
    let ab = b - a;
    let len2 = ab.length_squared();
    let t = if len2 > 0.0 {
        ((p - a).dot(ab) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p - (a + ab * t)).length_squared()
}

/// Whether the segment `[a, b]` meets the closed box `[lo, hi]` (Liang–Barsky clipping).
#[inline]
fn segment_meets_box(a: Vector, b: Vector, lo: Vector, hi: Vector) -> bool {
    let d = b - a;
    let (mut t0, mut t1) = (0.0f64, 1.0f64);
    for (p, q) in [
        (-d.x, a.x - lo.x),
        (d.x, hi.x - a.x),
        (-d.y, a.y - lo.y),
        (d.y, hi.y - a.y),
    ] {
        if p == 0.0 {
            if q < 0.0 {
                return false;
            }
        } else {
            let t = q / p;
            if p < 0.0 {
                t0 = t0.max(t);
            } else {
                t1 = t1.min(t);
            }
            if t0 > t1 {
                return false;
            }
        }
    }
    true
}

/// Squared distance between the segment `[a, b]` and the closed box `[lo, hi]`.
///
/// Two disjoint convex sets are nearest at a vertex of one of them, so the distance is the
/// least of the endpoints' distances to the box and the corners' distances to the segment.
pub fn segment_box_distance_sq(a: Vector, b: Vector, lo: Vector, hi: Vector) -> f64 {
    let ends = point_box_distance_sq(a, lo, hi).min(point_box_distance_sq(b, lo, hi));
    if ends == 0.0 || segment_meets_box(a, b, lo, hi) {
        return 0.0;
    }
    [lo, hi, Vector::new(lo.x, hi.y), Vector::new(hi.x, lo.y)]
        .into_iter()
        .map(|c| point_segment_distance_sq(c, a, b))
        .fold(ends, f64::min)
}

/// An episode's zone state: the map and, per zone, the step that first covered it.
#[derive(Debug, Clone)]
pub struct ZoneState {
    /// `-1` unreachable, `0` unvisited, `1` visited, per zone.
    pub map: Vec<i8>,
    /// Step after which each zone was first covered (0 = start), `-1` never; empty for an
    /// episode that keeps no first visits ([`ZoneState::untimed`]).
    pub first_visit: Vec<i32>,
    /// Number of visited zones.
    pub visited: usize,
}

impl ZoneState {
    /// A fresh state from the room's reachability map (`-1` / `0`).
    pub fn new(base: &[i8]) -> Self {
        ZoneState {
            map: base.to_vec(),
            first_visit: vec![-1; base.len()],
            visited: 0,
        }
    }

    /// [`ZoneState::new`] without first visits (`first_visit` stays empty): for an
    /// evaluation, which keeps only the count.
    pub fn untimed(base: &[i8]) -> Self {
        ZoneState {
            map: base.to_vec(),
            first_visit: Vec::new(),
            visited: 0,
        }
    }

    /// Marks the zones swept by the disc of radius `r` moving from `p0` to `p1` at `step`.
    /// Unreachable zones stay `-1` (they are never part of Z_max).
    #[inline]
    pub fn sweep(&mut self, grid: &ZoneGrid, p0: Vector, p1: Vector, r: f64, step: i32) {
        // only unvisited zones can change: the others skip the geometry
        let unvisited = |z: usize, s: &ZoneState| s.map[z] == UNVISITED;
        grid.for_each_swept_of(p0, p1, r, self, unvisited, |z, s| s.visit(z, step));
    }

    /// Marks zone `z` visited at `step` (unless it is unreachable or visited already).
    #[inline]
    pub fn visit(&mut self, z: usize, step: i32) {
        if self.map[z] == UNVISITED {
            self.map[z] = VISITED;
            if let Some(first) = self.first_visit.get_mut(z) {
                *first = step;
            }
            self.visited += 1;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R: f64 = 27.5;

    fn v(x: f64, y: f64) -> Vector {
        Vector::new(x, y)
    }

    fn swept(p0: Vector, p1: Vector) -> Vec<(usize, usize)> {
        let g = ZoneGrid::new(2750.0, 50);
        let mut out = Vec::new();
        g.for_each_swept(p0, p1, R, |z| out.push((z % 50, z / 50)));
        out
    }

    #[test]
    fn disc_centred_in_a_zone_covers_only_that_zone() {
        // centre (82.5, 82.5) is the middle of zone (1, 1); the disc (r = 27.5) touches the
        // zone's four edges from inside, overlapping no neighbour's interior.
        assert_eq!(swept(v(82.5, 82.5), v(82.5, 82.5)), vec![(1, 1)]);
    }

    #[test]
    fn disc_at_a_zone_corner_covers_four_zones() {
        assert_eq!(
            swept(v(110.0, 110.0), v(110.0, 110.0)),
            vec![(1, 1), (2, 1), (1, 2), (2, 2)]
        );
    }

    #[test]
    fn a_forward_move_covers_the_swept_stadium() {
        // along the row y = 82.5 from zone 1 to zone 2: the stadium touches rows 0 and 2
        // only along their edges, so it covers exactly zones (1,1), (2,1)
        assert_eq!(swept(v(82.5, 82.5), v(137.5, 82.5)), vec![(1, 1), (2, 1)]);
        // a diagonal move at 45 degrees from a zone centre reaches the corner neighbours
        let d = 55.0 * std::f64::consts::FRAC_1_SQRT_2;
        let z = swept(v(82.5, 82.5), v(82.5 + d, 82.5 + d));
        assert_eq!(z, vec![(1, 1), (2, 1), (1, 2), (2, 2)]);
    }

    #[test]
    fn segment_box_distance_matches_hand_cases() {
        let (lo, hi) = (v(0.0, 0.0), v(1.0, 1.0));
        // crossing the box: 0
        assert_eq!(
            segment_box_distance_sq(v(-1.0, 0.5), v(2.0, 0.5), lo, hi),
            0.0
        );
        // parallel above at height 3: distance 2
        assert_eq!(
            segment_box_distance_sq(v(-1.0, 3.0), v(2.0, 3.0), lo, hi),
            4.0
        );
        // the diagonal x + y = 3 passes the corner (1, 1) at distance 1/sqrt(2)
        let d2 = segment_box_distance_sq(v(3.0, 0.0), v(0.0, 3.0), lo, hi);
        assert!((d2 - 0.5).abs() < 1e-12, "{d2}");
        // a point
        assert_eq!(
            segment_box_distance_sq(v(4.0, 5.0), v(4.0, 5.0), lo, hi),
            9.0 + 16.0
        );
    }

    #[test]
    fn zone_state_counts_each_zone_once_and_keeps_unreachable() {
        let g = ZoneGrid::new(2750.0, 50);
        let mut base = vec![UNVISITED; g.len()];
        base[50 + 2] = UNREACHABLE;
        let mut s = ZoneState::new(&base);
        s.sweep(&g, v(110.0, 110.0), v(110.0, 110.0), R, 0);
        s.sweep(&g, v(110.0, 110.0), v(110.0, 110.0), R, 5);
        assert_eq!(s.visited, 3);
        assert_eq!(s.map[50 + 2], UNREACHABLE);
        assert_eq!(s.first_visit[50 + 1], 0);
    }

    #[test]
    fn an_untimed_zone_state_marks_and_counts_as_a_timed_one_without_first_visits() {
        let g = ZoneGrid::new(2750.0, 50);
        let mut base = vec![UNVISITED; g.len()];
        base[50 + 2] = UNREACHABLE;
        let (mut timed, mut untimed) = (ZoneState::new(&base), ZoneState::untimed(&base));
        for (s, step) in [
            (v(110.0, 110.0), 0),
            (v(160.0, 130.0), 4),
            (v(400.0, 90.0), 9),
        ] {
            timed.sweep(&g, v(110.0, 110.0), s, R, step);
            untimed.sweep(&g, v(110.0, 110.0), s, R, step);
        }
        assert!(timed.visited > 3);
        assert_eq!((untimed.visited, &untimed.map), (timed.visited, &timed.map));
        assert!(untimed.first_visit.is_empty());
    }
}
