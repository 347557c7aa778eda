//! Z_max never misses a zone the robot reaches: every zone its swept body overlaps
//! (footprint) or its centre enters (centre) is one the rule's map calls reachable — in the
//! bundled rooms, in rooms built to need contact, and in random rooms driven by random
//! actions. (Debug builds also assert it in every rollout.)
#![allow(clippy::unwrap_used)]

#[path = "support/episodes.rs"]
mod episodes;
#[path = "support/random_rooms.rs"]
mod random_rooms;

use aem_core::zones::{UNREACHABLE, UNVISITED};
use aem_core::{Baseline, Episode, FitnessRule, Model, RolloutOptions, Room, RoomSpec, rollout};
use episodes::run;
use parry2d_f64::math::Vector;
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use random_rooms::{
    grid_circle, grid_wall, random_actions, random_circle, random_wall, stub, turns_and_runs,
};
use std::f64::consts::{FRAC_PI_2, TAU};

const R: f64 = 27.5;

/// The zones the robot of `ep` reached under `rule` that the room's map calls unreachable,
/// as `(ix, iy, step)`.
fn missed(room: &Room, ep: &Episode, rule: FitnessRule) -> Vec<(usize, usize, usize)> {
    let (grid, map) = (room.grid(), room.base_map(rule));
    let n = grid.n;
    let p = |k: usize| Vector::new(ep.trace.poses[k][0], ep.trace.poses[k][1]);
    let mut out = Vec::new();
    for k in 0..ep.trace.poses.len() {
        let (a, b) = (p(k.saturating_sub(1)), p(k));
        let mut check = |z: usize| {
            if map[z] == UNREACHABLE {
                out.push((z % n, z / n, k));
            }
        };
        match rule {
            FitnessRule::Footprint => grid.for_each_swept(a, b, R, check),
            FitnessRule::Centre => check(grid.zone_of(b)),
        }
    }
    out
}

/// A room with a wall `x = 110` from the floor to `top`, 275 mm, 5 × 5 zones of 55 mm.
fn split(top: f64) -> Room {
    let spec = RoomSpec {
        name: "split".into(),
        size: 275.0,
        zones: 5,
        start: [55.0, 55.0, 0.0],
        walls: vec![[110.0, 0.0, 110.0, top]],
        obstacles: vec![],
    };
    Room::new(spec, "split").unwrap()
}

/// Up to the top wall, right along it over the inner wall's end, down the far side.
const OVER_THE_WALL: [u8; 20] = [1, 1, 1, 0, 0, 0, 0, 2, 2, 2, 0, 0, 0, 0, 2, 2, 2, 0, 0, 0];

#[test]
fn a_gap_exactly_the_disc_wide_is_passed_at_contact_and_counted() {
    // The gap above the wall is 55 mm: the disc sliding along the top wall at contact
    // touches the wall's end and passes (a touch does not block). Z_max used to call the far
    // side unreachable, so the visits there were not counted.
    let room = split(220.0);
    for rule in FitnessRule::ALL {
        let ep = run(&room, &OVER_THE_WALL, None, rule);
        let end = *ep.trace.poses.last().unwrap();
        assert_eq!([end[0], end[1]], [247.5, 82.5], "{rule}: the far side");
        assert!(missed(&room, &ep, rule).is_empty(), "{rule}");
        assert_eq!(room.max_zones_for(rule, 1000), 25, "{rule}");
    }
    assert_eq!(
        run(&room, &OVER_THE_WALL, None, FitnessRule::Centre)
            .outcome
            .visited,
        10
    );
    // a gap 1 mm narrower closes the far side
    let closed = split(221.0);
    assert_eq!(closed.reachability().centre_zones, 10);
    let ep = run(&closed, &OVER_THE_WALL, None, FitnessRule::Centre);
    assert!(ep.trace.poses.last().unwrap()[0] < 110.0);
}

#[test]
fn a_zone_entered_only_at_contact_is_reachable() {
    // a wall at y = 1400: a centre pressed on it from above is at y = 1427.5, in zone row 25
    // (1375..1430), which no position clear of the wall by more than the tolerance reaches
    let spec = RoomSpec {
        walls: vec![[0.0, 1400.0, 500.0, 1400.0]],
        ..RoomSpec::default()
    };
    let room = Room::new(spec, "stub").unwrap();
    let ep = run(
        &room,
        &[0; 4],
        Some([300.0, 1600.0, -FRAC_PI_2]),
        FitnessRule::Centre,
    );
    assert!((ep.trace.poses[4][1] - 1427.5).abs() < 1e-9);
    assert_eq!(ep.outcome.visited, 5, "rows 29, 28, 27, 26 and 25");
    assert_eq!(room.base_map(FitnessRule::Centre)[25 * 50 + 5], UNVISITED);
    assert!(missed(&room, &ep, FitnessRule::Centre).is_empty());
}

