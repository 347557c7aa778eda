//! Evaluations started ahead (`Evaluation`), against `evaluate`.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{Error, Evaluation, GENOME_SIZE, RolloutOptions, Room, evaluate};
use populations::evolved;
use std::sync::Arc;

fn opts(steps: usize) -> RolloutOptions {
    RolloutOptions {
        steps,
        seed: 7,
        ..RolloutOptions::default()
    }
}

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|f| f.to_bits()).collect()
}

#[test]
fn started_evaluations_equal_evaluate_and_mean_their_seeds_in_order() {
    // a population's tail started first (as train starts the next generation's random
    // individuals), then its head, joined in either order: together, bit for bit, one
    // evaluate per seed added into zeros and divided by the number of seeds, on any number
    // of threads
    let room = Arc::new(Room::bundled_in("structured", 1).unwrap());
    let pop = evolved(1);
    let o = opts(300);
    let seeds = vec![7, 11, 13];
    let mut expected = vec![0.0; pop.len() / GENOME_SIZE];
    for &seed in &seeds {
        let one = evaluate(&room, &pop, &RolloutOptions { seed, ..o }, Some(2)).unwrap();
        expected.iter_mut().zip(one).for_each(|(e, f)| *e += f);
    }
    expected.iter_mut().for_each(|e| *e /= seeds.len() as f64);
    let cut = 110;
    let (head, tail) = pop.split_at(cut * GENOME_SIZE);
    for (k, threads) in [Some(1), Some(2), Some(3), None].into_iter().enumerate() {
        let start = |rows: &[f64], first| {
            let s = seeds.clone();
            Evaluation::start(Arc::clone(&room), rows.to_vec(), &o, first, s, threads).unwrap()
        };
        let later = start(tail, cut as u64);
        let now = start(head, 0);
        let (mut got, rest) = if k % 2 == 0 {
            let first = now.join(&mut || false).unwrap();
            (first, later.join(&mut || false).unwrap())
        } else {
            let last = later.join(&mut || false).unwrap();
            (now.join(&mut || false).unwrap(), last)
        };
        got.extend(rest);
        assert_eq!(bits(&got), bits(&expected), "threads {threads:?}");
    }
    // one seed: evaluate's own results
    let one = Evaluation::start(Arc::clone(&room), pop.clone(), &o, 0, vec![7], Some(2));
    let direct = evaluate(&room, &pop, &o, Some(1)).unwrap();
    assert_eq!(
        bits(&one.unwrap().join(&mut || false).unwrap()),
        bits(&direct)
    );
}

#[test]
fn bad_evaluations_are_errors_before_any_work() {
    let room = Arc::new(Room::bundled_in("structured", 1).unwrap());
    let o = opts(10);
    let start = |g: Vec<f64>, seeds: Vec<u64>, threads| {
        Evaluation::start(Arc::clone(&room), g, &o, 0, seeds, threads)
    };
    let e = start(vec![0.0; GENOME_SIZE], vec![], None).unwrap_err();
    assert!(e.to_string().contains("seeds"), "{e}");
    let mut nan = vec![0.0; GENOME_SIZE];
    nan[3] = f64::NAN;
    let e = start(nan, vec![1], None).unwrap_err();
    assert!(e.to_string().contains("genomes[0, 3] is NaN"), "{e}");
    assert!(start(vec![0.0; 5], vec![1], None).is_err());
    assert!(start(vec![0.0; GENOME_SIZE], vec![1], Some(0)).is_err());
}

#[test]
fn a_started_evaluation_is_interrupted_and_a_dropped_one_does_not_disturb_the_next() {
    // seconds of work: asked after `POLL`, it ends cancelled; after one dropped unjoined
    // (cancelled), the next evaluation on the same pool gives its full results
    let room = Arc::new(Room::bundled_in("structured", 1).unwrap());
    let pop = evolved(1);
    let long = opts(50_000);
    let started = Evaluation::start(Arc::clone(&room), pop.clone(), &long, 0, vec![7], None);
    let r = started.unwrap().join(&mut || true);
    assert!(matches!(r, Err(Error::Cancelled)), "{r:?}");
    drop(Evaluation::start(Arc::clone(&room), pop.clone(), &long, 0, vec![7], Some(2)).unwrap());
    let short = opts(50);
    let next = Evaluation::start(Arc::clone(&room), pop.clone(), &short, 0, vec![7], Some(2));
    let got = next.unwrap().join(&mut || false).unwrap();
    assert_eq!(
        bits(&got),
        bits(&evaluate(&room, &pop, &short, Some(1)).unwrap())
    );
}
