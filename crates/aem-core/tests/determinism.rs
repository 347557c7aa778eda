//! One seed fixes everything: evaluate equals per-individual rollouts, whatever the threads.
#![allow(clippy::unwrap_used)]

#[path = "support/populations.rs"]
mod populations;

use aem_core::{
    Baseline, Error, GENOME_SIZE, MAX_STEPS, Network, RolloutOptions, Room, StartHeading, evaluate,
    evaluate_interruptible, rollout,
};

/// Each individual's fitness in `fitness` (an evaluation of `genomes` under `opts`) is its
/// own rollout's, bit for bit.
fn assert_rollouts_equal(room: &Room, genomes: &[f64], opts: &RolloutOptions, fitness: &[f64]) {
    for (i, chunk) in genomes.chunks(GENOME_SIZE).enumerate() {
        let o = RolloutOptions {
            index: i as u64,
            ..*opts
        };
        let ep = rollout(room, &mut Network::new(chunk).unwrap(), &o, None).unwrap();
        assert_eq!(
            ep.outcome.fitness.to_bits(),
            fitness[i].to_bits(),
            "individual {i}"
        );
    }
}

/// The episodes a thread evaluates share its memo, which keeps the start lattice and the
/// turned rays of the last start heading: an episode with another heading must get its own.
#[test]
fn evaluate_with_random_start_headings_equals_rollouts() {
    let room = Room::bundled_in("paper", 4).unwrap();
    let g = populations::random(16, 8);
    let opts = RolloutOptions {
        steps: 300,
        seed: 5,
        start_heading: StartHeading::Random,
        ..RolloutOptions::default()
    };
    let one = evaluate(&room, &g, &opts, Some(1)).unwrap();
    assert_rollouts_equal(&room, &g, &opts, &one);
}

#[test]
fn evaluate_equals_rollouts_with_one_or_two_threads() {
    let room = Room::bundled_in("structured", 6).unwrap();
    let g = populations::random(24, 5);
    let opts = RolloutOptions {
        steps: 400,
        seed: 99,
        ..RolloutOptions::default()
    };
    let one = evaluate(&room, &g, &opts, Some(1)).unwrap();
    let two = evaluate(&room, &g, &opts, Some(2)).unwrap();
    let pool = evaluate(&room, &g, &opts, None).unwrap();
    assert_eq!(one, two);
    assert_eq!(one, pool);
    assert_rollouts_equal(&room, &g, &opts, &one);
}

#[test]
fn the_seed_changes_noisy_runs_only() {
    let room = Room::bundled_in("structured", 1).unwrap();
    let g = populations::random(16, 6);
    let run = |seed, noise| {
        let opts = RolloutOptions {
            steps: 500,
            seed,
            noise,
            ..RolloutOptions::default()
        };
        evaluate(&room, &g, &opts, Some(2)).unwrap()
    };
    assert_eq!(run(1, true), run(1, true));
    assert_ne!(run(1, true), run(2, true));
    assert_eq!(run(1, false), run(2, false));
}

#[test]
fn baselines_are_deterministic_per_seed() {
    let room = Room::bundled_in("structured", 3).unwrap();
    for name in aem_core::BASELINES {
        let go = |seed| {
            let opts = RolloutOptions {
                seed,
                ..RolloutOptions::default()
            };
            let mut c = Baseline::by_name(name).unwrap();
            rollout(&room, &mut c, &opts, None).unwrap().trace.poses
        };
        assert_eq!(go(3), go(3), "{name}");
    }
    assert!(Baseline::by_name("roomba").is_err());
}

#[test]
fn bad_genomes_and_options_are_errors_not_panics() {
    let room = Room::bundled_in("structured", 1).unwrap();
    let opts = RolloutOptions::default();
    assert!(evaluate(&room, &[0.0; 56], &opts, None).is_err());
    assert!(evaluate(&room, &[], &opts, None).is_err());
    let mut g = vec![0.0; GENOME_SIZE];
    g[7] = f64::NAN;
    let e = evaluate(&room, &g, &opts, None).unwrap_err().to_string();
    assert!(e.contains("genomes[0, 7] is NaN"), "{e}");
    assert!(evaluate(&room, &[0.0; GENOME_SIZE], &opts, Some(0)).is_err());
    let zero = RolloutOptions { steps: 0, ..opts };
    assert!(evaluate(&room, &[0.0; GENOME_SIZE], &zero, None).is_err());
    // one step over the limit first: a mutant of the check that lets it through runs a
    // million steps (seconds) and fails here, before `usize::MAX` could run for ever
    for steps in [MAX_STEPS + 1, usize::MAX] {
        let huge = RolloutOptions { steps, ..opts };
        assert!(evaluate(&room, &[0.0; GENOME_SIZE], &huge, None).is_err());
    }
}

#[test]
fn an_interrupt_stops_a_long_evaluation_on_any_number_of_threads() {
    // the evolved case-1 population over 300 000 steps is about a second of work even in
    // a release build (trapped robots stop early, the others run every step): the calling
    // thread asks after `POLL` and the call ends cancelled; a call shorter than `POLL` never
    // asks. (50 000 steps once took longer than `POLL`; faster episodes made it a race.)
    let room = Room::bundled_in("structured", 1).unwrap();
    let pop = populations::evolved(1);
    let long = RolloutOptions {
        steps: 300_000,
        ..RolloutOptions::default()
    };
    for threads in [Some(1), Some(2), Some(3)] {
        let mut asked = 0;
        let r = evaluate_interruptible(&room, &pop, &long, threads, &mut || {
            asked += 1;
            true
        });
        assert!(
            matches!(r, Err(Error::Cancelled)),
            "threads {threads:?}: {r:?}"
        );
        assert_eq!(asked, 1, "threads {threads:?}");
    }
    let few = &pop[..4 * GENOME_SIZE];
    let short = RolloutOptions {
        steps: 20,
        ..RolloutOptions::default()
    };
    let mut asked = 0;
    let fit = evaluate_interruptible(&room, few, &short, Some(2), &mut || {
        asked += 1;
        true
    });
    assert_eq!(fit.unwrap(), evaluate(&room, few, &short, Some(1)).unwrap());
    assert_eq!(asked, 0);
}
