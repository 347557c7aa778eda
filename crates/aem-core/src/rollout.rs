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
#[derive(Debug, Clone)]
struct PoseCache {
    at: Vector,
    /// Bit `k`: heading `k`'s entry holds this position's readings.
    valid: u16,
    entries: [Entry; HEADINGS],
}

#[derive(Debug, Clone, Copy)]
struct Entry {
    raw: [f64; SENSORS],
    draws: u64,
    decision: Decision,
    /// The forward travel, mm; NaN until a forward move from here is swept.
    travel: f64,
}

/// What is known of the controller's action over every noise draw at one pose.
#[derive(Debug, Clone, Copy, PartialEq)]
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

    /// The entry of the robot's pose, which [`PoseCache::get`] filled for this step.
    #[inline(always)]
    fn current(&mut self, robot: &Robot) -> &mut Entry {
        debug_assert!(self.at == robot.centre() && self.valid & (1 << robot.heading_index()) != 0);
        &mut self.entries[robot.heading_index()]
    }
}

/// One episode in progress — the robot, its zones, its two random streams and the pose
/// cache — advanced one step at a time: the one step path of [`simulate`] and of the
/// batched stepper ([`crate::batch`]).
///
/// A step is [`EpisodeState::step`] (a controller inside the simulator: readings, action,
/// move) or, for a controller outside it, [`EpisodeState::sense`] (the readings, drawing
/// the step's noise) and then [`EpisodeState::act`] (the move); both make the move with the
/// same code. Every method takes the room the state was started in ([`EpisodeState::new`]).
#[derive(Debug, Clone)]
pub(crate) struct EpisodeState {
    body: Body,
    cache: PoseCache,
}

/// Everything of an episode but the pose cache (so that a step can hold a cache entry
/// while it moves the robot).
#[derive(Debug, Clone)]
struct Body {
    robot: Robot,
    zones: ZoneState,
    noise: StreamRng,
    own: StreamRng,
    rule: FitnessRule,
    noise_model: Option<NoiseModel>,
    steps: usize,
    /// Debug builds check that every reached zone is one Z_max counts, which holds for
    /// episodes from the room's start only: a `start` elsewhere may lie in a part of the
    /// room cut off from it.
    #[cfg(debug_assertions)]
    from_room_start: bool,
}

impl Body {
    /// The readings of the cached raw ones, drawing the step's noise.
    #[inline(always)]
    fn finish(&mut self, room: &Room, entry: &Entry, out: &mut [f64; SENSORS]) {
        let rng = self.noise_model.map(|m| (&mut self.noise, m));
        room.sensors().finish(&entry.raw, rng, out);
    }

    /// Performs `action` as the next step from the pose of `entry`, marking zones.
    #[inline(always)]
    fn act(&mut self, room: &Room, action: Action, entry: &mut Entry) {
        self.steps += 1;
        let (geometry, spec) = (room.geometry(), &room.model().robot);
        let (p0, p1) = self.robot.act_with(action, |centre, dir| {
            if entry.travel.is_nan() {
                entry.travel = geometry.sweep(centre, dir, spec.step);
            }
            entry.travel
        });
        if p0 != p1 {
            let step = self.steps as i32;
            self.rule
                .mark(&mut self.zones, room.grid(), p0, p1, spec.radius, step);
            #[cfg(debug_assertions)]
            if self.from_room_start {
                assert_reachable(room, self.rule, p0, p1, self.steps);
            }
        }
    }
}

impl EpisodeState {
    /// The state before the first step of an episode in `room` under `opts` (its `steps`
    /// are checked, not kept), from `start` (default: the room's start); the start pose's
    /// zones are marked visited at step 0.
    pub(crate) fn new(
        room: &Room,
        opts: &RolloutOptions,
        start: Option<[f64; 3]>,
    ) -> Result<EpisodeState> {
        let [x, y, h] = check(room, opts, start)?;
        let robot = Robot::new(x, y, h);
        let rule = opts.fitness;
        let mut zones = ZoneState::new(room.base_map(rule));
        let c = robot.centre();
        rule.mark(&mut zones, room.grid(), c, c, room.model().robot.radius, 0);
        #[cfg(debug_assertions)]
        let from_room_start = start.is_none_or(|s| s == room.spec().start);
        #[cfg(debug_assertions)]
        if from_room_start {
            assert_reachable(room, rule, c, c, 0);
        }
        let body = Body {
            robot,
            zones,
            noise: StreamRng::new(opts.seed, opts.index, Stream::SensorNoise),
            own: StreamRng::new(opts.seed, opts.index, Stream::Controller),
            rule,
            noise_model: opts.noise.then_some(opts.noise_model),
            steps: 0,
            #[cfg(debug_assertions)]
            from_room_start,
        };
        Ok(EpisodeState {
            body,
            cache: PoseCache::new(c),
        })
    }

