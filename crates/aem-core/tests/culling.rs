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
