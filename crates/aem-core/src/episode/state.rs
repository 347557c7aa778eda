//! One episode in progress ([`EpisodeState`]): the one step path of every episode.

use super::memo::RawMemo;
use super::noise_tree::{NoiseTree, Readings};
use super::options::{RolloutOptions, check};
use super::pose_cache::{Decision, Entry, PoseCache};
use super::reader::Reader;
use super::trace::Outcome;
use super::zero_bound::ZeroBound;
use crate::controller::{ANY_ACTION, ActionSet, BoxProof, Controller};
use crate::error::Result;
use crate::fitness::FitnessRule;
use crate::motion::Contacts;
use crate::rng::{Stream, StreamRng};
use crate::robot::{Action, HEADINGS, Robot};
use crate::room::Room;
use crate::sensor::{LevelBox, NoiseModel, SENSORS, SensorArray};
use crate::zones::ZoneState;
#[cfg(debug_assertions)]
use parry2d_f64::math::Vector;

mod exact;
use exact::Actuators;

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
    /// The noise tree of the all-zero readings (under `additive-all`, every pose that sees
    /// nothing), and their box; kept for the episode.
    zero: NoiseTree,
    zero_box: Option<LevelBox>,
    /// Which noise trees are used.
    trees: Trees,
    /// How poses are read: the sensors, turned rays, the lent memo.
    reader: Reader,
    /// The actions the controller may take at any all-zero pose (the zero box), once asked.
    zero_may: Option<ActionSet>,
    /// The zero box's linear bound: the steps the zero tree leaves open try it first.
    zero_bound: ZeroBound,
    /// Consecutive steps, up to the last, that left the robot where it was.
    idle: u16,
    /// The robot can never leave its position ([`EpisodeState::settled`]).
    trapped: bool,
}

/// Which noise trees an episode uses (else only whole-box proofs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Trees {
    /// The all-zero readings' tree: its node budget, 0 for none ([`ZERO_TREE_NODES`] by
    /// default: its root only).
    pub(crate) zero: usize,
    /// Each re-used pose's tree when its whole box is not proven (off by default: with the
    /// bounds of [`Controller::prove_box`] the trees of single poses cost more than they
    /// save on the bench populations, docs/speed.md).
    pub(crate) pose: bool,
}

/// Most nodes of the noise trees of one position (all its headings).
const POSE_TREE_NODES: usize = 24;
/// Steps the robot stays put between two checks of whether it is trapped.
const TRAP_CHECK: u16 = 16;
/// Most nodes of the all-zero readings' noise tree by default: 1, its root alone (the whole
/// box proven or not, once per episode). Each node is a box proof, and the tree is built per
/// episode, most of which are short: 64, 24, 8 and 4 nodes measured slower (docs/speed.md
/// rounds 3 and 5); tests give it more, to check its splits.
const ZERO_TREE_NODES: usize = 1;

/// A step's readings as a [`NoiseTree`] walk asks for them: each level computed from its
/// own draw, looked at without drawing the others.
struct StepReadings<'a> {
    sensors: &'a SensorArray,
    raw: &'a [f64; SENSORS],
    noise: Option<(&'a StreamRng, NoiseModel)>,
    draw_at: [u8; SENSORS],
    known: u8,
    levels: [u16; SENSORS],
}

