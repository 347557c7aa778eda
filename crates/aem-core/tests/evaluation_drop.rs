//! A pending `Evaluation` dropped unjoined (as an interrupt drops it) cancels its threads.
//!
//! Its own test binary: with `Drop` made a no-op (a mutant), the dropped job runs on for
//! minutes on its pool thread, which would hold up every later test of a shared binary
//! that uses that pool; alone, the test fails at its deadline and the process ends.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{Evaluation, RolloutOptions, Room};
use populations::evolved;
use std::sync::Arc;

#[test]
fn dropping_a_pending_evaluation_cancels_its_threads() {
    // a minute or more of work on one pool thread (the evolved case-1 population 20 times
    // over, 50 000 steps each); dropped unjoined, as an interrupt drops it, the pool thread
    // skips the rows it has not started, ends its broadcast and lets go of the job, and with
    // it of the room: within seconds (with `Drop` made a no-op, the thread runs on)
    let genomes = evolved(1).repeat(20);
    let room = Arc::new(Room::bundled_in("structured", 1).unwrap());
    let held = Arc::downgrade(&room);
    let opts = RolloutOptions {
        steps: 50_000,
        seed: 7,
        ..RolloutOptions::default()
    };
    let pending = Evaluation::start(room, genomes, &opts, 0, vec![7], Some(2)).unwrap();
    drop(pending);
    let since = std::time::Instant::now();
    while held.strong_count() > 0 {
        assert!(
            since.elapsed().as_secs() < 10,
            "a dropped evaluation still runs on its pool thread"
        );
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}
