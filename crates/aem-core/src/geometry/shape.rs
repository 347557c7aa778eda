//! Shapes and boxes: parry2d walls and circles, the nalgebra → parry conversion, the tolerances.

use nalgebra::{Point2, Vector2};
use parry2d_f64::math::Vector;
use parry2d_f64::query::{PointQuery, Ray, RayCast};
use parry2d_f64::shape::{Ball, Capsule, Segment};

/// Converts a nalgebra point (the robot's kinematics) to parry's vector type.
#[inline]
pub fn to_parry(p: &Point2<f64>) -> Vector {
    Vector::new(p.x, p.y)
}

/// Converts a nalgebra direction to parry's vector type.
#[inline]
pub fn dir_to_parry(v: &Vector2<f64>) -> Vector {
    Vector::new(v.x, v.y)
}

/// The one contact tolerance, mm: every decision at a contact is taken with this margin,
/// so that no outcome hinges on floating-point noise (~1e-12 mm at room scale).
///
/// - A disc counts as *touching* a shape when its gap (distance minus radius) is ≤ it
///   (a start pose or a Z_max lattice point must be clear by more).
/// - A forward move is *blocked* by a shape only when it would bring the gap below −it:
///   sliding along a touched wall and moving away are free; a blocked move stops at exact
///   contact.
/// - A zone is *visited* only when the swept disc overlaps its interior by more than it.
pub const CONTACT_TOLERANCE: f64 = 1e-6;

/// Margin, mm, by which the culling boxes ([`Aabb`]) are grown: a shape is skipped only
/// when the query misses it by more than this, so culling changes no result (parry's
/// rounding at room scale is ~1e-11 mm).
pub const CULL_MARGIN: f64 = 1e-6;

/// An axis-aligned box `[lo, hi]`, mm: the cheap first test of the culled queries.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Aabb {
    /// Lower-left corner.
    pub lo: Vector,
    /// Upper-right corner.
    pub hi: Vector,
}

impl Aabb {
    /// The box of the points `a` and `b`.
    #[inline]
    pub fn of(a: Vector, b: Vector) -> Aabb {
        Aabb {
            lo: a.min(b),
            hi: a.max(b),
        }
    }

    /// The box grown by `d` on every side.
    #[inline]
    pub fn grown(self, d: f64) -> Aabb {
        Aabb {
            lo: self.lo - Vector::splat(d),
            hi: self.hi + Vector::splat(d),
        }
    }

    /// The box moved by `d`.
    #[inline]
    pub fn translated(self, d: Vector) -> Aabb {
        Aabb {
            lo: self.lo + d,
            hi: self.hi + d,
        }
    }

    /// The box that also holds `p`.
    #[inline]
    pub fn with(self, p: Vector) -> Aabb {
        Aabb {
            lo: self.lo.min(p),
            hi: self.hi.max(p),
        }
    }

    /// Whether the boxes share a point (the four comparisons without a branch).
    #[inline]
    pub fn overlaps(&self, other: &Aabb) -> bool {
        (self.lo.x <= other.hi.x)
            & (other.lo.x <= self.hi.x)
            & (self.lo.y <= other.hi.y)
            & (other.lo.y <= self.hi.y)
    }
}

/// One solid thing in a room: a wall segment or a circular obstacle.
#[derive(Debug, Clone)]
pub enum Shape {
    /// A wall: a zero-thickness segment.
    Wall(Segment),
    /// A circular obstacle.
    Circle {
        /// Centre, mm.
        center: Vector,
        /// The disc, centred at the origin.
        ball: Ball,
    },
}

impl Shape {
    /// Distance from `p` to the shape (0 inside a circle), mm.
    #[inline]
    pub fn distance(&self, p: Vector) -> f64 {
        match self {
            Shape::Wall(s) => s.distance_to_local_point(p, true),
            Shape::Circle { center, ball } => ball.distance_to_local_point(p - *center, true),
        }
    }

    /// The point of the shape nearest to `p`.
    #[inline]
    pub fn closest_point(&self, p: Vector) -> Vector {
        match self {
            Shape::Wall(s) => s.project_local_point(p, true).point,
            Shape::Circle { center, ball } => {
                ball.project_local_point(p - *center, true).point + *center
            }
        }
    }

    /// Distance along the unit direction `dir` from `origin` to the shape, if within `max`.
    #[inline]
    pub fn ray_distance(&self, origin: Vector, dir: Vector, max: f64) -> Option<f64> {
        match self {
            Shape::Wall(s) => s.cast_local_ray(&Ray::new(origin, dir), max, true),
            Shape::Circle { center, ball } => {
                ball.cast_local_ray(&Ray::new(origin - *center, dir), max, true)
            }
        }
    }

    /// Whether moving from `p` along `dir` does not bring the centre closer to the shape
    /// (the distance to a convex shape along a line is convex: it never decreases later).
    #[inline]
    pub(super) fn is_left_by(&self, p: Vector, dir: Vector) -> bool {
        (p - self.closest_point(p)).dot(dir) >= 0.0
    }

    /// The shape grown by `radius`: the set of disc centres that touch or overlap it.
    pub(super) fn inflated(&self, radius: f64) -> Inflated {
        match self {
            Shape::Wall(s) => Inflated::Capsule(Capsule::new(s.a, s.b, radius)),
            Shape::Circle { center, ball } => Inflated::Ball {
                center: *center,
                ball: Ball::new(ball.radius + radius),
            },
        }
    }

    /// The shape's axis-aligned bounding box.
    pub fn aabb(&self) -> Aabb {
        match self {
            Shape::Wall(s) => Aabb::of(s.a, s.b),
            Shape::Circle { center, ball } => Aabb::of(*center, *center).grown(ball.radius),
        }
    }
}

/// A shape grown by the robot radius (Minkowski sum with the robot disc).
#[derive(Debug, Clone)]
pub(super) enum Inflated {
    Capsule(Capsule),
    Ball { center: Vector, ball: Ball },
}

impl Inflated {
    #[inline]
    pub(super) fn ray_distance(&self, origin: Vector, dir: Vector, max: f64) -> Option<f64> {
        match self {
            Inflated::Capsule(c) => c.cast_local_ray(&Ray::new(origin, dir), max, true),
            Inflated::Ball { center, ball } => {
                ball.cast_local_ray(&Ray::new(origin - *center, dir), max, true)
            }
        }
    }
}
