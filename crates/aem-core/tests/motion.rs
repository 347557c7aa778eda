//! Forward moves stop exactly at contact and never pass through anything.
#![allow(clippy::unwrap_used)]

#[path = "support/episodes.rs"]
mod episodes;
#[path = "support/random_rooms.rs"]
mod random_rooms;

use aem_core::{Action, ActionIndex, FitnessRule, Model, Room, RoomSpec};
use proptest::prelude::*;
use random_rooms::{arb_room, dist_point_segment, random_actions};

const R: f64 = 27.5;

fn run(room: &Room, actions: &[u8], start: [f64; 3]) -> Vec<[f64; 3]> {
    episodes::run(room, actions, Some(start), FitnessRule::Footprint)
        .trace
        .poses
}

#[test]
fn forward_stops_exactly_at_a_wall() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let x0 = 2750.0 - R - 30.0;
    let poses = run(&room, &[0, 0], [x0, 1000.0, 0.0]);
    assert!((poses[1][0] - (2750.0 - R)).abs() < 1e-9, "{:?}", poses[1]);
    assert_eq!(poses[2], poses[1], "a blocked move stays put");
    // and it can turn back and leave
    let poses = run(&room, &[0, 3, 0], [x0, 1000.0, 0.0]);
    assert!((poses[3][0] - (2750.0 - R - 55.0)).abs() < 1e-9);
}

#[test]
fn forward_stops_exactly_at_a_circle() {
    let spec = RoomSpec {
        obstacles: vec![[1100.0, 1000.0, 20.0]],
        ..RoomSpec::default()
    };
    let room = Room::new(spec, "circle").unwrap();
    let poses = run(&room, &[0], [1000.0, 1000.0, 0.0]);
    assert!((poses[1][0] - 1052.5).abs() < 1e-9, "{:?}", poses[1]);
    // a glancing approach: offset 40 mm sideways, contact when centres are 47.5 mm apart
    let poses = run(&room, &[0], [1030.0, 1040.0, 0.0]);
    let want = 1100.0 - (47.5f64.powi(2) - 40.0f64.powi(2)).sqrt();
    assert!(
        (poses[1][0] - want).abs() < 1e-9,
        "{:?} vs {want}",
        poses[1]
    );
}

#[test]
fn turns_are_in_place_on_the_30_degree_lattice() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let poses = run(&room, &[1, 1, 2, 3, 3], [500.0, 500.0, 0.0]);
    let deg: Vec<f64> = poses.iter().map(|p| p[2].to_degrees()).collect();
    for (got, want) in deg.iter().zip([0.0, 30.0, 60.0, 30.0, -150.0, 30.0]) {
        assert!((got - want).abs() < 1e-9, "{deg:?}");
    }
    assert!(poses.iter().all(|p| p[0] == 500.0 && p[1] == 500.0));
}

fn segments_cross(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> bool {
    let o = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2, d3, d4) = (o(c, d, a), o(c, d, b), o(a, b, c), o(a, b, d));
    d1 * d2 < 0.0 && d3 * d4 < 0.0
}

/// Distance between segments [a, b] and [c, d].
fn dist_segments(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    if segments_cross(a, b, c, d) {
        return 0.0;
    }
    dist_point_segment(a, c, d)
        .min(dist_point_segment(b, c, d))
        .min(dist_point_segment(c, a, b))
        .min(dist_point_segment(d, a, b))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn moves_never_pass_through_walls_or_circles(
        spec in arb_room(),
        actions in random_actions(1..300),
    ) {
        let model = Model { lattice: 20.0, ..Model::default() };
        let Ok(room) = Room::with_model(spec.clone(), "random", model) else {
            return Ok(()); // start touches something: not a valid room
        };
        let poses = run(&room, &actions, spec.start);
        let walls = spec.all_walls();
        for w in poses.windows(2) {
            let (a, b) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
            // the moved distance never exceeds one step
            prop_assert!((b[0] - a[0]).hypot(b[1] - a[1]) <= 55.0 + 1e-9);
            // the disc swept along the move keeps clear of every shape
            for s in &walls {
                let d = dist_segments(a, b, [s[0], s[1]], [s[2], s[3]]);
                prop_assert!(d >= R - 1e-7, "wall {s:?} at {d} from move {a:?} -> {b:?}");
            }
            for o in &spec.obstacles {
                let d = dist_point_segment([o[0], o[1]], a, b) - o[2];
                prop_assert!(d >= R - 1e-7, "circle {o:?} at {d} from move {a:?} -> {b:?}");
            }
        }
    }
}

#[test]
fn an_action_index_is_a_whole_number_from_0_to_3_of_any_type() {
    for (i, want) in Action::ALL.into_iter().enumerate() {
        assert_eq!((i as f64).action(), Some(want));
        assert_eq!((i as u8).action(), Some(want));
        assert_eq!((i as i64).action(), Some(want));
    }
    for bad in [0.5, 2.999, -1.0, 4.0, -0.5, f64::NAN, f64::INFINITY] {
        assert_eq!(bad.action(), None, "{bad}");
    }
    assert_eq!((-0.0f64).action(), Some(Action::Forward));
    for bad in [-1i64, 4, 256, i64::MAX] {
        assert_eq!(bad.action(), None, "{bad}");
    }
}

/// Regression (mutant `room/prepared.rs:118:9`, `Room::model` returning a default `Model`,
/// survived the whole suite): a room prepared for another robot keeps that robot's body and
/// step, and an episode in it moves by that step and stops at that radius from a wall.
#[test]
fn a_room_prepared_for_another_robot_moves_it_by_its_own_step_and_radius() {
    let model = Model {
        robot: aem_core::RobotSpec {
            radius: 10.0,
            step: 20.0,
        },
        ..Model::default()
    };
    let room = Room::with_model(RoomSpec::default(), "small", model.clone()).unwrap();
    assert_eq!(room.model(), &model);
    // 2 forward steps of 20 mm from x = 2700, then the wall at 2750 stops the centre at
    // 2750 - 10 (not 55 mm steps, not 27.5 mm from the wall)
    let poses = run(&room, &[0, 0, 0], [2700.0, 1000.0, 0.0]);
    let xs: Vec<f64> = poses.iter().map(|p| p[0]).collect();
    assert!((xs[1] - 2720.0).abs() < 1e-9, "{xs:?}");
    assert!((xs[2] - 2740.0).abs() < 1e-9, "{xs:?}");
    assert_eq!(
        xs[3], xs[2],
        "the wall at radius 10 blocks the third step: {xs:?}"
    );
}

/// An action list holds what it was given (mutant `controller/actions.rs:38:9`, `len` → 0,
/// survived the suite) and replays it, then turns left.
#[test]
fn an_action_list_holds_its_actions_replays_them_then_turns_left() {
    use aem_core::{ActionList, Controller};
    let mut list = ActionList::new(&[0u8, 2, 1]).unwrap();
    assert_eq!((list.len(), list.is_empty()), (3, false));
    let mut rng = aem_core::rng::StreamRng::new(0, 0, aem_core::rng::Stream::Controller);
    let acted: Vec<Action> = (0..5).map(|_| list.act(&[0.0; 8], &mut rng)).collect();
    use Action::*;
    assert_eq!(acted, [Forward, Right, Left, Left, Left]);
}
