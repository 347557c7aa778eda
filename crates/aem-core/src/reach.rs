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

use crate::geometry::{CONTACT_TOLERANCE, Geometry, Shape};
use crate::zones::{
    UNREACHABLE, UNVISITED, ZoneGrid, overlap_sq, point_box_distance_sq, segment_box_distance_sq,
};
use parry2d_f64::math::Vector;
use std::f64::consts::TAU;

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

/// A curve robot centres can lie on: a segment or an arc (angles in radians, CCW).
#[derive(Debug, Clone, Copy)]
enum Curve {
    /// `a + t·d`, `t ∈ [0, len]`, `d` a unit vector.
    Seg { a: Vector, d: Vector, len: f64 },
    /// `c + r·(cos t, sin t)`, `t ∈ [t0, t1]`, `t1 − t0 ≤ 2π`.
    Arc { c: Vector, r: f64, t0: f64, t1: f64 },
}

impl Curve {
    fn at(&self, t: f64) -> Vector {
        match *self {
            Curve::Seg { a, d, .. } => a + d * t,
            Curve::Arc { c, r, .. } => c + Vector::new(t.cos(), t.sin()) * r,
        }
    }

    fn range(&self) -> (f64, f64) {
        match *self {
            Curve::Seg { len, .. } => (0.0, len),
            Curve::Arc { t0, t1, .. } => (t0, t1),
        }
    }

    /// Axis-aligned bounds (conservative for arcs: the whole circle).
    fn bounds(&self) -> (Vector, Vector) {
        match *self {
            Curve::Seg { a, d, len } => {
                let b = a + d * len;
                (a.min(b), a.max(b))
            }
            Curve::Arc { c, r, .. } => (c - Vector::splat(r), c + Vector::splat(r)),
        }
    }

    /// The parameter of angle `theta` on an arc, if it lies in the arc's range.
    fn angle_param(t0: f64, t1: f64, theta: f64) -> Option<f64> {
        let t = t0 + (theta - t0).rem_euclid(TAU);
        (t <= t1).then_some(t)
    }

    /// Parameters (unsorted, possibly outside the range) where the curve meets the
    /// infinite line through `p` along the unit vector `e`.
    fn line_crossings(&self, p: Vector, e: Vector, out: &mut Vec<f64>) {
        match *self {
            Curve::Seg { a, d, .. } => {
                let den = cross(d, e);
                if den != 0.0 {
                    out.push(-cross(a - p, e) / den);
                }
            }
            Curve::Arc { c, r, t0, t1 } => {
                let n = Vector::new(-e.y, e.x);
                let off = (c - p).dot(n);
                if off.abs() <= r {
                    let foot = c - n * off;
                    let half = (r * r - off * off).max(0.0).sqrt();
                    for q in [foot + e * half, foot - e * half] {
                        let v = q - c;
                        out.extend(Curve::angle_param(t0, t1, v.y.atan2(v.x)));
                    }
                }
            }
        }
    }

    /// Parameters where the curve meets the circle of centre `o` and radius `rho`.
    fn circle_crossings(&self, o: Vector, rho: f64, out: &mut Vec<f64>) {
        match *self {
            Curve::Seg { a, d, .. } => {
                let w = a - o;
                let foot = -w.dot(d);
                let off2 = (w + d * foot).length_squared();
                if off2 <= rho * rho {
                    let half = (rho * rho - off2).sqrt();
                    out.push(foot - half);
                    out.push(foot + half);
                }
            }
            Curve::Arc { c, r, t0, t1 } => {
                let v = o - c;
                let dist = v.length();
                if dist == 0.0 || dist > r + rho || dist < (r - rho).abs() {
                    return;
                }
                let cos = ((r * r + dist * dist - rho * rho) / (2.0 * r * dist)).clamp(-1.0, 1.0);
                let (phi, alpha) = (v.y.atan2(v.x), cos.acos());
                out.extend(Curve::angle_param(t0, t1, phi + alpha));
                out.extend(Curve::angle_param(t0, t1, phi - alpha));
            }
        }
    }

    /// Parameters where the curve meets the outline of `shape` grown by `radius` (a
    /// superset: the full lines of a wall's sides and the full circles of its ends).
    fn outline_crossings(&self, shape: &Shape, radius: f64, out: &mut Vec<f64>) {
        match shape {
            Shape::Wall(s) => {
                self.circle_crossings(s.a, radius, out);
                self.circle_crossings(s.b, radius, out);
                let u = (s.b - s.a).normalize_or_zero();
                if u != Vector::ZERO {
                    let n = Vector::new(-u.y, u.x) * radius;
                    self.line_crossings(s.a + n, u, out);
                    self.line_crossings(s.a - n, u, out);
                }
            }
            Shape::Circle { center, ball } => {
                self.circle_crossings(*center, ball.radius + radius, out)
            }
        }
    }

