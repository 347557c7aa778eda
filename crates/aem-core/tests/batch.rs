//! The batched stepper runs the rollout's own step: action lists and the network give the
//! rollout's episodes bit for bit, in parallel or not; bad calls are errors, not panics.
#![allow(clippy::unwrap_used)]

#[path = "support/episodes.rs"]
mod episodes;

use aem_core::rng::{Stream, StreamRng};
use aem_core::{
    Batch, Controller, DEFAULT_NOISE_MODEL, EnvSpec, Error, FitnessRule, GENOME_SIZE, Network,
    Reset, RolloutOptions, Room, rollout,
};
use std::sync::Arc;

fn rooms() -> Vec<Arc<Room>> {
    [1, 3, 6]
        .map(|n| Arc::new(Room::bundled_in("structured", n).unwrap()))
        .to_vec()
}

fn spec(room: usize, steps: usize, noise: bool, fitness: FitnessRule) -> EnvSpec {
    EnvSpec {
        room,
        steps,
        noise,
        noise_model: DEFAULT_NOISE_MODEL,
        fitness,
    }
}

fn resets(n: usize, seed: u64) -> Vec<Reset> {
    (0..n)
        .map(|env| Reset {
            env,
            seed,
            index: env as u64,
        })
        .collect()
}

fn rule(i: usize) -> FitnessRule {
    FitnessRule::ALL[i % 2]
}

#[test]
fn action_lists_give_rollout_actions_poses_and_zones() {
    let rooms = rooms();
    let (n, steps) = (7, 300);
    let envs: Vec<EnvSpec> = (0..n).map(|i| spec(i % 3, steps, false, rule(i))).collect();
    let mut rng = StreamRng::new(11, 0, Stream::Controller);
    // forward-heavy random actions so that robots reach walls and slide
    let lists: Vec<Vec<u8>> = (0..n)
        .map(|_| {
            (0..steps)
                .map(|_| [0, 0, 0, 1, 2, 3][rng.below(6) as usize])
                .collect()
        })
        .collect();
    let mut batch = Batch::new(rooms.clone(), &envs, Some(1)).unwrap();
    batch.step(&vec![0; n], &resets(n, 0)).unwrap();
    let mut returns = vec![0.0; n];
    let mut new_zones = vec![0; n];
    let mut poses: Vec<Vec<[f64; 3]>> = (0..n).map(|i| vec![batch.pose(i).unwrap()]).collect();
    for t in 0..steps {
        let actions: Vec<i64> = lists.iter().map(|l| i64::from(l[t])).collect();
        batch.step(&actions, &[]).unwrap();
        for (i, out) in batch.outputs().unwrap().enumerate() {
            returns[i] += out.reward;
            new_zones[i] += out.new_zones;
            assert_eq!(out.truncated, t + 1 == steps);
            poses[i].push(batch.pose(i).unwrap());
        }
    }
    for i in 0..n {
        let ep = episodes::run(&rooms[i % 3], &lists[i], None, rule(i));
        assert_eq!(poses[i], ep.trace.poses, "env {i}");
        let zones = batch.zones(i).unwrap();
        assert_eq!(zones.map, ep.zones.map, "env {i}");
        assert_eq!(zones.first_visit, ep.zones.first_visit, "env {i}");
        assert_eq!(batch.outcome(i).unwrap(), ep.outcome, "env {i}");
        assert_eq!(new_zones[i], ep.outcome.visited, "env {i}");
        assert!((returns[i] - ep.outcome.fitness).abs() < 1e-12, "env {i}");
    }
}

/// Starts every robot's episode with `first`, then drives it with its network from the
/// batch's readings for a whole episode; returns each robot's readings per step.
fn drive(batch: &mut Batch, nets: &mut [Network], first: &[Reset]) -> Vec<Vec<[f64; 8]>> {
    let n = batch.len();
    let steps = batch.spec(0).unwrap().steps;
    batch.step(&vec![0; n], first).unwrap();
    let mut seen = vec![Vec::new(); n];
    let mut rng = StreamRng::new(0, 0, Stream::Controller);
    for _ in 0..steps {
        let actions: Vec<i64> = batch
            .outputs()
            .unwrap()
            .zip(nets.iter_mut())
            .enumerate()
            .map(|(i, (out, net))| {
                seen[i].push(out.observation);
                net.act(&out.observation, &mut rng) as i64
            })
            .collect();
        batch.step(&actions, &[]).unwrap();
    }
    seen
}

