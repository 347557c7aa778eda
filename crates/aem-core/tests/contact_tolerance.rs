//! The one contact tolerance at its boundary: a disc whose gap to a wall is exactly the
//! tolerance is at contact, not free ([`Geometry::disc_is_free`]: gap > tolerance).
#![allow(clippy::unwrap_used)]

use aem_core::geometry::CONTACT_TOLERANCE;
use aem_core::{Clearance, Room, RoomSpec};
use parry2d_f64::math::Vector;

#[test]
fn a_disc_exactly_the_tolerance_from_a_wall_is_not_free() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let g = room.geometry();
    let r = room.model().robot.radius + CONTACT_TOLERANCE;
    // above the middle of the bottom wall, the distance to it is the height, exactly
    let at = |y: f64| Vector::new(1375.0, y);
    let nearest = |p: Vector| {
        g.shapes()
            .iter()
            .map(|s| s.distance(p))
            .fold(f64::INFINITY, f64::min)
    };
    assert_eq!(nearest(at(r)), r, "the tie is exact");
    assert!(!g.disc_is_free(at(r)), "a gap of exactly the tolerance");
    assert!(g.disc_is_free(at(r.next_up())), "a gap just above it");
    assert!(!g.disc_is_free(at(27.5)), "exact contact");
    assert!(g.disc_is_free(at(1375.0)), "the middle of the room");
}

/// A disc already overlapping a wall by more than the tolerance (1 mm, as no room start or
/// move leaves it) may move away from it or along it, but not deeper into it.
#[test]
fn a_disc_overlapping_a_wall_may_leave_it_but_not_go_deeper() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let g = room.geometry();
    let deep = Vector::new(1375.0, 26.5);
    assert!(!g.disc_is_free(deep));
    assert_eq!(g.sweep(deep, Vector::new(0.0, 1.0), 55.0), 55.0, "away");
    assert_eq!(g.sweep(deep, Vector::new(1.0, 0.0), 55.0), 55.0, "along");
    assert_eq!(g.sweep(deep, Vector::new(0.0, -1.0), 55.0), 0.0, "deeper");
    let up_right = Vector::new(1.0, 1.0).normalize();
    assert_eq!(g.sweep(deep, up_right, 55.0), 55.0, "away and along");
}

/// A pose at contact with an outer wall, up to the tolerance into it, is one the robot can
/// take (`Clearance::Contact`, what `sense` checks), though not a start (a start's disc
/// must be inside the room by more than the tolerance); beyond the tolerance it leaves the
/// room. On each of the four outer walls.
#[test]
fn a_pose_within_the_tolerance_of_an_outer_wall_is_at_contact() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let (r, size) = (room.model().robot.radius, room.spec().size);
    let mid = size / 2.0;
    let half = CONTACT_TOLERANCE / 2.0;
    let (low, high) = (r, size - r);
    for (d, contact) in [(0.0, true), (half, true), (2.0 * CONTACT_TOLERANCE, false)] {
        for pose in [
            [low - d, mid, 0.0],
            [mid, low - d, 0.0],
            [high + d, mid, 0.0],
            [mid, high + d, 0.0],
        ] {
            let got = room.check_pose("pose", pose, Clearance::Contact);
            assert_eq!(got.is_ok(), contact, "{pose:?}: {got:?}");
            if !contact {
                let e = got.unwrap_err().to_string();
                assert!(e.contains("leaves the room"), "{e}");
            }
            let start = room
                .check_pose("start", pose, Clearance::Start)
                .unwrap_err();
            assert!(start.to_string().contains("leaves the room"), "{start}");
        }
    }
}
