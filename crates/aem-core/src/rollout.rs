//! Episodes: each step reads the sensors, asks the controller, acts and marks zones.

use crate::controller::Controller;
use crate::error::{Error, Result};
use crate::fitness::FitnessRule;
use crate::rng::{Stream, StreamRng};
use crate::robot::{Action, HEADINGS, Robot};
use crate::room::{Clearance, Room};
use crate::sensor::{NoiseModel, SENSORS};
use crate::zones::ZoneState;
use parry2d_f64::math::Vector;

/// Longest episode accepted, steps.
pub const MAX_STEPS: usize = 1_000_000;

/// Version of the simulated model: raised whenever a change makes the same seed give other
/// results (1: the first release; 2: contacts decided by one tolerance; 3: Z_max from the
/// exact free set, so that it counts the zones reachable only at contact). A run records
/// it; resuming a run made under another model version is refused.
pub const MODEL_VERSION: u32 = 3;

/// How to run an episode.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RolloutOptions {
    /// Steps (actions) in the episode.
    pub steps: usize,
    /// Run seed; with `index` it keys the episode's random streams.
    pub seed: u64,
    /// Individual index within the population.
    pub index: u64,
    /// Whether the sensors are noisy.
    pub noise: bool,
    /// How the noise enters a reading (when `noise` is on).
    pub noise_model: NoiseModel,
    /// Which zones count as visited and what Z_max is.
    pub fitness: FitnessRule,
}

impl Default for RolloutOptions {
    fn default() -> Self {
        RolloutOptions {
            steps: 1000,
            seed: 0,
            index: 0,
            noise: true,
            noise_model: NoiseModel::default(),
            fitness: FitnessRule::default(),
        }
    }
}

/// How well an episode explored: fitness `f = Z_v / Z_max` under `rule`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The fitness rule the zones were counted by.
    pub rule: FitnessRule,
    /// Z_v, visited zones.
    pub visited: usize,
    /// Z_max under the rule for the episode's length.
    pub max_zones: usize,
    /// `visited / max_zones`.
    pub fitness: f64,
}

/// What happened in each step of a recorded episode.
#[derive(Debug, Clone, Default)]
pub struct Trace {
    /// `[x, y, heading]` before each step and after the last (steps + 1 rows).
    pub poses: Vec<[f64; 3]>,
    /// The action of each step (0..=3).
    pub actions: Vec<u8>,
    /// The readings each action was chosen from.
    pub sensors: Vec<[f64; SENSORS]>,
}

/// A recorded episode.
#[derive(Debug, Clone)]
pub struct Episode {
    /// Per-step record.
    pub trace: Trace,
    /// Final zone map and first-visit steps.
    pub zones: ZoneState,
    /// The score.
    pub outcome: Outcome,
}

/// The episode's start pose after checking the options: `steps` in `1..=MAX_STEPS`, and a
/// given `start` clear of every shape ([`Room::check_pose`]).
fn check(room: &Room, opts: &RolloutOptions, start: Option<[f64; 3]>) -> Result<[f64; 3]> {
    if opts.steps == 0 || opts.steps > MAX_STEPS {
        return Err(Error::argument(format!(
            "steps must be from 1 to {MAX_STEPS}, got {}",
            opts.steps
        )));
    }
    match start {
        None => Ok(room.spec().start),
        Some(s) => room.check_pose("start", s, Clearance::Start),
    }
}

/// What the rollout knows about the robot's current position, per lattice heading: a robot
/// that is blocked or turning in place (most steps of evolved controllers) re-uses it.
///
/// - the noise-free readings ([`SensorArray::raw`]) and how many noise draws they take;
/// - whether the controller's action is the same for every noise draw
///   ([`Controller::act_in_box`] over [`SensorArray::bounds`]), worked out on the first
///   re-use: then a step that records nothing skips the readings and the controller, and
///   only advances the noise stream by the draws (the results are the same bit for bit);
/// - the forward move's travel ([`Geometry::sweep`] depends on the pose alone).
///
/// [`SensorArray::raw`]: crate::sensor::SensorArray::raw
/// [`SensorArray::bounds`]: crate::sensor::SensorArray::bounds
/// [`Geometry::sweep`]: crate::geometry::Geometry::sweep
struct PoseCache {
    at: Vector,
    /// Bit `k`: heading `k`'s entry holds this position's readings.
    valid: u16,
    entries: [Entry; HEADINGS],
}