    /// The point of parameter nearest to `p` and its distance from `p`, if the point lies
    /// in the curve's range.
    fn locate(&self, p: Vector) -> Option<(f64, f64)> {
        let t = match *self {
            Curve::Seg { a, d, len } => (p - a).dot(d).clamp(0.0, len),
            Curve::Arc { c, t0, t1, .. } => {
                let v = p - c;
                let theta = v.y.atan2(v.x);
                match Curve::angle_param(t0, t1, theta) {
                    Some(t) => t,
                    // just outside the range: the nearer end
                    None => {
                        let before = (t0 - theta).rem_euclid(TAU);
                        let after = (theta - t1).rem_euclid(TAU);
                        if before < after { t0 } else { t1 }
                    }
                }
            }
        };
        Some((t, (self.at(t) - p).length()))
    }
}

#[inline]
fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// What blocks a stretch of a curve: a shape (its index) or the outside of the room.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Blocker {
    Shape(u32),
    Outside,
}

/// A free stretch `[t0, t1]` of a curve, with what blocks it at each end (`None`: the end of
/// the curve itself).
#[derive(Debug, Clone, Copy)]
struct Span {
    t0: f64,
    t1: f64,
    lo: Option<Blocker>,
    hi: Option<Blocker>,
}

/// The parameter ranges of `curve` inside `shape` grown by `radius` (open: contact is free),
/// appended to `out` as `(from, to, blocker)`; `scratch` is reused.
fn blocked_by(
    curve: &Curve,
    shape: &Shape,
    k: u32,
    radius: f64,
    scratch: &mut Vec<f64>,
    out: &mut Vec<(f64, f64, Blocker)>,
) {
    let (t0, t1) = curve.range();
    if let Curve::Seg { a, d, .. } = *curve {
        // a line meets a convex shape in one interval: the union of where it is inside
        // the end discs and the band of a wall (or the disc of an obstacle)
        if let Some((lo, hi)) = line_inside(a, d, shape, radius) {
            let (lo, hi) = (lo.max(t0), hi.min(t1));
            if lo < hi {
                out.push((lo, hi, Blocker::Shape(k)));
            }
        }
        return;
    }
    if let Curve::Arc { c, r, .. } = *curve {
        if shape.distance(c) >= r + radius {
            return; // the whole circle is out of the shape's reach
        }
    }
    scratch.clear();
    scratch.push(t0);
    scratch.push(t1);
    curve.outline_crossings(shape, radius, scratch);
    scratch.retain(|&t| t >= t0 && t <= t1 && t.is_finite());
    scratch.sort_by(f64::total_cmp);
    scratch.dedup();
    let mut run: Option<(f64, f64)> = None;
    for w in scratch.windows(2) {
        let (a, b) = (w[0], w[1]);
        let inside = shape.distance(curve.at(0.5 * (a + b))) < radius;
        match (inside, run.as_mut()) {
            (true, Some(r)) => r.1 = b,
            (true, None) => run = Some((a, b)),
            (false, Some(_)) => {
                if let Some((a, b)) = run.take() {
                    out.push((a, b, Blocker::Shape(k)));
                }
            }
            (false, None) => {}
        }
    }
    if let Some((a, b)) = run {
        out.push((a, b, Blocker::Shape(k)));
    }
}

