//! Z_max where only the contact curves decide it: an obstacle whose grown circle runs into
//! a wall's grown band (the circle's free part ends on the band's side line), and a start
//! in a pocket that no scan line crosses (the start reaches the rest of the free set only
//! through the contacts it slides to). Counted by hand; 275 mm rooms of 5 × 5 zones of
//! 55 mm, scan lines every 2.5 mm, robot radius 27.5 mm. And in random rooms: the maps are
//! the same from every pose the robot reaches (most of them off the lattice, many pressed
//! on a wall) as from the room's start.
#![allow(clippy::unwrap_used)]

#[path = "support/episodes.rs"]
mod episodes;
#[path = "support/random_rooms.rs"]
mod random_rooms;

use aem_core::reach::reachability;
use aem_core::zones::{UNREACHABLE, UNVISITED};
use aem_core::{FitnessRule, Model, RobotSpec, Room, RoomSpec};
use episodes::run;
use parry2d_f64::math::Vector;
use proptest::prelude::*;
use proptest::test_runner::{FileFailurePersistence, RngSeed};
use random_rooms::{grid_wall, random_circle, random_wall, stub, turns_and_runs};
use std::f64::consts::TAU;

const R: f64 = 27.5;

fn room(start: [f64; 2], walls: Vec<[f64; 4]>, obstacles: Vec<[f64; 3]>) -> Room {
    let spec = RoomSpec {
        name: "contacts".into(),
        size: 275.0,
        zones: 5,
        start: [start[0], start[1], 0.0],
        walls,
        obstacles,
    };
    Room::new(spec, "contacts").unwrap()
}

/// A wall across the room at y = 110 (a zone boundary) shuts the start in the bottom two
/// zone rows, centres at y from 27.5 to 82.5: the discs at contact only touch row 2. An
/// obstacle of radius 10 at (137.5, 70) grows to a circle of radius 37.5 from y = 32.5 (a
/// 5 mm passage below it) to y = 107.5, into the wall's grown band (below y = 137.5, above
/// y = 82.5): that part of the circle is not free, else discs centred up to y = 107.5 would
/// overlap row 2 by 25 mm. Footprint: the 10 zones of rows 0 and 1. Centre: 9, as every
/// centre in zone (2, 1) (x 110..165, y 55..82.5) is within 37.5 mm of the obstacle. The
/// circle meets only the band's lower side line, so the wall's two directions (the line is
/// its `−n` side one way, its `+n` side the other) must give the same, hand-counted maps.
#[test]
fn an_obstacle_circle_entering_a_walls_grown_side_is_cut_at_that_side_line() {
    for wall in [[0.0, 110.0, 275.0, 110.0], [275.0, 110.0, 0.0, 110.0]] {
        let room = room([55.0, 30.0], vec![wall], vec![[137.5, 70.0, 10.0]]);
        let r = room.reachability();
        assert_eq!((r.max_zones, r.centre_zones), (10, 9), "wall {wall:?}");
        for z in 0..25 {
            let want = if z < 10 { UNVISITED } else { UNREACHABLE };
            assert_eq!(r.base_map[z], want, "wall {wall:?}, zone {z}");
            let centre = if z == 7 { UNREACHABLE } else { want };
            assert_eq!(r.centre_map[z], centre, "wall {wall:?}, zone {z}");
        }
        assert_eq!(room.max_zones_for(FitnessRule::Footprint, 1000), 10);
    }
}

/// A box of four walls 55.5 mm square, from 62.62 to 118.12 on both axes: the robot's centre
/// fits in the 0.5 mm square [90.12, 90.62]², which holds no scan line (90 and 92.5 lie
/// outside), so the start at its centre slides to a contact on every side and the free set
/// is known only through the four contact portions bounding the square. The zone corner
/// (110, 110) is 19.38·√2 = 27.408 mm from the square's far corner (90.62, 90.62), within
/// the radius: the disc there overlaps zone (2, 2); from the start's own slides (the cross
/// through (90.37, 90.37)) it is at least √(19.38² + 19.63²) = 27.585 mm away. So Z_max is
/// the four zones (1, 1), (2, 1), (1, 2), (2, 2) only if the start is joined to the contact
/// portions it slides to; the centre stays in zone (1, 1).
#[test]
fn a_start_in_a_pocket_between_scan_lines_reaches_its_contact_portions() {
    let (lo, hi) = (62.62, 118.12);
    let walls = vec![
        [lo, lo, hi, lo],
        [hi, lo, hi, hi],
        [hi, hi, lo, hi],
        [lo, hi, lo, lo],
    ];
    // the pocket, as the numbers above say
    let (p0, p1) = (lo + R, hi - R);
    assert!((p0 - 90.12).abs() < 1e-9 && (p1 - 90.62).abs() < 1e-9);
    let room = room([90.37, 90.37], walls, vec![]);
    let r = room.reachability();
    assert!(r.free_points > 0, "lattice points outside the box");
    assert_eq!(r.reachable_points, 0, "no lattice point fits in the pocket");
    let zone = |ix: usize, iy: usize| iy * 5 + ix;
    let reached: Vec<usize> = (0..25).filter(|&z| r.base_map[z] == UNVISITED).collect();
    assert_eq!(
        reached,
        vec![zone(1, 1), zone(2, 1), zone(1, 2), zone(2, 2)],
        "footprint"
    );
    assert_eq!(r.max_zones, 4);
    assert_eq!(r.centre_zones, 1);
    assert_eq!(r.centre_map[zone(1, 1)], UNVISITED);
}

