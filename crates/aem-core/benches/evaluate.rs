//! Robot-steps per second of `evaluate`, P = 200, 1000 steps, noise on, 1 and 2 threads: a
//! random population in room 6 and the evolved case-1 and case-2 populations of
//! `bench/data/` in rooms 1, 4 and 6 (issue 8's targets: ≥ 13 M/s with 1 thread, ≥ 25 M/s
//! with 2 on the evolved ones); and preparing room 6.
#![allow(missing_docs, clippy::unwrap_used)]

#[path = "../tests/support/populations.rs"]
mod populations;

use aem_core::{RolloutOptions, Room, evaluate};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const P: usize = 200;
const STEPS: usize = 1000;

fn bench(c: &mut Criterion) {
    let opts = RolloutOptions {
        steps: STEPS,
        seed: 1,
        noise: true,
        ..RolloutOptions::default()
    };
    let workloads = [
        ("random", populations::random(P, 2024), vec![6]),
        ("case1", populations::evolved(1), vec![1, 4, 6]),
        ("case2", populations::evolved(2), vec![1, 4, 6]),
    ];
    for (name, genomes, rooms) in &workloads {
        for &n in rooms {
            let room = Room::bundled(n).unwrap();
            let mut group = c.benchmark_group(format!("evaluate_{name}_room{n}_p200"));
            group.throughput(Throughput::Elements((P * STEPS) as u64));
            group.sample_size(20);
            for threads in [1usize, 2] {
                group.bench_function(format!("threads_{threads}"), |b| {
                    b.iter(|| evaluate(&room, black_box(genomes), &opts, Some(threads)))
                });
            }
            group.finish();
        }
    }
    c.bench_function("room6_prepare", |b| b.iter(|| Room::bundled(6)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
