//! Golden results under the run defaults (the `centre` reading, `additive-all` noise, given
//! explicitly): the fitness of the populations evolved under them (`bench/data/
//! centre-additive-all/`, every fifth individual) in rooms 1, 4 and 6 of both bundled sets,
//! from `evaluate` (which takes the pose cache's shortcuts) and from recorded rollouts
//! (which take none), and the traces of three individuals, pinned bit for bit. Pinned
//! before the speed work of issue 25, so that it may not move them; regenerate with
//! `AEM_GOLDEN_PRINT=1 cargo test --release --test golden_defaults -- --nocapture` only
//! with a new model version.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{
    FitnessRule, GENOME_SIZE, Network, NoiseModel, RolloutOptions, Room, evaluate, rollout,
};
use populations::{defaults, thin};

/// FNV-1a over the bits of `values`.
fn digest(values: impl IntoIterator<Item = f64>) -> u64 {
    values.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

const POPULATIONS: [(u8, u8); 4] = [(1, 0), (1, 1), (2, 0), (2, 1)];
const ROOMS: [(&str, i64); 6] = [
    ("structured", 1),
    ("structured", 4),
    ("structured", 6),
    ("paper", 1),
    ("paper", 4),
    ("paper", 6),
];

fn options(seed: u64) -> RolloutOptions {
    RolloutOptions {
        steps: 1000,
        seed,
        noise: true,
        noise_model: NoiseModel::AdditiveAll,
        fitness: FitnessRule::Centre,
        ..RolloutOptions::default()
    }
}

fn printing() -> bool {
    std::env::var_os("AEM_GOLDEN_PRINT").is_some()
}

/// (case, seed, set, room) → digest of the fitness values, evaluation seed 11.
const FITNESS: &[(u8, u8, &str, i64, u64)] = &[
    (1, 0, "structured", 1, 0x18e57563c6dbbeec),
    (1, 0, "structured", 4, 0xac76675856d6fef4),
    (1, 0, "structured", 6, 0x628a42f856a5cd3e),
    (1, 0, "paper", 1, 0x5d36f9505ddeb2e4),
    (1, 0, "paper", 4, 0x86e9f5126f5acb33),
    (1, 0, "paper", 6, 0x56555a46eadb7dd8),
    (1, 1, "structured", 1, 0xed4b063911ef12a6),
    (1, 1, "structured", 4, 0xaae3713d923e66e5),
    (1, 1, "structured", 6, 0x4bba90612258059d),
    (1, 1, "paper", 1, 0x0dbaa9b51941aa35),
    (1, 1, "paper", 4, 0x3078674e1b9c02c3),
    (1, 1, "paper", 6, 0x79d23734dccbb811),
    (2, 0, "structured", 1, 0xef305f35b2df41ba),
    (2, 0, "structured", 4, 0x00bc21ecaddb8139),
    (2, 0, "structured", 6, 0x414c5d7c5fbce528),
    (2, 0, "paper", 1, 0x6d666b6012201308),
    (2, 0, "paper", 4, 0x17175c765c63d62d),
    (2, 0, "paper", 6, 0xd7206103b337a824),
    (2, 1, "structured", 1, 0x727d2ac58572a8e7),
    (2, 1, "structured", 4, 0xe31181d38ac16a6d),
    (2, 1, "structured", 6, 0xd5d77e1cd22cd174),
    (2, 1, "paper", 1, 0xb885b7bd0281013a),
    (2, 1, "paper", 4, 0x7f195ed3e72b9628),
    (2, 1, "paper", 6, 0xd13b02001e76bf14),
];

/// (case, seed, individual, set, room) → digest of the poses, readings and actions.
const TRACES: &[(u8, u8, usize, &str, i64, u64)] = &[
    (1, 0, 0, "structured", 1, 0xbf005a65ce363313),
    (1, 0, 37, "structured", 1, 0x18ab7e40a011b19a),
    (1, 0, 151, "structured", 1, 0x339d66a8412cc04d),
    (1, 0, 0, "structured", 4, 0x70aea7eaf92c97e2),
    (1, 0, 37, "structured", 4, 0x3993e31ce29e04e0),
    (1, 0, 151, "structured", 4, 0x339d66a8412cc04d),
    (1, 0, 0, "structured", 6, 0xab0940ce161608c1),
    (1, 0, 37, "structured", 6, 0x890b1dbbbdcb63b2),
    (1, 0, 151, "structured", 6, 0x339d66a8412cc04d),
    (1, 0, 0, "paper", 1, 0xa013f40c3b9d524e),
    (1, 0, 37, "paper", 1, 0xf096b8c07f761d6d),
    (1, 0, 151, "paper", 1, 0x339d66a8412cc04d),
    (1, 0, 0, "paper", 4, 0xcba8486ce602e9ad),
    (1, 0, 37, "paper", 4, 0x7e9ae70a28f1f133),
    (1, 0, 151, "paper", 4, 0x339d66a8412cc04d),
    (1, 0, 0, "paper", 6, 0x28f5e940a01df6c7),
    (1, 0, 37, "paper", 6, 0x754b108930a868fd),
    (1, 0, 151, "paper", 6, 0x339d66a8412cc04d),
    (1, 1, 0, "structured", 1, 0x309375903bdf8000),
    (1, 1, 37, "structured", 1, 0x6e5fff41d514a123),
    (1, 1, 151, "structured", 1, 0xa01d77d3e3ac7065),
    (1, 1, 0, "structured", 4, 0x6afc51c2e1b528c6),
    (1, 1, 37, "structured", 4, 0x6e5fff41d514a123),
    (1, 1, 151, "structured", 4, 0xa01d77d3e3ac7065),
    (1, 1, 0, "structured", 6, 0x67d4cebdbb69ca29),
    (1, 1, 37, "structured", 6, 0x6e5fff41d514a123),
    (1, 1, 151, "structured", 6, 0xa01d77d3e3ac7065),
    (1, 1, 0, "paper", 1, 0x5bab6676e09c0d26),
    (1, 1, 37, "paper", 1, 0x6e5fff41d514a123),
    (1, 1, 151, "paper", 1, 0xa01d77d3e3ac7065),
    (1, 1, 0, "paper", 4, 0x07323133af4b0c51),
    (1, 1, 37, "paper", 4, 0x6e5fff41d514a123),
    (1, 1, 151, "paper", 4, 0xa01d77d3e3ac7065),
    (1, 1, 0, "paper", 6, 0x296563491bd8cca4),
    (1, 1, 37, "paper", 6, 0x6e5fff41d514a123),
    (1, 1, 151, "paper", 6, 0xa01d77d3e3ac7065),
    (2, 0, 0, "structured", 1, 0x5049cb5345e84a83),
    (2, 0, 37, "structured", 1, 0xd5d3d78b595be861),
    (2, 0, 151, "structured", 1, 0x339d66a8412cc04d),
    (2, 0, 0, "structured", 4, 0xc967a63911104420),
    (2, 0, 37, "structured", 4, 0xd5d3d78b595be861),
    (2, 0, 151, "structured", 4, 0x339d66a8412cc04d),
    (2, 0, 0, "structured", 6, 0x83062e810fed8e1d),
    (2, 0, 37, "structured", 6, 0xd5d3d78b595be861),
    (2, 0, 151, "structured", 6, 0x339d66a8412cc04d),
    (2, 0, 0, "paper", 1, 0x705c0a14d83a134d),
    (2, 0, 37, "paper", 1, 0xd5d3d78b595be861),
    (2, 0, 151, "paper", 1, 0x339d66a8412cc04d),
    (2, 0, 0, "paper", 4, 0xc34841b08e88a794),
    (2, 0, 37, "paper", 4, 0xd5d3d78b595be861),
    (2, 0, 151, "paper", 4, 0x339d66a8412cc04d),
    (2, 0, 0, "paper", 6, 0x570b695fb80474d8),
    (2, 0, 37, "paper", 6, 0xd5d3d78b595be861),
    (2, 0, 151, "paper", 6, 0x339d66a8412cc04d),
    (2, 1, 0, "structured", 1, 0xb5836000c92fe631),
    (2, 1, 37, "structured", 1, 0x1bf4a43cb8f14e65),
    (2, 1, 151, "structured", 1, 0xa01d77d3e3ac7065),
    (2, 1, 0, "structured", 4, 0x3f0e7f47b18c17f5),
    (2, 1, 37, "structured", 4, 0x1bf4a43cb8f14e65),
    (2, 1, 151, "structured", 4, 0xa01d77d3e3ac7065),
    (2, 1, 0, "structured", 6, 0x017a36a5915ca6a0),
    (2, 1, 37, "structured", 6, 0x1bf4a43cb8f14e65),
    (2, 1, 151, "structured", 6, 0xa01d77d3e3ac7065),
    (2, 1, 0, "paper", 1, 0x51d5b2f1d3ec73da),
    (2, 1, 37, "paper", 1, 0x1bf4a43cb8f14e65),
    (2, 1, 151, "paper", 1, 0xa01d77d3e3ac7065),
    (2, 1, 0, "paper", 4, 0xf11b9716786d1f7b),
    (2, 1, 37, "paper", 4, 0x1bf4a43cb8f14e65),
    (2, 1, 151, "paper", 4, 0xa01d77d3e3ac7065),
    (2, 1, 0, "paper", 6, 0xebcf9920b81a3a77),
    (2, 1, 37, "paper", 6, 0x1bf4a43cb8f14e65),
    (2, 1, 151, "paper", 6, 0xa01d77d3e3ac7065),
];

#[test]
fn fitness_under_the_run_defaults_is_pinned_and_rollouts_agree() {
    let rooms: Vec<Room> = ROOMS
        .iter()
        .map(|&(s, n)| Room::bundled_in(s, n).unwrap())
        .collect();
    let (mut k, mut changed) = (0, Vec::new());
    for (case, seed) in POPULATIONS {
        let pop = thin(&defaults(case, seed), 5);
        for (room, &(set, n)) in rooms.iter().zip(&ROOMS) {
            let fit = evaluate(room, &pop, &options(11), None).unwrap();
            for (i, g) in pop.chunks(GENOME_SIZE).enumerate() {
                let o = RolloutOptions {
                    index: i as u64,
                    ..options(11)
                };
                let ep = rollout(room, &mut Network::new(g).unwrap(), &o, None).unwrap();
                assert_eq!(
                    ep.outcome.fitness.to_bits(),
                    fit[i].to_bits(),
                    "case {case} seed {seed} {set}:{n} individual {i}"
                );
            }
            let d = digest(fit.iter().copied());
            if printing() {
                println!("    ({case}, {seed}, \"{set}\", {n}, {d:#018x}),");
            } else if FITNESS.get(k) != Some(&(case, seed, set, n, d)) {
                changed.push(format!("case {case} seed {seed} {set}:{n}"));
            }
            k += 1;
        }
    }
    assert!(printing() || FITNESS.len() == k, "regenerate the table");
    assert!(changed.is_empty(), "fitness changed: {changed:#?}");
}

#[test]
fn traces_under_the_run_defaults_are_pinned() {
    let (mut k, mut changed) = (0, Vec::new());
    for (case, seed) in POPULATIONS {
        let pop = defaults(case, seed);
        for &(set, n) in &ROOMS {
            let room = Room::bundled_in(set, n).unwrap();
            for i in [0, 37, 151] {
                let g = &pop[i * GENOME_SIZE..(i + 1) * GENOME_SIZE];
                let opts = RolloutOptions {
                    index: i as u64,
                    ..options(5)
                };
                let t = rollout(&room, &mut Network::new(g).unwrap(), &opts, None)
                    .unwrap()
                    .trace;
                let d = digest(
                    t.poses
                        .iter()
                        .flatten()
                        .chain(t.sensors.iter().flatten())
                        .copied()
                        .chain(t.actions.iter().map(|&a| f64::from(a))),
                );
                if printing() {
                    println!("    ({case}, {seed}, {i}, \"{set}\", {n}, {d:#018x}),");
                } else if TRACES.get(k) != Some(&(case, seed, i, set, n, d)) {
                    changed.push(format!("case {case} seed {seed} individual {i} {set}:{n}"));
                }
                k += 1;
            }
        }
    }
    assert!(printing() || TRACES.len() == k, "regenerate the table");
    assert!(changed.is_empty(), "traces changed: {changed:#?}");
}
