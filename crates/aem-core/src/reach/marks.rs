//! Marking the zones a reached span covers: swept segments as zone ranges, arcs, centre zones.

use super::Reachability;
use super::curve::Curve;
use super::free_set::FreeSet;
use super::spans::Span;
use super::union_find::UnionFind;
use crate::geometry::CONTACT_TOLERANCE;
use crate::zones::{
    UNREACHABLE, UNVISITED, ZoneGrid, overlap_sq, point_box_distance_sq, segment_box_distance_sq,
};
use parry2d_f64::math::Vector;

/// What the spans connected to the start (node `free.nodes`), the start and its `slides`
/// cover: segments first (as zone ranges, filled once), then arcs (skipping zones already
/// marked); `crossings` counts the lattice points of each row span.
pub(super) fn reached(
    free: &FreeSet<'_>,
    sets: &mut UnionFind,
    crossings: &[usize],
    grid: &ZoneGrid,
    start: Vector,
    slides: &[Vector],
) -> Reachability {
    let root = sets.find(free.nodes);
    let mut maps = Maps::new(grid, free.radius);
    let mut arcs = Vec::new();
    let mut reachable_points = 0;
    for split in free.lines().chain(free.pieces.iter()) {
        for (s, span) in split.spans.iter().enumerate() {
            let node = split.first + s as u32;
            if sets.find(node) != root {
                continue;
            }
            // row spans are nodes 0.., and count the lattice points they hold
            reachable_points += crossings.get(node as usize).copied().unwrap_or(0);
            match split.curve {
                Curve::Seg { .. } => {
                    let (a, b) = (split.curve.at(span.t0), split.curve.at(span.t1));
                    maps.segment(a, b, &split.curve, span.t0, span.t1);
                }
                Curve::Arc { .. } => arcs.push((split.curve, *span)),
            }
        }
    }
    for &end in slides {
        let len = (end - start).length();
        let seg = Curve::Seg {
            a: start,
            d: (end - start).normalize_or_zero(),
            len,
        };
        maps.segment(start, end, &seg, 0.0, len);
    }
    let (base_map, centre_map) = maps.finish(start, &arcs);
    let count = |map: &[i8]| map.iter().filter(|&&z| z == UNVISITED).count();
    Reachability {
        max_zones: count(&base_map),
        centre_zones: count(&centre_map),
        base_map,
        centre_map,
        free_points: crossings.iter().sum(),
        reachable_points,
        spacing: free.h,
    }
}

/// The two maps being marked: the body's zones (segments collected in [`Marks`]) and the
/// centre's.
struct Maps<'g> {
    grid: &'g ZoneGrid,
    radius: f64,
    marks: Marks,
    centre_map: Vec<i8>,
    buf: Vec<f64>,
}

impl<'g> Maps<'g> {
    fn new(grid: &'g ZoneGrid, radius: f64) -> Self {
        Maps {
            grid,
            radius,
            marks: Marks::new(grid.n),
            centre_map: vec![UNREACHABLE; grid.len()],
            buf: Vec::new(),
        }
    }

    /// The zones the disc swept from `a` to `b` overlaps, and those its centre passes
    /// through (`a` to `b` is the segment `curve` from `t0` to `t1`).
    fn segment(&mut self, a: Vector, b: Vector, curve: &Curve, t0: f64, t1: f64) {
        self.marks.segment(self.grid, a, b, self.radius);
        let centre_map = &mut self.centre_map;
        centre_zones_along(self.grid, curve, t0, t1, &mut self.buf, |z| {
            centre_map[z] = UNVISITED
        });
    }

    /// The maps, with the start and the reached `arcs` marked too.
    fn finish(mut self, start: Vector, arcs: &[(Curve, Span)]) -> (Vec<i8>, Vec<i8>) {
        let grid = self.grid;
        self.marks.segment(grid, start, start, self.radius);
        self.centre_map[grid.zone_of(start)] = UNVISITED;
        let mut base_map = vec![UNREACHABLE; grid.len()];
        self.marks.fill(&mut base_map);
        let centre_map = &mut self.centre_map;
        for (curve, span) in arcs {
            if let Curve::Arc { c, r, .. } = *curve {
                arc_zones(grid, c, r, span.t0, span.t1, self.radius, &mut base_map);
            }
            centre_zones_along(grid, curve, span.t0, span.t1, &mut self.buf, |z| {
                centre_map[z] = UNVISITED
            });
        }
        (base_map, self.centre_map)
    }
}

