//! Evaluates a saved population (`.npy`, P × 57 float64) in one bundled room, for profiling:
//! `cargo run --release --example evolved -- bench/data/case1_seed0_population.npy 6 [threads]
//! [reps]` (the median of `reps` calls).
#![allow(clippy::unwrap_used)]

#[path = "../tests/support/populations.rs"]
mod populations;

use aem_core::{RolloutOptions, Room, evaluate};
use std::time::Instant;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let genomes = populations::npy_file(&args[1]);
    let room = Room::bundled(args[2].parse().unwrap()).unwrap();
    let threads: Vec<usize> = args
        .get(3)
        .map_or("1".into(), |t| t.clone())
        .split(',')
        .map(|t| t.parse().unwrap())
        .collect();
    let reps: u64 = args.get(4).map_or(5, |t| t.parse().unwrap());
    let p = genomes.len() / aem_core::GENOME_SIZE;
    // the thread counts alternate, so that a drifting machine speed hits each alike
    let mut times = vec![Vec::new(); threads.len()];
    for seed in 0..reps {
        for (k, &n) in threads.iter().enumerate() {
            let opts = RolloutOptions {
                seed,
                ..RolloutOptions::default()
            };
            let t = Instant::now();
            let fit = evaluate(&room, &genomes, &opts, Some(n)).unwrap();
            times[k].push(t.elapsed().as_secs_f64());
            std::hint::black_box(fit);
        }
    }
    let rates: Vec<f64> = times
        .iter_mut()
        .map(|t| {
            t.sort_by(f64::total_cmp);
            (p * 1000) as f64 / t[t.len() / 2] / 1e6
        })
        .collect();
    for (n, r) in threads.iter().zip(&rates) {
        print!("{n} thread(s): {r:.2} M robot-steps/s  ");
    }
    println!(
        "(medians of {reps}; ratio {:.2})",
        rates[rates.len() - 1] / rates[0]
    );
}
