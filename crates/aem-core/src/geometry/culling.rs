//! [`Geometry`]: the room's shapes behind a culling grid; wall rays and exact swept-disc moves.

use super::shape::{Aabb, CONTACT_TOLERANCE, CULL_MARGIN, Inflated, Shape};
use parry2d_f64::math::{DEFAULT_EPSILON, Vector};
use parry2d_f64::query::details::closest_points_line_line_parameters_eps;
use parry2d_f64::shape::Segment;

/// The most culling cells per side of a room ([`Geometry::new`]).
pub const MAX_CELLS: usize = 100;

/// How much further than `reach` a cell's list reaches, mm: [`Geometry::near`] finds a
/// point's cell by a multiplication, which may put a point within about 1e-12 mm of a
/// cell's edge in the next cell, so each list also holds the shapes near its neighbours'
/// edges.
const CELL_SLACK: f64 = 1e-6;

/// The room's shapes with their robot-inflated twins and a culling grid.
///
/// Cell `c` lists every shape within `reach` of some point of `c`, so a robot whose centre
/// is in `c` can see (sensor rays) or hit (one forward move) only listed shapes. Each shape
/// is grown twice: by the robot radius R (the centres at contact) and by R − tolerance (the
/// centres that overlap it by more than [`CONTACT_TOLERANCE`], which block a move).
#[derive(Debug, Clone)]
pub struct Geometry {
    shapes: Vec<Shape>,
    /// Each shape's box grown by [`CULL_MARGIN`].
    boxes: Vec<Aabb>,
    /// Each wall's unit normal as parry computes it (zero for circles and for walls
    /// without one), kept for [`Geometry::ray_distance`].
    normals: Vec<Vector>,
    contact: Vec<Inflated>,
    blocking: Vec<Inflated>,
    /// Each blocking shape's box (the shape's grown by R − tolerance) grown by the margin.
    blocking_boxes: Vec<Aabb>,
    robot_radius: f64,
    /// How far from a cell its list reaches, mm ([`Geometry::new`]'s `reach`).
    reach: f64,
    /// Every shape's index, in order: what a query reaching further than `reach` looks at.
    all: Vec<u32>,
    /// `1 / cell`, the cell side being `cell` mm ([`Geometry::new`]).
    per_cell: f64,
    cells: usize,
    cell_start: Vec<u32>,
    cell_items: Vec<u32>,
}

impl Geometry {
    /// Builds the geometry of a square room of side `size` for a robot of `robot_radius`
    /// whose sensors and moves reach at most `reach` mm from its centre.
    ///
    /// Cells are `robot_radius` wide, or `size / MAX_CELLS` in larger rooms, so the grid
    /// has at most `MAX_CELLS²` cells (the culling is exact for any cell size).
    pub fn new(shapes: Vec<Shape>, size: f64, robot_radius: f64, reach: f64) -> Self {
        let cell = robot_radius.max(1.0).max(size / MAX_CELLS as f64);
        let cells = ((size / cell).ceil() as usize).clamp(1, MAX_CELLS);
        let half_diag = cell * std::f64::consts::FRAC_1_SQRT_2;
        let mut lists: Vec<Vec<u32>> = vec![Vec::new(); cells * cells];
        for (k, shape) in shapes.iter().enumerate() {
            let Aabb { lo, hi } = shape.aabb();
            let grow = reach + 2.0 * half_diag;
            let range = |a: f64, b: f64| {
                let i0 = ((a - grow) / cell).floor().max(0.0) as usize;
                let i1 = (((b + grow) / cell).floor() as usize).min(cells - 1);
                i0..=i1
            };
            for iy in range(lo.y, hi.y) {
                for ix in range(lo.x, hi.x) {
                    let centre = Vector::new((ix as f64 + 0.5) * cell, (iy as f64 + 0.5) * cell);
                    if shape.distance(centre) <= reach + half_diag + CELL_SLACK {
                        lists[iy * cells + ix].push(k as u32);
                    }
                }
            }
        }
        let mut cell_start = Vec::with_capacity(lists.len() + 1);
        let mut cell_items = Vec::new();
        cell_start.push(0);
        for list in &lists {
            cell_items.extend_from_slice(list);
            cell_start.push(cell_items.len() as u32);
        }
        let shapes_len = shapes.len() as u32;
        let contact = shapes.iter().map(|s| s.inflated(robot_radius)).collect();
        let blocking = shapes
            .iter()
            .map(|s| s.inflated(robot_radius - CONTACT_TOLERANCE))
            .collect();
        let boxes = shapes.iter().map(|s| s.aabb().grown(CULL_MARGIN)).collect();
        let normals = shapes
            .iter()
            .map(|s| match s {
                Shape::Wall(w) => w.normal().unwrap_or(Vector::ZERO),
                Shape::Circle { .. } => Vector::ZERO,
            })
            .collect();
        let grow = robot_radius - CONTACT_TOLERANCE + CULL_MARGIN;
        let blocking_boxes = shapes.iter().map(|s| s.aabb().grown(grow)).collect();
        Geometry {
            shapes,
            boxes,
            normals,
            contact,
            blocking,
            blocking_boxes,
            robot_radius,
            reach,
            all: (0..shapes_len).collect(),
            per_cell: 1.0 / cell,
            cells,
            cell_start,
            cell_items,
        }
    }

