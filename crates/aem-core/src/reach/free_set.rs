//! The free set on scan lines and contact curves, each split into free spans numbered as nodes.

use super::curve::{Curve, contact_curves, shape_bounds};
use super::spans::{Blocker, Span, blocked_by, free_spans, outside_room};
use crate::geometry::Shape;
use parry2d_f64::math::Vector;
use std::ops::Range;

/// A curve split into free spans; node ids `first..first + spans.len()`.
pub(super) struct SplitCurve {
    /// The curve.
    pub(super) curve: Curve,
    /// Its free spans, in increasing parameter.
    pub(super) spans: Vec<Span>,
    /// The node of the first span.
    pub(super) first: u32,
}

impl SplitCurve {
    /// The node of the span containing parameter `t` (within `tol`).
    pub(super) fn span_at(&self, t: f64, tol: f64) -> Option<u32> {
        let i = self.spans.partition_point(|s| s.t1 < t - tol);
        let s = self.spans.get(i)?;
        (s.t0 - tol <= t).then_some(self.first + i as u32)
    }

    /// [`SplitCurve::span_at`] starting from span `*at` and leaving it at the span found, so
    /// that increasing parameters cost a linear walk; falls back to a binary search.
    pub(super) fn span_from(&self, at: &mut u32, t: f64, tol: f64) -> Option<u32> {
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

/// The free set of a room: its scan lines and contact curves split into free spans.
pub(super) struct FreeSet<'a> {
    /// The room's shapes.
    pub(super) shapes: &'a [Shape],
    /// The robot's radius, mm.
    pub(super) radius: f64,
    /// The scan-line spacing, mm.
    pub(super) h: f64,
    /// Scan lines per axis.
    pub(super) m: usize,
    /// The rows `y = j·h` (nodes first, in row order).
    pub(super) rows: Vec<SplitCurve>,
    /// The columns `x = i·h`.
    pub(super) cols: Vec<SplitCurve>,
    /// The contact curves, shape by shape.
    pub(super) pieces: Vec<SplitCurve>,
    /// Per shape the index in `pieces` of its first contact curve, then one past the last.
    pub(super) first_curve: Vec<usize>,
    /// The number of span nodes; the start is node `nodes`.
    pub(super) nodes: u32,
}

impl<'a> FreeSet<'a> {
    /// Splits the scan lines `h` apart in a room of side `size`, then the contact curves of
    /// `shapes` grown by `radius`.
    pub(super) fn new(shapes: &'a [Shape], size: f64, radius: f64, h: f64) -> Self {
        let m = (size / h).floor() as usize + 1;
        // shapes whose grown bounds meet each scan line (the same lines on both axes)
        let bounds: Vec<(Vector, Vector)> = shapes
            .iter()
            .map(|s| {
                let (lo, hi) = shape_bounds(s);
                (lo - Vector::splat(radius), hi + Vector::splat(radius))
            })
            .collect();
        let mut on_row: Vec<Vec<u32>> = vec![Vec::new(); m];
        let mut on_col: Vec<Vec<u32>> = vec![Vec::new(); m];
        for (k, (lo, hi)) in bounds.iter().enumerate() {
            for j in lines_of(lo.y, hi.y, h, m) {
                on_row[j].push(k as u32);
            }
            for i in lines_of(lo.x, hi.x, h, m) {
                on_col[i].push(k as u32);
            }
        }
        let mut split = Splitter {
            shapes,
            radius,
            size,
            scratch: Vec::new(),
            blocked: Vec::new(),
            next: 0,
        };
        // scan lines: rows first (node ids in row order), then columns
        let rows = (0..m)
            .map(|j| split.line(j as f64 * h, true, &on_row[j]))
            .collect();
        let cols = (0..m)
            .map(|i| split.line(i as f64 * h, false, &on_col[i]))
            .collect();
        let (pieces, first_curve) = split.contact_curves(&bounds);
        FreeSet {
            shapes,
            radius,
            h,
            m,
            rows,
            cols,
            pieces,
            first_curve,
            nodes: split.next,
        }
    }

