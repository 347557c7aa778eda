//! Scripted baseline controllers, scored with the same sensors and actions as the network.

use super::Controller;
use crate::error::{Error, Result};
use crate::rng::StreamRng;
use crate::robot::Action;
use crate::sensor::SENSORS;

/// Names of the baselines, as accepted by [`Baseline::by_name`].
pub const BASELINES: [&str; 3] = ["random", "bouncer", "wall-follower"];

/// Reading above which a baseline takes a sensor to see an obstacle (the bouncer's front
/// sensors, the wall follower's right side): twice the
/// half-width of the sensor noise (`SensorModel::default().noise`, ±0.05 of full scale), so
/// that a reading above it has a clean signal above 0.05 under every noise model (additive
/// noise moves a reading by less than 0.05, multiplicative by less than 5 %; a clean zero
/// reads at most q(0.05) = 51/1023 under `additive-all`, zero under the others). Noise
/// alone then never makes the bouncer turn, nor the wall follower think a wall is on its
/// right, in the open or beside a wall it only glimpses:
/// it turns whatever the draw at a clean reading above 0.15 (a wall about 31 mm or nearer
/// straight ahead), never at one of 0.05 or less (37 mm or farther); noise-free at 0.1
/// (about 34 mm).
pub const SEES: f64 = 0.1;
/// Reading above which the wall follower treats the wall ahead as blocking.
const FRONT_BLOCKED: f64 = 0.2;
/// Right-diagonal reading (sensor 4) above which, when it exceeds the right side's (5),
/// the wall follower is heading into the wall and steers left.
const CONVERGING: f64 = 0.5;
/// Lost-wall turns after which the wall follower gives up and goes straight.
const GIVE_UP: u32 = 12;

/// A scripted controller.
#[derive(Debug, Clone)]
pub enum Baseline {
    /// Each step one of the four actions, uniformly at random.
    Random,
    /// Roomba-style: straight on until a front sensor (1–4) sees an obstacle (a reading
    /// above [`SEES`], above the noise), then a random number (1–6) of 30° turns in
    /// a random direction, then straight on again.
    Bouncer {
        /// Turns still to make.
        pending: u32,
        /// Their direction.
        turn: Action,
    },
    /// Right-hand wall follower: turn left when the front (1–3) is blocked or the wall on
    /// the right converges (sensor 4 close and above sensor 5), go on while the right side
    /// (4, 5) sees the wall (a reading above [`SEES`]), turn right and go on to find it again when lost (up to 12
    /// times); straight on when no wall has been seen.
    WallFollower {
        /// Turn-and-go cycles since the wall was last seen (`None`: no wall yet).
        lost: Option<u32>,
        /// Whether the last action was a search turn (then go forward).
        turned: bool,
    },
}

impl Baseline {
    /// The baseline called `name` (see [`BASELINES`]).
    pub fn by_name(name: &str) -> Result<Baseline> {
        match name {
            "random" => Ok(Baseline::Random),
            "bouncer" => Ok(Baseline::Bouncer {
                pending: 0,
                turn: Action::Left,
            }),
            "wall-follower" => Ok(Baseline::WallFollower {
                lost: None,
                turned: false,
            }),
            other => Err(Error::argument(format!(
                "unknown baseline {other:?}; expected one of {}",
                BASELINES.join(", ")
            ))),
        }
    }
}

impl Controller for Baseline {
    fn act(&mut self, s: &[f64; SENSORS], rng: &mut StreamRng) -> Action {
        match self {
            Baseline::Random => Action::ALL[rng.below(4) as usize],
            Baseline::Bouncer { pending, turn } => {
                if *pending == 0 && s[1..=4].iter().any(|&v| v > SEES) {
                    *pending = 1 + rng.below(6);
                    *turn = if rng.below(2) == 0 {
                        Action::Left
                    } else {
                        Action::Right
                    };
                }
                if *pending > 0 {
                    *pending -= 1;
                    *turn
                } else {
                    Action::Forward
                }
            }
            Baseline::WallFollower { lost, turned } => {
                let front = s[1].max(s[2]).max(s[3]);
                let converging = s[4] > CONVERGING && s[4] >= s[5];
                let action = if front > FRONT_BLOCKED || converging {
                    *lost = Some(0);
                    Action::Left
                } else if s[4] > SEES || s[5] > SEES {
                    *lost = Some(0);
                    Action::Forward
                } else if *turned {
                    Action::Forward
                } else {
                    match lost {
                        Some(n) if *n < GIVE_UP => {
                            *n += 1;
                            Action::Right
                        }
                        _ => {
                            *lost = None;
                            Action::Forward
                        }
                    }
                };
                *turned = action == Action::Right;
                action
            }
        }
    }
}