    /// All shapes, outer walls first.
    pub fn shapes(&self) -> &[Shape] {
        &self.shapes
    }

    /// Indices of the shapes near the cell containing `p` (see the struct doc).
    #[inline]
    pub fn near(&self, p: Vector) -> &[u32] {
        // ⌊v / cell⌋ clamped to the grid, by truncation (every v < 0 clamps to 0 either way),
        // as a multiplication (within CELL_SLACK of the cell, which the lists cover)
        let clamp = |v: f64| ((v * self.per_cell) as i64).clamp(0, self.cells as i64 - 1) as usize;
        let c = clamp(p.y) * self.cells + clamp(p.x);
        let (a, b) = (self.cell_start[c] as usize, self.cell_start[c + 1] as usize);
        &self.cell_items[a..b]
    }

    /// The shapes a query from `p` that reaches `d` mm from it may meet: the list of
    /// `p`'s cell ([`Geometry::near`]) when `d` is within [`Geometry::reach`], else every
    /// shape (a forward move stretched by actuator noise, say).
    #[inline]
    pub fn near_within(&self, p: Vector, d: f64) -> &[u32] {
        if d <= self.reach {
            self.near(p)
        } else {
            &self.all
        }
    }

    /// How far from the centre a sensor ray or move may reach for [`Geometry::near`]'s
    /// lists to hold every shape it can meet, mm.
    #[inline]
    pub fn reach(&self) -> f64 {
        self.reach
    }

    /// Every shape's index: the candidates of a query reaching further than
    /// [`Geometry::reach`] (a sensor ray longer than the room's model's).
    #[inline]
    pub fn all(&self) -> &[u32] {
        &self.all
    }

    /// Shape `k`.
    #[inline]
    pub fn shape(&self, k: u32) -> &Shape {
        &self.shapes[k as usize]
    }

    /// Distance along the unit direction `dir` from `origin` to shape `k`, if within `max`:
    /// [`Shape::ray_distance`] (parry's cast), bit for bit, faster for walls.
    ///
    /// For a wall it is parry's segment cast (the line–line parameters of
    /// `closest_points_line_line_parameters_eps`, then the bounds and the test of the
    /// wall's normal against the ray) with the normal computed once instead of per cast,
    /// and without the division of the wall's parameter `u = x / e`: with `e = |seg|² > 0`
    /// correctly rounded division is monotone and `x / e ≤ 1` exactly when `x ≤ e` (for
    /// `x > e`, `x / e ≥ 1 + ulp(e)/e > 1 + 2⁻⁵³`, which rounds above 1), `x / e ≥ 0`
    /// exactly when `x ≥ 0`, and neither holds for NaN. A ray that parry might call
    /// parallel to the wall (a superset of its test) or a degenerate one takes parry's cast.
    #[inline]
    pub fn ray_distance(&self, k: u32, origin: Vector, dir: Vector, max: f64) -> Option<f64> {
        let k = k as usize;
        let Shape::Wall(wall) = &self.shapes[k] else {
            return self.shapes[k].ray_distance(origin, dir, max);
        };
        let seg = wall.scaled_direction();
        // parry's arithmetic, in its order
        let r = origin - wall.a;
        let (a, e, f) = (dir.length_squared(), seg.length_squared(), seg.dot(r));
        let (c, b) = (dir.dot(r), dir.dot(seg));
        let (ae, bb) = (a * e, b * b);
        let denom = ae - bb;
        // parry: parallel when denom ≤ ε or ae, bb are within 4 ulps or f64::EPSILON
        let near_parallel = (ae - bb).abs() <= f64::EPSILON.max(1e-9 * ae.abs());
        if a <= DEFAULT_EPSILON || e <= DEFAULT_EPSILON || denom <= DEFAULT_EPSILON || near_parallel
        {
            return self.cast_wall_with_parry(k, wall, origin, dir, max);
        }
        let t = (b * f - c * e) / denom;
        let x = b * t + f; // u = x / e
        // `t ∈ [0, max]` and `x ∈ [0, e]` (false for NaN), the four tests without a branch
        if (0.0 <= t) & (t <= max) & (0.0 <= x) & (x <= e) {
            let dot = self.normals[k].dot(dir);
            (dot.abs() > 0.0).then_some(t) // parry: dot > 0 or dot < 0 (not 0, not NaN)
        } else {
            None
        }
    }