    /// The coordinate of scan line `i`.
    pub(super) fn coord(&self, i: usize) -> f64 {
        i as f64 * self.h
    }

    /// The scan lines from `lo` to `hi`.
    pub(super) fn lines_of(&self, lo: f64, hi: f64) -> Range<usize> {
        lines_of(lo, hi, self.h, self.m)
    }

    /// The rows, then the columns.
    pub(super) fn lines(&self) -> impl Iterator<Item = &SplitCurve> {
        self.rows.iter().chain(self.cols.iter())
    }
}

/// The scan lines `h` apart (`m` of them) from `lo` to `hi`.
fn lines_of(lo: f64, hi: f64, h: f64, m: usize) -> Range<usize> {
    let a = (lo / h).ceil().max(0.0) as usize;
    let b = ((hi / h).floor().max(-1.0) as isize).min(m as isize - 1);
    a..(b + 1).max(0) as usize
}

/// Splits curves into free spans and numbers them; its buffers are reused.
struct Splitter<'a> {
    shapes: &'a [Shape],
    radius: f64,
    size: f64,
    scratch: Vec<f64>,
    blocked: Vec<(f64, f64, Blocker)>,
    next: u32,
}

impl Splitter<'_> {
    /// The scan line at `at` (a row if `horizontal`), blocked by the shapes `list`.
    fn line(&mut self, at: f64, horizontal: bool, list: &[u32]) -> SplitCurve {
        let curve = if horizontal {
            Curve::Seg {
                a: Vector::new(0.0, at),
                d: Vector::new(1.0, 0.0),
                len: self.size,
            }
        } else {
            Curve::Seg {
                a: Vector::new(at, 0.0),
                d: Vector::new(0.0, 1.0),
                len: self.size,
            }
        };
        self.blocked.clear();
        for &k in list {
            blocked_by(
                &curve,
                &self.shapes[k as usize],
                k,
                self.radius,
                &mut self.scratch,
                &mut self.blocked,
            );
        }
        self.finish(curve)
    }

    /// Every shape's contact curves, each blocked by the other shapes whose grown `bounds`
    /// meet it and by the outside of the room; and per shape the index of its first curve.
    fn contact_curves(&mut self, bounds: &[(Vector, Vector)]) -> (Vec<SplitCurve>, Vec<usize>) {
        let mut curves = Vec::new();
        let mut owner = Vec::new();
        let mut first_curve = Vec::with_capacity(self.shapes.len() + 1);
        for (k, s) in self.shapes.iter().enumerate() {
            first_curve.push(curves.len());
            let before = curves.len();
            contact_curves(s, self.radius, &mut curves);
            owner.extend(std::iter::repeat_n(k as u32, curves.len() - before));
        }
        first_curve.push(curves.len());
        let mut pieces = Vec::with_capacity(curves.len());
        for (c, curve) in curves.iter().enumerate() {
            let (lo, hi) = curve.bounds();
            self.blocked.clear();
            for (k, (blo, bhi)) in bounds.iter().enumerate() {
                if k as u32 == owner[c]
                    || blo.x > hi.x
                    || bhi.x < lo.x
                    || blo.y > hi.y
                    || bhi.y < lo.y
                {
                    continue;
                }
                blocked_by(
                    curve,
                    &self.shapes[k],
                    k as u32,
                    self.radius,
                    &mut self.scratch,
                    &mut self.blocked,
                );
            }
            outside_room(curve, self.size, &mut self.scratch, &mut self.blocked);
            pieces.push(self.finish(*curve));
        }
        (pieces, first_curve)
    }

    /// `curve` split where it is not blocked, its spans numbered from the next free node.
    fn finish(&mut self, curve: Curve) -> SplitCurve {
        let mut spans = Vec::new();
        free_spans(curve.range(), &mut self.blocked, &mut spans);
        let first = self.next;
        self.next += spans.len() as u32;
        SplitCurve {
            curve,
            spans,
            first,
        }
    }
}
