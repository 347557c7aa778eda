//! The pool cache of `parallel.rs`: few pools, a bounded number of threads. Alone in its
//! test binary, so that no other test's calls change the cache under it.
#![allow(clippy::unwrap_used)]

use aem_core::parallel::{KEPT_POOLS, MAX_THREADS, kept, pool};
use std::sync::{Arc, Mutex};

/// Held by each test: they share the process's cache.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

#[test]
fn the_cache_keeps_few_pools_and_a_bounded_number_of_threads() {
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    assert_eq!(
        pool(MAX_THREADS).unwrap_err().to_string(),
        format!(
            "threads must be from 1 to {MAX_THREADS}, got {}",
            MAX_THREADS + 1
        )
    );
    for n in 1..=20 {
        let p = pool(n).unwrap();
        assert_eq!(p.current_num_threads(), n);
        let kept = kept();
        assert!(kept.len() <= KEPT_POOLS, "{kept:?}");
        assert!(kept.iter().sum::<usize>() <= MAX_THREADS);
        assert_eq!(kept.last(), Some(&n));
    }
    assert_eq!(kept(), [17, 18, 19, 20]);
    // a kept pool is reused (and becomes the most recently used)
    let again = pool(18).unwrap();
    assert!(Arc::ptr_eq(&again, &pool(18).unwrap()));
    assert_eq!(kept(), [17, 19, 20, 18]);
    // the largest pool evicts every other one: the threads kept stay within the cap
    let big = pool(MAX_THREADS - 1).unwrap();
    assert_eq!(big.current_num_threads(), MAX_THREADS - 1);
    assert_eq!(kept(), [MAX_THREADS - 1]);
    drop(big);
    pool(2).unwrap();
    assert_eq!(kept(), [2]);
}

/// Threads of this process (Linux; `None` elsewhere).
fn process_threads() -> Option<usize> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = status.lines().find(|l| l.starts_with("Threads:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The defect: `evaluate` kept a pool for every distinct thread count for the life of the
/// process, so calls on 2, 3, ..., 13 threads left 1 + 2 + ... + 12 = 78 threads behind.
#[test]
fn evaluations_on_many_thread_counts_leave_few_threads_behind() {
    use aem_core::{GENOME_SIZE, RolloutOptions, Room, evaluate};
    let _one = ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner());
    let Some(before) = process_threads() else {
        return;
    };
    let room = Room::bundled_in("structured", 1).unwrap();
    let opts = RolloutOptions {
        steps: 5,
        ..RolloutOptions::default()
    };
    let genomes = vec![0.1; 4 * GENOME_SIZE];
    for threads in 2..=13 {
        evaluate(&room, &genomes, &opts, Some(threads)).unwrap();
    }
    // at most the four largest pools (10 + 11 + 12 + 13 threads) stay; evicted pools' threads
    // end a moment after
    let bound = before + 46;
    let since = std::time::Instant::now();
    while process_threads().unwrap() > bound && since.elapsed().as_secs() < 5 {
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(
        process_threads().unwrap() <= bound,
        "{:?} threads",
        process_threads()
    );
}