/// The open parameter interval where the line `p + t·d` (`d` a unit vector) lies inside
/// `shape` grown by `radius` (closer than `radius`), if any.
fn line_inside(p: Vector, d: Vector, shape: &Shape, radius: f64) -> Option<(f64, f64)> {
    // where the line is inside the disc of centre `c` and radius `rho`
    let disc = |c: Vector, rho: f64| -> Option<(f64, f64)> {
        let w = p - c;
        let foot = -w.dot(d);
        let off2 = (w + d * foot).length_squared();
        (off2 < rho * rho).then(|| {
            let half = (rho * rho - off2).sqrt();
            (foot - half, foot + half)
        })
    };
    // where `lo < v0 + t·dv < hi`
    let slab = |v0: f64, dv: f64, lo: f64, hi: f64| -> Option<(f64, f64)> {
        if dv == 0.0 {
            return (lo < v0 && v0 < hi).then_some((f64::NEG_INFINITY, f64::INFINITY));
        }
        let (a, b) = ((lo - v0) / dv, (hi - v0) / dv);
        Some((a.min(b), a.max(b)))
    };
    match shape {
        Shape::Circle { center, ball } => disc(*center, ball.radius + radius),
        Shape::Wall(s) => {
            let v = s.b - s.a;
            let len = v.length();
            let u = v / len;
            let n = Vector::new(-u.y, u.x);
            let w = p - s.a;
            let band = slab(w.dot(n), d.dot(n), -radius, radius).and_then(|(a0, a1)| {
                let (b0, b1) = slab(w.dot(u), d.dot(u), 0.0, len)?;
                let (lo, hi) = (a0.max(b0), a1.min(b1));
                (lo < hi).then_some((lo, hi))
            });
            [disc(s.a, radius), disc(s.b, radius), band]
                .into_iter()
                .flatten()
                .reduce(|(a0, a1), (b0, b1)| (a0.min(b0), a1.max(b1)))
        }
    }
}

/// The parameter ranges of `curve` outside the room `[0, size]²`, appended to `out`.
fn outside_room(
    curve: &Curve,
    size: f64,
    scratch: &mut Vec<f64>,
    out: &mut Vec<(f64, f64, Blocker)>,
) {
    let (t0, t1) = curve.range();
    scratch.clear();
    scratch.push(t0);
    scratch.push(t1);
    let (x, y) = (Vector::new(1.0, 0.0), Vector::new(0.0, 1.0));
    curve.line_crossings(Vector::ZERO, x, scratch);
    curve.line_crossings(Vector::new(0.0, size), x, scratch);
    curve.line_crossings(Vector::ZERO, y, scratch);
    curve.line_crossings(Vector::new(size, 0.0), y, scratch);
    scratch.retain(|&t| t >= t0 && t <= t1 && t.is_finite());
    scratch.sort_by(f64::total_cmp);
    scratch.dedup();
    for w in scratch.windows(2) {
        let p = curve.at(0.5 * (w[0] + w[1]));
        if !((0.0..=size).contains(&p.x) && (0.0..=size).contains(&p.y)) {
            out.push((w[0], w[1], Blocker::Outside));
        }
    }
}

/// The free spans of a curve given its blocked ranges (sorted here); spans of zero length
/// (a pinch where two blocked ranges touch) are dropped.
fn free_spans(range: (f64, f64), blocked: &mut [(f64, f64, Blocker)], out: &mut Vec<Span>) {
    blocked.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut cur, mut lo) = (range.0, None);
    for &(a, b, who) in blocked.iter() {
        if a > cur {
            out.push(Span {
                t0: cur,
                t1: a,
                lo,
                hi: Some(who),
            });
        }
        if b > cur {
            cur = b;
            lo = Some(who);
        }
    }
    if range.1 > cur {
        out.push(Span {
            t0: cur,
            t1: range.1,
            lo,
            hi: None,
        });
    }
}

/// Union-find over nodes (spans and the start).
struct Sets {
    parent: Vec<u32>,
}

impl Sets {
    fn new(n: usize) -> Self {
        Sets {
            parent: (0..n as u32).collect(),
        }
    }

    fn find(&mut self, mut x: u32) -> u32 {
        while self.parent[x as usize] != x {
            let p = self.parent[x as usize];
            self.parent[x as usize] = self.parent[p as usize];
            x = p;
        }
        x
    }

    fn union(&mut self, a: u32, b: u32) {
        let (a, b) = (self.find(a), self.find(b));
        if a != b {
            self.parent[a.max(b) as usize] = a.min(b);
        }
    }
}

/// A curve split into free spans; node ids `first..first + spans.len()`.
struct Split {
    curve: Curve,
    spans: Vec<Span>,
    first: u32,
}

impl Split {
    /// The node of the span containing parameter `t` (within `tol`).
    fn span_at(&self, t: f64, tol: f64) -> Option<u32> {
        let i = self.spans.partition_point(|s| s.t1 < t - tol);
        let s = self.spans.get(i)?;
        (s.t0 - tol <= t).then_some(self.first + i as u32)
    }

