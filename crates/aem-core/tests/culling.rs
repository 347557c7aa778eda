//! The culling grid and the sensor candidate filter are exact: readings and moves equal those
//! computed against every shape of the room.
#![allow(clippy::unwrap_used)]

use aem_core::Room;
use aem_core::geometry::Geometry;
use aem_core::rng::{Stream, StreamRng};
use nalgebra::{Isometry2, Vector2};
use parry2d_f64::math::Vector;

#[test]
fn culled_queries_equal_brute_force_in_every_bundled_room() {
    for n in 1..=6 {
        let room = Room::bundled_in("structured", n).unwrap();
        let mut rng = StreamRng::new(n as u64, 0, Stream::Controller);
        let seen = culled_equals_unculled(&room, &mut rng, 3000);
        assert!(seen > 50, "room {n}: only {seen} poses saw anything");
    }
}

#[test]
fn coarse_culling_cells_of_large_rooms_are_exact() {
    // a 20 000 mm room: cells of 200 mm (at most 100 per side) instead of the radius
    let size = 20_000.0;
    let mut rng = StreamRng::new(99, 0, Stream::Controller);
    let mut spec = aem_core::RoomSpec {
        size,
        zones: 100,
        start: [100.0, 100.0, 0.0],
        ..aem_core::RoomSpec::default()
    };
    for _ in 0..300 {
        let (x, y) = (rng.next_f64() * size, rng.next_f64() * size);
        let (a, l) = (
            rng.symmetric(std::f64::consts::PI),
            50.0 + rng.next_f64() * 3000.0,
        );
        let w = [
            x,
            y,
            (x + l * a.cos()).clamp(0.0, size),
            (y + l * a.sin()).clamp(0.0, size),
        ];
        if (w[0] - 100.0).hypot(w[1] - 100.0) > 4000.0
            && (w[2] - 100.0).hypot(w[3] - 100.0) > 4000.0
        {
            spec.walls.push(w);
        }
        let o = [
            rng.next_f64() * size,
            rng.next_f64() * size,
            5.0 + rng.next_f64() * 300.0,
        ];
        if (o[0] - 100.0).hypot(o[1] - 100.0) > 4000.0 {
            spec.obstacles.push(o);
        }
    }
    let room = Room::new(spec, "large").unwrap();
    let seen = culled_equals_unculled(&room, &mut rng, 5000);
    assert!(seen > 20, "only {seen} poses saw anything");
}

/// At `poses` random free poses of `room`, the readings and the forward move's travel
/// equal those against the same shapes with a reach so large that every cell lists every
/// shape (no culling); returns how many of the poses saw anything. Every other pose lies on
/// a culling cell's edge, or an ulp off it (the cell is found by a multiplication).
fn culled_equals_unculled(room: &Room, rng: &mut StreamRng, poses: usize) -> usize {
    let size = room.spec().size;
    let g = room.geometry();
    let radius = room.model().robot.radius;
    let all = Geometry::new(g.shapes().to_vec(), size, radius, 1e9);
    assert_eq!(all.near(Vector::new(1.0, 1.0)).len(), g.shapes().len());
    // the cell size of `Geometry::new`
    let cell = radius
        .max(1.0)
        .max(size / aem_core::geometry::MAX_CELLS as f64);
    let on_edge = |v: f64, k: u64| {
        let e = (v / cell).round() * cell; // ≥ 0: the next floats are a bit apart
        let down = if e > 0.0 { e.to_bits() - 1 } else { 0 };
        [e, f64::from_bits(e.to_bits() + 1), f64::from_bits(down)][k as usize % 3]
    };
    let (mut checked, mut seen) = (0, 0);
    while checked < poses {
        let mut p = Vector::new(rng.next_f64() * size, rng.next_f64() * size);
        if checked % 2 == 0 {
            let k = rng.next_u64();
            p = Vector::new(on_edge(p.x, k), on_edge(p.y, k / 3));
        }
        if !g.disc_is_free(p) {
            continue;
        }
        checked += 1;
        let h = rng.symmetric(std::f64::consts::PI);
        let pose = Isometry2::new(Vector2::new(p.x, p.y), h);
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        room.sensors().raw(g, &pose, &mut a);
        room.sensors().raw(&all, &pose, &mut b);
        assert_eq!(a, b, "{}: pose {p:?} {h}", room.spec().name);
        seen += usize::from(a.iter().any(|&v| v > 0.0));
        let dir = Vector::new(h.cos(), h.sin());
        let name = &room.spec().name;
        assert_eq!(
            g.sweep(p, dir, 55.0),
            all.sweep(p, dir, 55.0),
            "{name} at {p:?}"
        );
    }
    seen
}