#[derive(Clone, Copy)]
struct Entry {
    raw: [f64; SENSORS],
    draws: u64,
    decision: Decision,
    /// The forward travel, mm; NaN until a forward move from here is swept.
    travel: f64,
}

/// What is known of the controller's action over every noise draw at one pose.
#[derive(Clone, Copy, PartialEq)]
enum Decision {
    /// The readings were used once: not worked out yet.
    Unknown,
    /// The action may depend on the draws.
    Open,
    /// The action for every draw.
    Fixed(Action),
}

impl PoseCache {
    fn new(at: Vector) -> Self {
        let empty = Entry {
            raw: [0.0; SENSORS],
            draws: 0,
            decision: Decision::Unknown,
            travel: f64::NAN,
        };
        PoseCache {
            at,
            valid: 0,
            entries: [empty; HEADINGS],
        }
    }

    /// The entry of the robot's pose; `fresh` when its readings were just computed.
    #[inline]
    fn get(
        &mut self,
        robot: &Robot,
        compute: impl FnOnce(&mut [f64; SENSORS]),
    ) -> (&mut Entry, bool) {
        let c = robot.centre();
        if c != self.at {
            self.at = c;
            self.valid = 0;
        }
        let k = robot.heading_index();
        let e = &mut self.entries[k];
        let fresh = self.valid & (1 << k) == 0;
        if fresh {
            compute(&mut e.raw);
            e.decision = Decision::Unknown;
            e.travel = f64::NAN;
            self.valid |= 1 << k;
        }
        (e, fresh)
    }
}

/// Runs an episode of `controller` in `room`; records it when `trace` is given.
pub fn simulate<C: Controller>(
    room: &Room,
    controller: &mut C,
    opts: &RolloutOptions,
    start: Option<[f64; 3]>,
    mut trace: Option<&mut Trace>,
) -> Result<(Outcome, ZoneState)> {
    let [x, y, h] = check(room, opts, start)?;
    let geometry = room.geometry();
    let sensors = room.sensors();
    let grid = room.grid();
    let spec = &room.model().robot;
    let mut noise = StreamRng::new(opts.seed, opts.index, Stream::SensorNoise);
    let mut own = StreamRng::new(opts.seed, opts.index, Stream::Controller);
    let mut robot = Robot::new(x, y, h);
    let rule = opts.fitness;
    let mut zones = ZoneState::new(room.base_map(rule));
    let c = robot.centre();
    rule.mark(&mut zones, grid, c, c, spec.radius, 0);
    // Z_max is what the robot can reach from the room's start; a `start` elsewhere may
    // lie in a part of the room cut off from it
    #[cfg(debug_assertions)]
    let from_room_start = start.is_none_or(|s| s == room.spec().start);
    #[cfg(debug_assertions)]
    if from_room_start {
        assert_reachable(room, rule, c, c, 0);
    }
    if let Some(t) = trace.as_deref_mut() {
        t.poses.reserve(opts.steps + 1);
        t.actions.reserve(opts.steps);
        t.sensors.reserve(opts.steps);
    }
    let mut readings = [0.0; SENSORS];
    let mut cache = PoseCache::new(robot.centre());
    let noise_model = opts.noise.then_some(opts.noise_model);
    for step in 1..=opts.steps {
        let (entry, fresh) = cache.get(&robot, |out| sensors.raw(geometry, robot.pose(), out));
        if !fresh && entry.decision == Decision::Unknown && trace.is_none() {
            let (lo, hi, draws) = sensors.bounds(&entry.raw, noise_model);
            entry.draws = draws;
            entry.decision = controller
                .act_in_box(&lo, &hi)
                .map_or(Decision::Open, Decision::Fixed);
        }
        let action = match entry.decision {
            Decision::Fixed(action) if trace.is_none() => {
                #[cfg(debug_assertions)]
                {
                    // the skipped readings would have given the same action
                    let mut rng = noise.clone();
                    let rng = noise_model.map(|m| (&mut rng, m));
                    sensors.finish(&entry.raw, rng, &mut readings);
                    let exact = controller.act(&readings, &mut own.clone());
                    assert_eq!(exact, action, "step {step}: readings {readings:?}");
                }
                noise.skip(entry.draws);
                action
            }
            _ => {
                let rng = opts.noise.then_some((&mut noise, opts.noise_model));
                sensors.finish(&entry.raw, rng, &mut readings);
                controller.act(&readings, &mut own)
            }
        };
        if let Some(t) = trace.as_deref_mut() {
            t.poses.push(robot.state());
            t.actions.push(action as u8);
            t.sensors.push(readings);
        }
        let (p0, p1) = robot.act_with(action, |centre, dir| {
            if entry.travel.is_nan() {
                entry.travel = geometry.sweep(centre, dir, spec.step);
            }
            entry.travel
        });
        if p0 != p1 {
            rule.mark(&mut zones, grid, p0, p1, spec.radius, step as i32);
            #[cfg(debug_assertions)]
            if from_room_start {
                assert_reachable(room, rule, p0, p1, step);
            }
        }
    }
    if let Some(t) = trace {
        t.poses.push(robot.state());
    }
    let max_zones = room.max_zones_for(rule, opts.steps);
    let outcome = Outcome {
        rule,
        visited: zones.visited,
        max_zones,
        fitness: zones.visited as f64 / max_zones.max(1) as f64,
    };
    Ok((outcome, zones))
}

