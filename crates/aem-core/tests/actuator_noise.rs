//! Actuator noise (`RolloutOptions::actuator_noise`): each step and turn off by a keyed draw.
#![allow(clippy::unwrap_used)]

#[path = "support/random_rooms.rs"]
mod random_rooms;

use aem_core::geometry::CONTACT_TOLERANCE;
use aem_core::rng::{Stream, StreamRng};
use aem_core::robot::wrap_angle;
use aem_core::{
    ActionList, Contacts, Episode, Error, FitnessRule, Model, RolloutOptions, Room, RoomSpec,
    rollout,
};
use proptest::prelude::*;
use random_rooms::{arb_room, random_actions, too_close};
use std::f64::consts::PI;

const R: f64 = 27.5;

fn run(room: &Room, actions: &[u8], start: Option<[f64; 3]>, opts: RolloutOptions) -> Episode {
    let opts = RolloutOptions {
        steps: actions.len(),
        noise: false,
        ..opts
    };
    rollout(room, &mut ActionList::new(actions).unwrap(), &opts, start).unwrap()
}

fn noisy(f: f64, seed: u64, index: u64) -> RolloutOptions {
    RolloutOptions {
        seed,
        index,
        actuator_noise: f,
        ..RolloutOptions::default()
    }
}

fn empty() -> Room {
    Room::new(RoomSpec::default(), "empty").unwrap()
}

#[test]
fn a_perturbed_step_and_turn_move_by_their_draws() {
    // forward, left, forward, right, turn back from the empty room's centre: the k-th
    // forward move is 55 (1 + u_k) mm, the k-th turn θ (1 + v_k), u and v the k-th draws
    // of the episode's step and turn streams
    let room = empty();
    let (f, seed, index) = (0.05, 8, 3);
    let mut steps = StreamRng::new(seed, index, Stream::ActuatorStep);
    let mut turns = StreamRng::new(seed, index, Stream::ActuatorTurn);
    let (u0, u1) = (steps.symmetric(f), steps.symmetric(f));
    let (v0, v1, v2) = (turns.symmetric(f), turns.symmetric(f), turns.symmetric(f));
    assert!(u0 != 0.0 && u0 != u1 && v0 != v1);
    let start = [1375.0, 1375.0, 0.0];
    let p = run(&room, &[0, 1, 0, 2, 3], Some(start), noisy(f, seed, index))
        .trace
        .poses;
    let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
    let x1 = 1375.0 + 55.0 * (1.0 + u0);
    assert!(close(p[1][0], x1) && p[1][1] == 1375.0, "{:?}", p[1]);
    let h2 = PI / 6.0 * (1.0 + v0);
    assert!(close(p[2][2], h2) && p[2][..2] == p[1][..2], "{:?}", p[2]);
    let l3 = 55.0 * (1.0 + u1);
    let (x3, y3) = (x1 + l3 * h2.cos(), 1375.0 + l3 * h2.sin());
    assert!(close(p[3][0], x3) && close(p[3][1], y3), "{:?}", p[3]);
    let h4 = h2 - PI / 6.0 * (1.0 + v1);
    assert!(close(p[4][2], h4), "{:?}", p[4]);
    let h5 = wrap_angle(h4 + PI * (1.0 + v2));
    assert!(close(p[5][2], h5), "{:?} vs {h5}", p[5]);
    // other draws for another individual; none without the option
    let other = run(&room, &[0], Some(start), noisy(f, seed, index + 1))
        .trace
        .poses;
    assert_ne!(other[1], p[1]);
    let exact = run(&room, &[0, 1], Some(start), RolloutOptions::default())
        .trace
        .poses;
    assert_eq!(exact[1], [1375.0 + 55.0, 1375.0, 0.0]);
    assert!(close(exact[2][2], PI / 6.0));
}

#[test]
fn a_perturbed_step_into_a_wall_still_stops_or_slides_at_the_contact() {
    // 30 mm short of the right wall, heading 0: a step of 55 (1 + u) > 30 mm stops at it
    let room = empty();
    let start = [2750.0 - R - 30.0, 1000.0, 0.0];
    let p = run(&room, &[0], Some(start), noisy(0.2, 1, 0)).trace.poses;
    assert!((p[1][0] - (2750.0 - R)).abs() < 1e-9, "{:?}", p[1]);
    // at −30° into the floor, 10 mm above contact: 20 mm to it, then 55 (1 + u) − 20 along
    let start = [1000.0, R + 10.0, -PI / 6.0];
    let u = StreamRng::new(1, 0, Stream::ActuatorStep).symmetric(0.2);
    let slide = RolloutOptions {
        contacts: Contacts::Slide,
        ..noisy(0.2, 1, 0)
    };
    let p = run(&room, &[0], Some(start), slide).trace.poses;
    let want = 1000.0 + 20.0 * (PI / 6.0).cos() + 55.0 * (1.0 + u) - 20.0;
    assert!(
        (p[1][0] - want).abs() < 1e-9 && (p[1][1] - R).abs() < 1e-9,
        "{:?}",
        p[1]
    );
}

#[test]
fn an_actuator_noise_outside_0_to_1_is_an_argument_error() {
    let room = Room::bundled(1).unwrap();
    for bad in [-0.01, 1.01, f64::NAN, f64::INFINITY] {
        let opts = RolloutOptions {
            steps: 5,
            actuator_noise: bad,
            ..RolloutOptions::default()
        };
        let err = rollout(&room, &mut ActionList::new(&[0]).unwrap(), &opts, None).unwrap_err();
        assert!(matches!(err, Error::Argument(_)), "{bad}: {err:?}");
        assert!(err.to_string().contains("actuator_noise"), "{err}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, ..ProptestConfig::default() })]

    /// Under actuator noise (either contacts) every pose keeps the disc clear of every
    /// shape and no step goes further than 55 (1 + F) mm; debug builds also check that every
    /// zone reached is one Z_max counts.
    #[test]
    fn noisy_moves_never_enter_walls_or_circles(
        spec in arb_room(),
        actions in random_actions(1..300),
        slide in any::<bool>(),
        seed in 0..1000u64,
    ) {
        let model = Model { lattice: 20.0, ..Model::default() };
        let Ok(room) = Room::with_model(spec.clone(), "random", model) else {
            return Ok(());
        };
        let contacts = if slide { Contacts::Slide } else { Contacts::Stop };
        let opts = RolloutOptions { contacts, fitness: FitnessRule::Footprint, ..noisy(0.3, seed, 0) };
        let poses = run(&room, &actions, None, opts).trace.poses;
        for w in poses.windows(2) {
            let (a, b) = ([w[0][0], w[0][1]], [w[1][0], w[1][1]]);
            prop_assert!((b[0] - a[0]).hypot(b[1] - a[1]) <= 55.0 * 1.3 + 1e-9);
            let near = too_close(&spec, b, R - CONTACT_TOLERANCE - 1e-9);
            prop_assert!(near.is_none(), "{}", near.unwrap_or_default());
        }
    }
}