    /// [`Geometry::ray_distance`] of wall `k` through parry's own line–line parameters:
    /// its cast where they are parallel.
    #[cold]
    fn cast_wall_with_parry(
        &self,
        k: usize,
        wall: &Segment,
        origin: Vector,
        dir: Vector,
        max: f64,
    ) -> Option<f64> {
        let seg = wall.scaled_direction();
        let (t, u, parallel) =
            closest_points_line_line_parameters_eps(origin, dir, wall.a, seg, DEFAULT_EPSILON);
        if parallel {
            return self.shapes[k].ray_distance(origin, dir, max);
        }
        if (0.0..=max).contains(&t) && (0.0..=1.0).contains(&u) {
            let dot = self.normals[k].dot(dir);
            (dot.abs() > 0.0).then_some(t)
        } else {
            None
        }
    }

    /// Shape `k`'s box grown by [`CULL_MARGIN`]: a query that stays outside it cannot
    /// touch the shape.
    #[inline]
    pub fn aabb(&self, k: u32) -> &Aabb {
        &self.boxes[k as usize]
    }

    /// Whether a robot disc centred at `p` is clear of every shape (gap > tolerance).
    pub fn disc_is_free(&self, p: Vector) -> bool {
        let r = self.robot_radius + CONTACT_TOLERANCE;
        self.near(p)
            .iter()
            .all(|&k| self.shapes[k as usize].distance(p) > r)
    }

    /// How far the robot disc at `centre` can move along the unit `dir`, at most `max` mm:
    /// an exact swept-disc test with one tolerance (see [`CONTACT_TOLERANCE`]).
    ///
    /// A shape blocks the move when the disc swept along it would overlap the shape by more
    /// than the tolerance (the centre's ray hits the shape grown by R − tolerance); the
    /// move then stops at the first contact (the ray's hit on the shape grown by R, 0 if
    /// the disc already touches it). A move that only grazes a shape, or slides along or
    /// away from a touched one, is not blocked: the disc's gap never falls below −tolerance.
    pub fn sweep(&self, centre: Vector, dir: Vector, max: f64) -> f64 {
        let mut free = max;
        let path = Aabb::of(centre, centre + dir * max);
        // a shape the disc touches at the end of the move is within max + R of the centre
        for &k in self.near_within(centre, max + self.robot_radius) {
            let k = k as usize;
            if !self.blocking_boxes[k].overlaps(&path) {
                continue; // the grown shape is beyond the whole move
            }
            if let Some(block) = self.blocking[k].ray_distance(centre, dir, free) {
                if block == 0.0 && self.shapes[k].is_left_by(centre, dir) {
                    continue; // overlapping it by more than the tolerance already: may leave
                }
                // The contact comes no later than the block. A disc at exact contact has its
                // centre on the grown shape's boundary, where the cast may miss or report the
                // far side: it is then touching, and cannot move into the shape at all.
                let contact = self.contact[k].ray_distance(centre, dir, free);
                free = free.min(contact.filter(|&c| c <= block).unwrap_or(0.0).max(0.0));
            }
        }
        free
    }

    /// [`Geometry::sweep`] with the shape that blocks the move: `(travel, Some(k))` when
    /// shape `k` stops it short of `max` (the first such shape in the culling list when
    /// several stop it at the same travel), `(max, None)` when nothing does. The travel is
    /// [`Geometry::sweep`]'s, bit for bit.
    pub fn sweep_hit(&self, centre: Vector, dir: Vector, max: f64) -> (f64, Option<u32>) {
        let (mut free, mut hit) = (max, None);
        let path = Aabb::of(centre, centre + dir * max);
        for &k in self.near_within(centre, max + self.robot_radius) {
            let i = k as usize;
            if !self.blocking_boxes[i].overlaps(&path) {
                continue;
            }
            if let Some(block) = self.blocking[i].ray_distance(centre, dir, free) {
                if block == 0.0 && self.shapes[i].is_left_by(centre, dir) {
                    continue;
                }
                let contact = self.contact[i].ray_distance(centre, dir, free);
                let t = contact.filter(|&c| c <= block).unwrap_or(0.0).max(0.0);
                if t < free {
                    (free, hit) = (t, Some(k));
                }
            }
        }
        (free, hit)
    }
}
