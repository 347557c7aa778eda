//! Sensor readings against hand-computed geometry (docs/domain.md §2), noise off.
#![allow(clippy::unwrap_used)]

use aem_core::{NoiseModel, Room, RoomSpec, sense};

/// r(d) = min(1, exp(-0.178 (d - 21.2))) within 50 mm, else 0.
fn r(d: f64) -> f64 {
    if d <= 50.0 {
        (-0.178 * (d - 21.2)).exp().min(1.0)
    } else {
        0.0
    }
}

fn q(v: f64) -> f64 {
    (v * 1023.0).round() / 1023.0
}

fn reading(left: f64, centre: f64, right: f64) -> f64 {
    q((r(left) + 2.0 * r(centre) + r(right)) / 4.0)
}

fn empty() -> Room {
    Room::new(RoomSpec::default(), "empty").expect("empty room")
}

#[test]
fn nothing_in_range_reads_zero() {
    let room = empty();
    for h in [0.0, 0.7, 2.0, -3.0] {
        assert_eq!(sense(&room, [1375.0, 1375.0, h], None).unwrap(), [0.0; 8]);
    }
}

#[test]
fn wall_straight_ahead_at_known_distances() {
    let room = empty();
    let deg = |a: f64| a.to_radians().cos();
    for gap in [5.0, 20.0, 30.0, 45.0] {
        // the body edge is `gap` mm from the right outer wall (x = 2750), facing it
        let x = 2750.0 - 27.5 - gap;
        let s = sense(&room, [x, 1375.0, 0.0], None).unwrap();
        // sensors 2 and 3 sit 24.5 mm ahead: rays at ±10° and ±10° ± 15°
        let d = 2750.0 - (x + 24.5);
        let front = reading(d / deg(25.0), d / deg(10.0), d / deg(5.0));
        assert!(
            (s[2] - front).abs() < 1e-12,
            "gap {gap}: {} vs {front}",
            s[2]
        );
        assert!((s[3] - front).abs() < 1e-12, "gap {gap}");
        // sensor 1 at (18, 17.5), 45°: rays at 60°, 45°, 30°
        let d1 = 2750.0 - (x + 18.0);
        let diag = reading(d1 / deg(60.0), d1 / deg(45.0), d1 / deg(30.0));
        assert!((s[1] - diag).abs() < 1e-12, "gap {gap}: {} vs {diag}", s[1]);
        assert!((s[4] - diag).abs() < 1e-12, "gap {gap}");
        // the side and back sensors see nothing
        assert_eq!([s[0], s[5], s[6], s[7]], [0.0; 4], "gap {gap}");
    }
}

#[test]
fn touching_wall_saturates_and_far_wall_reads_zero() {
    let room = empty();
    let s = sense(&room, [2750.0 - 27.5 - 1e-6, 1375.0, 0.0], None).unwrap();
    assert_eq!(s[2], 1.0);
    let s = sense(&room, [2750.0 - 27.5 - 60.0, 1375.0, 0.0], None).unwrap();
    assert_eq!(s, [0.0; 8]);
}

#[test]
fn circle_at_an_angle() {
    // sensor 1 of a robot at (1000, 1000) facing +x sits at (1018, 1017.5) looking at 45°;
    // a circle of radius 100 mm whose surface is 30 mm along that ray
    let (px, py) = (1018.0, 1017.5);
    let u = std::f64::consts::FRAC_1_SQRT_2;
    let (cx, cy, rad) = (px + 130.0 * u, py + 130.0 * u, 100.0);
    let spec = RoomSpec {
        obstacles: vec![[cx, cy, rad]],
        ..RoomSpec::default()
    };
    let room = Room::new(spec, "circle").unwrap();
    let hit = |a: f64| {
        let (dx, dy) = (a.to_radians().cos(), a.to_radians().sin());
        let (ox, oy) = (cx - px, cy - py);
        let b = dx * ox + dy * oy;
        let disc = b * b - (ox * ox + oy * oy - rad * rad);
        if disc < 0.0 {
            f64::INFINITY
        } else {
            b - disc.sqrt()
        }
    };
    assert!((hit(45.0) - 30.0).abs() < 1e-9);
    let s = sense(&room, [1000.0, 1000.0, 0.0], None).unwrap();
    let want = reading(hit(60.0), hit(45.0), hit(30.0));
    assert!((s[1] - want).abs() < 1e-12, "{} vs {want}", s[1]);
    assert_eq!([s[5], s[6], s[7]], [0.0; 3]);
}

