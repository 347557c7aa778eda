//! Free spans of a curve: the ranges shapes and the room's outside block, and what is left.

use super::curve::Curve;
use crate::geometry::Shape;
use parry2d_f64::math::Vector;

/// What blocks a stretch of a curve: a shape (its index) or the outside of the room.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Blocker {
    Shape(u32),
    Outside,
}

/// A free stretch `[t0, t1]` of a curve, with what blocks it at each end (`None`: the end of
/// the curve itself).
#[derive(Debug, Clone, Copy)]
pub(super) struct Span {
    pub(super) t0: f64,
    pub(super) t1: f64,
    pub(super) lo: Option<Blocker>,
    pub(super) hi: Option<Blocker>,
}

/// The parameter ranges of `curve` inside `shape` grown by `radius` (open: contact is free),
/// appended to `out` as `(from, to, blocker)`; `scratch` is reused.
pub(super) fn blocked_by(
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
    if let Curve::Arc { c, r, .. } = *curve
        && shape.distance(c) >= r + radius
    {
        return; // the whole circle is out of the shape's reach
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
pub(super) fn outside_room(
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
pub(super) fn free_spans(
    range: (f64, f64),
    blocked: &mut [(f64, f64, Blocker)],
    out: &mut Vec<Span>,
) {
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
