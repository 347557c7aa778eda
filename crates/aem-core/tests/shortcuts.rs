//! The rollout's shortcuts for a robot that stands still are exact: the action proven for a
//! whole noise box is the one every draw gives (and the actions a box allows hold every
//! draw's), the box holds every noisy reading, and an
//! episode that takes the shortcuts (`evaluate`, nothing recorded) equals the recorded one
//! (which computes every reading) bit for bit, for evolved and random populations.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::rng::{Stream, StreamRng};
use aem_core::{
    Controller, FitnessRule, GENOME_SIZE, Network, NoiseModel, RolloutOptions, Room, SensorModel,
    evaluate, rollout,
};
use populations::{evolved, random, thin};

const LEVELS: f64 = 1023.0;

/// A random box of readings: some inputs 0, some a single level, others a range.
fn random_box(rng: &mut StreamRng) -> ([f64; 8], [f64; 8]) {
    let (mut lo, mut hi) = ([0.0; 8], [0.0; 8]);
    for i in 0..8 {
        match rng.below(4) {
            0 => {}
            1 => {
                lo[i] = f64::from(rng.below(1024)) / LEVELS;
                hi[i] = lo[i];
            }
            _ => {
                let a = f64::from(rng.below(1024));
                let w = f64::from(rng.below(120));
                lo[i] = a / LEVELS;
                hi[i] = (a + w).min(LEVELS) / LEVELS;
            }
        }
    }
    (lo, hi)
}

#[test]
fn an_action_proven_for_a_box_is_the_action_at_every_point_of_it() {
    let mut rng = StreamRng::new(17, 0, Stream::Controller);
    let dummy = &mut StreamRng::new(0, 0, Stream::Controller);
    let pops = [random(300, 3), evolved(1), evolved(2)];
    let (mut proven, mut boxes, mut allowed) = (0, 0, 0);
    for pop in &pops {
        for g in pop.chunks(GENOME_SIZE) {
            // weights as evolved, and scaled up so that knife edges are common
            let scale = [1.0, 8.0][rng.below(2) as usize];
            let genome: Vec<f64> = g.iter().map(|w| w * scale).collect();
            let mut net = Network::new(&genome).unwrap();
            for _ in 0..4 {
                let (lo, hi) = random_box(&mut rng);
                boxes += 1;
                // every action at a point of the box is one `may_act` allows
                let may = net.may_act(&lo, &hi);
                for _ in 0..16 {
                    let x: [f64; 8] = std::array::from_fn(|i| {
                        let (l, h) = ((lo[i] * LEVELS) as u32, (hi[i] * LEVELS) as u32);
                        f64::from(l + rng.below(h - l + 1)) / LEVELS
                    });
                    let a = net.act(&x, dummy);
                    assert!(may & (1 << a as u8) != 0, "{a:?} not in {may:#06b}: {x:?}");
                    allowed += u32::from(may.count_ones() > 1);
                }
                let Some(action) = net.act_in_box(&lo, &hi) else {
                    continue;
                };
                assert_eq!(
                    may,
                    1 << action as u8,
                    "a proven box allows its action only"
                );
                proven += 1;
                for corner in 0..64u32 {
                    // corners first, then random levels inside
                    let mut x = [0.0; 8];
                    for i in 0..8 {
                        let (l, h) = ((lo[i] * LEVELS) as u32, (hi[i] * LEVELS) as u32);
                        let q = if corner < 2 {
                            [l, h][corner as usize]
                        } else {
                            l + rng.below(h - l + 1)
                        };
                        x[i] = f64::from(q) / LEVELS;
                    }
                    assert_eq!(net.act(&x, dummy), action, "genome {genome:?}, x {x:?}");
                }
            }
        }
    }
    // the test is not vacuous: most boxes are proven, not all
    assert!(proven > boxes / 3 && proven < boxes, "{proven} of {boxes}");
    assert!(
        allowed > 100,
        "open boxes allowing several actions: {allowed} points"
    );
}

#[test]
fn the_noise_box_holds_every_noisy_reading_and_counts_the_draws() {
    let sensors = SensorModel::default().prepare();
    let mut values = StreamRng::new(5, 0, Stream::Controller);
    for model in NoiseModel::ALL {
        for trial in 0..500 {
            let mut raw = [0.0; 8];
            for v in &mut raw {
                *v = match values.below(5) {
                    0 => 0.0,
                    1 => 1.0,
                    2 => values.next_f64() * 1e-3, // rounds to level 0 or 1
                    _ => values.next_f64(),
                };
            }
            let (lo, hi, draws) = sensors.bounds(&raw, Some(model));
            let drawn = match model {
                NoiseModel::AdditiveAll => 8,
                _ => raw.iter().filter(|&&v| v > 0.0).count() as u64,
            };
            assert_eq!(draws, drawn, "{model:?}");
            let mut rng = StreamRng::new(trial, 1, Stream::SensorNoise);
            for _ in 0..200 {
                let mut skipped = rng.clone();
                let mut out = [0.0; 8];
                sensors.finish(&raw, Some((&mut rng, model)), &mut out);
                for i in 0..8 {
                    assert!(lo[i] <= out[i] && out[i] <= hi[i], "{model:?} {raw:?} {i}");
                }
                skipped.skip(draws);
                assert_eq!(skipped.next_u64(), rng.clone().next_u64());
            }
            let (lo, hi, draws) = sensors.bounds(&raw, None);
            let mut out = [0.0; 8];
            sensors.finish(&raw, None, &mut out);
            assert_eq!((lo, hi, draws), (out, out, 0));
        }
    }
}

#[test]
fn episodes_that_skip_readings_equal_recorded_episodes() {
    let rooms: Vec<Room> = (1..=6)
        .map(|r| Room::bundled_in("structured", r).unwrap())
        .collect();
    let pops = [
        thin(&random(200, 8), 10),
        thin(&evolved(1), 10),
        thin(&evolved(2), 10),
    ];
    for (room, pop) in rooms.iter().zip(pops.iter().cycle()) {
        for (rule, noise, model) in [
            (FitnessRule::Footprint, true, NoiseModel::Multiplicative),
            (FitnessRule::Centre, true, NoiseModel::Additive),
            (FitnessRule::Centre, true, NoiseModel::AdditiveAll),
            (FitnessRule::Footprint, false, NoiseModel::Multiplicative),
        ] {
            let opts = RolloutOptions {
                seed: 23,
                noise,
                noise_model: model,
                fitness: rule,
                ..RolloutOptions::default()
            };
            let fast = evaluate(room, pop, &opts, Some(1)).unwrap();
            for (i, g) in pop.chunks(GENOME_SIZE).enumerate() {
                let o = RolloutOptions {
                    index: i as u64,
                    ..opts
                };
                let ep = rollout(room, &mut Network::new(g).unwrap(), &o, None).unwrap();
                assert_eq!(
                    ep.outcome.fitness.to_bits(),
                    fast[i].to_bits(),
                    "{} individual {i} {rule} noise={noise} {model:?}",
                    room.source()
                );
            }
        }
    }
}
