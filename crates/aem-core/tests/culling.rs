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
        let room = Room::bundled(n).unwrap();
        let size = room.spec().size;
        let g = room.geometry();
        // the same shapes with a reach so large that every cell lists every shape
        let all = Geometry::new(g.shapes().to_vec(), size, room.model().robot.radius, 1e9);
        assert_eq!(all.near(Vector::new(1.0, 1.0)).len(), g.shapes().len());
        let mut rng = StreamRng::new(n as u64, 0, Stream::Controller);
        let (mut checked, mut seen) = (0, 0);
        while checked < 3000 {
            let p = Vector::new(rng.next_f64() * size, rng.next_f64() * size);
            if !g.disc_is_free(p) {
                continue;
            }
            checked += 1;
            let h = rng.symmetric(std::f64::consts::PI);
            let pose = Isometry2::new(Vector2::new(p.x, p.y), h);
            let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
            room.sensors().raw(g, &pose, &mut a);
            room.sensors().raw(&all, &pose, &mut b);
            assert_eq!(a, b, "room {n}, pose {p:?} {h}");
            seen += usize::from(a.iter().any(|&v| v > 0.0));
            let dir = Vector::new(h.cos(), h.sin());
            assert_eq!(
                g.sweep(p, dir, 55.0),
                all.sweep(p, dir, 55.0),
                "room {n} at {p:?}"
            );
        }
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
    let g = room.geometry();
    let all = Geometry::new(g.shapes().to_vec(), size, room.model().robot.radius, 1e9);
    let (mut checked, mut seen) = (0, 0);
    while checked < 5000 {
        let p = Vector::new(rng.next_f64() * size, rng.next_f64() * size);
        if !g.disc_is_free(p) {
            continue;
        }
        checked += 1;
        let h = rng.symmetric(std::f64::consts::PI);
        let pose = Isometry2::new(Vector2::new(p.x, p.y), h);
        let (mut a, mut b) = ([0.0; 8], [0.0; 8]);
        room.sensors().raw(g, &pose, &mut a);
        room.sensors().raw(&all, &pose, &mut b);
        assert_eq!(a, b, "pose {p:?} {h}");
        seen += usize::from(a.iter().any(|&v| v > 0.0));
        let dir = Vector::new(h.cos(), h.sin());
        assert_eq!(g.sweep(p, dir, 55.0), all.sweep(p, dir, 55.0), "at {p:?}");
    }
    assert!(seen > 20, "only {seen} poses saw anything");
}