    /// One step of `controller`: the readings at the current pose (written to `readings`,
    /// drawing the step's noise), its action (returned), the move. With `shortcut`, a robot
    /// that re-uses a pose whose action the controller proves for every noise draw gets
    /// that action without the readings (`readings` is left as it is) and the noise stream
    /// skips their draws — the same episode bit for bit, for a caller recording no readings.
    #[inline(always)]
    pub(crate) fn step<C: Controller>(
        &mut self,
        room: &Room,
        controller: &mut C,
        shortcut: bool,
        readings: &mut [f64; SENSORS],
    ) -> Action {
        let (sensors, body) = (room.sensors(), &mut self.body);
        let robot = &body.robot;
        let (entry, fresh) = self
            .cache
            .get(robot, |o| sensors.raw(room.geometry(), robot.pose(), o));
        if shortcut && !fresh && entry.decision == Decision::Unknown {
            let (lo, hi, draws) = sensors.bounds(&entry.raw, body.noise_model);
            entry.draws = draws;
            entry.decision = controller
                .act_in_box(&lo, &hi)
                .map_or(Decision::Open, Decision::Fixed);
        }
        let action = match entry.decision {
            Decision::Fixed(action) if shortcut => {
                #[cfg(debug_assertions)]
                {
                    // the skipped readings would have given the same action
                    let mut probe = body.clone();
                    probe.finish(room, entry, readings);
                    let exact = controller.act(readings, &mut probe.own);
                    let step = body.steps + 1;
                    assert_eq!(exact, action, "step {step}: readings {readings:?}");
                }
                body.noise.skip(entry.draws);
                action
            }
            _ => {
                body.finish(room, entry, readings);
                controller.act(readings, &mut body.own)
            }
        };
        body.act(room, action, entry);
        action
    }

    /// Writes the readings at the current pose into `out`, drawing the next step's sensor
    /// noise (once per step, before [`EpisodeState::act`]).
    #[inline(always)]
    pub(crate) fn sense(&mut self, room: &Room, out: &mut [f64; SENSORS]) {
        let (sensors, body) = (room.sensors(), &mut self.body);
        let robot = &body.robot;
        let (entry, _) = self
            .cache
            .get(robot, |o| sensors.raw(room.geometry(), robot.pose(), o));
        body.finish(room, entry, out);
    }

    /// Performs `action` as the next step (after [`EpisodeState::sense`] at this pose).
    #[inline(always)]
    pub(crate) fn act(&mut self, room: &Room, action: Action) {
        let entry = self.cache.current(&self.body.robot);
        self.body.act(room, action, entry);
    }

    /// The robot.
    pub(crate) fn robot(&self) -> &Robot {
        &self.body.robot
    }

    /// The zone map so far.
    pub(crate) fn zones(&self) -> &ZoneState {
        &self.body.zones
    }

    /// Steps taken.
    pub(crate) fn steps(&self) -> usize {
        self.body.steps
    }

    /// The score after `steps` steps: Z_v so far over the Z_max of an episode of `steps`.
    pub(crate) fn outcome(&self, room: &Room, steps: usize) -> Outcome {
        let (rule, visited) = (self.body.rule, self.body.zones.visited);
        let max_zones = room.max_zones_for(rule, steps);
        Outcome {
            rule,
            visited,
            max_zones,
            fitness: visited as f64 / max_zones.max(1) as f64,
        }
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
    let mut ep = EpisodeState::new(room, opts, start)?;
    if let Some(t) = trace.as_deref_mut() {
        t.poses.reserve(opts.steps + 1);
        t.actions.reserve(opts.steps);
        t.sensors.reserve(opts.steps);
        t.poses.push(ep.robot().state());
    }
    let shortcut = trace.is_none();
    let mut readings = [0.0; SENSORS];
    for _ in 0..opts.steps {
        let action = ep.step(room, controller, shortcut, &mut readings);
        if let Some(t) = trace.as_deref_mut() {
            t.actions.push(action as u8);
            t.sensors.push(readings);
            t.poses.push(ep.robot().state());
        }
    }
    let outcome = ep.outcome(room, opts.steps);
    Ok((outcome, ep.body.zones))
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