/// The readings at `pose` from plain parry ray casts against every shape of the room: no
/// culling grid, no boxes (the reference the culled kernel must equal bit for bit).
fn reference_raw(room: &Room, pose: &Isometry2<f64>) -> [f64; 8] {
    let m = room.sensors().model();
    let mut out = [0.0; 8];
    for (o, s) in out.iter_mut().zip(&m.layout) {
        let p = pose * nalgebra::Point2::new(s.x, s.y);
        let p = Vector::new(p.x, p.y);
        let r = [s.direction + m.spread, s.direction, s.direction - m.spread].map(|a| {
            let d = pose.rotation * Vector2::new(a.cos(), a.sin());
            let hit = room
                .geometry()
                .shapes()
                .iter()
                .filter_map(|sh| sh.ray_distance(p, Vector::new(d.x, d.y), m.range))
                .fold(f64::INFINITY, f64::min);
            if hit.is_finite() {
                m.response(hit)
            } else {
                0.0
            }
        });
        *o = (r[0] + 2.0 * r[1] + r[2]) / 4.0;
    }
    out
}

/// The forward travel from `c` along `dir` by the swept-disc rule against every shape, with
/// plain parry casts on the grown shapes (see `Geometry::sweep`).
fn reference_sweep(room: &Room, c: Vector, dir: Vector, max: f64) -> f64 {
    use aem_core::geometry::{CONTACT_TOLERANCE, Shape};
    use parry2d_f64::query::{Ray, RayCast};
    use parry2d_f64::shape::{Ball, Capsule};
    let radius = room.model().robot.radius;
    let cast = |sh: &Shape, grow: f64, free: f64| match sh {
        Shape::Wall(s) => {
            Capsule::new(s.a, s.b, grow).cast_local_ray(&Ray::new(c, dir), free, true)
        }
        Shape::Circle { center, ball } => {
            Ball::new(ball.radius + grow).cast_local_ray(&Ray::new(c - *center, dir), free, true)
        }
    };
    let mut free = max;
    for sh in room.geometry().shapes() {
        if let Some(block) = cast(sh, radius - CONTACT_TOLERANCE, free) {
            if block == 0.0 && (c - sh.closest_point(c)).dot(dir) >= 0.0 {
                continue;
            }
            let contact = cast(sh, radius, free);
            free = free.min(contact.filter(|&t| t <= block).unwrap_or(0.0).max(0.0));
        }
    }
    free
}

#[test]
fn culled_kernels_equal_plain_parry_on_the_poses_of_evolved_robots() {
    #[path = "support/populations.rs"]
    mod populations;
    use aem_core::{GENOME_SIZE, Network, RolloutOptions, rollout};
    let pop = populations::evolved(1);
    let (mut poses, mut seen, mut blocked) = (0, 0, 0);
    for n in 1..=6 {
        let room = Room::bundled_in("structured", n).unwrap();
        let step = room.model().robot.step;
        for i in (0..200).step_by(40) {
            let g = &pop[i * GENOME_SIZE..(i + 1) * GENOME_SIZE];
            let o = RolloutOptions {
                index: i as u64,
                steps: 300,
                ..RolloutOptions::default()
            };
            let ep = rollout(&room, &mut Network::new(g).unwrap(), &o, None).unwrap();
            for &[x, y, h] in ep.trace.poses.iter().step_by(3) {
                poses += 1;
                let pose = Isometry2::new(Vector2::new(x, y), h);
                let mut raw = [0.0; 8];
                room.sensors().raw(room.geometry(), &pose, &mut raw);
                assert_eq!(
                    raw,
                    reference_raw(&room, &pose),
                    "room {n} pose {x} {y} {h}"
                );
                seen += usize::from(raw.iter().any(|&v| v > 0.0));
                let c = Vector::new(x, y);
                for k in 0..12 {
                    let a = h + f64::from(k) * std::f64::consts::TAU / 12.0;
                    let dir = Vector::new(a.cos(), a.sin());
                    let t = room.geometry().sweep(c, dir, step);
                    assert_eq!(
                        t,
                        reference_sweep(&room, c, dir, step),
                        "room {n} at {c:?} {a}"
                    );
                    blocked += usize::from(t < step);
                }
            }
        }
    }
    // the poses are the hard ones: most see a wall, many moves are blocked
    assert!(
        seen > poses / 2 && blocked > poses,
        "{seen} and {blocked} of {poses}"
    );
}

