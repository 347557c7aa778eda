//! The pool cache of `parallel.rs`: few pools, a bounded number of threads. Alone in its
//! test binary, so that no other test's calls change the cache under it.
#![allow(clippy::unwrap_used)]

use aem_core::parallel::{KEPT_POOLS, MAX_THREADS, kept, pool};
use std::sync::Arc;

#[test]
fn the_cache_keeps_few_pools_and_a_bounded_number_of_threads() {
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
