//! Batched stepping: N robots, each in its own episode (room, fitness reading, noise
//! stream), advanced together by one call per step — the core of the Gymnasium vector
//! environment (`aemrs.gym`), for controllers that live outside the simulator.
//!
//! Each robot runs the step path of [`crate::episode::simulate`] itself (its
//! `EpisodeState`), so stepping robot `i` with a rollout's actions gives that rollout's
//! poses and zones bit for bit, and choosing its actions with the episode's own readings
//! and the 8-5-2 network gives [`crate::rollout()`]'s episode (same seed and index). Its
//! readings are always computed (they are the observation), so the rollout's shortcut for
//! a controller that proves its action without them does not apply. With more than one
//! thread the robots are split into one run per thread.
//!
//! Timing of one robot, as Gymnasium has it: [`Batch::step`] with a reset of robot `i`
//! starts its episode and returns the readings at the start pose (drawing the first
//! step's noise); each later step performs the action, marks zones and returns the
//! readings at the new pose. The reward is the zones first counted in that step over
//! Z_max — the first step also counts the start pose's zones — so an episode's rewards
//! add up to its fitness. An episode is *truncated* after `steps` steps and *terminated*
//! once it has visited all Z_max zones (its fitness is 1 and cannot grow).

use crate::episode::{EpisodeState, Outcome, RolloutOptions};
use crate::error::{Error, Result};
use crate::fitness::FitnessRule;
use crate::parallel::{self, check_threads};
use crate::robot::{Action, ActionIndex};
use crate::room::Room;
use crate::sensor::{NoiseModel, SENSORS};
use crate::zones::ZoneState;
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::{Duration, Instant};

/// Most robots of a batch.
pub const MAX_ENVS: usize = 100_000;

/// Fewest robots per thread: a batch of fewer than twice this steps on the calling thread.
const PER_TASK: usize = 32;

/// How one robot of a batch runs its episodes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EnvSpec {
    /// Index of the robot's room in the batch's rooms (`room_index[i]` in messages).
    pub room: usize,
    /// Steps after which an episode is truncated (1..=[`crate::MAX_STEPS`]); Z_max is that
    /// of an episode of this length.
    pub steps: usize,
    /// Whether the sensors are noisy.
    pub noise: bool,
    /// How the noise enters a reading.
    pub noise_model: NoiseModel,
    /// Which zones count as visited and what Z_max is.
    pub fitness: FitnessRule,
}

/// A request to (re)start robot `env`'s episode with the random streams of `(seed, index)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Reset {
    /// The robot.
    pub env: usize,
    /// Run seed of the episode's streams.
    pub seed: u64,
    /// Individual index of the episode's streams.
    pub index: u64,
}

/// What the last call told about one robot.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct EnvOutput {
    /// The readings at the robot's pose, values in [0, 1].
    pub observation: [f64; SENSORS],
    /// Zones first counted in the step (the first step also counts the start's).
    pub new_zones: usize,
    /// `new_zones / Z_max`.
    pub reward: f64,
    /// Whether the episode has visited all Z_max zones.
    pub terminated: bool,
    /// Whether the episode has made its `steps` steps.
    pub truncated: bool,
}

/// One robot: its spec, its episode (none before the first reset) and its last output.
#[derive(Debug, Clone)]
struct Slot {
    spec: EnvSpec,
    max_zones: usize,
    episode: Option<EpisodeState>,
    /// Zones already paid out as reward in the current episode.
    credited: usize,
    out: EnvOutput,
}

/// What a slot does in a step.
#[derive(Debug, Clone, Copy)]
enum Command {
    Act(Action),
    Reset { seed: u64, index: u64 },
}

impl Slot {
    fn run(&mut self, room: &Room, command: Command) -> Result<()> {
        let out = &mut self.out;
        let episode = match command {
            Command::Reset { seed, index } => {
                let opts = RolloutOptions {
                    steps: self.spec.steps,
                    seed,
                    index,
                    noise: self.spec.noise,
                    noise_model: self.spec.noise_model,
                    fitness: self.spec.fitness,
                    ..RolloutOptions::default()
                };
                self.credited = 0;
                *out = EnvOutput::default();
                self.episode.insert(EpisodeState::new(room, &opts, None)?)
            }
            Command::Act(action) => {
                let Some(episode) = self.episode.as_mut() else {
                    return Err(Error::argument("an episode must be reset before it steps"));
                };
                episode.act(room, action);
                let visited = episode.zones().visited;
                out.new_zones = visited - self.credited;
                out.reward = out.new_zones as f64 / self.max_zones.max(1) as f64;
                self.credited = visited;
                out.terminated = visited >= self.max_zones;
                out.truncated = episode.steps() >= self.spec.steps;
                episode
            }
        };
        episode.sense(room, &mut out.observation);
        Ok(())
    }

