//! Every input limit of docs/limits.md at its edge: the edge value accepted, one past it
//! refused with the limit's error type.
#![allow(clippy::unwrap_used)]

use aem_core::reach::MAX_LINES;
use aem_core::robot::{MAX_LATTICE, MAX_RADIUS, MAX_STEP, MIN_RADIUS};
use aem_core::room::{MAX_OBSTACLES, MAX_SIZE, MAX_WALLS, MAX_ZONES, MIN_SIZE, MIN_ZONE_SIDE};
use aem_core::room_file::{self, MAX_FILE_BYTES};
use aem_core::{
    Batch, DEFAULT_FITNESS, DEFAULT_NOISE_MODEL, EnvSpec, Error, Evaluation, GENOME_SIZE, MAX_ENVS,
    MAX_POPULATION, MAX_STEPS, MAX_THREADS, MAX_TRIALS, Model, RolloutOptions, Room, RoomSpec,
    evaluate, evaluate_interruptible,
};
use std::sync::Arc;

fn up(x: f64) -> f64 {
    f64::from_bits(x.to_bits() + 1)
}

fn down(x: f64) -> f64 {
    f64::from_bits(x.to_bits() - 1)
}

fn argument<T>(r: Result<T, Error>) -> String {
    match r.map(|_| "accepted") {
        Err(Error::Argument(m)) => m,
        other => panic!("expected an argument error, got {other:?}"),
    }
}

fn room_error<T>(r: Result<T, Error>) -> String {
    match r.map(|_| "accepted") {
        Err(e @ Error::Room { .. }) => e.to_string(),
        other => panic!("expected a room error, got {other:?}"),
    }
}

fn one_step() -> RolloutOptions {
    RolloutOptions {
        steps: 1,
        ..RolloutOptions::default()
    }
}

/// An empty room of side `size` with `zones` zones per side, the start at its centre.
fn square(size: f64, zones: usize) -> RoomSpec {
    RoomSpec {
        size,
        zones,
        start: [size / 2.0, size / 2.0, 0.0],
        ..RoomSpec::default()
    }
}

fn env(steps: usize) -> EnvSpec {
    EnvSpec {
        room: 0,
        steps,
        noise: false,
        noise_model: DEFAULT_NOISE_MODEL,
        fitness: DEFAULT_FITNESS,
    }
}

#[test]
fn threads_from_1_to_max_threads() {
    let room = Arc::new(Room::new(square(1000.0, 1), "t").unwrap());
    let g = vec![0.0; GENOME_SIZE];
    for bad in [0, MAX_THREADS + 1] {
        let want = format!("threads must be from 1 to {MAX_THREADS}, got {bad}");
        assert_eq!(argument(evaluate(&room, &g, &one_step(), Some(bad))), want);
        assert_eq!(
            argument(Batch::new(vec![Arc::clone(&room)], &[env(1)], Some(bad))),
            want
        );
    }
    evaluate(&room, &g, &one_step(), Some(MAX_THREADS)).unwrap();
    Batch::new(vec![room], &[env(1)], Some(MAX_THREADS)).unwrap();
}

#[test]
fn population_at_most_max_population_rows() {
    let room = Room::new(square(1000.0, 1), "t").unwrap();
    let mut g = vec![0.0; MAX_POPULATION * GENOME_SIZE];
    // the edge is accepted: the work starts (and is then cancelled)
    let r = evaluate_interruptible(&room, &g, &one_step(), Some(1), &mut || true);
    assert_eq!(r, Err(Error::Cancelled));
    g.extend([0.0; GENOME_SIZE]);
    assert_eq!(
        evaluate(&room, &g, &one_step(), Some(1)),
        Err(Error::Genome(format!(
            "genomes must have at most {MAX_POPULATION} rows (individuals), got {}",
            MAX_POPULATION + 1
        )))
    );
}

#[test]
fn trials_from_1_to_max_trials_seeds() {
    let room = Arc::new(Room::new(square(1000.0, 1), "t").unwrap());
    let g = vec![0.0; GENOME_SIZE];
    let start = |n: usize| {
        let seeds = (0..n as u64).collect();
        Evaluation::start(Arc::clone(&room), g.clone(), &one_step(), 0, seeds, Some(1))
    };
    for bad in [0, MAX_TRIALS + 1] {
        let e = argument(start(bad));
        assert_eq!(
            e,
            format!("seeds must hold 1 to {MAX_TRIALS} seeds (one per trial), got {bad}")
        );
    }
    let f = start(MAX_TRIALS).unwrap().join(&mut || false).unwrap();
    assert_eq!(f.len(), 1);
}

#[test]
fn steps_from_1_to_max_steps() {
    let room = Arc::new(Room::new(square(1000.0, 1), "t").unwrap());
    for bad in [0, MAX_STEPS + 1] {
        let e = argument(Batch::new(vec![Arc::clone(&room)], &[env(bad)], None));
        assert_eq!(e, format!("steps must be from 1 to {MAX_STEPS}, got {bad}"));
        let opts = RolloutOptions {
            steps: bad,
            ..RolloutOptions::default()
        };
        argument(evaluate(&room, &[0.0; GENOME_SIZE], &opts, Some(1)));
    }
    Batch::new(vec![room], &[env(MAX_STEPS)], None).unwrap();
}