impl Readings for StepReadings<'_> {
    #[inline]
    fn level(&mut self, i: usize) -> u16 {
        if self.known & (1 << i) == 0 {
            self.known |= 1 << i;
            self.levels[i] = self
                .sensors
                .noisy_level(self.raw[i], self.noise, self.draw_at[i]);
        }
        self.levels[i]
    }

    fn value(&self, q: u16) -> f64 {
        self.sensors.value(q)
    }

    fn split_at(&self, i: usize, lo: u16, hi: u16) -> u16 {
        let model = self.noise.map_or(NoiseModel::Additive, |(_, m)| m);
        self.sensors.split_level(self.raw[i], model, lo, hi)
    }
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
    contacts: Contacts,
    /// The actuator noise's streams (`actuator_noise > 0`: every step takes the exact
    /// path of [`exact`], off the heading lattice and without the pose cache).
    actuators: Option<Actuators>,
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
        if action == Action::Forward && self.contacts == Contacts::Slide {
            self.slide(room, room.model().robot.step);
            return;
        }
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
        Self::with_memo(room, opts, start, None)
    }

    /// [`EpisodeState::new`], lent `memo` if given: an evaluation's episode, which takes
    /// its readings, turned rays and start lattice through the memo (kept there for the
    /// thread's next episodes) and keeps no first visits ([`ZoneState::untimed`]: an
    /// evaluation keeps only the score).
    pub(crate) fn with_memo(
        room: &Room,
        opts: &RolloutOptions,
        start: Option<[f64; 3]>,
        mut memo: Option<Box<RawMemo>>,
    ) -> Result<EpisodeState> {
        let [x, y, h] = check(room, opts, start)?;
        let heading = opts.start_heading.heading(h, opts.seed, opts.index);
        let rule = opts.fitness;
        let (robot, mut zones) = match memo.as_deref_mut() {
            Some(m) => (
                Robot::on(m.lattice(heading), x, y),
                ZoneState::untimed(room.base_map(rule)),
            ),
            None => (
                Robot::new(x, y, heading),
                ZoneState::new(room.base_map(rule)),
            ),
        };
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
            contacts: opts.contacts,
            actuators: Actuators::new(opts),
            steps: 0,
            #[cfg(debug_assertions)]
            from_room_start,
        };
        let zero_box = match body.noise_model {
            Some(m @ NoiseModel::AdditiveAll) => room.sensors().level_box(&[0.0; SENSORS], Some(m)),
            _ => None,
        };
        Ok(EpisodeState {
            body,
            cache: PoseCache::new(c),
            zero: NoiseTree::default(),
            zero_box,
            trees: Trees {
                zero: ZERO_TREE_NODES,
                pose: false,
            },
            reader: Reader::new(room, opts.sensor_range, memo),
            zero_may: None,
            zero_bound: ZeroBound::default(),
            idle: 0,
            trapped: false,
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
        if self.body.actuators.is_some() {
            return self.step_exact(room, controller, readings);
        }
        let sensors = room.sensors();
        let EpisodeState {
            body,
            cache,
            zero,
            zero_box,
            trees,
            reader,
            idle,
            zero_bound,
            ..
        } = self;
        let robot = &body.robot;
        let (entry, tree, fresh) = cache.get(robot, |o| reader.read(room, robot, o));
        // an unknown entry: decided by the zero tree, or (once re-used) proven
        if shortcut
            && entry.decision == Decision::Unknown
            && !Self::zero_decision(*zero_box, *trees, zero, entry)
            && !fresh
        {
            Self::prove(sensors, body.noise_model, *trees, entry, tree, controller);
        }
        let proven = match entry.decision {
            Decision::Fixed(action) if shortcut => Some(action),
            Decision::Tree(_) | Decision::Zero if shortcut => {
                let (t, root, budget) = match entry.decision {
                    Decision::Tree(root) => (tree, root, POSE_TREE_NODES),
                    _ => (zero, 0, trees.zero),
                };
                let mut r = StepReadings {
                    sensors,
                    raw: &entry.raw,
                    noise: body.noise_model.map(|m| (&body.noise, m)),
                    draw_at: entry.draw_at,
                    known: 0,
                    levels: [0; SENSORS],
                };
                t.decide(root, &*controller, &mut r, budget)
            }
            _ => None,
        };
        let action = match proven {
            Some(action) => {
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
            None => {
                body.finish(room, entry, readings);
                // an all-zero pose the tree left open: the zero box's linear bound first
                let bound = match (entry.decision, zero_box) {
                    (Decision::Zero, Some(b)) if shortcut => {
                        zero_bound.decide(b, sensors, controller, readings, &body.own)
                    }
                    _ => None,
                };
                bound.unwrap_or_else(|| controller.act(readings, &mut body.own))
            }
        };
        let at = body.robot.centre();
        body.act(room, action, entry);
        if body.robot.centre() != at {
            *idle = 0;
        } else {
            *idle = idle.saturating_add(1);
            if shortcut && *idle % TRAP_CHECK == 0 {
                self.trapped = self.trapped(room, controller);
            }
        }
        action
    }

    /// Under `additive-all`, the pose's all-zero readings are the zero box's: decides the
    /// entry by the episode's tree of that box (rooted on first use); false otherwise.
    #[inline]
    fn zero_decision(
        zero_box: Option<LevelBox>,
        trees: Trees,
        zero: &mut NoiseTree,
        entry: &mut Entry,
    ) -> bool {
        let Some(b) = zero_box.filter(|_| trees.zero > 0 && entry.raw == [0.0; SENSORS]) else {
            return false;
        };
        entry.draws = b.draws;
        entry.draw_at = b.draw_at;
        if zero.len() == 0 {
            zero.root(b.lo, b.hi);
        }
        entry.decision = Decision::Zero;
        true
    }

    /// Whether the robot can never leave its position, whatever the noise draws: the
    /// headings it may reach from here by the actions its controller may take
    /// ([`Controller::may_act`] over each heading's noise box) are all known, and at none
    /// of them may it move forward (the action is not possible, or the move is blocked:
    /// its travel is 0). Then no later step marks a zone. The entries of headings not seen
    /// yet are filled (readings and proofs, as a later step would make them), so this
    /// changes what the cache knows, never an action. Only with the pose cache's lattice
    /// moves and contacts that stop.
    #[cold]
    fn trapped<C: Controller>(&mut self, room: &Room, controller: &C) -> bool {
        if self.body.contacts != Contacts::Stop || self.body.actuators.is_some() {
            return false;
        }
        let home = self.body.robot.heading_index();
        let (mut seen, mut todo, mut n) = (1u16 << home, [home; HEADINGS], 1);
        let mut trapped = true;
        while n > 0 {
            n -= 1;
            let h = todo[n];
            self.body.robot.set_heading(h);
            let may = self.may_act_here(room, controller);
            if may & (1 << Action::Forward as u8) != 0 {
                let (robot, step) = (&self.body.robot, room.model().robot.step);
                let entry = self.cache.current(robot);
                if entry.travel.is_nan() {
                    entry.travel = room
                        .geometry()
                        .sweep(robot.centre(), robot.direction(), step);
                }
                if entry.travel != 0.0 {
                    trapped = false;
                    break;
                }
            }
            for a in [Action::Left, Action::Right, Action::TurnBack] {
                let next = (h + a.turn()) % HEADINGS;
                if may & (1 << a as u8) != 0 && seen & (1 << next) == 0 {
                    seen |= 1 << next;
                    todo[n] = next;
                    n += 1;
                }
            }
        }
        self.body.robot.set_heading(home);
        trapped
    }

    /// The actions the controller may take at the robot's current pose, whatever the
    /// noise draws; fills the pose's cache entry (readings, and the proof) if need be.
    fn may_act_here<C: Controller>(&mut self, room: &Room, controller: &C) -> ActionSet {
        let sensors = room.sensors();
        let EpisodeState {
            body,
            cache,
            zero,
            zero_box,
            trees,
            reader,
            zero_may,
            ..
        } = self;
        let robot = &body.robot;
        let (entry, tree, _) = cache.get(robot, |o| reader.read(room, robot, o));
        if entry.decision == Decision::Unknown
            && !Self::zero_decision(*zero_box, *trees, zero, entry)
        {
            Self::prove(sensors, body.noise_model, *trees, entry, tree, controller);
        }
        match entry.decision {
            Decision::Fixed(a) => 1 << a as u8,
            Decision::Open => entry.may,
            Decision::Zero => *zero_may.get_or_insert_with(|| match zero_box {
                Some(b) => controller.may_act(
                    &b.lo.map(|q| sensors.value(q)),
                    &b.hi.map(|q| sensors.value(q)),
                ),
                None => ANY_ACTION,
            }),
            Decision::Tree(_) | Decision::Unknown => ANY_ACTION,
        }
    }

    /// Lends the episode `memo` for its readings; returns the one it had.
    pub(crate) fn lend(&mut self, memo: Option<Box<RawMemo>>) -> Option<Box<RawMemo>> {
        self.reader.lend(memo)
    }

    /// Whether the episode has settled: the robot can never leave its position, so no
    /// later step changes a zone or the score and a caller that records nothing may stop.
    /// Asked of the pose cache every [`TRAP_CHECK`] steps the robot stays put
    /// ([`EpisodeState::trapped`]), in episodes that take the shortcuts.
    #[inline(always)]
    pub(crate) fn settled(&self) -> bool {
        self.trapped
    }

    /// What is known of the action at a re-used pose: proven for its whole noise box, or
    /// a noise tree over the box (with `trees.pose`), or open.
    /// Sets the entry's decision, and for an open one the actions it may take
    /// ([`Controller::may_act`]).
    #[cold]
    fn prove<C: Controller>(
        sensors: &SensorArray,
        noise: Option<NoiseModel>,
        trees: Trees,
        entry: &mut Entry,
        tree: &mut NoiseTree,
        controller: &C,
    ) {
        let Some(b) = sensors.level_box(&entry.raw, noise) else {
            let (lo, hi, draws) = sensors.bounds(&entry.raw, noise);
            entry.draws = draws;
            entry.may = ANY_ACTION;
            entry.decision = controller
                .act_in_box(&lo, &hi)
                .map_or(Decision::Open, Decision::Fixed);
            return;
        };
        entry.draws = b.draws;
        entry.draw_at = b.draw_at;
        let (lo, hi) = (
            b.lo.map(|q| sensors.value(q)),
            b.hi.map(|q| sensors.value(q)),
        );
        entry.decision = match controller.prove_box(&lo, &hi) {
            BoxProof::Action(action) => Decision::Fixed(action),
            BoxProof::Split(_) if trees.pose && b.draws > 0 && tree.len() + 1 < POSE_TREE_NODES => {
                Decision::Tree(tree.root(b.lo, b.hi))
            }
            _ => {
                entry.may = controller.may_act(&lo, &hi);
                Decision::Open
            }
        };
    }

    /// Which noise trees steps use; with neither, a pose's action is proven for its
    /// whole noise box or not at all, as a check of the trees.
    #[cfg(test)]
    pub(crate) fn set_trees(&mut self, trees: Trees) {
        self.trees = trees;
    }

    /// Writes the readings at the current pose into `out`, drawing the next step's sensor
    /// noise (once per step, before [`EpisodeState::act`]).
    #[inline(always)]
    pub(crate) fn sense(&mut self, room: &Room, out: &mut [f64; SENSORS]) {
        if self.body.actuators.is_some() {
            return self.sense_exact(room, out);
        }
        let (body, reader) = (&mut self.body, &mut self.reader);
        let robot = &body.robot;
        let (entry, _, _) = self.cache.get(robot, |o| reader.read(room, robot, o));
        body.finish(room, entry, out);
    }

    /// Performs `action` as the next step (after [`EpisodeState::sense`] at this pose).
    #[inline(always)]
    pub(crate) fn act(&mut self, room: &Room, action: Action) {
        if self.body.actuators.is_some() {
            return self.body.act_exact(room, action);
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::{GENOME_SIZE, Network};
    use crate::room::Clearance;
    use std::f64::consts::PI;

    /// A network of one hidden unit `h = tanh(Σ_i gain[i] · x_i − bias)` whose outputs are
    /// `h` and `−h`: it turns right when `h > 0` and left when `h < 0` (a `bias` that no
    /// reading meets exactly keeps `h` off 0), so the robot never leaves its position.
    fn turner(gain: [f64; SENSORS], bias: f64) -> Network {
        let mut g = vec![0.0; GENOME_SIZE];
        g[..SENSORS].copy_from_slice(&gain); // W1[0]
        g[40] = -bias; // b1[0]
        g[45] = 1.0; // W2[0][0]
        g[50] = -1.0; // W2[1][0]
        Network::new(&g).unwrap()
    }

    /// The actions of `steps` steps from `pose`, and the noise stream's next draw after
    /// them; with `shortcut` (the pose cache's proofs) and `trees`, or neither.
    fn run(
        room: &Room,
        net: &Network,
        pose: [f64; 3],
        shortcut: bool,
        trees: Trees,
    ) -> (Vec<Action>, u64, EpisodeState) {
        let opts = RolloutOptions {
            steps: 600,
            seed: 3,
            noise_model: NoiseModel::AdditiveAll,
            fitness: FitnessRule::Centre,
            ..RolloutOptions::default()
        };
        let mut ep = EpisodeState::new(room, &opts, Some(pose)).unwrap();
        ep.set_trees(trees);
        let mut net = net.clone();
        let mut readings = [0.0; SENSORS];
        let actions = (0..opts.steps)
            .map(|_| ep.step(room, &mut net, shortcut, &mut readings))
            .collect();
        let next = ep.body.noise.clone().next_u64();
        (actions, next, ep)
    }

    /// The episode with both noise trees, with whole-box proofs only and with no proofs at
    /// all (every reading computed, as a recorded rollout does) is the same: actions and noise stream; and the tree was
    /// split. Returns the episode with the trees.
    fn same_with_and_without_proofs(room: &Room, net: &Network, pose: [f64; 3]) -> EpisodeState {
        let (both, none) = (
            Trees {
                zero: 64,
                pose: true,
            },
            Trees {
                zero: 0,
                pose: false,
            },
        );
        let (with, next, ep) = run(room, net, pose, true, both);
        let (whole, next_whole, _) = run(room, net, pose, true, none);
        let (plain, next_plain, _) = run(room, net, pose, false, none);
        assert_eq!(with, plain, "trees against no proofs");
        assert_eq!(whole, plain, "whole-box proofs against no proofs");
        assert_eq!((next, next_whole), (next_plain, next_plain));
        for a in [Action::Right, Action::Left] {
            assert!(with.iter().filter(|&&x| x == a).count() > 30, "{a:?} taken");
        }
        assert!(
            !ep.settled(),
            "the action depends on the draws: not settled"
        );
        ep
    }

    /// A network without weights: its outputs are its biases, one action whatever it reads.
    fn constant(action: Action) -> Network {
        let mut g = vec![0.0; GENOME_SIZE];
        let sign = |b: bool| if b { 1.0 } else { -1.0 };
        g[55] = sign(matches!(action, Action::Forward | Action::Right));
        g[56] = sign(matches!(action, Action::Forward | Action::Left));
        Network::new(&g).unwrap()
    }

    /// An open-space pose of room 1 where no sensor sees anything at any heading.
    fn open_pose(room: &Room) -> [f64; 3] {
        (0..20)
            .flat_map(|i| {
                (0..20).map(move |j| {
                    [
                        300.0 + 100.0 * f64::from(i),
                        300.0 + 100.0 * f64::from(j),
                        0.0,
                    ]
                })
            })
            .find(|&p| {
                (0..12).all(|h| {
                    let q = [p[0], p[1], f64::from(h) * PI / 6.0];
                    room.check_pose("pose", q, Clearance::Start).is_ok()
                        && crate::episode::sense(room, q, None).unwrap() == [0.0; SENSORS]
                })
            })
            .expect("a pose in open space")
    }

    /// A network whose output `k` is `bias[k] + sway[k] · h`, `h = tanh(x_1 + x_4 − t)` with
    /// `t` (below 0.1, off the levels) a threshold that the all-zero box's noisy readings
    /// straddle (in open space under `additive-all`, `h` takes either sign by the draw).
    fn swayed(bias: [f64; 2], sway: [f64; 2], t: f64) -> Network {
        let mut g = vec![0.0; GENOME_SIZE];
        (g[1], g[4], g[40]) = (1.0, 1.0, -(t + 0.5 / 1023.0));
        (g[45], g[50], g[55], g[56]) = (sway[0], sway[1], bias[0], bias[1]);
        Network::new(&g).unwrap()
    }

    #[test]
    fn a_robot_whose_turns_depend_on_the_draws_but_that_never_goes_forward_is_trapped() {
        let room = Room::bundled_in("structured", 1).unwrap();
        let pose = open_pose(&room);
        let opts = RolloutOptions {
            steps: 400,
            seed: 9,
            noise_model: NoiseModel::AdditiveAll,
            fitness: FitnessRule::Centre,
            ..RolloutOptions::default()
        };
        let mut readings = [0.0; SENSORS];
        // output 0 always negative, output 1 either sign: Left or TurnBack by the draw
        let mut net = swayed([-10.0, 0.0], [0.0, 1.0], 0.04);
        let mut ep = EpisodeState::new(&room, &opts, Some(pose)).unwrap();
        let at = (1..=opts.steps)
            .find(|_| {
                ep.step(&room, &mut net, true, &mut readings);
                ep.settled()
            })
            .expect("trapped");
        assert_eq!(usize::from(TRAP_CHECK), at, "found at the first check");
        let centre = ep.robot().centre();
        let actions: Vec<Action> = (at..opts.steps)
            .map(|_| {
                let a = ep.step(&room, &mut net, false, &mut readings);
                assert_eq!(ep.robot().centre(), centre);
                a
            })
            .collect();
        for a in [Action::Left, Action::TurnBack] {
            assert!(
                actions.iter().filter(|&&x| x == a).count() > 50,
                "{a:?} taken"
            );
        }
        // output 1 always positive, output 0 mostly negative: Left, and now and then Forward
        // (free in open space): it stays put for many steps, but is never trapped there
        let mut net = swayed([0.0, 10.0], [1.0, 0.0], 0.08);
        let mut ep = EpisodeState::new(&room, &opts, Some(pose)).unwrap();
        let (mut longest, mut run, mut moves) = (0, 0, 0);
        for step in 0..opts.steps {
            let c = ep.robot().centre();
            if crate::episode::sense(&room, ep.robot().state(), None).unwrap() != [0.0; SENSORS] {
                break; // near a wall, where it may well be trapped
            }
            ep.step(&room, &mut net, true, &mut readings);
            assert!(!ep.settled(), "trapped in open space at step {step}");
            (run, moves) = if ep.robot().centre() == c {
                (run + 1, moves)
            } else {
                (0, moves + 1)
            };
            longest = longest.max(run);
        }
        assert!(
            longest >= TRAP_CHECK && moves > 3,
            "stayed {longest} steps at most, moved {moves} times"
        );
    }

    #[test]
    fn an_episode_settles_only_when_no_later_step_changes_anything() {
        let room = Room::bundled_in("structured", 1).unwrap();
        let r = room.model().robot.radius;
        // driving into the left wall (blocked from then on), and spinning in place
        for (action, pose) in [
            (Action::Forward, [r + 40.0, 500.0, PI]),
            (Action::Left, [500.0, 500.0, 0.0]),
        ] {
            for model in NoiseModel::ALL {
                let opts = RolloutOptions {
                    steps: 300,
                    seed: 5,
                    noise_model: model,
                    fitness: FitnessRule::Centre,
                    ..RolloutOptions::default()
                };
                let mut net = constant(action);
                let mut ep = EpisodeState::new(&room, &opts, Some(pose)).unwrap();
                let mut readings = [0.0; SENSORS];
                let settled = (1..=opts.steps).find(|_| {
                    assert_eq!(ep.step(&room, &mut net, true, &mut readings), action);
                    ep.settled()
                });
                let at = settled.unwrap_or_else(|| panic!("{action:?} {model:?} never settled"));
                // a robot turning in place settles after its 12 fresh headings, its first
                // re-use of each, and the 13 steps of the rule; one at the wall soon after
                assert!(at <= 80, "{action:?} {model:?}: settled at step {at}");
                // every later step, with every reading computed, leaves the zones and the
                // position as they are
                let (centre, visited) = (ep.robot().centre(), ep.zones().visited);
                for step in at..opts.steps {
                    assert_eq!(ep.step(&room, &mut net, false, &mut readings), action);
                    assert_eq!(
                        ep.robot().centre(),
                        centre,
                        "{action:?} {model:?} step {step}"
                    );
                    assert_eq!(ep.zones().visited, visited, "{action:?} {model:?}");
                }
                // and the episode that stops there scores what the whole one does
                let (whole, _) =
                    super::super::simulate(&room, &mut net, &opts, Some(pose), None).unwrap();
                assert_eq!(whole.visited, visited, "{action:?} {model:?}");
            }
        }
    }

    #[test]
    fn a_reading_straddling_a_decision_boundary_is_split_on_and_the_episode_is_unchanged() {
        let room = Room::bundled_in("structured", 1).unwrap();
        // a pose facing the left wall whose front-left sensor (2) reads well inside (0, 1):
        // its noise box straddles the network's boundary at that very reading
        let r = room.model().robot.radius;
        let (pose, v) = (0..40)
            .flat_map(|k| {
                (0..8).map(move |g| {
                    [
                        r + 10.0 + 3.0 * f64::from(g),
                        200.0 + 50.0 * f64::from(k),
                        PI,
                    ]
                })
            })
            .filter(|&p| room.check_pose("pose", p, Clearance::Start).is_ok())
            .map(|p| (p, crate::episode::sense(&room, p, None).unwrap()[2]))
            .find(|&(_, v)| (0.3..0.7).contains(&v))
            .expect("a pose near the left wall");
        let mut gain = [0.0; SENSORS];
        gain[2] = 4.0;
        let ep = same_with_and_without_proofs(&room, &turner(gain, 4.0 * (v + 0.5 / 1023.0)), pose);
        assert!(ep.cache.tree.has_split(), "the pose's tree was split");
    }

    #[test]
    fn open_space_readings_straddling_a_boundary_are_split_on_and_the_episode_is_unchanged() {
        let room = Room::bundled_in("structured", 1).unwrap();
        // a pose where no sensor sees anything at any heading: under additive-all each reads
        // 0 to 0.05, and the network turns on whether two of them sum to more than about 0.04
        let pose = (0..20)
            .flat_map(|i| {
                (0..20).map(move |j| {
                    [
                        300.0 + 100.0 * f64::from(i),
                        300.0 + 100.0 * f64::from(j),
                        0.0,
                    ]
                })
            })
            .find(|&p| {
                (0..12).all(|h| {
                    let q = [p[0], p[1], f64::from(h) * PI / 6.0];
                    room.check_pose("pose", q, Clearance::Start).is_ok()
                        && crate::episode::sense(&room, q, None).unwrap() == [0.0; SENSORS]
                })
            })
            .expect("a pose in open space");
        let mut gain = [0.0; SENSORS];
        (gain[1], gain[4]) = (1.0, 1.0);
        let ep = same_with_and_without_proofs(&room, &turner(gain, 0.04 + 0.5 / 1023.0), pose);
        assert!(ep.zero.has_split(), "the all-zero box's tree was split");
    }

    #[test]
    fn open_space_steps_the_zero_box_leaves_open_are_decided_by_the_linear_bound_unchanged() {
        let room = Room::bundled_in("structured", 1).unwrap();
        let pose = open_pose(&room);
        // turns right or left by whether x_1 + x_4 exceeds about 0.04: the zero box (each
        // reading 0 to 0.05) is not proven, and most draws lie far enough from the boundary
        let mut gain = [0.0; SENSORS];
        (gain[1], gain[4]) = (1.0, 1.0);
        let net = turner(gain, 0.04 + 0.5 / 1023.0);
        let root_only = Trees {
            zero: ZERO_TREE_NODES,
            pose: false,
        };
        let (fast, next, ep) = run(&room, &net, pose, true, root_only);
        let (plain, next_plain, _) = run(&room, &net, pose, false, root_only);
        assert_eq!(fast, plain, "the bound's actions are the network's");
        assert_eq!(next, next_plain, "the same draws");
        for a in [Action::Right, Action::Left] {
            assert!(fast.iter().filter(|&&x| x == a).count() > 30, "{a:?} taken");
        }
        assert!(
            ep.zero_bound.steps > 300,
            "{} of 600 steps decided by the bound",
            ep.zero_bound.steps
        );
    }
}