    fn ended(&self) -> bool {
        self.out.terminated || self.out.truncated
    }
}

/// A run of consecutive robots, their commands, how stepping them went and when it ended.
struct Part<'a> {
    slots: &'a mut [Slot],
    commands: &'a [Option<Command>],
    result: Result<()>,
    done: Option<Instant>,
}

/// Hands every part of `rest` to the pool of `scope` and works on `first` meanwhile;
/// `pending` counts the parts still running.
fn spread<'s, 'p, W>(
    scope: &rayon::Scope<'s>,
    first: &mut Part<'p>,
    rest: &'s mut [Part<'p>],
    work: &'s W,
    pending: &'s AtomicUsize,
) where
    W: Fn(&mut Part<'p>) + Sync,
    'p: 's,
{
    pending.store(rest.len(), Ordering::Relaxed);
    for part in rest.iter_mut() {
        scope.spawn(move |_| {
            work(part);
            pending.fetch_sub(1, Ordering::Release);
        });
    }
    work(first);
    // the other runs end within microseconds of this one: waiting for them here, rather
    // than asleep at the end of the scope, saves the calling thread a wake-up; yielding,
    // not spinning, so that a pool thread woken on this core can run
    let since = Instant::now();
    while pending.load(Ordering::Acquire) > 0 && since.elapsed() < SPIN {
        std::thread::yield_now();
    }
}

/// Longest the calling thread spins for the other threads' runs before it blocks.
const SPIN: Duration = Duration::from_micros(500);

/// N robots stepped together (see the module doc).
#[derive(Debug)]
pub struct Batch {
    rooms: Vec<Arc<Room>>,
    slots: Vec<Slot>,
    /// `None`: rayon's global pool; `Some(n)`: the calling thread and a kept pool of `n - 1`.
    threads: Option<usize>,
    pool: Option<Arc<rayon::ThreadPool>>,
    /// Robots the calling thread steps itself when the pool shares the work (adapted to
    /// how late the pool's threads start).
    lead: Option<f64>,
}

impl Batch {
    /// A batch of one robot per entry of `envs` in `rooms`, none started yet; `threads`:
    /// `None` steps on rayon's global pool, `Some(n)` (1 to [`parallel::MAX_THREADS`]) on
    /// the calling thread and a kept pool of `n - 1` ([`crate::parallel`], shared with
    /// evaluations of that many threads).
    pub fn new(rooms: Vec<Arc<Room>>, envs: &[EnvSpec], threads: Option<usize>) -> Result<Batch> {
        if envs.is_empty() || envs.len() > MAX_ENVS {
            return Err(Error::argument(format!(
                "a batch needs 1 to {MAX_ENVS} environments, got {}",
                envs.len()
            )));
        }
        let slots = envs
            .iter()
            .enumerate()
            .map(|(i, spec)| {
                let room = rooms.get(spec.room).ok_or_else(|| {
                    Error::argument(format!(
                        "environment {i}: room index {} is out of range for {} rooms \
                         (room_index[{i}])",
                        spec.room,
                        rooms.len()
                    ))
                })?;
                let opts = RolloutOptions {
                    steps: spec.steps,
                    ..RolloutOptions::default()
                };
                // checks steps now rather than at the first reset
                EpisodeState::new(room, &opts, None)?;
                Ok(Slot {
                    spec: *spec,
                    max_zones: room.max_zones_for(spec.fitness, spec.steps),
                    episode: None,
                    credited: 0,
                    out: EnvOutput::default(),
                })
            })
            .collect::<Result<Vec<Slot>>>()?;
        let pool = match threads.map(check_threads).transpose()? {
            Some(n) if n > 1 => Some(parallel::pool(n - 1)?),
            _ => None,
        };
        Ok(Batch {
            rooms,
            slots,
            threads,
            pool,
            lead: None,
        })
    }

    /// Number of robots.
    pub fn len(&self) -> usize {
        self.slots.len()
    }

    /// Whether the batch has no robots (never: [`Batch::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.slots.is_empty()
    }

    /// Robot `env`'s spec.
    pub fn spec(&self, env: usize) -> Option<&EnvSpec> {
        self.slots.get(env).map(|s| &s.spec)
    }

    /// Robot `env`'s Z_max.
    pub fn max_zones(&self, env: usize) -> Option<usize> {
        self.slots.get(env).map(|s| s.max_zones)
    }

    /// (Re)starts the episodes of `resets` only; the other robots and their outputs are
    /// left as they are. Every robot not yet started must be in `resets` (the first call
    /// resets them all), so that every robot has an episode to report afterwards; else an
    /// [`Error::Argument`] and nothing changes.
    pub fn reset(&mut self, resets: &[Reset]) -> Result<()> {
        let mut commands = vec![None; self.len()];
        self.plan_resets(resets, &mut commands)?;
        if let Some(i) = (0..self.len()).find(|&i| commands[i].is_none() && !self.started(i)) {
            return Err(Error::argument(format!(
                "environment {i} has not been reset: a batch's first reset must reset every \
                 environment"
            )));
        }
        self.run(&commands)
    }

    /// One step of every robot: robot `i` performs action `actions[i]` (0..=3, as in
    /// [`Action`]), except the robots of `resets`, which start a new episode instead (their
    /// action is ignored). Every other robot's episode must be running: reset at least once
    /// and not ended. Nothing changes when an argument is refused.
    pub fn step<A: ActionIndex>(&mut self, actions: &[A], resets: &[Reset]) -> Result<()> {
        if actions.len() != self.len() {
            return Err(Error::argument(format!(
                "actions must hold one action per environment ({}), got {}",
                self.len(),
                actions.len()
            )));
        }
        let mut commands = vec![None; self.len()];
        self.plan_resets(resets, &mut commands)?;
        for (i, (c, &a)) in commands.iter_mut().zip(actions).enumerate() {
            if c.is_some() {
                continue;
            }
            let action = a.action().ok_or_else(|| {
                Error::argument(format!("actions[{i}] is {a}, expected 0, 1, 2 or 3"))
            })?;
            let slot = &self.slots[i];
            if !self.started(i) {
                return Err(Error::argument(format!(
                    "environment {i} has not been reset: reset it before stepping"
                )));
            }
            if slot.ended() {
                return Err(Error::argument(format!(
                    "environment {i}'s episode has ended (step {} of {}): reset it before \
                     stepping again",
                    slot.episode.as_ref().map_or(0, EpisodeState::steps),
                    slot.spec.steps
                )));
            }
            *c = Some(Command::Act(action));
        }
        self.run(&commands)
    }

    fn plan_resets(&self, resets: &[Reset], commands: &mut [Option<Command>]) -> Result<()> {
        for r in resets {
            let c = commands.get_mut(r.env).ok_or_else(|| {
                Error::argument(format!(
                    "cannot reset environment {}: the batch has {}",
                    r.env,
                    self.slots.len()
                ))
            })?;
            if c.is_some() {
                return Err(Error::argument(format!(
                    "environment {} is reset twice in one call",
                    r.env
                )));
            }
            *c = Some(Command::Reset {
                seed: r.seed,
                index: r.index,
            });
        }
        Ok(())
    }

    /// Carries out the commands (`None`: leave the robot alone), in parallel for large N.
    ///
    /// The robots are cut into one run of consecutive robots per thread; the calling thread
    /// steps the first run itself while the pool steps the others, so that a step costs
    /// one thread wake-up, not the two of handing all the work to the pool.
    fn run(&mut self, commands: &[Option<Command>]) -> Result<()> {
        let rooms = &self.rooms;
        let one = |(slot, c): (&mut Slot, &Option<Command>)| match c {
            Some(c) => slot.run(&rooms[slot.spec.room], *c),
            None => Ok(()),
        };
        let threads = self.threads.unwrap_or_else(rayon::current_num_threads);
        let n = self.slots.len();
        if threads == 1 || n < 2 * PER_TASK {
            return self.slots.iter_mut().zip(commands).try_for_each(one);
        }
        // the caller's run is `lead` robots, the pool's runs share the rest
        let others = threads.min(n / PER_TASK) - 1;
        let lead = (self.lead.unwrap_or(n as f64 / (others + 1) as f64) as usize)
            .clamp(PER_TASK.min(n), n - others);
        let (head, tail) = self.slots.split_at_mut(lead);
        let (head_commands, tail_commands) = commands.split_at(lead);
        let size = tail.len().div_ceil(others);
        let mut parts: Vec<Part<'_>> = std::iter::once((head, head_commands))
            .chain(tail.chunks_mut(size).zip(tail_commands.chunks(size)))
            .map(|(slots, commands)| Part {
                slots,
                commands,
                result: Ok(()),
                done: None,
            })
            .collect();
        let work = |part: &mut Part<'_>| {
            part.result = part
                .slots
                .iter_mut()
                .zip(part.commands.iter())
                .try_for_each(one);
            part.done = Some(Instant::now());
        };
        let pending = AtomicUsize::new(0);
        let start = Instant::now();
        if let Some((first, rest)) = parts.split_first_mut() {
            let (work, pending) = (&work, &pending);
            // (`threads == 1`, the one case without a pool of its own, returned above)
            match &self.pool {
                Some(pool) => pool.in_place_scope(|s| spread(s, first, rest, work, pending)),
                None => rayon::in_place_scope(|s| spread(s, first, rest, work, pending)),
            }
        }
        // move robots between the caller and the pool so that they end together next time:
        // the pool's threads start late by a wake-up; which thread steps a robot changes
        // nothing in its episode
        let took = |p: &Part<'_>| p.done.map_or(0.0, |d| (d - start).as_secs_f64());
        let mine = took(&parts[0]);
        let theirs = parts[1..].iter().map(took).fold(0.0, f64::max);
        if mine > 0.0 {
            let moved = 0.25 * lead as f64 * (theirs - mine) / mine;
            self.lead = Some((lead as f64 + moved).clamp(1.0, n as f64));
        }
        parts.into_iter().try_for_each(|p| p.result)
    }

    /// What the last call told about each robot, in order; an [`Error::Argument`] before
    /// every robot has been reset (a robot without an episode has nothing to tell).
    pub fn outputs(&self) -> Result<impl ExactSizeIterator<Item = &EnvOutput>> {
        if let Some(i) = (0..self.len()).find(|&i| !self.started(i)) {
            return Err(not_reset(i));
        }
        Ok(self.slots.iter().map(|s| &s.out))
    }

    /// Robot `env`'s current pose `[x, y, heading]`.
    pub fn pose(&self, env: usize) -> Result<[f64; 3]> {
        Ok(self.episode(env)?.0.robot().state())
    }

    /// Robot `env`'s zone map and first-visit steps so far.
    pub fn zones(&self, env: usize) -> Result<&ZoneState> {
        Ok(self.episode(env)?.0.zones())
    }

    /// Robot `env`'s score so far: Z_v over the Z_max of its full episode.
    pub fn outcome(&self, env: usize) -> Result<Outcome> {
        let (episode, slot) = self.episode(env)?;
        Ok(episode.outcome(&self.rooms[slot.spec.room], slot.spec.steps))
    }

    /// Steps robot `env`'s current episode has made.
    pub fn steps(&self, env: usize) -> Result<usize> {
        Ok(self.episode(env)?.0.steps())
    }

    /// Whether robot `env` exists and has been reset.
    fn started(&self, env: usize) -> bool {
        self.slots.get(env).is_some_and(|s| s.episode.is_some())
    }

    /// Robot `env`'s episode: an [`Error::Argument`] for a robot out of range or never
    /// reset (a NaN pose or zero zones would read as values).
    fn episode(&self, env: usize) -> Result<(&EpisodeState, &Slot)> {
        let slot = self.slots.get(env).ok_or_else(|| {
            Error::argument(format!(
                "env must be from 0 to {}, got {env}",
                self.slots.len() - 1
            ))
        })?;
        Ok((slot.episode.as_ref().ok_or_else(|| not_reset(env))?, slot))
    }
}

fn not_reset(env: usize) -> Error {
    Error::argument(format!(
        "environment {env} has not been reset: reset it before reading it"
    ))
}