    /// [`Split::span_at`] starting from span `*at` and leaving it at the span found, so
    /// that increasing parameters cost a linear walk; falls back to a binary search.
    fn span_from(&self, at: &mut u32, t: f64, tol: f64) -> Option<u32> {
        let mut i = *at as usize;
        if i >= self.spans.len() || self.spans[i].t0 - tol > t {
            i = self.spans.partition_point(|s| s.t1 < t - tol);
        } else {
            while i < self.spans.len() && self.spans[i].t1 < t - tol {
                i += 1;
            }
        }
        *at = i as u32;
        let s = self.spans.get(i)?;
        (s.t0 - tol <= t).then_some(self.first + i as u32)
    }
}

/// An end of one of a shape's contact curves: (curve index within the shape, its last end?).
type CurveEnd = (usize, bool);

/// The contact curves of a shape grown by `r`: a wall's two sides and two end half-circles,
/// an obstacle's circle.
fn contact_curves(shape: &Shape, r: f64, out: &mut Vec<Curve>) {
    match shape {
        Shape::Wall(s) => {
            let v = s.b - s.a;
            let len = v.length();
            let d = v / len;
            let n = Vector::new(-d.y, d.x);
            let up = n.y.atan2(n.x);
            out.push(Curve::Seg {
                a: s.a + n * r,
                d,
                len,
            });
            out.push(Curve::Seg {
                a: s.a - n * r,
                d,
                len,
            });
            // the end caps: around b from +n clockwise to −n (facing +d), around a from
            // −n clockwise to +n (facing −d); as CCW ranges
            out.push(Curve::Arc {
                c: s.b,
                r,
                t0: up - std::f64::consts::PI,
                t1: up,
            });
            out.push(Curve::Arc {
                c: s.a,
                r,
                t0: up,
                t1: up + std::f64::consts::PI,
            });
        }
        Shape::Circle { center, ball } => out.push(Curve::Arc {
            c: *center,
            r: ball.radius + r,
            t0: 0.0,
            t1: TAU,
        }),
    }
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
    let shapes = geometry.shapes();
    let m = (size / h).floor() as usize + 1;
    let coord = |i: usize| i as f64 * h;
    let mut scratch = Vec::new();
    let mut blocked = Vec::new();

    // Shapes whose grown bounds meet each scan line (the same lines on both axes).
    let bounds: Vec<(Vector, Vector)> = shapes
        .iter()
        .map(|s| {
            let (lo, hi) = shape_bounds(s);
            (lo - Vector::splat(radius), hi + Vector::splat(radius))
        })
        .collect();
    let lines_of = |lo: f64, hi: f64| {
        let a = (lo / h).ceil().max(0.0) as usize;
        let b = ((hi / h).floor().max(-1.0) as isize).min(m as isize - 1);
        a..(b + 1).max(0) as usize
    };
    let mut on_row: Vec<Vec<u32>> = vec![Vec::new(); m];
    let mut on_col: Vec<Vec<u32>> = vec![Vec::new(); m];
    for (k, (lo, hi)) in bounds.iter().enumerate() {
        for j in lines_of(lo.y, hi.y) {
            on_row[j].push(k as u32);
        }
        for i in lines_of(lo.x, hi.x) {
            on_col[i].push(k as u32);
        }
    }

    // Scan lines: rows first (node ids in row order), then columns.
    let mut next = 0u32;
    let mut split_line = |at: f64, horizontal: bool, list: &[u32], next: &mut u32| {
        let curve = if horizontal {
            Curve::Seg {
                a: Vector::new(0.0, at),
                d: Vector::new(1.0, 0.0),
                len: size,
            }
        } else {
            Curve::Seg {
                a: Vector::new(at, 0.0),
                d: Vector::new(0.0, 1.0),
                len: size,
            }
        };
        blocked.clear();
        for &k in list {
            blocked_by(
                &curve,
                &shapes[k as usize],
                k,
                radius,
                &mut scratch,
                &mut blocked,
            );
        }
        let mut spans = Vec::new();
        free_spans(curve.range(), &mut blocked, &mut spans);
        let first = *next;
        *next += spans.len() as u32;
        Split {
            curve,
            spans,
            first,
        }
    };
    let rows: Vec<Split> = (0..m)
        .map(|j| split_line(coord(j), true, &on_row[j], &mut next))
        .collect();
    let cols: Vec<Split> = (0..m)
        .map(|i| split_line(coord(i), false, &on_col[i], &mut next))
        .collect();

    // Contact curves, each split into free portions.
    let mut curves = Vec::new();
    let mut owner = Vec::new();
    let mut first_curve = Vec::with_capacity(shapes.len() + 1);
    for (k, s) in shapes.iter().enumerate() {
        first_curve.push(curves.len());
        let before = curves.len();
        contact_curves(s, radius, &mut curves);
        owner.extend(std::iter::repeat_n(k as u32, curves.len() - before));
    }
    first_curve.push(curves.len());
    let mut pieces: Vec<Split> = Vec::with_capacity(curves.len());
    for (c, curve) in curves.iter().enumerate() {
        let (lo, hi) = curve.bounds();
        blocked.clear();
        for (k, (blo, bhi)) in bounds.iter().enumerate() {
            if k as u32 == owner[c] || blo.x > hi.x || bhi.x < lo.x || blo.y > hi.y || bhi.y < lo.y
            {
                continue;
            }
            blocked_by(
                curve,
                &shapes[k],
                k as u32,
                radius,
                &mut scratch,
                &mut blocked,
            );
        }
        outside_room(curve, size, &mut scratch, &mut blocked);
        let mut spans = Vec::new();
        free_spans(curve.range(), &mut blocked, &mut spans);
        let first = next;
        next += spans.len() as u32;
        pieces.push(Split {
            curve: *curve,
            spans,
            first,
        });
    }
    let start_node = next;
    let mut sets = Sets::new(next as usize + 1);

    // Rows meet columns at lattice points.
    let mut cursor = vec![0usize; m];
    let mut crossings = vec![0usize; rows.iter().map(|r| r.spans.len()).sum()];
    for (j, row) in rows.iter().enumerate() {
        let y = coord(j);
        for (s, span) in row.spans.iter().enumerate() {
            for i in lines_of(span.t0, span.t1) {
                let col = &cols[i];
                let c = &mut cursor[i];
                while *c < col.spans.len() && col.spans[*c].t1 < y {
                    *c += 1;
                }
                if let Some(cs) = col.spans.get(*c) {
                    if cs.t0 <= y {
                        let node = row.first + s as u32;
                        sets.union(node, col.first + *c as u32);
                        crossings[node as usize] += 1;
                    }
                }
            }
        }
    }

    // Intervals end on the contact portions of the shape that bounds them.
    // per contact curve, the span the last lookup found (lookups come in runs of
    // increasing parameter: a row after another meets a side at a higher point)
    let mut cursors = vec![0u32; pieces.len()];
    let portion_at = |cursors: &mut [u32], p: Vector, k: u32| -> Option<u32> {
        let mut on = |c: usize| {
            let piece = &pieces[c];
            let (t, d) = piece.curve.locate(p)?;
            let tol = match piece.curve {
                Curve::Seg { .. } => SAME_POINT,
                Curve::Arc { r, .. } => SAME_POINT / r,
            };
            if d > SAME_POINT {
                return None;
            }
            piece.span_from(&mut cursors[c], t, tol)
        };
        let (c0, c1) = (first_curve[k as usize], first_curve[k as usize + 1]);
        // the curve of a wall's outline that `p` faces: a side, or the cap beyond an end
        let likely = match &shapes[k as usize] {
            Shape::Wall(w) => {
                let v = w.b - w.a;
                let along = (p - w.a).dot(v);
                c0 + if along > v.length_squared() {
                    2
                } else if along < 0.0 {
                    3
                } else if cross(v, p - w.a) >= 0.0 {
                    0
                } else {
                    1
                }
            }
            Shape::Circle { .. } => c0,
        };
        on(likely).or_else(|| (c0..c1).filter(|&c| c != likely).find_map(on))
    };
    let mut joins = Vec::new();
    for line in rows.iter().chain(cols.iter()) {
        for (s, span) in line.spans.iter().enumerate() {
            let node = line.first + s as u32;
            for (t, who) in [(span.t0, span.lo), (span.t1, span.hi)] {
                if let Some(Blocker::Shape(k)) = who {
                    if let Some(p) = portion_at(&mut cursors, line.curve.at(t), k) {
                        joins.push((node, p));
                    }
                }
            }
        }
    }
    for (a, b) in joins.drain(..) {
        sets.union(a, b);
    }

    // Portions meet at corners: a portion ending where it enters another shape's grown
    // outline continues on that outline. Consecutive curves of a shape meet at their ends.
    for (k, shape) in shapes.iter().enumerate() {
        let (c0, c1) = (first_curve[k], first_curve[k + 1]);
        for piece in &pieces[c0..c1] {
            for (s, span) in piece.spans.iter().enumerate() {
                let node = piece.first + s as u32;
                for (t, who) in [(span.t0, span.lo), (span.t1, span.hi)] {
                    if let Some(Blocker::Shape(j)) = who {
                        if let Some(p) = portion_at(&mut cursors, piece.curve.at(t), j) {
                            joins.push((node, p));
                        }
                    }
                }
            }
        }
        // (curve, end) pairs that are the same point: for a wall, side +n ends where the
        // cap at b ends, side −n ends where it starts, the cap at a runs from side +n's
        // start to side −n's; an obstacle's circle closes on itself
        let pairs: &[(CurveEnd, CurveEnd)] = match shape {
            Shape::Wall(_) => &[
                ((0, true), (2, true)),
                ((1, true), (2, false)),
                ((3, false), (0, false)),
                ((3, true), (1, false)),
            ],
            Shape::Circle { .. } => &[((0, false), (0, true))],
        };
        let end_node = |c: usize, last: bool| -> Option<u32> {
            let piece = &pieces[c];
            let (t0, t1) = piece.curve.range();
            if last {
                piece.spans.last().filter(|s| s.t1 == t1)?;
                Some(piece.first + piece.spans.len() as u32 - 1)
            } else {
                piece.spans.first().filter(|s| s.t0 == t0)?;
                Some(piece.first)
            }
        };
        for &((ca, la), (cb, lb)) in pairs {
            if let (Some(x), Some(y)) = (end_node(c0 + ca, la), end_node(c0 + cb, lb)) {
                joins.push((x, y));
            }
        }
    }
    for (a, b) in joins.drain(..) {
        sets.union(a, b);
    }

    // The start slides along ±x and ±y to the nearest scan line or to a contact.
    let mut slides = Vec::new();
    for (dir, horizontal) in [
        (Vector::new(0.0, -1.0), true),
        (Vector::new(0.0, 1.0), true),
        (Vector::new(-1.0, 0.0), false),
        (Vector::new(1.0, 0.0), false),
    ] {
        let along = if horizontal { start.y } else { start.x };
        let below = (along / h).floor();
        // down / left: the line at or below; up / right: the line at or above
        let line = if dir.x + dir.y < 0.0 || below * h == along {
            below
        } else {
            below + 1.0
        };
        let Some(line) = (line >= 0.0 && line < m as f64).then_some(line as usize) else {
            continue;
        };
        let want = (along - coord(line)).abs();
        let went = if want == 0.0 {
            0.0
        } else {
            geometry.sweep(start, dir, want)
        };
        let end = start + dir * went;
        slides.push(end);
        let node = if went >= want {
            let split = if horizontal { &rows[line] } else { &cols[line] };
            let t = if horizontal { end.x } else { end.y };
            split.span_at(t, SAME_POINT)
        } else {
            geometry
                .near(end)
                .iter()
                .filter(|&&k| (shapes[k as usize].distance(end) - radius).abs() <= SAME_POINT)
                .find_map(|&k| portion_at(&mut cursors, end, k))
        };
        if let Some(n) = node {
            sets.union(start_node, n);
        }
    }

    // Mark what the reached spans, the start and its slides cover: segments first (as
    // zone ranges, filled once), then arcs (skipping zones already marked).
    let root = sets.find(start_node);
    let mut base_map = vec![UNREACHABLE; grid.len()];
    let mut centre_map = vec![UNREACHABLE; grid.len()];
    let mut marks = Marks::new(grid.n);
    let mut buf = Vec::new();
    let mut arcs = Vec::new();
    let mut reachable_points = 0;
    for split in rows.iter().chain(cols.iter()).chain(pieces.iter()) {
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
                    marks.segment(grid, a, b, radius);
                    centre_zones_along(grid, &split.curve, span.t0, span.t1, &mut buf, |z| {
                        centre_map[z] = UNVISITED
                    });
                }
                Curve::Arc { .. } => arcs.push((split.curve, *span)),
            }
        }
    }
    for end in slides {
        let len = (end - start).length();
        let seg = Curve::Seg {
            a: start,
            d: (end - start).normalize_or_zero(),
            len,
        };
        marks.segment(grid, start, end, radius);
        centre_zones_along(grid, &seg, 0.0, len, &mut buf, |z| {
            centre_map[z] = UNVISITED
        });
    }
    marks.segment(grid, start, start, radius);
    centre_map[grid.zone_of(start)] = UNVISITED;
    marks.fill(&mut base_map);
    for (curve, span) in arcs {
        if let Curve::Arc { c, r, .. } = curve {
            arc_zones(grid, c, r, span.t0, span.t1, radius, &mut base_map);
        }
        centre_zones_along(grid, &curve, span.t0, span.t1, &mut buf, |z| {
            centre_map[z] = UNVISITED
        });
    }

    let count = |map: &[i8]| map.iter().filter(|&&z| z == UNVISITED).count();
    Reachability {
        max_zones: count(&base_map),
        centre_zones: count(&centre_map),
        base_map,
        centre_map,
        free_points: crossings.iter().sum(),
        reachable_points,
        spacing: h,
    }
}

