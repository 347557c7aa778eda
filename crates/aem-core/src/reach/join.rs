//! Joining the free set's spans: where rows cross columns, where intervals end on contact
//! portions, where portions meet at corners.

use super::SAME_POINT;
use super::curve::{Curve, cross};
use super::free_set::{FreeSet, SplitCurve};
use super::spans::Blocker;
use super::union_find::UnionFind;
use crate::geometry::Shape;
use parry2d_f64::math::Vector;

/// An end of one of a shape's contact curves: (curve index within the shape, its last end?).
type CurveEnd = (usize, bool);

/// Joins every row span to the column spans it crosses at lattice points; returns, per row
/// span node, the number of lattice points it holds.
pub(super) fn lattice(free: &FreeSet<'_>, sets: &mut UnionFind) -> Vec<usize> {
    let mut cursor = vec![0usize; free.m];
    let mut crossings = vec![0usize; free.rows.iter().map(|r| r.spans.len()).sum()];
    for (j, row) in free.rows.iter().enumerate() {
        let y = free.coord(j);
        for (s, span) in row.spans.iter().enumerate() {
            for i in free.lines_of(span.t0, span.t1) {
                let col = &free.cols[i];
                let c = &mut cursor[i];
                while *c < col.spans.len() && col.spans[*c].t1 < y {
                    *c += 1;
                }
                if let Some(cs) = col.spans.get(*c)
                    && cs.t0 <= y
                {
                    let node = row.first + s as u32;
                    sets.union(node, col.first + *c as u32);
                    crossings[node as usize] += 1;
                }
            }
        }
    }
    crossings
}

/// Finds the contact portion a point lies on; per contact curve it keeps the span the last
/// lookup found (lookups come in runs of increasing parameter: a row after another meets a
/// side at a higher point).
pub(super) struct Portions<'f> {
    free: &'f FreeSet<'f>,
    cursors: Vec<u32>,
}

impl<'f> Portions<'f> {
    /// Lookups in the contact curves of `free`.
    pub(super) fn new(free: &'f FreeSet<'f>) -> Self {
        Portions {
            free,
            cursors: vec![0u32; free.pieces.len()],
        }
    }

    /// The node of the free portion of shape `k`'s contact curves at `p`, if any.
    pub(super) fn at(&mut self, p: Vector, k: u32) -> Option<u32> {
        let free = self.free;
        let (c0, c1) = (
            free.first_curve[k as usize],
            free.first_curve[k as usize + 1],
        );
        let likely = c0 + facing(&free.shapes[k as usize], p);
        self.on(likely, p).or_else(|| {
            (c0..c1)
                .filter(|&c| c != likely)
                .find_map(|c| self.on(c, p))
        })
    }

    /// The node of the free portion of contact curve `c` at `p`, if `p` is on it.
    fn on(&mut self, c: usize, p: Vector) -> Option<u32> {
        let piece = &self.free.pieces[c];
        let (t, d) = piece.curve.locate(p)?;
        let tol = match piece.curve {
            Curve::Seg { .. } => SAME_POINT,
            Curve::Arc { r, .. } => SAME_POINT / r,
        };
        if d > SAME_POINT {
            return None;
        }
        piece.span_from(&mut self.cursors[c], t, tol)
    }
}

/// The curve of a shape's outline that `p` faces, within the shape: a wall's side, or the
/// cap beyond an end; an obstacle's circle.
fn facing(shape: &Shape, p: Vector) -> usize {
    match shape {
        Shape::Wall(w) => {
            let v = w.b - w.a;
            let along = (p - w.a).dot(v);
            if along > v.length_squared() {
                2
            } else if along < 0.0 {
                3
            } else if cross(v, p - w.a) >= 0.0 {
                0
            } else {
                1
            }
        }
        Shape::Circle { .. } => 0,
    }
}

/// Joins every scan-line interval to the contact portions of the shapes that end it.
pub(super) fn line_ends(free: &FreeSet<'_>, portions: &mut Portions<'_>, sets: &mut UnionFind) {
    let mut joins = Vec::new();
    for line in free.lines() {
        join_ends(line, portions, &mut joins);
    }
    for (a, b) in joins {
        sets.union(a, b);
    }
}