#[test]
fn the_network_gives_the_rollout_episode_in_parallel() {
    let rooms = rooms();
    // enough robots for the parallel path, several rooms and both readings
    let (n, steps, seed) = (70, 250, 42);
    let envs: Vec<EnvSpec> = (0..n).map(|i| spec(i % 3, steps, true, rule(i))).collect();
    let mut rng = StreamRng::new(5, 0, Stream::Controller);
    let genomes: Vec<Vec<f64>> = (0..n)
        .map(|_| (0..GENOME_SIZE).map(|_| rng.symmetric(1.0)).collect())
        .collect();
    let nets = || -> Vec<Network> { genomes.iter().map(|g| Network::new(g).unwrap()).collect() };
    let mut two = Batch::new(rooms.clone(), &envs, Some(2)).unwrap();
    let seen = drive(&mut two, &mut nets(), &resets(n, seed));
    let mut one = Batch::new(rooms.clone(), &envs, Some(1)).unwrap();
    assert_eq!(drive(&mut one, &mut nets(), &resets(n, seed)), seen);
    for i in 0..n {
        let opts = RolloutOptions {
            steps,
            seed,
            index: i as u64,
            fitness: rule(i),
            ..RolloutOptions::default()
        };
        let mut net = Network::new(&genomes[i]).unwrap();
        let ep = rollout(&rooms[i % 3], &mut net, &opts, None).unwrap();
        assert_eq!(seen[i], ep.trace.sensors, "env {i}");
        assert_eq!(two.pose(i).unwrap(), *ep.trace.poses.last().unwrap());
        assert_eq!(two.zones(i).unwrap().first_visit, ep.zones.first_visit);
        assert_eq!(two.outcome(i).unwrap(), ep.outcome, "env {i}");
        assert_eq!(one.outcome(i).unwrap(), ep.outcome, "env {i}");
    }
}

#[test]
fn a_reset_inside_a_step_starts_that_robot_again_and_leaves_the_others() {
    let rooms = rooms();
    let envs = vec![spec(0, 3, true, FitnessRule::Footprint); 2];
    let mut batch = Batch::new(rooms, &envs, None).unwrap();
    batch.reset(&resets(2, 9)).unwrap();
    let start: Vec<_> = batch.outputs().unwrap().copied().collect();
    for _ in 0..3 {
        batch.step(&[0, 0], &[]).unwrap();
    }
    assert!(
        batch
            .outputs()
            .unwrap()
            .all(|o| o.truncated && !o.terminated)
    );
    let e = batch.step(&[0, 0], &[]).unwrap_err().to_string();
    assert!(e.contains("environment 0's episode has ended"), "{e}");
    // robot 1 restarts with its streams: the same first readings; robot 0 is untouched
    let before0 = *batch.outputs().unwrap().next().unwrap();
    batch
        .reset(&[Reset {
            env: 1,
            seed: 9,
            index: 1,
        }])
        .unwrap();
    let now: Vec<_> = batch.outputs().unwrap().copied().collect();
    assert_eq!(now[0], before0);
    assert_eq!(now[1], start[1]);
    assert_eq!(batch.steps(1).unwrap(), 0);
    // in a step: robot 0 is reset (its action ignored), robot 1 acts
    let reset0 = Reset {
        env: 0,
        seed: 9,
        index: 0,
    };
    batch.step(&[99, 0], &[reset0]).unwrap();
    let now: Vec<_> = batch.outputs().unwrap().copied().collect();
    assert_eq!(now[0], start[0]);
    assert_eq!((batch.steps(0).unwrap(), batch.steps(1).unwrap()), (0, 1));
    assert!(now[1].reward > 0.0 && !now[1].truncated);
}

#[test]
fn an_episode_that_visits_every_counted_zone_terminates() {
    // centre reading, one step: Z_max = min(2, C) = 2, and a forward step of one zone side
    // from the start enters a second zone
    let room = Arc::new(Room::bundled_in("structured", 1).unwrap());
    let envs = [spec(0, 1, false, FitnessRule::Centre)];
    let mut batch = Batch::new(vec![room], &envs, None).unwrap();
    assert_eq!(batch.max_zones(0), Some(2));
    batch.reset(&resets(1, 0)).unwrap();
    batch.step(&[0], &[]).unwrap();
    let out = batch.outputs().unwrap().next().copied().unwrap();
    assert!(out.terminated && out.truncated, "{out:?}");
    assert_eq!((out.new_zones, out.reward), (2, 1.0));
}