#[test]
fn the_wall_ray_kernel_equals_parrys_cast_bit_for_bit() {
    use aem_core::geometry::Shape;
    use parry2d_f64::shape::Segment;
    let mut rng = StreamRng::new(41, 0, Stream::Controller);
    let mut u = |a: f64, b: f64| a + (b - a) * rng.next_f64();
    let mut walls = Vec::new();
    for _ in 0..60 {
        let a = Vector::new(u(0.0, 500.0), u(0.0, 500.0));
        // axis-aligned, diagonal, random and degenerate walls
        let b = match walls.len() % 4 {
            0 => a + Vector::new(u(-300.0, 300.0), 0.0),
            1 => a + Vector::new(0.0, u(-300.0, 300.0)),
            2 => Vector::new(u(0.0, 500.0), u(0.0, 500.0)),
            _ => a + Vector::new(1e-9, 0.0),
        };
        walls.push(Shape::Wall(Segment::new(a, b)));
    }
    let g = Geometry::new(walls.clone(), 500.0, 27.5, 1e9);
    let (mut casts, mut hits) = (0, 0);
    for _ in 0..4000 {
        let origin = Vector::new(u(-50.0, 550.0), u(-50.0, 550.0));
        for (k, wall) in walls.iter().enumerate() {
            let Shape::Wall(s) = wall else { unreachable!() };
            let along = (s.b - s.a).normalize_or_zero();
            // lattice headings, directions along the wall (nearly parallel), and at random
            let angle = match casts % 3 {
                0 => (casts % 24) as f64 * 15f64.to_radians(),
                1 => along.y.atan2(along.x) + [0.0, 1e-12, -1e-9, std::f64::consts::PI][casts % 4],
                _ => u(-3.2, 3.2),
            };
            let dir = Vector::new(angle.cos(), angle.sin());
            // origins on the wall's line too, and rays aimed at an end of the wall (its
            // parameter u at 0 or 1, give or take rounding)
            let o = if casts % 5 == 0 {
                s.a + (s.b - s.a) * u(-0.5, 1.5)
            } else if casts % 7 == 0 {
                [s.a, s.b][casts % 2] - dir * u(1.0, 40.0)
            } else {
                origin
            };
            let want = wall.ray_distance(o, dir, 50.0 + 400.0 * ((casts % 2) as f64));
            let got = g.ray_distance(k as u32, o, dir, 50.0 + 400.0 * ((casts % 2) as f64));
            assert_eq!(
                got.map(f64::to_bits),
                want.map(f64::to_bits),
                "wall {k}, {o:?} {dir:?}"
            );
            casts += 1;
            hits += usize::from(want.is_some());
        }
    }
    assert!(hits > casts / 20, "{hits} hits of {casts}");
}

/// A forward move longer than the culling grid was built for (a step stretched by actuator
/// noise) went through a wall beyond its cell's list: such moves look at every shape.
#[test]
fn a_move_longer_than_the_culling_reach_is_stopped_by_a_wall_beyond_the_cells_list() {
    use parry2d_f64::shape::Segment;
    let wall = aem_core::geometry::Shape::Wall(Segment::new(
        Vector::new(300.0, 100.0),
        Vector::new(300.0, 400.0),
    ));
    // lists of shapes within 40 mm of a cell's points; the wall is 100 mm ahead
    let g = Geometry::new(vec![wall], 500.0, 27.5, 40.0);
    let (centre, dir) = (Vector::new(200.0, 250.0), Vector::new(1.0, 0.0));
    assert!(
        g.near(centre).is_empty(),
        "the wall is beyond the cell's list"
    );
    // a 90 mm move reaches it (contact at 100 − 27.5); a 60 mm one does not
    assert!((g.sweep(centre, dir, 90.0) - 72.5).abs() < 1e-9);
    assert_eq!(g.sweep_hit(centre, dir, 90.0).1, Some(0));
    assert_eq!(g.sweep(centre, dir, 60.0), 60.0);
    let slid = g.slide(centre, dir, 90.0);
    assert!((slid.contact.x - 72.5 - 200.0).abs() < 1e-9, "{slid:?}");
}
