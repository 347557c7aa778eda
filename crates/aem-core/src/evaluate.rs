//! Populations: every individual's episode in parallel, results in population order.

use crate::controller::{GENOME_SIZE, Network};
use crate::error::{Error, Result};
use crate::rollout::{RolloutOptions, simulate};
use crate::room::Room;
use rayon::ThreadPool;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

/// Most worker threads an evaluation may ask for (its pool is kept for later calls).
pub const MAX_THREADS: usize = 1024;

/// Fitness of each genome of a population, `genomes` being `P × GENOME_SIZE` row-major.
///
/// Individual `i` runs with `RolloutOptions { index: i, ..opts }`, so its result equals its
/// own rollout bit for bit, whatever the number of `threads` (`None`: as many as rayon's
/// global pool has, one per core; `Some(n)`: `n`, the calling thread and a kept pool of
/// `n - 1`).
pub fn evaluate(
    room: &Room,
    genomes: &[f64],
    opts: &RolloutOptions,
    threads: Option<usize>,
) -> Result<Vec<f64>> {
    evaluate_interruptible(room, genomes, opts, threads, &mut || false)
}

/// How often the calling thread of [`evaluate_interruptible`] asks whether to stop.
pub const POLL: Duration = Duration::from_millis(50);

/// [`evaluate`] that stops early with [`Error::Cancelled`] once `interrupt` returns true.
///
/// The calling thread asks between its individuals, and while it waits for the other
/// threads, at most every [`POLL`] (never during a call of under 50 ms) and until it says
/// yes; no thread then starts another individual. A finished call's results are unaffected.
pub fn evaluate_interruptible(
    room: &Room,
    genomes: &[f64],
    opts: &RolloutOptions,
    threads: Option<usize>,
    interrupt: &mut dyn FnMut() -> bool,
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
    let total = threads.unwrap_or_else(rayon::current_num_threads);
    if !(1..=MAX_THREADS).contains(&total) {
        return Err(Error::argument(format!(
            "threads must be from 1 to {MAX_THREADS}, got {total}"
        )));
    }
    let p = genomes.len() / GENOME_SIZE;
    let cancelled = AtomicBool::new(false);
    let one = |i: usize| -> Result<f64> {
        let mut net = Network::new(&genomes[i * GENOME_SIZE..(i + 1) * GENOME_SIZE])?;
        let o = RolloutOptions {
            index: i as u64,
            ..*opts
        };
        Ok(simulate(room, &mut net, &o, None, None)?.0.fitness)
    };
    // Individuals differ 10-100x in cost (a robot stuck at a wall is cheap, an explorer
    // dear): every thread takes the next individual in population order, one at a time,
    // until none is left, so no thread idles while another holds a run of dear ones. The
    // calling thread is one of them, beside a pool of `total - 1` woken at once (one
    // broadcast), and it waits for the others awake: a calling thread that sleeps through
    // the call (or hands it to a thread of its own) comes back to cold caches, which costs
    // the Python code after it more than the GA's whole budget.
    let next = AtomicUsize::new(0);
    let fitness: Vec<AtomicU64> = (0..p).map(|_| AtomicU64::new(0)).collect();
    let failure: Mutex<Option<Error>> = Mutex::new(None);
    let fail = |e: Error| {
        next.store(p, Ordering::Relaxed); // nobody starts another individual
        let mut slot = failure.lock().unwrap_or_else(|poison| poison.into_inner());
        slot.get_or_insert(e);
    };
    // one individual, or none when all are taken or the call was cancelled
    let take = || -> bool {
        let i = next.fetch_add(1, Ordering::Relaxed);
        if i >= p {
            return false;
        }
        if cancelled.load(Ordering::Relaxed) {
            fail(Error::Cancelled);
            return false;
        }
        match one(i) {
            Ok(f) => fitness[i].store(f.to_bits(), Ordering::Relaxed),
            Err(e) => fail(e),
        }
        true
    };
    let mut last_poll = Instant::now();
    let mut poll = || {
        if last_poll.elapsed() >= POLL && !cancelled.load(Ordering::Relaxed) {
            last_poll = Instant::now();
            if interrupt() {
                cancelled.store(true, Ordering::Relaxed);
            }
        }
    };
    if total == 1 {
        while take() {
            poll();
        }
    } else {
        let pending = AtomicUsize::new(total - 1);
        pool(total - 1)?.in_place_scope(|s| {
            s.spawn_broadcast(|_, _| {
                while take() {}
                pending.fetch_sub(1, Ordering::Release);
            });
            while take() {
                poll();
            }
            // the others' last individuals: awake, asking meanwhile
            while pending.load(Ordering::Acquire) > 0 {
                std::thread::yield_now();
                poll();
            }
        });
    }
    if let Some(e) = failure
        .into_inner()
        .unwrap_or_else(|poison| poison.into_inner())
    {
        return Err(e);
    }
    Ok(fitness
        .into_iter()
        .map(|f| f64::from_bits(f.into_inner()))
        .collect())
}

/// The pool of `n` threads, started on first use and kept (a population's evaluation is
/// ~10 ms: starting threads for each call would cost a few per cent of it).
fn pool(n: usize) -> Result<Arc<ThreadPool>> {
    static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());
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
