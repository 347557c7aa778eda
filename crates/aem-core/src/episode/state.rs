//! One episode in progress ([`EpisodeState`]): the one step path of every episode.

use super::options::{RolloutOptions, check};
use super::pose_cache::{Decision, Entry, PoseCache};
use super::trace::Outcome;
use crate::controller::Controller;
use crate::error::Result;
use crate::fitness::FitnessRule;
use crate::rng::{Stream, StreamRng};
use crate::robot::{Action, Robot};
use crate::room::Room;
use crate::sensor::{NoiseModel, SENSORS};
use crate::zones::ZoneState;
#[cfg(debug_assertions)]
use parry2d_f64::math::Vector;

/// One episode in progress — the robot, its zones, its two random streams and the pose
/// cache — advanced one step at a time: the one step path of [`simulate`](super::simulate) and of the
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

    /// The zone map, the episode over.
    pub(crate) fn into_zones(self) -> ZoneState {
        self.body.zones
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