/// Debug builds, episodes from the room's start: every zone the robot's body overlaps on
/// the move from `p0` to `p1` (footprint rule) or its centre ends in (centre rule) is one
/// the rule's map calls reachable — Z_max never misses a zone the robot reaches
/// ([`crate::reach`]).
#[cfg(debug_assertions)]
fn assert_reachable(room: &Room, rule: FitnessRule, p0: Vector, p1: Vector, step: usize) {
    let (map, grid) = (room.base_map(rule), room.grid());
    let check = |z: usize| {
        assert!(
            map[z] != crate::zones::UNREACHABLE,
            "{}: step {step}: the robot moving from {p0:?} to {p1:?} reaches zone ({}, {}), \
             which the {rule} map calls unreachable",
            room.source(),
            z % grid.n,
            z / grid.n
        );
    };
    match rule {
        FitnessRule::Footprint => {
            grid.for_each_swept(p0, p1, room.model().robot.radius, check);
        }
        FitnessRule::Centre => check(grid.zone_of(p1)),
    }
}

/// Runs and records an episode.
pub fn rollout<C: Controller>(
    room: &Room,
    controller: &mut C,
    opts: &RolloutOptions,
    start: Option<[f64; 3]>,
) -> Result<Episode> {
    let mut trace = Trace::default();
    let (outcome, zones) = simulate(room, controller, opts, start, Some(&mut trace))?;
    Ok(Episode {
        trace,
        zones,
        outcome,
    })
}

/// The readings of the sensors of a robot at `pose` (`[x, y, heading]`), a pose the robot
/// can take: in the room, overlapping no shape by more than the contact tolerance (else an
/// [`Error::Argument`] naming the pose); with
/// `noise = Some((seed, model))`, noisy with the `(seed, index 0)` sensor stream (the stream
/// of the first step of individual 0's episode) under `model`.
pub fn sense(
    room: &Room,
    pose: [f64; 3],
    noise: Option<(u64, NoiseModel)>,
) -> Result<[f64; SENSORS]> {
    let pose = room.check_pose("pose", pose, Clearance::Contact)?;
    let iso = nalgebra::Isometry2::new(nalgebra::Vector2::new(pose[0], pose[1]), pose[2]);
    let mut rng = noise.map(|(seed, model)| (StreamRng::new(seed, 0, Stream::SensorNoise), model));
    let noise = rng.as_mut().map(|(r, model)| (r, *model));
    let mut out = [0.0; SENSORS];
    room.sensors().read(room.geometry(), &iso, noise, &mut out);
    Ok(out)
}
