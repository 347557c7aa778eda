//! Populations: every individual's episode in parallel, results in population order.

use crate::controller::{GENOME_SIZE, Network};
use crate::error::{Error, Result};
use crate::rollout::{RolloutOptions, simulate};
use crate::room::Room;
use rayon::ThreadPool;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};

/// Most worker threads an evaluation may ask for (its pool is kept for later calls).
pub const MAX_THREADS: usize = 1024;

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
    let p = genomes.len() / GENOME_SIZE;
    let one = |i: usize| -> Result<f64> {
        if cancel.load(Ordering::Relaxed) {
            return Err(Error::Cancelled);
        }
        let mut net = Network::new(&genomes[i * GENOME_SIZE..(i + 1) * GENOME_SIZE])?;
        let o = RolloutOptions {
            index: i as u64,
            ..*opts
        };
        Ok(simulate(room, &mut net, &o, None, None)?.0.fitness)
    };
    // Individuals differ 10-100x in cost (a robot stuck at a wall is cheap, an explorer
    // dear): every thread of the pool is woken at once (a broadcast: one wake-up for all
    // rather than one per split, +20 % on two threads) and takes the next individual in
    // population order, one at a time, until none is left, so no thread idles while
    // another holds a run of dear ones.
    let next = AtomicUsize::new(0);
    let worker = |_: rayon::BroadcastContext<'_>| -> Result<Vec<(usize, f64)>> {
        let mut done = Vec::new();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= p {
                return Ok(done);
            }
            done.push((i, one(i)?));
        }
    };
    let parts = match threads {
        None => rayon::broadcast(worker),
        Some(n) => pool(n)?.broadcast(worker),
    };
    let mut fitness = vec![0.0; p];
    for part in parts {
        for (i, f) in part? {
            fitness[i] = f;
        }
    }
    Ok(fitness)
}

/// The pool of `n` threads, started on first use and kept (a population's evaluation is
/// ~10 ms: starting threads for each call would cost a few per cent of it).
fn pool(n: usize) -> Result<Arc<ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());
    if !(1..=MAX_THREADS).contains(&n) {
        return Err(Error::argument(format!(
            "threads must be from 1 to {MAX_THREADS}, got {n}"
        )));
    }
    let mut pools = POOLS
        .lock()
        .unwrap_or_else(|poisoned| poisoned.into_inner());
    if let Some((_, p)) = pools.iter().find(|(m, _)| *m == n) {
        return Ok(Arc::clone(p));
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| Error::argument(format!("threads: cannot start {n} threads: {e}")))?;
    let p = Arc::new(p);
    pools.push((n, Arc::clone(&p)));
    Ok(p)
}