#[test]
fn bundled_rooms_z_max_and_every_zone_their_baselines_reach() {
    // Z_max of the footprint and centre readings (model version 3: from the exact free set)
    let footprint = [2446, 2418, 2422, 2423, 2417, 2445];
    let centre = [2419, 2376, 2383, 2372, 2313, 2365];
    for (n, (&footprint, &centre)) in (1..).zip(footprint.iter().zip(&centre)) {
        let room = Room::bundled_in("structured", n).unwrap();
        assert_eq!(room.max_zones(), footprint, "room {n}");
        assert_eq!(room.reachability().centre_zones, centre, "room {n}");
        assert_eq!(room.reachability().spacing, 2.5, "room {n}");
        for rule in FitnessRule::ALL {
            for (b, seed) in [("random", 1), ("bouncer", 2), ("wall-follower", 3)] {
                let opts = RolloutOptions {
                    steps: 3000,
                    seed,
                    fitness: rule,
                    ..RolloutOptions::default()
                };
                let mut ctl = Baseline::by_name(b).unwrap();
                let ep = rollout(&room, &mut ctl, &opts, None).unwrap();
                let m = missed(&room, &ep, rule);
                assert!(m.is_empty(), "room {n}, {b}, {rule}: {m:?}");
                assert!(ep.outcome.visited <= ep.outcome.max_zones);
            }
        }
    }
}

#[test]
fn large_rooms_coarsen_the_lattice_and_keep_every_zone() {
    // 22 000 mm: 20 mm scan lines, culling cells of 220 mm; the walls' and obstacles'
    // zones reached by a wall follower are all in the map
    let spec = RoomSpec {
        name: "hall".into(),
        size: 22_000.0,
        zones: 400,
        start: [100.0, 100.0, 0.0],
        walls: vec![
            [5000.0, 0.0, 5000.0, 15_000.0],
            [5000.0, 15_000.0, 12_345.6, 21_000.0],
        ],
        obstacles: vec![[3000.0, 2000.0, 500.0], [9000.0, 9000.0, 37.0]],
    };
    let room = Room::new(spec, "hall").unwrap();
    assert_eq!(room.reachability().spacing, 20.0);
    for rule in FitnessRule::ALL {
        let opts = RolloutOptions {
            steps: 4000,
            fitness: rule,
            ..RolloutOptions::default()
        };
        let ep = rollout(
            &room,
            &mut Baseline::by_name("wall-follower").unwrap(),
            &opts,
            None,
        );
        let ep = ep.unwrap();
        assert!(missed(&room, &ep, rule).is_empty(), "{rule}");
    }
}

#[test]
fn a_start_cut_off_from_the_rooms_start_counts_nothing_there() {
    // a sealed box: Z_max is what the room's start reaches, outside; an episode started
    // inside the box visits zones that are not part of it (and debug builds do not assert)
    let (a, b) = (1100.0, 1650.0);
    let spec = RoomSpec {
        walls: vec![[a, a, b, a], [b, a, b, b], [b, b, a, b], [a, b, a, a]],
        ..RoomSpec::default()
    };
    let room = Room::new(spec, "pocket").unwrap();
    for rule in FitnessRule::ALL {
        let ep = run(
            &room,
            &[0, 0, 1, 0, 0, 0],
            Some([1375.0, 1375.0, 0.0]),
            rule,
        );
        assert!(!missed(&room, &ep, rule).is_empty(), "{rule}");
        assert_eq!(ep.outcome.visited, 0, "{rule}");
    }
}

