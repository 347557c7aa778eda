//! The curves robot centres lie on (segments and arcs), their crossings, and shapes' contact curves.

use crate::geometry::Shape;
use parry2d_f64::math::Vector;
use std::f64::consts::TAU;

/// A curve robot centres can lie on: a segment or an arc (angles in radians, CCW).
#[derive(Debug, Clone, Copy)]
pub(super) enum Curve {
    /// `a + t·d`, `t ∈ [0, len]`, `d` a unit vector.
    Seg { a: Vector, d: Vector, len: f64 },
    /// `c + r·(cos t, sin t)`, `t ∈ [t0, t1]`, `t1 − t0 ≤ 2π`.
    Arc { c: Vector, r: f64, t0: f64, t1: f64 },
}

impl Curve {
    pub(super) fn at(&self, t: f64) -> Vector {
        match *self {
            Curve::Seg { a, d, .. } => a + d * t,
            Curve::Arc { c, r, .. } => c + Vector::new(t.cos(), t.sin()) * r,
        }
    }

    pub(super) fn range(&self) -> (f64, f64) {
        match *self {
            Curve::Seg { len, .. } => (0.0, len),
            Curve::Arc { t0, t1, .. } => (t0, t1),
        }
    }

    /// Axis-aligned bounds (conservative for arcs: the whole circle).
    pub(super) fn bounds(&self) -> (Vector, Vector) {
        match *self {
            Curve::Seg { a, d, len } => {
                let b = a + d * len;
                (a.min(b), a.max(b))
            }
            Curve::Arc { c, r, .. } => (c - Vector::splat(r), c + Vector::splat(r)),
        }
    }

    /// The parameter of angle `theta` on an arc, if it lies in the arc's range.
    pub(super) fn angle_param(t0: f64, t1: f64, theta: f64) -> Option<f64> {
        let t = t0 + (theta - t0).rem_euclid(TAU);
        (t <= t1).then_some(t)
    }

    /// Parameters (unsorted, possibly outside the range) where the curve meets the
    /// infinite line through `p` along the unit vector `e`.
    pub(super) fn line_crossings(&self, p: Vector, e: Vector, out: &mut Vec<f64>) {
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
    pub(super) fn circle_crossings(&self, o: Vector, rho: f64, out: &mut Vec<f64>) {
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
    pub(super) fn outline_crossings(&self, shape: &Shape, radius: f64, out: &mut Vec<f64>) {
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
    pub(super) fn locate(&self, p: Vector) -> Option<(f64, f64)> {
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
pub(super) fn cross(a: Vector, b: Vector) -> f64 {
    a.x * b.y - a.y * b.x
}

/// The contact curves of a shape grown by `r`: a wall's two sides and two end half-circles,
/// an obstacle's circle.
pub(super) fn contact_curves(shape: &Shape, r: f64, out: &mut Vec<Curve>) {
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

/// Axis-aligned bounds of a shape.
pub(super) fn shape_bounds(shape: &Shape) -> (Vector, Vector) {
    match shape {
        Shape::Wall(s) => (s.a.min(s.b), s.a.max(s.b)),
        Shape::Circle { center, ball } => (
            *center - Vector::splat(ball.radius),
            *center + Vector::splat(ball.radius),
        ),
    }
}

#[cfg(test)]
mod tests {
    //! Hand-computed crossings, so that a changed sign or operator in them shows.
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
}