/// Zones a disc swept along segments overlaps, collected as index ranges per zone row
/// (mostly horizontal segments) or zone column (mostly vertical ones) and filled once, so
/// that the cost is the number of ranges, not of zones times segments.
pub(super) struct Marks {
    n: usize,
    rows: Vec<Vec<(u32, u32)>>,
    cols: Vec<Vec<(u32, u32)>>,
}

impl Marks {
    pub(super) fn new(n: usize) -> Self {
        Marks {
            n,
            rows: vec![Vec::new(); n],
            cols: vec![Vec::new(); n],
        }
    }

    /// The zones [`ZoneGrid::for_each_swept`] calls for the disc of radius `r` swept from
    /// `p0` to `p1`: per zone row (or column) a contiguous range, found from the segment's
    /// extent and trimmed at both ends by the same exact test.
    pub(super) fn segment(&mut self, grid: &ZoneGrid, p0: Vector, p1: Vector, r: f64) {
        let d = p1 - p0;
        let across = d.x.abs() >= d.y.abs();
        // work in (u, v) = (x, y) for rows, (y, x) for columns
        let flip = |p: Vector| if across { p } else { Vector::new(p.y, p.x) };
        let (a, b) = (flip(p0), flip(p1));
        let r2 = overlap_sq(r);
        let reach = r - CONTACT_TOLERANCE;
        let side = grid.side;
        let last = self.n as f64 - 1.0;
        let idx = |v: f64| (v / side).floor().clamp(0.0, last) as usize;
        let hits = |iu: usize, iv: usize| {
            let (ix, iy) = if across { (iu, iv) } else { (iv, iu) };
            let lo = Vector::new(ix as f64 * side, iy as f64 * side);
            segment_box_distance_sq(p0, p1, lo, lo + Vector::splat(side)) < r2
        };
        let (vlo, vhi) = (a.y.min(b.y), a.y.max(b.y));
        for iv in idx(vlo - r)..=idx(vhi + r) {
            // the part of the segment within `reach` of the zone row's band
            let (w0, w1) = (iv as f64 * side - reach, (iv + 1) as f64 * side + reach);
            let (t0, t1) = if b.y == a.y {
                if a.y < w0 || a.y > w1 {
                    continue;
                }
                (0.0, 1.0)
            } else {
                let (s0, s1) = ((w0 - a.y) / (b.y - a.y), (w1 - a.y) / (b.y - a.y));
                (s0.min(s1).max(0.0), s0.max(s1).min(1.0))
            };
            if t0 > t1 {
                continue;
            }
            let (u0, u1) = (a.x + (b.x - a.x) * t0, a.x + (b.x - a.x) * t1);
            let (mut lo, mut hi) = (
                idx(u0.min(u1) - reach).saturating_sub(1),
                (idx(u0.max(u1) + reach) + 1).min(self.n - 1),
            );
            while lo <= hi && !hits(lo, iv) {
                lo += 1;
            }
            while hi > lo && !hits(hi, iv) {
                hi -= 1;
            }
            if lo <= hi {
                let list = if across {
                    &mut self.rows[iv]
                } else {
                    &mut self.cols[iv]
                };
                list.push((lo as u32, hi as u32));
            }
        }
    }

    /// Marks every collected zone `UNVISITED` in `map`.
    pub(super) fn fill(&mut self, map: &mut [i8]) {
        let n = self.n;
        for (transposed, lists) in [(false, &mut self.rows), (true, &mut self.cols)] {
            for (iv, list) in lists.iter_mut().enumerate() {
                list.sort_unstable();
                let mut next = 0u32; // first index not yet marked in this row / column
                for &(lo, hi) in list.iter() {
                    for iu in lo.max(next)..=hi {
                        let z = if transposed {
                            iu as usize * n + iv
                        } else {
                            iv * n + iu as usize
                        };
                        map[z] = UNVISITED;
                    }
                    next = next.max(hi + 1);
                }
            }
        }
    }
}