/// Joins contact portions at corners: a portion ending where it enters another shape's grown
/// outline continues on that outline; consecutive curves of a shape meet at their ends.
pub(super) fn corners(free: &FreeSet<'_>, portions: &mut Portions<'_>, sets: &mut UnionFind) {
    let mut joins = Vec::new();
    for (k, shape) in free.shapes.iter().enumerate() {
        let (c0, c1) = (free.first_curve[k], free.first_curve[k + 1]);
        for piece in &free.pieces[c0..c1] {
            join_ends(piece, portions, &mut joins);
        }
        for &((ca, la), (cb, lb)) in same_points(shape) {
            if let (Some(x), Some(y)) = (end_node(free, c0 + ca, la), end_node(free, c0 + cb, lb)) {
                joins.push((x, y));
            }
        }
    }
    for (a, b) in joins {
        sets.union(a, b);
    }
}

/// Each span of `split` that ends on a shape, joined (pushed to `joins`) to that shape's
/// contact portion there.
fn join_ends(split: &SplitCurve, portions: &mut Portions<'_>, joins: &mut Vec<(u32, u32)>) {
    for (s, span) in split.spans.iter().enumerate() {
        let node = split.first + s as u32;
        for (t, who) in [(span.t0, span.lo), (span.t1, span.hi)] {
            if let Some(Blocker::Shape(k)) = who
                && let Some(p) = portions.at(split.curve.at(t), k)
            {
                joins.push((node, p));
            }
        }
    }
}

/// The (curve, end) pairs of a shape's contact curves that are the same point: for a wall,
/// side +n ends where the cap at b ends, side −n ends where it starts, the cap at a runs
/// from side +n's start to side −n's; an obstacle's circle closes on itself.
fn same_points(shape: &Shape) -> &'static [(CurveEnd, CurveEnd)] {
    match shape {
        Shape::Wall(_) => &[
            ((0, true), (2, true)),
            ((1, true), (2, false)),
            ((3, false), (0, false)),
            ((3, true), (1, false)),
        ],
        Shape::Circle { .. } => &[((0, false), (0, true))],
    }
}

/// The node of the span at the first (or `last`) end of contact curve `c`, if that end is free.
fn end_node(free: &FreeSet<'_>, c: usize, last: bool) -> Option<u32> {
    let piece = &free.pieces[c];
    let (t0, t1) = piece.curve.range();
    if last {
        piece.spans.last().filter(|s| s.t1 == t1)?;
        Some(piece.first + piece.spans.len() as u32 - 1)
    } else {
        piece.spans.first().filter(|s| s.t0 == t0)?;
        Some(piece.first)
    }
}

/// Joins the start (node `free.nodes`) to whatever it slides to along ±x and ±y: the nearest
/// scan line, or a contact on the way; returns where each slide ended.
pub(super) fn start(
    free: &FreeSet<'_>,
    portions: &mut Portions<'_>,
    sets: &mut UnionFind,
    geometry: &crate::geometry::Geometry,
    start: Vector,
) -> Vec<Vector> {
    let h = free.h;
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
        let Some(line) = (line >= 0.0 && line < free.m as f64).then_some(line as usize) else {
            continue;
        };
        let want = (along - free.coord(line)).abs();
        let went = if want == 0.0 {
            0.0
        } else {
            geometry.sweep(start, dir, want)
        };
        let end = start + dir * went;
        slides.push(end);
        let node = if went >= want {
            let split = if horizontal {
                &free.rows[line]
            } else {
                &free.cols[line]
            };
            let t = if horizontal { end.x } else { end.y };
            split.span_at(t, SAME_POINT)
        } else {
            geometry
                .near(end)
                .iter()
                .filter(|&&k| {
                    (free.shapes[k as usize].distance(end) - free.radius).abs() <= SAME_POINT
                })
                .find_map(|&k| portions.at(end, k))
        };
        if let Some(n) = node {
            sets.union(free.nodes, n);
        }
    }
    slides
}