#[test]
fn bad_calls_are_argument_errors_and_change_nothing() {
    let rooms = rooms();
    let envs = vec![spec(0, 10, true, FitnessRule::Footprint); 3];
    let argument = |r: Result<_, Error>| match r {
        Err(Error::Argument(m)) => m,
        other => panic!("expected an argument error, got {other:?}"),
    };
    let e = argument(Batch::new(rooms.clone(), &[], None).map(|_| ()));
    assert!(e.contains("1 to 100000 environments, got 0"), "{e}");
    let e = argument(Batch::new(rooms.clone(), &[spec(3, 10, true, rule(0))], None).map(|_| ()));
    assert!(e.contains("room index 3"), "{e}");
    let e = argument(Batch::new(rooms.clone(), &[spec(0, 0, true, rule(0))], None).map(|_| ()));
    assert!(e.contains("steps"), "{e}");
    let e = argument(Batch::new(rooms.clone(), &envs, Some(0)).map(|_| ()));
    assert!(e.contains("threads"), "{e}");
    let mut batch = Batch::new(rooms, &envs, None).unwrap();
    let e = argument(batch.step(&[0, 0, 0], &[]));
    assert!(e.contains("environment 0 has not been reset"), "{e}");
    batch.reset(&resets(3, 1)).unwrap();
    let before: Vec<_> = batch.outputs().unwrap().copied().collect();
    for (actions, want) in [
        (vec![0, 0], "one action per environment (3), got 2"),
        (vec![0, 4, 0], "actions[1] is 4, expected 0, 1, 2 or 3"),
        (vec![0, 0, -1], "actions[2] is -1"),
        (vec![i64::MAX, 0, 0], "actions[0] is 9223372036854775807"),
    ] {
        let e = argument(batch.step(&actions, &[]));
        assert!(e.contains(want), "{e}");
    }
    let r = |env| Reset {
        env,
        seed: 0,
        index: 0,
    };
    let e = argument(batch.step(&[0, 0, 0], &[r(3)]));
    assert!(e.contains("cannot reset environment 3"), "{e}");
    let e = argument(batch.reset(&[r(1), r(1)]));
    assert!(e.contains("reset twice"), "{e}");
    assert_eq!(
        batch.outputs().unwrap().copied().collect::<Vec<_>>(),
        before
    );
    assert_eq!(batch.steps(0).unwrap(), 0);
}

/// The defect: a robot never reset reported a NaN pose, 0 visited and all-zero readings
/// that looked like values; now reading it is an argument error, and a first reset that
/// leaves a robot unstarted is refused (changing nothing).
#[test]
fn reading_a_robot_that_was_never_reset_is_an_argument_error() {
    let rooms = rooms();
    let envs = vec![spec(0, 10, true, FitnessRule::Footprint); 2];
    let mut batch = Batch::new(rooms, &envs, None).unwrap();
    let argument = |r: Result<(), Error>| match r {
        Err(Error::Argument(m)) => m,
        other => panic!("expected an argument error, got {other:?}"),
    };
    let unread = "environment 0 has not been reset: reset it before reading it";
    assert_eq!(argument(batch.outputs().map(|_| ())), unread);
    assert_eq!(argument(batch.pose(0).map(|_| ())), unread);
    assert_eq!(argument(batch.zones(0).map(|_| ())), unread);
    assert_eq!(argument(batch.outcome(0).map(|_| ())), unread);
    assert_eq!(argument(batch.steps(0).map(|_| ())), unread);
    assert_eq!(
        argument(batch.pose(2).map(|_| ())),
        "env must be from 0 to 1, got 2"
    );
    let only_one = [Reset {
        env: 1,
        seed: 0,
        index: 0,
    }];
    assert_eq!(
        argument(batch.reset(&only_one)),
        "environment 0 has not been reset: a batch's first reset must reset every environment"
    );
    assert!(batch.pose(1).is_err());
    batch.reset(&resets(2, 0)).unwrap();
    assert_eq!(batch.outputs().unwrap().len(), 2);
    // once started, a robot may be reset alone
    batch.reset(&only_one).unwrap();
    assert_eq!(batch.pose(0).unwrap(), batch.pose(1).unwrap());
}

#[test]
fn more_threads_than_the_robots_fill_steps_as_one_thread() {
    // 64 robots, two runs' worth (32 each): on 40 threads the batch still makes at most two
    // runs, and every robot's steps are the one-thread steps bit for bit
    let room = Arc::new(Room::bundled_in("structured", 3).unwrap());
    let specs = vec![spec(0, 100, true, FitnessRule::Centre); 64];
    let mut rng = StreamRng::new(5, 0, Stream::Controller);
    let actions: Vec<Vec<u8>> = (0..40)
        .map(|_| (0..64).map(|_| rng.below(4) as u8).collect())
        .collect();
    let mut outs = Vec::new();
    for threads in [Some(1), Some(40)] {
        let mut batch = Batch::new(vec![Arc::clone(&room)], &specs, threads).unwrap();
        batch.reset(&resets(64, 9)).unwrap();
        let mut got = Vec::new();
        for a in &actions {
            batch.step(a, &[]).unwrap();
            got.extend(
                batch
                    .outputs()
                    .unwrap()
                    .map(|o| (o.observation, o.new_zones)),
            );
        }
        outs.push(got);
    }
    assert_eq!(outs[0], outs[1]);
}