/// Calls `f` for every zone holding a point of `curve` between `t0` and `t1` under the
/// centre rule ([`ZoneGrid::zone_of`]); `ts` is scratch space.
pub(super) fn centre_zones_along(
    grid: &ZoneGrid,
    curve: &Curve,
    t0: f64,
    t1: f64,
    ts: &mut Vec<f64>,
    mut f: impl FnMut(usize),
) {
    let (p, q) = (curve.at(t0), curve.at(t1));
    if let Curve::Seg { d, .. } = curve
        && (d.x == 0.0 || d.y == 0.0)
    {
        // along a row or column: the zones between the ends'
        let (a, b) = (grid.zone_of(p), grid.zone_of(q));
        let (a, b) = (a.min(b), a.max(b));
        let step = if d.y == 0.0 { 1 } else { grid.n };
        (a..=b).step_by(step).for_each(f);
        return;
    }
    let (lo, hi) = match curve {
        Curve::Seg { .. } => (p.min(q), p.max(q)),
        Curve::Arc { .. } => curve.bounds(),
    };
    let side = grid.side;
    let last = grid.n as f64 - 1.0;
    // zone edges as zone_of sees them: a point within ε below an edge is on it
    let edges = |a: f64, b: f64| {
        let i0 = ((a + CONTACT_TOLERANCE) / side).floor().clamp(0.0, last) as usize;
        let i1 = ((b + CONTACT_TOLERANCE) / side).floor().clamp(0.0, last) as usize;
        i0 + 1..=i1
    };
    ts.clear();
    ts.push(t0);
    ts.push(t1);
    for i in edges(lo.x, hi.x) {
        curve.line_crossings(
            Vector::new(i as f64 * side - CONTACT_TOLERANCE, 0.0),
            Vector::new(0.0, 1.0),
            ts,
        );
    }
    for j in edges(lo.y, hi.y) {
        curve.line_crossings(
            Vector::new(0.0, j as f64 * side - CONTACT_TOLERANCE),
            Vector::new(1.0, 0.0),
            ts,
        );
    }
    ts.retain(|&t| t >= t0 && t <= t1);
    ts.sort_by(f64::total_cmp);
    for &t in ts.iter() {
        f(grid.zone_of(curve.at(t)));
    }
    for w in ts.windows(2) {
        f(grid.zone_of(curve.at(0.5 * (w[0] + w[1]))));
    }
}

/// Marks `UNVISITED` in `map` every zone whose interior the disc of radius `r` overlaps by
/// more than the contact tolerance somewhere along the arc of centre `c`, radius `rc`,
/// angles `[t0, t1]` — every zone whose reach (`dist < r − ε`) the arc meets. The arc is
/// cut into pieces about a zone or a radius long, each tested against the zones near it.
pub(super) fn arc_zones(
    grid: &ZoneGrid,
    c: Vector,
    rc: f64,
    t0: f64,
    t1: f64,
    r: f64,
    map: &mut [i8],
) {
    let piece = (grid.side.max(r) / rc).min(std::f64::consts::FRAC_PI_2);
    let count = (((t1 - t0) / piece).ceil() as usize).max(1);
    let mut ts = Vec::new();
    for k in 0..count {
        let a0 = t0 + (t1 - t0) * k as f64 / count as f64;
        let a1 = if k + 1 == count {
            t1
        } else {
            t0 + (t1 - t0) * (k + 1) as f64 / count as f64
        };
        sub_arc_zones(grid, c, rc, a0, a1, r, map, &mut ts);
    }
}

