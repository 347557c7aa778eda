//! Sliding contacts (`Contacts::Slide`): a blocked move continues along the contact tangent.
#![allow(clippy::unwrap_used)]

#[path = "support/random_rooms.rs"]
mod random_rooms;

use aem_core::geometry::CONTACT_TOLERANCE;
use aem_core::{
    ActionList, Contacts, Episode, FitnessRule, Model, RolloutOptions, Room, RoomSpec, rollout,
};
use proptest::prelude::*;
use random_rooms::{arb_room, random_actions, too_close};
use std::f64::consts::{FRAC_1_SQRT_2, PI, SQRT_2};

const R: f64 = 27.5;

fn run(room: &Room, actions: &[u8], start: Option<[f64; 3]>, contacts: Contacts) -> Episode {
    let opts = RolloutOptions {
        steps: actions.len(),
        noise: false,
        fitness: FitnessRule::Footprint,
        contacts,
        ..RolloutOptions::default()
    };
    rollout(room, &mut ActionList::new(actions).unwrap(), &opts, start).unwrap()
}

fn close(a: [f64; 3], b: [f64; 3], tol: f64) -> bool {
    (0..2).all(|i| (a[i] - b[i]).abs() < tol)
}

/// A room with one wall along y = x, from (1000, 1000) to (2000, 2000).
fn diagonal_room() -> Room {
    let spec = RoomSpec {
        walls: vec![[1000.0, 1000.0, 2000.0, 2000.0]],
        ..RoomSpec::default()
    };
    Room::new(spec, "diagonal").unwrap()
}

#[test]
fn a_move_into_a_45_degree_wall_slides_the_rest_of_its_length_along_it() {
    // facing west (180°) at 20 mm before contact: the disc touches y = x when its centre is
    // R·√2 to the right of it, x = 1300 + R√2; the other 35 mm go along the wall, down-left
    let room = diagonal_room();
    let start = [1300.0 + R * SQRT_2 + 20.0, 1300.0, PI];
    let contact = [1300.0 + R * SQRT_2, 1300.0];
    let d = 35.0 * FRAC_1_SQRT_2;
    let want = [contact[0] - d, contact[1] - d, PI];
    let slid = run(&room, &[0], Some(start), Contacts::Slide);
    let got = slid.trace.poses[1];
    assert!(close(got, want, 1e-9), "{got:?} vs {want:?}");
    assert!(
        (got[2] - PI).abs() < 1e-12,
        "the heading is unchanged: {got:?}"
    );
    // the same move under `stop` ends at the contact
    let stopped = run(&room, &[0], Some(start), Contacts::Stop);
    let at = stopped.trace.poses[1];
    assert!(close(at, [contact[0], contact[1], PI], 1e-9), "{at:?}");
    // a second step, touching the wall: the whole 55 mm along it
    let two = run(&room, &[0, 0], Some(start), Contacts::Slide)
        .trace
        .poses[2];
    let d2 = (35.0 + 55.0) * FRAC_1_SQRT_2;
    let want2 = [contact[0] - d2, contact[1] - d2, PI];
    assert!(close(two, want2, 1e-9), "{two:?} vs {want2:?}");
}

#[test]
fn a_move_at_30_degrees_into_the_bottom_wall_slides_along_it() {
    // heading −30° from 10 mm above contact: 20 mm to the wall, then 35 mm along +x
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let start = [1000.0, R + 10.0, -PI / 6.0];
    let want = [1000.0 + 20.0 * (PI / 6.0).cos() + 35.0, R, -PI / 6.0];
    let got = run(&room, &[0], Some(start), Contacts::Slide).trace.poses[1];
    assert!(close(got, want, 1e-9), "{got:?} vs {want:?}");
}

