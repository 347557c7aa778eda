//! Evaluates saved populations (`.npy`, P × 57 float64) in bundled rooms, for profiling and
//! for before/after comparisons of the core's speed:
//!
//! ```text
//! cargo run --release --example evolved -- [--pop FILE]... [--room SET:N]... [--threads 1,2]
//!     [--reps N] [--fitness centre] [--noise-model additive-all] [--steps 1000]
//! ```
//!
//! Defaults: the four populations of `bench/data/centre-additive-all/`, rooms 1, 4 and 6
//! of the `structured` and `paper` sets, 1 and 2 threads, 5 calls each (seeds 0..reps), the
//! `centre` reading with `additive-all` noise, 1000 steps. Prints, per population, room and
//! thread count, the median robot-steps/s of the calls; then, per thread count, the median
//! over every population and room, and the ratio of the last thread count to the first.
//! The thread counts alternate call by call, so that a drifting machine speed hits each
//! alike.
#![allow(clippy::unwrap_used)]

#[path = "../tests/support/populations.rs"]
mod populations;

use aem_core::{FitnessRule, GENOME_SIZE, NoiseModel, RolloutOptions, Room, evaluate};
use std::time::Instant;

/// What to run, from the command line.
struct Args {
    pops: Vec<String>,
    rooms: Vec<String>,
    threads: Vec<usize>,
    reps: u64,
    fitness: FitnessRule,
    noise: NoiseModel,
    steps: usize,
}

fn parse() -> Args {
    let data = format!(
        "{}/../../bench/data/centre-additive-all",
        env!("CARGO_MANIFEST_DIR")
    );
    let mut a = Args {
        pops: Vec::new(),
        rooms: Vec::new(),
        threads: vec![1, 2],
        reps: 5,
        fitness: FitnessRule::Centre,
        noise: NoiseModel::AdditiveAll,
        steps: 1000,
    };
    let argv: Vec<String> = std::env::args().skip(1).collect();
    for pair in argv.chunks(2) {
        let v = pair.get(1).expect("every option takes a value").clone();
        match pair[0].as_str() {
            "--pop" => a.pops.push(v),
            "--room" => a.rooms.push(v),
            "--threads" => a.threads = v.split(',').map(|t| t.parse().unwrap()).collect(),
            "--reps" => a.reps = v.parse().unwrap(),
            "--fitness" => a.fitness = FitnessRule::by_name(&v).unwrap(),
            "--noise-model" => a.noise = NoiseModel::by_name(&v).unwrap(),
            "--steps" => a.steps = v.parse().unwrap(),
            other => panic!("unknown option {other}"),
        }
    }
    if a.pops.is_empty() {
        a.pops = ["case1_seed0", "case1_seed1", "case2_seed0", "case2_seed1"]
            .map(|p| format!("{data}/{p}_population.npy"))
            .into();
    }
    if a.rooms.is_empty() {
        a.rooms = ["structured", "paper"]
            .iter()
            .flat_map(|s| [1, 4, 6].map(|n| format!("{s}:{n}")))
            .collect();
    }
    a
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        (v[n / 2 - 1] + v[n / 2]) / 2.0
    }
}

fn main() {
    let a = parse();
    let mut overall = vec![Vec::new(); a.threads.len()];
    let rooms: Vec<Room> = a
        .rooms
        .iter()
        .map(|spec| {
            let (set, n) = spec.split_once(':').unwrap();
            Room::bundled_in(set, n.parse().unwrap()).unwrap()
        })
        .collect();
    for path in &a.pops {
        let genomes = populations::npy_file(path);
        let p = genomes.len() / GENOME_SIZE;
        let name = path.rsplit('/').next().unwrap_or(path);
        for (spec, room) in a.rooms.iter().zip(&rooms) {
            let mut times = vec![Vec::new(); a.threads.len()];
            for seed in 0..a.reps {
                for (k, &t) in a.threads.iter().enumerate() {
                    let opts = RolloutOptions {
                        steps: a.steps,
                        seed,
                        noise: true,
                        noise_model: a.noise,
                        fitness: a.fitness,
                        ..RolloutOptions::default()
                    };
                    let start = Instant::now();
                    let fit = evaluate(room, &genomes, &opts, Some(t)).unwrap();
                    times[k].push(start.elapsed().as_secs_f64());
                    std::hint::black_box(fit);
                }
            }
            print!("{name} {spec}:");
            for (k, t) in times.iter_mut().enumerate() {
                let rate = (p * a.steps) as f64 / median(t) / 1e6;
                overall[k].push(rate);
                print!("  {} thread(s) {rate:.1} M/s", a.threads[k]);
            }
            println!();
        }
    }
    let rates: Vec<f64> = overall.iter_mut().map(|r| median(r)).collect();
    print!("median over populations and rooms:");
    for (t, r) in a.threads.iter().zip(&rates) {
        print!("  {t} thread(s) {r:.1} M robot-steps/s");
    }
    println!(
        "  (ratio {:.2}; {} calls each, {} {})",
        rates[rates.len() - 1] / rates[0],
        a.reps,
        a.fitness,
        a.noise.name()
    );
}