#[allow(clippy::too_many_arguments)]
fn sub_arc_zones(
    grid: &ZoneGrid,
    c: Vector,
    rc: f64,
    t0: f64,
    t1: f64,
    r: f64,
    map: &mut [i8],
    ts: &mut Vec<f64>,
) {
    let arc = Curve::Arc { c, r: rc, t0, t1 };
    let (a, b) = (arc.at(t0), arc.at(t1));
    let (mut lo, mut hi) = (a.min(b), a.max(b));
    for k in 0..4 {
        let theta = k as f64 * std::f64::consts::FRAC_PI_2;
        if Curve::angle_param(t0, t1, theta).is_some() {
            let p = arc.at(theta);
            lo = lo.min(p);
            hi = hi.max(p);
        }
    }
    let reach = r - CONTACT_TOLERANCE;
    let last = grid.n as f64 - 1.0;
    let idx = |v: f64| (v / grid.side).floor().clamp(0.0, last) as usize;
    let r2 = overlap_sq(r);
    for iy in idx(lo.y - r)..=idx(hi.y + r) {
        for ix in idx(lo.x - r)..=idx(hi.x + r) {
            let z = iy * grid.n + ix;
            if map[z] == UNVISITED {
                continue;
            }
            let zlo = Vector::new(ix as f64 * grid.side, iy as f64 * grid.side);
            let zhi = zlo + Vector::splat(grid.side);
            // the zone's reach: two crossed rectangles and four corner discs; the arc
            // meets it if an end lies in it, it passes nearest a corner within the reach,
            // or it crosses a rectangle's edge
            let hit = point_box_distance_sq(a, zlo, zhi) < r2
                || point_box_distance_sq(b, zlo, zhi) < r2
                || [
                    zlo,
                    zhi,
                    Vector::new(zlo.x, zhi.y),
                    Vector::new(zhi.x, zlo.y),
                ]
                .iter()
                .any(|&q| {
                    let v = q - c;
                    Curve::angle_param(t0, t1, v.y.atan2(v.x)).is_some()
                        && (v.length() - rc).abs() < reach
                })
                || [
                    (zlo - Vector::new(reach, 0.0), zhi + Vector::new(reach, 0.0)),
                    (zlo - Vector::new(0.0, reach), zhi + Vector::new(0.0, reach)),
                ]
                .iter()
                .any(|&(blo, bhi)| {
                    ts.clear();
                    let (ex, ey) = (Vector::new(1.0, 0.0), Vector::new(0.0, 1.0));
                    arc.line_crossings(blo, ex, ts);
                    arc.line_crossings(bhi, ex, ts);
                    arc.line_crossings(blo, ey, ts);
                    arc.line_crossings(bhi, ey, ts);
                    ts.iter().any(|&t| {
                        let p = arc.at(t);
                        p.x >= blo.x && p.x <= bhi.x && p.y >= blo.y && p.y <= bhi.y
                    })
                });
            if hit {
                map[z] = UNVISITED;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    //! Hand-computed swept and arc zones, so that a changed sign or operator in them shows.
    use super::*;
    use std::f64::consts::{FRAC_PI_2, TAU};

    fn v(x: f64, y: f64) -> Vector {
        Vector::new(x, y)
    }

    /// A small deterministic generator for the sampled checks.
    struct Lcg(u64);

    impl Lcg {
        fn next(&mut self) -> f64 {
            self.0 = self
                .0
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (self.0 >> 11) as f64 / (1u64 << 53) as f64
        }
    }

    fn swept(grid: &ZoneGrid, p0: Vector, p1: Vector, r: f64) -> Vec<usize> {
        let mut out = Vec::new();
        grid.for_each_swept(p0, p1, r, |z| out.push(z));
        out.sort_unstable();
        out
    }

    fn marked(grid: &ZoneGrid, p0: Vector, p1: Vector, r: f64) -> Vec<usize> {
        let mut marks = Marks::new(grid.n);
        marks.segment(grid, p0, p1, r);
        let mut map = vec![UNREACHABLE; grid.n * grid.n];
        marks.fill(&mut map);
        (0..map.len()).filter(|&z| map[z] == UNVISITED).collect()
    }

    #[test]
    fn marks_of_a_swept_disc_are_the_zones_for_each_swept_calls() {
        // hand-made: along a row, a column, a diagonal, a point, an edge of the room
        let grid = ZoneGrid::new(550.0, 10);
        let r = 27.5;
        for (p0, p1) in [
            (v(82.5, 82.5), v(412.5, 82.5)),
            (v(82.5, 82.5), v(82.5, 300.0)),
            (v(60.0, 70.0), v(480.0, 400.0)),
            (v(480.0, 60.0), v(70.0, 500.0)),
            (v(275.0, 275.0), v(275.0, 275.0)),
            (v(27.5, 27.5), v(522.5, 27.5)),
            (v(110.0, 110.0), v(164.9, 110.0)),
        ] {
            for (a, b) in [(p0, p1), (p1, p0)] {
                assert_eq!(marked(&grid, a, b, r), swept(&grid, a, b, r), "{a} -> {b}");
            }
        }
        // sampled: steps of up to 3 zones in any direction, radii up to 2 zones; and long
        // sweeps of thin discs across many rows and columns
        let mut rng = Lcg(7);
        for k in 0..4000 {
            let p0 = v(rng.next() * 550.0, rng.next() * 550.0);
            let (len, angle) = (rng.next() * 165.0, rng.next() * TAU);
            let (len, r) = if k < 3000 {
                (len, 1.0 + rng.next() * 109.0)
            } else {
                (len * 3.0, 1.0 + rng.next() * 20.0)
            };
            let p1 = p0 + v(angle.cos(), angle.sin()) * len;
            assert_eq!(
                marked(&grid, p0, p1, r),
                swept(&grid, p0, p1, r),
                "{p0} -> {p1}, {r}"
            );
        }
    }

    /// The zones whose reach (`r − ε`) a sample of points on the arc meets.
    fn sampled_arc(grid: &ZoneGrid, c: Vector, rc: f64, t0: f64, t1: f64, r: f64) -> Vec<usize> {
        let mut map = vec![UNREACHABLE; grid.n * grid.n];
        let k = 4000;
        for i in 0..=k {
            let t = t0 + (t1 - t0) * i as f64 / k as f64;
            let p = c + v(t.cos(), t.sin()) * rc;
            grid.for_each_swept(p, p, r, |z| map[z] = UNVISITED);
        }
        (0..map.len()).filter(|&z| map[z] == UNVISITED).collect()
    }

    fn arc_marks(grid: &ZoneGrid, c: Vector, rc: f64, t0: f64, t1: f64, r: f64) -> Vec<usize> {
        let mut map = vec![UNREACHABLE; grid.n * grid.n];
        arc_zones(grid, c, rc, t0, t1, r, &mut map);
        (0..map.len()).filter(|&z| map[z] == UNVISITED).collect()
    }

    #[test]
    fn arc_zones_are_the_zones_the_swept_arc_reaches() {
        // between the zones a fine sample of the arc reaches with r and with r + 0.5 mm
        let grid = ZoneGrid::new(550.0, 10);
        let mut rng = Lcg(11);
        for _ in 0..300 {
            let c = v(100.0 + rng.next() * 350.0, 100.0 + rng.next() * 350.0);
            let rc = 5.0 + rng.next() * 150.0;
            let t0 = (rng.next() - 0.5) * TAU;
            let t1 = t0 + rng.next() * TAU;
            let r = 5.0 + rng.next() * 40.0;
            let got = arc_marks(&grid, c, rc, t0, t1, r);
            let inner = sampled_arc(&grid, c, rc, t0, t1, r);
            let outer = sampled_arc(&grid, c, rc, t0, t1, r + 0.5);
            let what = format!("arc at {c}, radius {rc}, [{t0}, {t1}], disc {r}");
            assert!(
                inner.iter().all(|z| got.contains(z)),
                "{what}: misses a zone"
            );
            assert!(
                got.iter().all(|z| outer.contains(z)),
                "{what}: marks too much"
            );
        }
        // by hand: a quarter arc of radius 110 about the zone corner (275, 275), disc 27.5:
        // it stays within 110 ± 27.5 of the corner, so the four zones at the corner
        // (0 to 55 mm away) are not reached, and the zone it passes through is
        let got = arc_marks(&grid, v(275.0, 275.0), 110.0, 0.0, FRAC_PI_2, 27.5);
        let zone = |ix: usize, iy: usize| iy * 10 + ix;
        for z in [zone(4, 4), zone(5, 4), zone(4, 5), zone(5, 5)] {
            assert!(!got.contains(&z), "{got:?}");
        }
        // the arc's middle (275 + 77.8, 275 + 77.8) lies in zone (6, 6)
        assert!(got.contains(&zone(6, 6)), "{got:?}");
    }
}
