//! A random start heading (`StartHeading::Random`): drawn per episode from its own keyed stream.
#![allow(clippy::unwrap_used)]

use aem_core::rng::{Stream, StreamRng};
use aem_core::robot::wrap_angle;
use aem_core::{ActionList, Episode, RolloutOptions, Room, RoomSpec, StartHeading, rollout};
use std::f64::consts::{PI, TAU};

fn run(room: &Room, actions: &[u8], seed: u64, index: u64, start_heading: StartHeading) -> Episode {
    let opts = RolloutOptions {
        steps: actions.len(),
        seed,
        index,
        noise: false,
        start_heading,
        ..RolloutOptions::default()
    };
    rollout(room, &mut ActionList::new(actions).unwrap(), &opts, None).unwrap()
}

/// The empty room, started at its centre.
fn centred() -> Room {
    let spec = RoomSpec {
        start: [1375.0, 1375.0, 0.0],
        ..RoomSpec::default()
    };
    Room::new(spec, "empty").unwrap()
}

#[test]
fn a_random_start_heading_is_the_first_draw_of_the_episodes_stream() {
    let room = centred();
    let [x, y, h] = room.spec().start;
    let fixed = run(&room, &[1], 7, 2, StartHeading::Fixed).trace.poses[0];
    assert_eq!(fixed, [x, y, wrap_angle(h)]);
    for (seed, index) in [(7, 2), (7, 3), (8, 2), (0, 0)] {
        let u = StreamRng::new(seed, index, Stream::StartHeading).next_f64();
        let poses = run(&room, &[1, 1, 3, 0], seed, index, StartHeading::Random)
            .trace
            .poses;
        assert_eq!(poses[0], [x, y, wrap_angle(TAU * u)], "({seed}, {index})");
        // the lattice is the drawn heading's: +30°, +60°, +240°
        for (k, turn) in [(1, PI / 6.0), (2, PI / 3.0), (3, PI / 3.0 + PI)] {
            let want = wrap_angle(TAU * u + turn);
            let d = wrap_angle(poses[k][2] - want);
            assert!(d.abs() < 1e-12, "step {k}: {} vs {want}", poses[k][2]);
        }
        // and the forward step goes 55 mm along it
        let moved = (poses[4][0] - x).hypot(poses[4][1] - y);
        assert!((moved - 55.0).abs() < 1e-9, "{moved}");
    }
}

#[test]
fn a_random_start_heading_leaves_the_sensor_noise_stream_alone() {
    // in the empty room's centre no sensor sees anything at any heading, so every reading
    // is its noise draw alone: the same draws whatever the heading
    let room = centred();
    let go = |s| {
        let opts = RolloutOptions {
            steps: 3,
            seed: 4,
            start_heading: s,
            ..RolloutOptions::default()
        };
        rollout(&room, &mut ActionList::new(&[1]).unwrap(), &opts, None)
            .unwrap()
            .trace
            .sensors
    };
    assert_eq!(go(StartHeading::Fixed), go(StartHeading::Random));
}