#[test]
fn environments_from_1_to_max_envs() {
    let room = Arc::new(Room::new(square(1000.0, 1), "t").unwrap());
    let rooms = vec![room];
    for bad in [0, MAX_ENVS + 1] {
        let e = argument(Batch::new(rooms.clone(), &vec![env(1); bad], None));
        assert_eq!(
            e,
            format!("a batch needs 1 to {MAX_ENVS} environments, got {bad}")
        );
    }
    Batch::new(rooms, &vec![env(1); MAX_ENVS], None).unwrap();
}

#[test]
fn room_size_from_min_size_to_max_size() {
    for ok in [MIN_SIZE, MAX_SIZE] {
        Room::new(square(ok, 1), "t").unwrap();
    }
    for bad in [down(MIN_SIZE), up(MAX_SIZE)] {
        let e = room_error(Room::new(square(bad, 1), "t"));
        assert!(
            e.starts_with("t: size: expected a side from 110 to 30000 mm"),
            "{e}"
        );
    }
}

#[test]
fn zones_from_1_to_max_zones_each_at_least_min_zone_side_wide() {
    let side = MIN_ZONE_SIDE * MAX_ZONES as f64;
    Room::new(square(side, MAX_ZONES), "t").unwrap();
    let e = room_error(Room::new(square(side, MAX_ZONES + 1), "t"));
    assert!(
        e.contains("zones: expected 1..=1000 zones per side, got 1001"),
        "{e}"
    );
    let e = room_error(Room::new(square(side, 0), "t"));
    assert!(e.contains("got 0"), "{e}");
    let e = room_error(Room::new(square(down(side), MAX_ZONES), "t"));
    assert!(e.contains("less than the 2.5 mm a zone may be"), "{e}");
}

#[test]
fn walls_and_obstacles_at_most_max_walls_and_max_obstacles() {
    // short walls and small obstacles along the top of a 2750 mm room, clear of the start
    let wall = |i: usize| {
        let x = 10.0 + 2.7 * i as f64;
        [x, 2600.0, x, 2700.0]
    };
    let obstacle = |i: usize| [10.0 + 2.7 * i as f64, 2400.0, 1.0];
    let spec = |walls: usize, obstacles: usize| RoomSpec {
        walls: (0..walls).map(wall).collect(),
        obstacles: (0..obstacles).map(obstacle).collect(),
        ..RoomSpec::default()
    };
    Room::new(spec(MAX_WALLS, MAX_OBSTACLES), "t").unwrap();
    let e = room_error(Room::new(spec(MAX_WALLS + 1, 0), "t"));
    assert!(
        e.contains("walls: 1001 entries, more than the 1000 allowed"),
        "{e}"
    );
    let e = room_error(Room::new(spec(0, MAX_OBSTACLES + 1), "t"));
    assert!(
        e.contains("obstacles: 1001 entries, more than the 1000 allowed"),
        "{e}"
    );
    // the file format refuses them as it reads
    let text = room_file::write(&spec(MAX_WALLS + 1, 0));
    let e = room_error(room_file::parse(&text, "t"));
    assert!(e.contains("walls: 1001 entries"), "{e}");
}

#[test]
fn a_room_file_at_most_max_file_bytes() {
    let head = "schema = 1\n#";
    let file = |n: usize| format!("{head}{}", "x".repeat(n - head.len()));
    room_file::parse(&file(MAX_FILE_BYTES), "t").unwrap();
    let e = room_error(room_file::parse(&file(MAX_FILE_BYTES + 1), "t"));
    assert!(
        e.contains("more than the 1048576 bytes a room file may have"),
        "{e}"
    );
}

fn model(radius: f64, step: f64, lattice: f64) -> Model {
    let mut m = Model::default();
    m.robot.radius = radius;
    m.robot.step = step;
    m.lattice = lattice;
    m
}

#[test]
fn robot_radius_from_min_radius_to_max_radius_and_size_over_max_lines() {
    let with = |spec: RoomSpec, r: f64| Room::with_model(spec, "t", model(r, 55.0, 2.5));
    Room::with_model(square(MIN_SIZE, 1), "t", model(MIN_RADIUS, 1.0, 2.5)).unwrap();
    with(square(2750.0, 50), MAX_RADIUS).unwrap();
    for bad in [down(MIN_RADIUS), up(MAX_RADIUS), f64::NAN] {
        let e = argument(with(square(2750.0, 50), bad));
        assert!(
            e.starts_with("model: robot radius must be from 1 to 1000 mm"),
            "{e}"
        );
    }
    // the radius bounds Z_max's scan lines per axis: at least size / MAX_LINES
    let size = 10.0 * MAX_LINES as f64;
    let r = with(square(size, 50), 10.0).unwrap();
    assert!(r.reachability().spacing >= size / MAX_LINES as f64);
    let e = argument(with(square(size, 50), down(10.0)));
    assert!(
        e.contains("is below the 10 mm (size / 1100) a 11000 mm room needs"),
        "{e}"
    );
}

#[test]
fn robot_step_and_lattice_positive_and_at_most_their_maxima() {
    let with = |step: f64, lattice: f64| {
        Room::with_model(square(2750.0, 50), "t", model(27.5, step, lattice))
    };
    with(MAX_STEP, MAX_LATTICE).unwrap();
    for bad in [0.0, up(MAX_STEP), f64::INFINITY] {
        let e = argument(with(bad, 2.5));
        assert!(
            e.starts_with("model: robot step must be in (0, 1000] mm"),
            "{e}"
        );
    }
    for bad in [0.0, up(MAX_LATTICE), f64::NAN] {
        let e = argument(with(55.0, bad));
        assert!(
            e.starts_with("model: lattice must be in (0, 1000] mm"),
            "{e}"
        );
    }
}
