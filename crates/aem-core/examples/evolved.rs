//! Evaluates a saved population (`.npy`, P × 57 float64) in one bundled room, for profiling:
//! `cargo run --release --example evolved -- bench/data/case1_seed0_population.npy 6 [threads] [reps]`.
#![allow(clippy::unwrap_used)]

use aem_core::{RolloutOptions, Room, evaluate};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bytes = std::fs::read(&args[1]).unwrap();
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let genomes: Vec<f64> = bytes[10 + header..]
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let room = Room::bundled(args[2].parse().unwrap()).unwrap();
    let threads = args.get(3).map_or(1, |t| t.parse().unwrap());
    let reps: u64 = args.get(4).map_or(5, |t| t.parse().unwrap());
    let p = genomes.len() / aem_core::GENOME_SIZE;
    let mut times = Vec::new();
    for seed in 0..reps {
        let opts = RolloutOptions {
            seed,
            ..RolloutOptions::default()
        };
        let t = Instant::now();
        let fit = evaluate(&room, &genomes, &opts, Some(threads)).unwrap();
        times.push(t.elapsed().as_secs_f64());
        std::hint::black_box(fit);
    }
    times.sort_by(f64::total_cmp);
    let med = times[times.len() / 2];
    println!(
        "{:.2} M robot-steps/s (median of {reps})",
        (p * 1000) as f64 / med / 1e6
    );
}