#[test]
fn a_head_on_move_stops_dead_and_a_slide_stops_at_its_own_contact() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    // straight into the right wall (and west, whose direction's y is 1.2e-16, not 0)
    for (start, end) in [
        ([2750.0 - R - 30.0, 1000.0, 0.0], [2750.0 - R, 1000.0]),
        ([R + 30.0, 1000.0, PI], [R, 1000.0]),
    ] {
        let got = run(&room, &[0, 0], Some(start), Contacts::Slide)
            .trace
            .poses;
        assert!(close(got[1], [end[0], end[1], 0.0], 1e-9), "{got:?}");
        assert_eq!(got[2], got[1], "a head-on contact does not slide");
    }
    // into the bottom wall at −30° near the right wall: the slide ends in the corner
    let start = [2750.0 - R - 20.0, R + 5.0, -PI / 6.0];
    let got = run(&room, &[0], Some(start), Contacts::Slide).trace.poses[1];
    assert!(close(got, [2750.0 - R, R, 0.0], 1e-9), "{got:?}");
}

#[test]
fn sliding_visits_the_zones_along_the_slide() {
    // 20 steps down the left wall at −120° (pressed into it after the first): under stop
    // the robot stays where it first touches, under slide it runs down the wall
    let room = Room::bundled(1).unwrap();
    let start = [R + 5.0, 1400.0, -2.0 * PI / 3.0];
    let stop = run(&room, &[0; 20], Some(start), Contacts::Stop);
    let slide = run(&room, &[0; 20], Some(start), Contacts::Slide);
    assert!(slide.trace.poses[20][1] < stop.trace.poses[20][1] - 500.0);
    assert!(slide.outcome.visited > stop.outcome.visited + 10);
}

/// The room mirrored about x = size / 2.
fn mirrored(spec: &RoomSpec) -> RoomSpec {
    let s = spec.size;
    RoomSpec {
        walls: spec
            .walls
            .iter()
            .map(|w| [s - w[0], w[1], s - w[2], w[3]])
            .collect(),
        obstacles: spec
            .obstacles
            .iter()
            .map(|o| [s - o[0], o[1], o[2]])
            .collect(),
        start: [s - spec.start[0], spec.start[1], PI - spec.start[2]],
        ..spec.clone()
    }
}

#[test]
fn a_mirrored_room_gives_the_mirrored_sliding_episode() {
    let actions: Vec<u8> = (0..600u32)
        .map(|i| match (i * 7919) % 23 {
            0 | 1 => 1,
            2 => 2,
            3 => 3,
            _ => 0,
        })
        .collect();
    let swapped: Vec<u8> = actions
        .iter()
        .map(|&a| match a {
            1 => 2,
            2 => 1,
            a => a,
        })
        .collect();
    for n in 1..=6 {
        let spec = Room::bundled(n).unwrap().spec().clone();
        let room = Room::new(spec.clone(), "room").unwrap();
        let image = Room::new(mirrored(&spec), "mirror").unwrap();
        let a = run(&room, &actions, None, Contacts::Slide);
        let b = run(&image, &swapped, None, Contacts::Slide);
        let stop = run(&room, &actions, None, Contacts::Stop);
        assert_ne!(
            a.trace.poses, stop.trace.poses,
            "room {n}: some move slides"
        );
        for (k, (p, q)) in a.trace.poses.iter().zip(&b.trace.poses).enumerate() {
            let want = [spec.size - p[0], p[1], 0.0];
            assert!(close(*q, want, 1e-6), "room {n}, step {k}: {q:?} vs {p:?}");
        }
        assert_eq!(a.outcome.visited, b.outcome.visited, "room {n}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    /// Every pose of a sliding episode keeps the disc clear of every shape (within the
    /// tolerance), and no step goes further than its length (debug builds also check that
    /// every zone reached is one Z_max counts).
    #[test]
    fn slides_never_enter_walls_or_circles(spec in arb_room(), actions in random_actions(1..300)) {
        let model = Model { lattice: 20.0, ..Model::default() };
        let Ok(room) = Room::with_model(spec.clone(), "random", model) else {
            return Ok(());
        };
        let poses = run(&room, &actions, None, Contacts::Slide).trace.poses;
        for w in poses.windows(2) {
            let (a, b) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
            prop_assert!((b[0] - a[0]).hypot(b[1] - a[1]) <= 55.0 + 1e-9);
            let near = too_close(&spec, b, R - CONTACT_TOLERANCE - 1e-9);
            prop_assert!(near.is_none(), "{}", near.unwrap_or_default());
        }
    }
}
