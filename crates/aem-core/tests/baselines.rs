//! The scripted baselines decision by decision, on hand-made readings: each branch and
//! each threshold of `baseline.rs` at and beside its edge.
#![allow(clippy::unwrap_used)]

use aem_core::baseline::SEES;
use aem_core::rng::{Stream, StreamRng};
use aem_core::{
    Action, Baseline, Controller, DEFAULT_NOISE_MODEL, Error, NoiseModel, RolloutOptions, Room,
    RoomSpec, SensorModel, rollout,
};

const F: Action = Action::Forward;
const L: Action = Action::Left;
const R: Action = Action::Right;

fn zeros() -> [f64; 8] {
    [0.0; 8]
}

/// Readings with `(sensor, value)` set, the others 0.
fn seeing(set: &[(usize, f64)]) -> [f64; 8] {
    let mut s = zeros();
    for &(i, v) in set {
        s[i] = v;
    }
    s
}

/// Readings with the front sensors (1-4) at `v`, the others 0.
fn front(v: f64) -> [f64; 8] {
    seeing(&[(1, v), (2, v), (3, v), (4, v)])
}

fn rng() -> StreamRng {
    StreamRng::new(3, 0, Stream::Controller)
}

#[test]
fn names_select_the_baselines() {
    assert!(matches!(Baseline::by_name("random"), Ok(Baseline::Random)));
    assert!(matches!(
        Baseline::by_name("bouncer"),
        Ok(Baseline::Bouncer { pending: 0, .. })
    ));
    assert!(matches!(
        Baseline::by_name("wall-follower"),
        Ok(Baseline::WallFollower {
            lost: None,
            turned: false
        })
    ));
    assert_eq!(
        Baseline::by_name("roomba").unwrap_err(),
        Error::Argument(
            "unknown baseline \"roomba\"; expected one of random, bouncer, wall-follower".into()
        )
    );
}

#[test]
fn random_draws_each_action_from_its_stream() {
    let (mut b, mut r, mut copy) = (Baseline::by_name("random").unwrap(), rng(), rng());
    for _ in 0..50 {
        let want = Action::ALL[copy.below(4) as usize];
        assert_eq!(b.act(&zeros(), &mut r), want);
    }
}

#[test]
fn the_bouncer_goes_straight_until_a_front_sensor_sees_then_turns_a_drawn_number_of_times() {
    let mut b = Baseline::by_name("bouncer").unwrap();
    let mut r = rng();
    // nothing seen, or seen by the side and back sensors only (0, 5, 6, 7), or the front
    // sensors at most `SEES` (the highest a clean zero reads with noise, 51/1023,
    // and the threshold itself): straight on, and no draws are made
    let noise_top = 51.0 / 1023.0;
    for s in [
        zeros(),
        seeing(&[(0, 1.0), (5, 1.0), (6, 1.0), (7, 1.0)]),
        front(noise_top),
        front(SEES),
    ] {
        assert_eq!(b.act(&s, &mut r), F);
    }
    let mut copy = r.clone();
    let turns = 1 + copy.below(6);
    let turn = if copy.below(2) == 0 { L } else { R };
    // sensor 3 reads the next level above the threshold (0.1 = 102.3/1023): `turns` turns
    // in the drawn direction, whatever is seen meanwhile, then straight on
    let mut got = vec![b.act(&seeing(&[(3, 103.0 / 1023.0)]), &mut r)];
    for _ in 1..turns {
        got.push(b.act(&seeing(&[(1, 1.0)]), &mut r));
    }
    got.push(b.act(&zeros(), &mut r));
    let mut want = vec![turn; turns as usize];
    want.push(F);
    assert_eq!(got, want);
    // the draws were exactly those two
    assert_eq!(r.below(1000), copy.below(1000));
}

#[test]
fn the_bouncers_turns_and_directions_follow_the_stream() {
    // over many encounters every count 1..=6 and both directions occur, as drawn
    let mut b = Baseline::by_name("bouncer").unwrap();
    let (mut r, mut copy) = (rng(), rng());
    let mut counts = [0; 7];
    for _ in 0..200 {
        let turns = 1 + copy.below(6);
        let turn = if copy.below(2) == 0 { L } else { R };
        for _ in 0..turns {
            assert_eq!(b.act(&seeing(&[(2, 0.5)]), &mut r), turn);
        }
        assert_eq!(b.act(&zeros(), &mut r), F);
        counts[turns as usize] += 1;
    }
    assert_eq!(counts[0], 0);
    assert!(counts[1..].iter().all(|&c| c > 0), "{counts:?}");
}

fn follower() -> Baseline {
    Baseline::by_name("wall-follower").unwrap()
}

fn acts(b: &mut Baseline, readings: &[[f64; 8]]) -> Vec<Action> {
    let mut r = rng();
    readings.iter().map(|s| b.act(s, &mut r)).collect()
}

#[test]
fn the_wall_follower_turns_left_when_the_front_is_blocked() {
    for front in 1..=3 {
        // the threshold 0.2 itself does not block (and the right side sees nothing)
        assert_eq!(acts(&mut follower(), &[seeing(&[(front, 0.2)])]), [F]);
        assert_eq!(acts(&mut follower(), &[seeing(&[(front, 0.21)])]), [L]);
    }
    // sensors 0 and 6, 7 are not the front
    let mut b = follower();
    assert_eq!(
        acts(&mut b, &[seeing(&[(0, 1.0), (6, 1.0), (7, 1.0)])]),
        [F]
    );
    assert!(matches!(b, Baseline::WallFollower { lost: None, .. }));
}