/// Random rooms: sizes and zone grids of several scales, walls at random angles or on the
/// zone grid, stubs from the outer walls, obstacles anywhere or on zone corners, random
/// starts; lattices of 2.5 mm (the default) or coarser.
fn arb_room() -> impl Strategy<Value = (RoomSpec, f64)> {
    (
        prop::sample::select(vec![
            (1100.0, 20usize),
            (2200.0, 40),
            (2750.0, 50),
            (1000.0, 37),
            (1100.0, 40),
        ]),
        prop::sample::select(vec![2.5, 5.0, 20.0]),
    )
        .prop_flat_map(|((size, n), lattice)| {
            let side = size / n as f64;
            let wall = prop_oneof![
                random_wall(size, 0.02..0.5),
                grid_wall(size, n),
                stub(
                    size,
                    (0.05..0.95f64).prop_map(move |c| c * size),
                    (0.05..0.5f64).prop_map(move |l| l * size)
                ),
            ];
            let circle = prop_oneof![
                random_circle(size, 0.0..1.0, 2.0..200.0),
                grid_circle(size, n, vec![R, 55.0, side]),
            ];
            let start = (R + 1.0..size - R - 1.0, R + 1.0..size - R - 1.0, 0.0..TAU)
                .prop_map(|(x, y, h)| [x, y, h]);
            (
                Just((size, n, lattice)),
                prop::collection::vec(wall, 0..12),
                prop::collection::vec(circle, 0..10),
                start,
            )
        })
        .prop_map(|((size, zones, lattice), walls, obstacles, start)| {
            let spec = RoomSpec {
                name: "random".into(),
                size,
                zones,
                start,
                walls,
                obstacles,
            };
            (spec, lattice)
        })
}

/// Runs of forward moves between turns (to reach walls, press on them and slide along
/// them), or plain random actions.
fn arb_actions() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        turns_and_runs(vec![1, 1, 2, 2, 3], 30, 1..40),
        random_actions(1..600)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 256,
        max_global_rejects: 4096,
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..ProptestConfig::default()
    })]

    #[test]
    fn z_max_never_misses_a_zone_the_robot_reaches(
        (spec, lattice) in arb_room(),
        actions in arb_actions(),
    ) {
        let model = Model { lattice, ..Model::default() };
        let room = Room::with_model(spec, "random", model);
        prop_assume!(room.is_ok()); // the start touches something: not a valid room
        let room = room.unwrap();
        for rule in FitnessRule::ALL {
            let ep = run(&room, &actions, None, rule);
            let m = missed(&room, &ep, rule);
            prop_assert!(m.is_empty(), "{}: zones (ix, iy, step) {:?}", rule, m);
            prop_assert!(ep.outcome.visited <= ep.outcome.max_zones);
            let counted = ep.zones.map.iter().filter(|&&z| z == 1).count();
            prop_assert_eq!(counted, ep.outcome.visited);
        }
    }
}

/// Counted by hand: scan lines every 2.5 mm; a disc of 27.5 mm fits (contact included) at
/// x, y from 27.5 to 2722.5, lines 11 to 1089 (1079 per axis). A wall down the middle
/// (x = 1375) leaves lines 11..=539 left of it and 561..=1089 right of it, the start's
/// side reachable: its 25 columns of zones.
#[test]
fn lattice_counts_of_an_empty_and_a_halved_room_are_the_hand_counted_ones() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let r = room.reachability();
    assert_eq!(r.spacing, 2.5);
    assert_eq!(
        (r.free_points, r.reachable_points),
        (1079 * 1079, 1079 * 1079)
    );
    assert_eq!((r.max_zones, r.centre_zones), (2500, 2500));
    let halved = RoomSpec {
        walls: vec![[1375.0, 0.0, 1375.0, 2750.0]],
        ..RoomSpec::default()
    };
    let room = Room::new(halved, "halved").unwrap();
    let r = room.reachability();
    assert_eq!(r.free_points, 2 * 529 * 1079);
    assert_eq!(r.reachable_points, 529 * 1079);
    assert_eq!((r.max_zones, r.centre_zones), (25 * 50, 25 * 50));
    for iy in 0..50 {
        for ix in 0..50 {
            let want = if ix < 25 { UNVISITED } else { UNREACHABLE };
            assert_eq!(r.base_map[iy * 50 + ix], want, "zone ({ix}, {iy})");
        }
    }
}

/// A wall 0.5 mm above the bottom wall, from x = 100 to 2000: the discs of the first free
/// row (y = 27.5) come within 27 mm of it between x = 94.78 and 2005.22 (where
/// dx² + 27² < 27.5²), lattice points 38..=802 of that row, 765 points; the rows above
/// are clear.
#[test]
fn a_wall_just_above_the_bottom_blocks_the_hand_counted_points_of_the_first_row() {
    let spec = RoomSpec {
        walls: vec![[100.0, 0.5, 2000.0, 0.5]],
        ..RoomSpec::default()
    };
    let room = Room::new(spec, "low wall").unwrap();
    let r = room.reachability();
    assert_eq!(r.free_points, 1079 * 1079 - 765);
    assert_eq!(r.reachable_points, r.free_points);
}
