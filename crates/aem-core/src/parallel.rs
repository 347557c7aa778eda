//! The worker-thread pools of [`crate::evaluate`] and [`crate::batch`], kept between calls
//! in one bounded cache.
//!
//! Starting threads for each call would cost a few per cent of a population's ~10 ms
//! evaluation, so a pool is kept for later calls; but only the [`KEPT_POOLS`] most recently
//! used sizes, and at most [`MAX_THREADS`] threads in all: a new pool evicts the least
//! recently used ones until it fits (an evicted pool's threads end once the last call
//! using it returns).

use crate::error::{Error, Result};
use rayon::ThreadPool;
use std::sync::{Arc, Mutex};

/// Most threads a call may run on (an evaluation's `threads`, a batch's `threads`), and
/// most threads the kept pools hold together.
pub const MAX_THREADS: usize = 1024;

/// Most pools kept (distinct thread counts) between calls.
pub const KEPT_POOLS: usize = 4;

/// The kept pools, least recently used first.
static POOLS: Mutex<Vec<(usize, Arc<ThreadPool>)>> = Mutex::new(Vec::new());

/// `threads` as a call's total thread count (the calling thread included): 1 to
/// [`MAX_THREADS`], else an [`Error::Argument`].
pub fn check_threads(threads: usize) -> Result<usize> {
    if (1..=MAX_THREADS).contains(&threads) {
        Ok(threads)
    } else {
        Err(Error::argument(format!(
            "threads must be from 1 to {MAX_THREADS}, got {threads}"
        )))
    }
}

/// A pool of `n` worker threads (1 to `MAX_THREADS - 1`: the calling thread is the
/// call's other one), from the cache or started and kept.
pub fn pool(n: usize) -> Result<Arc<ThreadPool>> {
    check_threads(n + 1)?;
    let mut pools = POOLS.lock().unwrap_or_else(|p| p.into_inner());
    if let Some(i) = pools.iter().position(|(m, _)| *m == n) {
        let kept = pools.remove(i);
        let p = Arc::clone(&kept.1);
        pools.push(kept);
        return Ok(p);
    }
    let p = rayon::ThreadPoolBuilder::new()
        .num_threads(n)
        .build()
        .map_err(|e| Error::argument(format!("threads: cannot start {n} threads: {e}")))?;
    let p = Arc::new(p);
    while !pools.is_empty()
        && (pools.len() >= KEPT_POOLS
            || pools.iter().map(|(m, _)| m).sum::<usize>() + n > MAX_THREADS)
    {
        pools.remove(0);
    }
    pools.push((n, Arc::clone(&p)));
    Ok(p)
}

/// The thread counts of the kept pools, least recently used first.
pub fn kept() -> Vec<usize> {
    let pools = POOLS.lock().unwrap_or_else(|p| p.into_inner());
    pools.iter().map(|(n, _)| *n).collect()
}