#[test]
fn the_wall_follower_turns_left_when_the_right_wall_converges() {
    // sensor 4 above 0.5 and at least sensor 5: converging
    for (s4, s5, want) in [
        (0.6, 0.6, L),
        (0.6, 0.59, L),
        (0.6, 0.61, F),
        (0.5, 0.0, F),
        (0.51, 0.0, L),
        (0.3, 0.1, F),
    ] {
        let mut b = follower();
        assert_eq!(
            acts(&mut b, &[seeing(&[(4, s4), (5, s5)])]),
            [want],
            "{s4}, {s5}"
        );
        assert!(matches!(b, Baseline::WallFollower { lost: Some(0), .. }));
    }
}

#[test]
fn the_wall_follower_goes_on_along_a_wall_and_searches_for_it_when_lost() {
    // the right side (4 or 5) sees the wall: forward; then it is lost: right, forward,
    // right, ... 12 times, then straight on for good
    for side in [4, 5] {
        let mut b = follower();
        let mut readings = vec![seeing(&[(side, 0.11)])];
        readings.extend(vec![zeros(); 30]);
        let got = acts(&mut b, &readings);
        let mut want = vec![F];
        for _ in 0..12 {
            want.extend([R, F]);
        }
        want.extend(vec![F; 30 - 24]);
        assert_eq!(got, want, "side {side}");
        assert!(matches!(
            b,
            Baseline::WallFollower {
                lost: None,
                turned: false
            }
        ));
    }
}

#[test]
fn the_wall_follower_counts_its_search_turns_and_starts_again_when_the_wall_returns() {
    let mut b = follower();
    let wall = seeing(&[(5, 0.3)]);
    let got = acts(&mut b, &[wall, zeros(), zeros(), zeros(), zeros(), zeros()]);
    assert_eq!(got, [F, R, F, R, F, R]);
    assert!(matches!(
        b,
        Baseline::WallFollower {
            lost: Some(3),
            turned: true
        }
    ));
    // the wall is back: the count starts from 0 again
    let got = acts(&mut b, &[wall, zeros(), zeros()]);
    assert_eq!(got, [F, R, F]);
    assert!(matches!(
        b,
        Baseline::WallFollower {
            lost: Some(1),
            turned: false
        }
    ));
    // nothing seen from the start: straight on, no search
    let mut fresh = follower();
    assert_eq!(acts(&mut fresh, &vec![zeros(); 5]), [F; 5]);
}

#[test]
fn the_wall_follower_does_not_take_the_noise_of_the_open_for_a_wall() {
    // Regression: the right side counted as seeing a wall at any reading above 0, so under
    // `additive-all` (a clean zero reads up to 51/1023) the follower never searched for a
    // lost wall. Readings at the threshold are noise: it searches (right, forward, ...);
    // just above it, the wall is there: forward.
    for side in [4, 5] {
        let noise = seeing(&[(side, SEES)]);
        let mut b = follower();
        let got = acts(&mut b, &[seeing(&[(side, 0.11)]), noise, noise, noise]);
        assert_eq!(got, [F, R, F, R], "side {side}");
        let mut b = follower();
        let got = acts(&mut b, &[seeing(&[(side, 0.11)]), seeing(&[(side, 0.101)])]);
        assert_eq!(got, [F, F], "side {side}");
    }
    // (that the highest a clean zero reads under additive-all, 51/1023, is below the
    // threshold is the bouncer's threshold test below)
}

#[test]
fn the_bouncers_threshold_is_above_all_that_noise_makes_of_a_faint_signal() {
    // clean readings up to 0.05 (nothing, or a wall 37 mm or farther) at the extreme draws of
    // each noise model: never above the threshold; a clean 0.16: above, whatever the draw
    let sensors = SensorModel::default().prepare();
    for model in NoiseModel::ALL {
        for clean in [0.0, 0.005, 0.02, 0.05] {
            let (_, hi, _) = sensors.bounds(&[clean; 8], Some(model));
            assert!(hi.iter().all(|&v| v <= SEES), "{model:?} {clean}: {hi:?}");
        }
        let (lo, _, _) = sensors.bounds(&[0.16; 8], Some(model));
        assert!(lo.iter().all(|&v| v > SEES), "{model:?}: {lo:?}");
    }
    assert_eq!(2.0 * SensorModel::default().noise, SEES);
}

#[test]
fn the_bouncer_crosses_an_empty_room_before_it_turns_under_every_noise_model() {
    // from (55, 55) heading along the bottom wall of an empty 2750 mm room: 48 steps forward,
    // to x = 2695, where the front sensors are 30.5 mm from the right wall, then a turn; the
    // same with noise off and under each noise model, for several seeds (the old rule, "any
    // reading above zero", turned at once: a side ray of sensor 4 sees the bottom wall
    // faintly, about 0.005; a threshold of the noise's half-width turned at that glimpse
    // whenever an `additive` draw lifted it above 0.05)
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let mut runs = vec![(false, DEFAULT_NOISE_MODEL)];
    runs.extend(NoiseModel::ALL.map(|m| (true, m)));
    for (noise, noise_model) in runs {
        for seed in 0..4 {
            let opts = RolloutOptions {
                steps: 60,
                seed,
                noise,
                noise_model,
                ..RolloutOptions::default()
            };
            let mut b = Baseline::by_name("bouncer").unwrap();
            let actions = rollout(&room, &mut b, &opts, None).unwrap().trace.actions;
            let first_turn = actions.iter().position(|&a| a != F as u8);
            assert_eq!(
                first_turn,
                Some(48),
                "{noise} {noise_model:?} {seed}: {actions:?}"
            );
        }
    }
}
