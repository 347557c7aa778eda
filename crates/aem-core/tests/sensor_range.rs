//! Longer sensor rays (`RolloutOptions::sensor_range`): the same response curve, seen further.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{
    ActionList, Error, GENOME_SIZE, Model, Network, RolloutOptions, Room, RoomSpec, SensorModel,
    rollout,
};
use nalgebra::{Isometry2, Vector2};
use std::f64::consts::PI;

/// The clean reading of sensor 0 (left, 90°, at (9.5, 23) on the robot) when its three rays
/// (90° and ±15°) meet a wall `d` mm straight out and each is `range` mm long: the centre
/// ray hits at `d`, the side rays at `d / cos 15°`.
fn by_hand(d: f64, range: f64) -> f64 {
    let r = |x: f64| {
        if x <= range {
            (-0.178 * (x - 21.2)).exp().min(1.0)
        } else {
            0.0
        }
    };
    let side = r(d / 15f64.to_radians().cos());
    (side + 2.0 * r(d) + side) / 4.0
}

/// The empty room's robot facing west at `x = 1375`, its left sensor `d` mm above the floor.
fn facing_the_floor(d: f64) -> [f64; 3] {
    [1375.0, d + 23.0, PI]
}

fn first_readings(room: &Room, start: [f64; 3], sensor_range: Option<f64>) -> [f64; 8] {
    let opts = RolloutOptions {
        steps: 1,
        noise: false,
        sensor_range,
        ..RolloutOptions::default()
    };
    let ep = rollout(
        room,
        &mut ActionList::new(&[1]).unwrap(),
        &opts,
        Some(start),
    )
    .unwrap();
    ep.trace.sensors[0]
}

#[test]
fn a_wall_55_mm_away_is_seen_with_100_mm_rays_and_not_with_50() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let start = facing_the_floor(55.0);
    let want = by_hand(55.0, 100.0);
    assert!((want * 1023.0 - 2.13).abs() < 0.01, "{}", want * 1023.0); // level 2
    let long = first_readings(&room, start, Some(100.0))[0];
    assert_eq!(long, 2.0 / 1023.0, "the quantised reading of {want}");
    assert_eq!(first_readings(&room, start, Some(50.0))[0], 0.0);
    assert_eq!(
        first_readings(&room, start, None)[0],
        0.0,
        "the default is 50 mm"
    );
    // a wall at 30 mm reads the same with either range
    let near = facing_the_floor(30.0);
    let both = [Some(50.0), Some(100.0), None].map(|r| first_readings(&room, near, r)[0]);
    assert!(
        both[0] > 0.0 && both.iter().all(|&v| v == both[0]),
        "{both:?}"
    );
}

#[test]
fn a_wall_70_mm_away_responds_with_100_mm_rays_and_quantises_to_zero() {
    // r(70) = exp(−0.178 · 48.8) ≈ 1.7e-4: seen, but below half a level of 1/1023
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let [x, y, h] = facing_the_floor(70.0);
    let pose = Isometry2::new(Vector2::new(x, y), h);
    let mut raw = [0.0; 8];
    for (range, want) in [(100.0, by_hand(70.0, 100.0)), (50.0, 0.0)] {
        let model = SensorModel {
            range,
            ..SensorModel::default()
        };
        model.prepare().raw(room.geometry(), &pose, &mut raw);
        assert!(
            (raw[0] - want).abs() < 1e-15,
            "{range}: {} vs {want}",
            raw[0]
        );
    }
    assert!(by_hand(70.0, 100.0) > 1e-4 && by_hand(70.0, 100.0) * 1023.0 < 0.5);
}

#[test]
fn longer_rays_equal_a_room_prepared_for_them_bit_for_bit() {
    // the room's culling grid lists the shapes within the default rays' reach; longer rays
    // look at every shape, and must read what a room built for them reads
    let g = populations::random(6, 9);
    for n in [1, 4, 6] {
        let spec = Room::bundled(n).unwrap().spec().clone();
        let room = Room::new(spec.clone(), "room").unwrap();
        let model = Model {
            sensors: SensorModel {
                range: 100.0,
                ..SensorModel::default()
            },
            ..Model::default()
        };
        let built = Room::with_model(spec, "room", model).unwrap();
        for (i, genome) in g.chunks(GENOME_SIZE).enumerate() {
            let opts = RolloutOptions {
                steps: 300,
                seed: 2,
                index: i as u64,
                ..RolloutOptions::default()
            };
            let longer = RolloutOptions {
                sensor_range: Some(100.0),
                ..opts
            };
            let a = rollout(&room, &mut Network::new(genome).unwrap(), &longer, None).unwrap();
            let b = rollout(&built, &mut Network::new(genome).unwrap(), &opts, None).unwrap();
            assert_eq!(a.trace.sensors, b.trace.sensors, "room {n}, individual {i}");
            assert_eq!(a.trace.poses, b.trace.poses, "room {n}, individual {i}");
        }
    }
}

#[test]
fn a_range_outside_0_to_1000_mm_is_an_argument_error() {
    let room = Room::bundled(1).unwrap();
    for bad in [0.0, -1.0, 1000.5, f64::NAN, f64::INFINITY] {
        let opts = RolloutOptions {
            steps: 5,
            sensor_range: Some(bad),
            ..RolloutOptions::default()
        };
        let err = rollout(&room, &mut ActionList::new(&[0]).unwrap(), &opts, None).unwrap_err();
        assert!(matches!(err, Error::Argument(_)), "{bad}: {err:?}");
        assert!(err.to_string().contains("sensor_range"), "{err}");
    }
    let ok = RolloutOptions {
        steps: 5,
        sensor_range: Some(1000.0),
        ..RolloutOptions::default()
    };
    assert!(rollout(&room, &mut ActionList::new(&[0]).unwrap(), &ok, None).is_ok());
}