/// A robot of radius 1 mm in a 110 mm room of 11 × 11 zones of 10 mm (scan lines every
/// 1 mm), a wall across it at y = 9.5: centres from y = 10.5 (pressed on the wall) up, so
/// the discs pressed on the wall overlap the top 0.5 mm of zone row 0, and only they (a disc
/// centred at y ≥ 11 only touches it). Footprint: all 121 zones; centre: rows 1 to 10, 110.
#[test]
fn a_small_disc_pressed_on_a_wall_overlaps_the_zone_row_beyond_it() {
    let spec = RoomSpec {
        name: "small robot".into(),
        size: 110.0,
        zones: 11,
        start: [55.0, 55.0, 0.0],
        walls: vec![[0.0, 9.5, 110.0, 9.5]],
        obstacles: vec![],
    };
    let model = Model {
        robot: RobotSpec {
            radius: 1.0,
            step: 5.0,
        },
        ..Model::default()
    };
    let room = Room::with_model(spec, "small robot", model).unwrap();
    let r = room.reachability();
    assert_eq!(r.spacing, 1.0);
    assert_eq!((r.max_zones, r.centre_zones), (121, 110));
    for z in 0..121 {
        let centre = if z < 11 { UNREACHABLE } else { UNVISITED };
        assert_eq!(r.centre_map[z], centre, "zone {z}");
    }
}

/// 550 mm rooms of 10 × 10 zones with random walls, stubs and obstacles and a random start.
fn arb_small_room() -> impl Strategy<Value = RoomSpec> {
    let (size, n) = (550.0, 10);
    let wall = prop_oneof![
        random_wall(size, 0.05..0.6),
        grid_wall(size, n),
        stub(
            size,
            (0.05..0.95f64).prop_map(move |c| c * size),
            (0.05..0.6f64).prop_map(move |l| l * size)
        ),
    ];
    let circle = random_circle(size, 0.0..1.0, 2.0..80.0);
    let start = (R + 1.0..size - R - 1.0, R + 1.0..size - R - 1.0, 0.0..TAU)
        .prop_map(|(x, y, h)| [x, y, h]);
    (
        prop::collection::vec(wall, 0..6),
        prop::collection::vec(circle, 0..4),
        start,
    )
        .prop_map(move |(walls, obstacles, start)| RoomSpec {
            name: "random".into(),
            size,
            zones: n,
            start,
            walls,
            obstacles,
        })
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 32,
        max_global_rejects: 4096,
        rng_seed: RngSeed::Fixed(18),
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..ProptestConfig::default()
    })]

    /// The robot's poses lie in the free set connected to the start, so the free set (and
    /// so both maps) computed from any of them is the one computed from the start: the
    /// slides of a start off the lattice, or at a contact, find the same set.
    #[test]
    fn the_maps_from_any_reached_pose_are_the_maps_from_the_start(
        spec in arb_small_room(),
        actions in turns_and_runs(vec![1, 1, 2, 2, 3], 25, 1..30),
    ) {
        let room = Room::new(spec, "random");
        prop_assume!(room.is_ok()); // the start touches something: not a valid room
        let room = room.unwrap();
        let from_start = room.reachability();
        let ep = run(&room, &actions, None, FitnessRule::Footprint);
        let (size, radius) = (room.spec().size, room.model().robot.radius);
        let every = (ep.trace.poses.len() / 10).max(1);
        for (k, pose) in ep.trace.poses.iter().enumerate().step_by(every) {
            let p = Vector::new(pose[0], pose[1]);
            let r = reachability(room.geometry(), room.grid(), size, p, radius, from_start.spacing);
            prop_assert_eq!(r.max_zones, from_start.max_zones, "step {} at {:?}", k, p);
            prop_assert_eq!(r.centre_zones, from_start.centre_zones, "step {} at {:?}", k, p);
            prop_assert!(r.base_map == from_start.base_map, "step {} at {:?}", k, p);
            prop_assert!(r.centre_map == from_start.centre_map, "step {} at {:?}", k, p);
            prop_assert_eq!(r.reachable_points, from_start.reachable_points, "step {}", k);
        }
    }
}
