//! How to run an episode ([`RolloutOptions`]), its limits, and the check of its start.

use crate::error::{Error, Result};
use crate::fitness::FitnessRule;
use crate::motion::{Contacts, StartHeading};
use crate::room::{Clearance, Room};
use crate::sensor::{MAX_SENSOR_RANGE, NoiseModel};

/// Longest episode accepted, steps.
pub const MAX_STEPS: usize = 1_000_000;

/// Largest actuator noise (`RolloutOptions::actuator_noise`): ±100 % of a step or turn.
pub const MAX_ACTUATOR_NOISE: f64 = 1.0;

/// Version of the simulated model: raised whenever a change makes the same seed give other
/// results (1: the first release; 2: contacts decided by one tolerance; 3: Z_max from the
/// exact free set, so that it counts the zones reachable only at contact; 4: a forward move
/// that actuator noise stretches past the culling grid's reach is checked against every
/// shape, where it could end inside a wall beyond its cell's list). A run records it;
/// resuming a run made under another model version is refused.
pub const MODEL_VERSION: u32 = 4;

/// The fitness reading of an episode unless one is given: `centre`, the reading the fidelity
/// study (docs/fidelity.md) finds closer to the paper's Table 1. The one place this default
/// is set: [`RolloutOptions::default`], the bindings, `aemrs train` and the gym env read it.
pub const DEFAULT_FITNESS: FitnessRule = FitnessRule::Centre;

/// The sensor noise model of an episode unless one is given: `additive-all` (every reading
/// takes a draw), for the same reason and read by the same entry points as
/// [`DEFAULT_FITNESS`].
pub const DEFAULT_NOISE_MODEL: NoiseModel = NoiseModel::AdditiveAll;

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
    /// What a blocked forward move does (default [`Contacts::Stop`]; the model in its doc).
    pub contacts: Contacts,
    /// The length of every sensor ray, mm, in (0, [`MAX_SENSOR_RANGE`]]; `None` (the
    /// default): the room's model's ([`crate::SensorModel::range`], 50 mm). The response
    /// curve is the same, `r(d) = min(1, exp(−decay · (d − offset)))`: a ray now sees a
    /// wall up to `sensor_range` mm away. (With the default curve a noise-free reading
    /// quantises to 0 beyond about 64 mm, and a ray's response is below the ±0.05 noise
    /// beyond about 38 mm, so rays longer than 64 mm add nothing.)
    pub sensor_range: Option<f64>,
    /// The start heading: the start pose's (default [`StartHeading::Fixed`]) or drawn per
    /// episode (the model in its doc).
    pub start_heading: StartHeading,
    /// Actuator noise `F` in [0, [`MAX_ACTUATOR_NOISE`]] (default 0, none): each forward step
    /// is `L · (1 + u)` mm and each turn `θ · (1 + v)` (θ = ±30° or 180°), `u`, `v` uniform
    /// in [−F, F), drawn from the episode's own streams (`Stream::ActuatorStep`,
    /// `Stream::ActuatorTurn`, keyed by `(seed, index)`), one draw per move of its kind.
    /// Headings then leave the 30° lattice: every step computes its readings and its move
    /// afresh (no pose cache, no proofs; the exact path, `episode/state/exact.rs`).
    pub actuator_noise: f64,
}

impl Default for RolloutOptions {
    /// 1000 steps, seed 0, index 0, noise on, [`DEFAULT_NOISE_MODEL`], [`DEFAULT_FITNESS`],
    /// contacts that stop, the room's sensor range, the start pose's heading, no actuator
    /// noise.
    fn default() -> Self {
        RolloutOptions {
            steps: 1000,
            seed: 0,
            index: 0,
            noise: true,
            noise_model: DEFAULT_NOISE_MODEL,
            fitness: DEFAULT_FITNESS,
            contacts: Contacts::Stop,
            sensor_range: None,
            start_heading: StartHeading::Fixed,
            actuator_noise: 0.0,
        }
    }
}

/// The episode's start pose after checking the options: `steps` in `1..=MAX_STEPS`, a
/// `sensor_range` in (0, [`MAX_SENSOR_RANGE`]], an `actuator_noise` in [0,
/// [`MAX_ACTUATOR_NOISE`]], and a given `start` clear of every shape ([`Room::check_pose`]).
pub(super) fn check(
    room: &Room,
    opts: &RolloutOptions,
    start: Option<[f64; 3]>,
) -> Result<[f64; 3]> {
    if opts.steps == 0 || opts.steps > MAX_STEPS {
        return Err(Error::argument(format!(
            "steps must be from 1 to {MAX_STEPS}, got {}",
            opts.steps
        )));
    }
    if let Some(r) = opts.sensor_range
        && !(r > 0.0 && r <= MAX_SENSOR_RANGE)
    {
        return Err(Error::argument(format!(
            "sensor_range must be in (0, {MAX_SENSOR_RANGE}] mm, got {r}"
        )));
    }
    let f = opts.actuator_noise;
    if !(0.0..=MAX_ACTUATOR_NOISE).contains(&f) {
        return Err(Error::argument(format!(
            "actuator_noise must be in [0, {MAX_ACTUATOR_NOISE}], got {f}"
        )));
    }
    match start {
        None => Ok(room.spec().start),
        Some(s) => room.check_pose("start", s, Clearance::Start),
    }
}
