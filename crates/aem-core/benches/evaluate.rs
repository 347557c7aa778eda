//! Robot-steps per second of `evaluate` under the run defaults (the `centre` reading,
//! `additive-all` noise, given explicitly), P = 200, 1000 steps, 1 and 2 threads: the
//! populations evolved under those defaults in `bench/data/centre-additive-all/` (case 1
//! and case 2, seeds 0 and 1) in rooms 1, 4 and 6 of the `structured` and `paper` sets, a
//! random population in room 6; and preparing room 6. Issue 25's target: the median over
//! the evolved populations and rooms ≥ 60 M robot-steps/s with 2 threads.
#![allow(missing_docs, clippy::unwrap_used)]

#[path = "../tests/support/populations.rs"]
mod populations;

use aem_core::{FitnessRule, NoiseModel, RolloutOptions, Room, evaluate};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const P: usize = 200;
const STEPS: usize = 1000;

fn bench(c: &mut Criterion) {
    let opts = RolloutOptions {
        steps: STEPS,
        seed: 1,
        noise: true,
        noise_model: NoiseModel::AdditiveAll,
        fitness: FitnessRule::Centre,
        ..RolloutOptions::default()
    };
    let mut workloads = vec![(
        "random".to_string(),
        populations::random(P, 2024),
        vec![("structured", 6)],
    )];
    let rooms: Vec<(&str, i64)> = ["structured", "paper"]
        .into_iter()
        .flat_map(|s| [1, 4, 6].map(|n| (s, n)))
        .collect();
    for case in [1, 2] {
        for seed in [0, 1] {
            let name = format!("case{case}_seed{seed}");
            workloads.push((name, populations::defaults(case, seed), rooms.clone()));
        }
    }
    for (name, genomes, rooms) in &workloads {
        for &(set, n) in rooms {
            let room = Room::bundled_in(set, n).unwrap();
            let mut group = c.benchmark_group(format!("evaluate_{name}_{set}{n}_p200"));
            group.throughput(Throughput::Elements((P * STEPS) as u64));
            group.sample_size(10);
            for threads in [1usize, 2] {
                group.bench_function(format!("threads_{threads}"), |b| {
                    b.iter(|| evaluate(&room, black_box(genomes), &opts, Some(threads)))
                });
            }
            group.finish();
        }
    }
    c.bench_function("room6_prepare", |b| {
        b.iter(|| Room::bundled_in("structured", 6))
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
