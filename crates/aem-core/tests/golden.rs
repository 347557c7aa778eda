//! Golden results: fitness values and whole traces pinned bit for bit for fixed genomes
//! (random ones and the evolved case-1 and case-2 populations in `bench/data/`), rooms,
//! seeds, noise models and both fitness readings. A speed-up may not change any of them;
//! a change that means to (a new model version) regenerates them with
//! `AEM_GOLDEN_PRINT=1 cargo test --release --test golden -- --nocapture`.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{
    FitnessRule, GENOME_SIZE, Network, NoiseModel, RolloutOptions, Room, evaluate, rollout,
};
use populations::{evolved, random, thin};

/// Every `EVERY`th individual of a 200-genome population is pinned (debug builds are slow).
const EVERY: usize = 5;

/// FNV-1a over the bits of `values`.
fn digest(values: impl IntoIterator<Item = f64>) -> u64 {
    values.into_iter().fold(0xcbf2_9ce4_8422_2325, |h, v| {
        (h ^ v.to_bits()).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

fn populations() -> [(&'static str, Vec<f64>); 3] {
    [
        ("random", thin(&random(200, 2024), EVERY)),
        ("case1", thin(&evolved(1), EVERY)),
        ("case2", thin(&evolved(2), EVERY)),
    ]
}

/// (population, room, rule, noise, model) → digest of the fitness values, seed 11.
const FITNESS: &[(&str, usize, &str, bool, &str, u64)] = &[
    (
        "random",
        1,
        "footprint",
        true,
        "multiplicative",
        0x9dc93f42698c5701,
    ),
    (
        "random",
        1,
        "centre",
        true,
        "multiplicative",
        0xa7dbaff1278ede9c,
    ),
    (
        "random",
        2,
        "footprint",
        true,
        "multiplicative",
        0xe7c7d8f3dc4e4a71,
    ),
    (
        "random",
        2,
        "centre",
        true,
        "multiplicative",
        0x2b0c5c8f6ba14de7,
    ),
    (
        "random",
        3,
        "footprint",
        true,
        "multiplicative",
        0xa83a0eaec2b9d0b0,
    ),
    (
        "random",
        3,
        "centre",
        true,
        "multiplicative",
        0xab1adeb66e8f311b,
    ),
    (
        "random",
        4,
        "footprint",
        true,
        "multiplicative",
        0xfd4c1347d6bc9070,
    ),
    (
        "random",
        4,
        "centre",
        true,
        "multiplicative",
        0x84ff88bd431073df,
    ),
    (
        "random",
        5,
        "footprint",
        true,
        "multiplicative",
        0x702d45783b1423fe,
    ),
    (
        "random",
        5,
        "centre",
        true,
        "multiplicative",
        0x630b1807a57f96e8,
    ),
    (
        "random",
        6,
        "footprint",
        true,
        "multiplicative",
        0xc9ec1b837245366e,
    ),
    (
        "random",
        6,
        "centre",
        true,
        "multiplicative",
        0xd6863a47564e7c65,
    ),
    (
        "random",
        1,
        "footprint",
        false,
        "multiplicative",
        0x9dc93f42698c5701,
    ),
    ("random", 1, "centre", true, "additive", 0x45ed020b9182a173),
    (
        "random",
        6,
        "footprint",
        false,
        "multiplicative",
        0x951ac771070540c5,
    ),
    ("random", 6, "centre", true, "additive", 0x3a67d4fc587a256f),
    (
        "case1",
        1,
        "footprint",
        true,
        "multiplicative",
        0xe5d854b7bee2be95,
    ),
    (
        "case1",
        1,
        "centre",
        true,
        "multiplicative",
        0xcada3acba8883894,
    ),
    (
        "case1",
        2,
        "footprint",
        true,
        "multiplicative",
        0x7bef74f66bde829c,
    ),
    (
        "case1",
        2,
        "centre",
        true,
        "multiplicative",
        0x722489aa24b91505,
    ),
    (
        "case1",
        3,
        "footprint",
        true,
        "multiplicative",
        0x7e8d35583315666b,
    ),
    (
        "case1",
        3,
        "centre",
        true,
        "multiplicative",
        0x2994db7100d98b36,
    ),
    (
        "case1",
        4,
        "footprint",
        true,
        "multiplicative",
        0x34bd8099b8dbab31,
    ),
    (
        "case1",
        4,
        "centre",
        true,
        "multiplicative",
        0xc692e518989751f7,
    ),
    (
        "case1",
        5,
        "footprint",
        true,
        "multiplicative",
        0xabb9c2885a0c87db,
    ),
    (
        "case1",
        5,
        "centre",
        true,
        "multiplicative",
        0x44d76883715b9e39,
    ),
    (
        "case1",
        6,
        "footprint",
        true,
        "multiplicative",
        0x39b1a8cf45f7190f,
    ),
    (
        "case1",
        6,
        "centre",
        true,
        "multiplicative",
        0x3c014933313e8914,
    ),
    (
        "case1",
        1,
        "footprint",
        false,
        "multiplicative",
        0x81066d7aabb19299,
    ),
    ("case1", 1, "centre", true, "additive", 0xc7cca5a6cfbd46b4),
    (
        "case1",
        6,
        "footprint",
        false,
        "multiplicative",
        0x39b1a8cf45f7190f,
    ),
    ("case1", 6, "centre", true, "additive", 0x980c10f8fd3c3c74),
    (
        "case2",
        1,
        "footprint",
        true,
        "multiplicative",
        0x9866cd598f5c5fa4,
    ),
    (
        "case2",
        1,
        "centre",
        true,
        "multiplicative",
        0x680aae22d6c4fddc,
    ),
    (
        "case2",
        2,
        "footprint",
        true,
        "multiplicative",
        0xa8735328b91b69c1,
    ),
    (
        "case2",
        2,
        "centre",
        true,
        "multiplicative",
        0x9f5f4d0a8e3e2e40,
    ),
    (
        "case2",
        3,
        "footprint",
        true,
        "multiplicative",
        0xd2943fabdedaf773,
    ),
    (
        "case2",
        3,
        "centre",
        true,
        "multiplicative",
        0xff3137e35701ef2f,
    ),
    (
        "case2",
        4,
        "footprint",
        true,
        "multiplicative",
        0x3d9e7ae9ebadfb32,
    ),
    (
        "case2",
        4,
        "centre",
        true,
        "multiplicative",
        0x0b2dd8b8123a32e8,
    ),
    (
        "case2",
        5,
        "footprint",
        true,
        "multiplicative",
        0xbe07ade78d465b7c,
    ),
    (
        "case2",
        5,
        "centre",
        true,
        "multiplicative",
        0xff6c088f21c784d7,
    ),
    (
        "case2",
        6,
        "footprint",
        true,
        "multiplicative",
        0xbac385ae0c809b03,
    ),
    (
        "case2",
        6,
        "centre",
        true,
        "multiplicative",
        0xa065ab7f3bed376b,
    ),
    (
        "case2",
        1,
        "footprint",
        false,
        "multiplicative",
        0x0f300cda5170e6cf,
    ),
    ("case2", 1, "centre", true, "additive", 0x817736b43b5fadc4),
    (
        "case2",
        6,
        "footprint",
        false,
        "multiplicative",
        0xbac385ae0c809b03,
    ),
    ("case2", 6, "centre", true, "additive", 0x045cc215c5cf54e8),
];

/// (population, individual, room) → digest of the poses and readings of its episode.
const TRACES: &[(&str, usize, usize, u64)] = &[
    ("case1", 0, 1, 0xd0fa7d9f5656e656),
    ("case1", 7, 1, 0x8b43d8770ca64da7),
    ("case1", 23, 1, 0x3bbe299b3f73416e),
    ("case1", 0, 4, 0x692fe8b70e3bf723),
    ("case1", 7, 4, 0x4378f489a8a2d9ff),
    ("case1", 23, 4, 0x3bbe299b3f73416e),
    ("case1", 0, 6, 0xc42156705576384d),
    ("case1", 7, 6, 0x7f123d74055cd336),
    ("case1", 23, 6, 0x3bbe299b3f73416e),
    ("case2", 0, 1, 0x8e350e6258f5cd01),
    ("case2", 7, 1, 0x60253689c172ff3a),
    ("case2", 23, 1, 0x3bbe299b3f73416e),
    ("case2", 0, 4, 0x5a5d3d2b3f4ccc29),
    ("case2", 7, 4, 0xfe56897ffbe208da),
    ("case2", 23, 4, 0x3bbe299b3f73416e),
    ("case2", 0, 6, 0x34bae33462aaa57e),
    ("case2", 7, 6, 0xf5aeeef082ef878a),
    ("case2", 23, 6, 0x3bbe299b3f73416e),
];

fn options(rule: &str, noise: bool, model: &str) -> RolloutOptions {
    RolloutOptions {
        steps: 1000,
        seed: 11,
        noise,
        noise_model: NoiseModel::by_name(model).unwrap(),
        fitness: FitnessRule::by_name(rule).unwrap(),
        ..RolloutOptions::default()
    }
}

fn cases() -> Vec<(&'static str, usize, &'static str, bool, &'static str)> {
    let mut out = Vec::new();
    for pop in ["random", "case1", "case2"] {
        for room in 1..=6 {
            for rule in ["footprint", "centre"] {
                out.push((pop, room, rule, true, "multiplicative"));
            }
        }
        for room in [1, 6] {
            out.push((pop, room, "footprint", false, "multiplicative"));
            out.push((pop, room, "centre", true, "additive"));
        }
    }
    out
}

fn printing() -> bool {
    std::env::var_os("AEM_GOLDEN_PRINT").is_some()
}

#[test]
fn fitness_values_are_pinned() {
    let pops = populations();
    let rooms: Vec<Room> = (1..=6)
        .map(|r| Room::bundled_in("structured", r).unwrap())
        .collect();
    let mut changed = Vec::new();
    for (k, (pop, room, rule, noise, model)) in cases().into_iter().enumerate() {
        let genomes = &pops.iter().find(|(n, _)| *n == pop).unwrap().1;
        let fit = evaluate(
            &rooms[room - 1],
            genomes,
            &options(rule, noise, model),
            None,
        )
        .unwrap();
        let d = digest(fit.iter().copied());
        if printing() {
            println!("    (\"{pop}\", {room}, \"{rule}\", {noise}, \"{model}\", {d:#018x}),");
        } else if FITNESS.get(k) != Some(&(pop, room, rule, noise, model, d)) {
            changed.push(format!("{pop} room {room} {rule} noise={noise} {model}"));
        }
    }
    assert!(
        printing() || FITNESS.len() == cases().len(),
        "regenerate the table"
    );
    assert!(changed.is_empty(), "fitness changed: {changed:#?}");
}

#[test]
fn traces_are_pinned() {
    let pops = populations();
    let mut changed = Vec::new();
    let mut k = 0;
    for (pop, genomes) in &pops[1..] {
        for room in [1, 4, 6] {
            let r = Room::bundled_in("structured", room).unwrap();
            for i in [0, 7, 23] {
                let g = &genomes[i * GENOME_SIZE..(i + 1) * GENOME_SIZE];
                let opts = RolloutOptions {
                    index: i as u64,
                    ..options("footprint", true, "multiplicative")
                };
                let ep = rollout(&r, &mut Network::new(g).unwrap(), &opts, None).unwrap();
                let t = &ep.trace;
                let d = digest(
                    t.poses
                        .iter()
                        .flatten()
                        .chain(t.sensors.iter().flatten())
                        .copied()
                        .chain(t.actions.iter().map(|&a| f64::from(a))),
                );
                if printing() {
                    println!("    (\"{pop}\", {i}, {room}, {d:#018x}),");
                } else if TRACES.get(k) != Some(&(pop, i, room as usize, d)) {
                    changed.push(format!("{pop} individual {i} room {room}"));
                }
                k += 1;
            }
        }
    }
    assert!(printing() || TRACES.len() == k, "regenerate the table");
    assert!(changed.is_empty(), "traces changed: {changed:#?}");
}