/// Zones a disc swept along segments overlaps, collected as index ranges per zone row
/// (mostly horizontal segments) or zone column (mostly vertical ones) and filled once, so
/// that the cost is the number of ranges, not of zones times segments.
struct Marks {
    n: usize,
    rows: Vec<Vec<(u32, u32)>>,
    cols: Vec<Vec<(u32, u32)>>,
}

impl Marks {
    fn new(n: usize) -> Self {
        Marks {
            n,
            rows: vec![Vec::new(); n],
            cols: vec![Vec::new(); n],
        }
    }

    /// The zones [`ZoneGrid::for_each_swept`] calls for the disc of radius `r` swept from
    /// `p0` to `p1`: per zone row (or column) a contiguous range, found from the segment's
    /// extent and trimmed at both ends by the same exact test.
    fn segment(&mut self, grid: &ZoneGrid, p0: Vector, p1: Vector, r: f64) {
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
    fn fill(mut self, map: &mut [i8]) {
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

/// Axis-aligned bounds of a shape.
fn shape_bounds(shape: &Shape) -> (Vector, Vector) {
    match shape {
        Shape::Wall(s) => (s.a.min(s.b), s.a.max(s.b)),
        Shape::Circle { center, ball } => (
            *center - Vector::splat(ball.radius),
            *center + Vector::splat(ball.radius),
        ),
    }
}

/// Calls `f` for every zone holding a point of `curve` between `t0` and `t1` under the
/// centre rule ([`ZoneGrid::zone_of`]); `ts` is scratch space.
fn centre_zones_along(
    grid: &ZoneGrid,
    curve: &Curve,
    t0: f64,
    t1: f64,
    ts: &mut Vec<f64>,
    mut f: impl FnMut(usize),
) {
    let (p, q) = (curve.at(t0), curve.at(t1));
    if let Curve::Seg { d, .. } = curve {
        if d.x == 0.0 || d.y == 0.0 {
            // along a row or column: the zones between the ends'
            let (a, b) = (grid.zone_of(p), grid.zone_of(q));
            let (a, b) = (a.min(b), a.max(b));
            let step = if d.y == 0.0 { 1 } else { grid.n };
            (a..=b).step_by(step).for_each(f);
            return;
        }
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
fn arc_zones(grid: &ZoneGrid, c: Vector, rc: f64, t0: f64, t1: f64, r: f64, map: &mut [i8]) {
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
    //! Hand-computed geometry of the private pieces (crossings, swept and arc zones), so
    //! that a changed sign or operator in them shows.
    use super::*;
    use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI};

    fn v(x: f64, y: f64) -> Vector {
        Vector::new(x, y)
    }

    fn sorted(mut t: Vec<f64>) -> Vec<f64> {
        t.sort_by(f64::total_cmp);
        t
    }

    fn close(got: &[f64], want: &[f64]) {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-12, "{got:?} vs {want:?}");
        }
    }

    fn line(curve: &Curve, p: Vector, e: Vector) -> Vec<f64> {
        let mut out = Vec::new();
        curve.line_crossings(p, e, &mut out);
        sorted(out)
    }

    fn circle(curve: &Curve, o: Vector, rho: f64) -> Vec<f64> {
        let mut out = Vec::new();
        curve.circle_crossings(o, rho, &mut out);
        sorted(out)
    }

    /// The segment from (1, 2) along (0.6, 0.8), 10 long.
    fn seg() -> Curve {
        Curve::Seg {
            a: v(1.0, 2.0),
            d: v(0.6, 0.8),
            len: 10.0,
        }
    }

    #[test]
    fn a_segment_crosses_a_line_at_its_parameter() {
        // x = 4: 1 + 0.6 t = 4 at t = 5; y = 10 (from the right): 2 + 0.8 t = 10 at t = 10
        close(&line(&seg(), v(4.0, -7.0), v(0.0, 1.0)), &[5.0]);
        close(&line(&seg(), v(9.0, 10.0), v(-1.0, 0.0)), &[10.0]);
        // and a slanted line: through (1, 6) along (1, 0)·rotated, t = 5 (point (4, 6))
        let e = v(0.8, -0.6);
        close(&line(&seg(), v(4.0, 6.0) - e * 3.0, e), &[5.0]);
        // parallel lines: none
        assert!(line(&seg(), v(0.0, 0.0), v(0.6, 0.8)).is_empty());
    }

    #[test]
    fn an_arc_crosses_a_line_at_the_angles_of_the_chord() {
        let full = Curve::Arc {
            c: v(1.0, 1.0),
            r: 2.0,
            t0: -PI,
            t1: PI,
        };
        // y = 2: the chord from (1 - √3, 2) to (1 + √3, 2), angles π/6 and 5π/6, whichever
        // way the line runs and wherever its point is
        for (p, e) in [(v(0.0, 2.0), v(1.0, 0.0)), (v(7.0, 2.0), v(-1.0, 0.0))] {
            close(&line(&full, p, e), &[FRAC_PI_6, 5.0 * FRAC_PI_6]);
        }
        // x = 2 (vertical): angles ±π/3
        close(
            &line(&full, v(2.0, -5.0), v(0.0, 1.0)),
            &[-PI / 3.0, PI / 3.0],
        );
        // tangent y = 3: π/2 twice; y = 3.5 misses
        close(
            &line(&full, v(0.0, 3.0), v(1.0, 0.0)),
            &[FRAC_PI_2, FRAC_PI_2],
        );
        assert!(line(&full, v(0.0, 3.5), v(1.0, 0.0)).is_empty());
        // a half arc keeps the crossing in its range only
        let half = Curve::Arc {
            c: v(1.0, 1.0),
            r: 2.0,
            t0: -FRAC_PI_2,
            t1: FRAC_PI_2,
        };
        close(&line(&half, v(0.0, 2.0), v(1.0, 0.0)), &[FRAC_PI_6]);
    }

    #[test]
    fn a_segment_crosses_a_circle_at_both_ends_of_the_chord() {
        let s = Curve::Seg {
            a: v(-2.0, 1.0),
            d: v(1.0, 0.0),
            len: 20.0,
        };
        // centre (1, 5), radius 5: the line y = 1 is 4 away, half chord 3, foot at t = 3
        close(&circle(&s, v(1.0, 5.0), 5.0), &[0.0, 6.0]);
        close(&circle(&s, v(1.0, -3.0), 5.0), &[0.0, 6.0]);
        close(&circle(&s, v(1.0, 5.0), 4.0), &[3.0, 3.0]);
        assert!(circle(&s, v(1.0, 5.0), 3.9).is_empty());
        // along a slanted segment: (1, 2) + t (0.6, 0.8), circle at (1, 2) + 5 (0.6, 0.8)
        // shifted 4 sideways, radius 5: t = 5 ∓ 3
        let o = v(1.0, 2.0) + v(0.6, 0.8) * 5.0 + v(-0.8, 0.6) * 4.0;
        close(&circle(&seg(), o, 5.0), &[2.0, 8.0]);
    }

    #[test]
    fn an_arc_crosses_a_circle_at_the_angles_of_the_common_chord() {
        let arc = |t0: f64, t1: f64| Curve::Arc {
            c: v(2.0, -1.0),
            r: 5.0,
            t0,
            t1,
        };
        let alpha = 0.6f64.acos(); // 3-4-5: the circles meet at (2, -1) + (3, ±4)
        let c = v(2.0, -1.0);
        close(
            &circle(&arc(-PI, PI), c + v(6.0, 0.0), 5.0),
            &[-alpha, alpha],
        );
        // the other circle above: angles π/2 ∓ α
        close(
            &circle(&arc(-PI, PI), c + v(0.0, 6.0), 5.0),
            &[FRAC_PI_2 - alpha, FRAC_PI_2 + alpha],
        );
        // in range only
        close(
            &circle(&arc(0.0, FRAC_PI_2), c + v(6.0, 0.0), 5.0),
            &[alpha],
        );
        // touching from outside (distance r + rho) and inside (|r - rho|): once each way
        close(&circle(&arc(-PI, PI), c + v(7.0, 0.0), 2.0), &[0.0, 0.0]);
        close(&circle(&arc(-PI, PI), c + v(3.0, 0.0), 2.0), &[0.0, 0.0]);
        // too far, nested, or concentric: none
        assert!(circle(&arc(-PI, PI), c + v(7.1, 0.0), 2.0).is_empty());
        assert!(circle(&arc(-PI, PI), c + v(2.9, 0.0), 2.0).is_empty());
        assert!(circle(&arc(-PI, PI), c, 5.0).is_empty());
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