#[test]
fn noise_is_multiplicative_bounded_and_keeps_zero() {
    let room = empty();
    let pose = [2750.0 - 27.5 - 25.0, 1375.0, 0.0];
    let clean = sense(&room, pose, None).unwrap();
    let mut differs = false;
    for seed in 0..200 {
        let s = sense(&room, pose, Some((seed, NoiseModel::Multiplicative))).unwrap();
        for k in 0..8 {
            if clean[k] == 0.0 {
                assert_eq!(s[k], 0.0);
            } else {
                // ±5 %, plus half a quantisation step either side
                assert!(
                    (s[k] - clean[k]).abs() <= 0.05 * clean[k] + 1.0 / 1023.0,
                    "{k}"
                );
                differs |= s[k] != clean[k];
            }
        }
    }
    assert!(differs);
}

#[test]
fn additive_noise_is_five_percent_of_full_scale_and_keeps_zero() {
    let room = empty();
    // far from the wall: small readings, where ±5 % of full scale dwarfs ±5 % of the value
    let pose = [2750.0 - 27.5 - 30.0, 1375.0, 0.0];
    let clean = sense(&room, pose, None).unwrap();
    assert!(clean.iter().any(|&v| v > 0.0 && v < 0.5), "{clean:?}");
    let mut beyond_multiplicative = false;
    for seed in 0..200 {
        let s = sense(&room, pose, Some((seed, NoiseModel::Additive))).unwrap();
        for k in 0..8 {
            if clean[k] == 0.0 {
                assert_eq!(s[k], 0.0, "nothing seen reads 0");
            } else {
                let d = (s[k] - clean[k]).abs();
                assert!(d <= 0.05 + 1.0 / 1023.0, "{k}: {d}");
                beyond_multiplicative |= d > 0.05 * clean[k] + 1.0 / 1023.0;
            }
        }
    }
    assert!(
        beyond_multiplicative,
        "additive noise must exceed ±5 % of small readings"
    );
}

#[test]
fn additive_all_noise_reaches_zero_readings_within_five_percent() {
    let room = empty();
    // in the open: nothing in range, so every clean reading is 0
    let pose = [1375.0, 1375.0, 0.3];
    assert_eq!(sense(&room, pose, None).unwrap(), [0.0; 8]);
    let (mut nonzero, mut top) = (0, 0.0f64);
    for seed in 0..400 {
        let s = sense(&room, pose, Some((seed, NoiseModel::AdditiveAll))).unwrap();
        for v in s {
            // v = q(clip(0 + u, 0, 1)) with u in [-0.05, 0.05): 0 <= v <= q(0.05)
            assert!((0.0..=q(0.05)).contains(&v), "{v}");
            // a quantised level: 1023 v is a whole number
            assert_eq!((v * 1023.0).round(), v * 1023.0);
            nonzero += usize::from(v > 0.0);
            top = top.max(v);
        }
        // the same seed gives the same readings
        assert_eq!(
            s,
            sense(&room, pose, Some((seed, NoiseModel::AdditiveAll))).unwrap()
        );
    }
    // about half the draws are positive (u >= 0.5 / 1023 quantises above zero)
    assert!((1300..1900).contains(&nonzero), "{nonzero} of 3200");
    assert!(top > 0.045, "the largest draw reads near 0.05, got {top}");
}

#[test]
fn additive_all_noise_equals_additive_on_nonzero_readings_bounded_by_full_scale() {
    let room = empty();
    let pose = [2750.0 - 27.5 - 30.0, 1375.0, 0.0];
    let clean = sense(&room, pose, None).unwrap();
    assert!(clean.iter().any(|&v| v > 0.0) && clean.contains(&0.0));
    for seed in 0..200 {
        let s = sense(&room, pose, Some((seed, NoiseModel::AdditiveAll))).unwrap();
        for k in 0..8 {
            let d = (s[k] - clean[k]).abs();
            assert!(d <= 0.05 + 1.0 / 1023.0, "{k}: {d}");
        }
    }
}
