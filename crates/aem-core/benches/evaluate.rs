//! Robot-steps per second of `evaluate`: P = 200 random genomes, 1000 steps, room 6, noise on,
//! with 1 and 2 threads (the target: ≥ 10 M steps/s with 2 threads, ≥ 1.7× 1 thread).

use aem_core::{GENOME_SIZE, RolloutOptions, Room, evaluate, rng::Stream, rng::StreamRng};
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use std::hint::black_box;

const P: usize = 200;
const STEPS: usize = 1000;

fn population() -> Vec<f64> {
    let mut rng = StreamRng::new(2024, 0, Stream::Controller);
    (0..P * GENOME_SIZE).map(|_| rng.symmetric(1.0)).collect()
}

fn bench(c: &mut Criterion) {
    let room = Room::bundled(6).expect("bundled room 6");
    let genomes = population();
    let opts = RolloutOptions {
        steps: STEPS,
        seed: 1,
        index: 0,
        noise: true,
        ..RolloutOptions::default()
    };
    let mut group = c.benchmark_group("evaluate_room6_p200");
    group.throughput(Throughput::Elements((P * STEPS) as u64));
    group.sample_size(20);
    for threads in [1usize, 2] {
        group.bench_function(format!("threads_{threads}"), |b| {
            b.iter(|| evaluate(&room, black_box(&genomes), &opts, Some(threads)))
        });
    }
    group.finish();
    c.bench_function("room6_prepare", |b| b.iter(|| Room::bundled(6)));
}

criterion_group!(benches, bench);
criterion_main!(benches);
