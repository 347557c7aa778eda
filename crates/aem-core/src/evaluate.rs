//! Populations: every individual's episode in parallel, results in population order.

use crate::controller::{GENOME_SIZE, Network};
use crate::error::{Error, Result};
use crate::rollout::{RolloutOptions, simulate};
use crate::room::Room;
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};

/// Fitness of each genome of a population, `genomes` being `P × GENOME_SIZE` row-major.
///
/// Individual `i` runs with `RolloutOptions { index: i, ..opts }`, so its result equals its
/// own rollout bit for bit, whatever the number of `threads` (`None`: rayon's global pool,
/// one per core; `Some(n)`: a pool of `n` threads for this call).
pub fn evaluate(
    room: &Room,
    genomes: &[f64],
    opts: &RolloutOptions,
    threads: Option<usize>,
) -> Result<Vec<f64>> {
    evaluate_cancellable(room, genomes, opts, threads, &AtomicBool::new(false))
}

/// [`evaluate`] that stops early with [`Error::Cancelled`] once `cancel` is set (checked
/// before each individual); the results of a finished call are unaffected.
pub fn evaluate_cancellable(
    room: &Room,
    genomes: &[f64],
    opts: &RolloutOptions,
    threads: Option<usize>,
    cancel: &AtomicBool,
) -> Result<Vec<f64>> {
    if genomes.is_empty() || genomes.len() % GENOME_SIZE != 0 {
        return Err(Error::genome(format!(
            "genomes must be a non-empty P x {GENOME_SIZE} array, got {} numbers",
            genomes.len()
        )));
    }
    if let Some(k) = genomes.iter().position(|w| !w.is_finite()) {
        return Err(Error::genome(format!(
            "genomes[{}, {}] is {}, expected a finite number",
            k / GENOME_SIZE,
            k % GENOME_SIZE,
            genomes[k]
        )));
    }
    let one = |(i, g): (usize, &[f64])| -> Result<f64> {
        if cancel.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        let mut net = Network::new(g)?;
        let o = RolloutOptions {
            index: i as u64,
            ..*opts
        };
        Ok(simulate(room, &mut net, &o, None, None)?.0.fitness)
    };
    let run = || {
        genomes
            .par_chunks(GENOME_SIZE)
            .enumerate()
            .map(one)
            .collect::<Result<Vec<f64>>>()
    };
    match threads {
        None => run(),
        Some(0) => Err(Error::argument("threads must be at least 1, got 0")),
        Some(n) => rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .map_err(|e| Error::argument(format!("threads: cannot start {n} threads: {e}")))?
            .install(run),
    }
}
