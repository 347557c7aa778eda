//! The motion options of an episode: what a blocked forward move does ([`Contacts`]), the
//! start heading ([`StartHeading`]).

use crate::error::{Error, Result};
use crate::rng::{Stream, StreamRng};
use std::f64::consts::TAU;

/// What a forward move (action A1) does when a wall or obstacle blocks it before its full
/// length `L` ([`crate::RobotSpec::step`]).
///
/// - `Stop` (the default, the model of every earlier version): the disc stops at the first
///   contact, travel `t < L`; the step counts.
/// - `Slide`: the disc reaches the contact point `c` (travel `t`), then continues along the
///   contact tangent for the rest of the length, `L − t` mm. With `d` the move's unit
///   direction and `n` the unit contact normal at `c` (from the blocking shape's nearest
///   point to `c`: a wall's, or an obstacle's centre), the slide's direction is
///   `τ = (d − (d·n) n) / |d − (d·n) n|`, and the disc moves from `c` along `τ` by up to
///   `L − t` mm, stopping dead at the slide's own first contact (the same swept-disc test
///   as a move, [`crate::geometry::Geometry::sweep`]; at most one slide per step). Each
///   decision has one named tolerance
///   ([`SLIDE_HEAD_ON`](crate::geometry::SLIDE_HEAD_ON): no slide when `|d − (d·n) n|` is
///   at most it, a head-on contact; [`CONTACT_TOLERANCE`](crate::geometry::CONTACT_TOLERANCE):
///   no slide when `L − t` is at most it). The zones visited are those of the path
///   `p0 → c → end` (footprint reading: both segments' swept discs; centre reading: the
///   end's zone). The heading does not change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Contacts {
    /// A blocked move stops at the contact (the default).
    #[default]
    Stop,
    /// A blocked move slides along the contact tangent for the rest of its length.
    Slide,
}

impl Contacts {
    /// Every model, in the order the names are listed (`CONTACTS`).
    pub const ALL: [Contacts; 2] = [Contacts::Stop, Contacts::Slide];

    /// The model's name: `"stop"` or `"slide"`.
    pub const fn name(self) -> &'static str {
        match self {
            Contacts::Stop => "stop",
            Contacts::Slide => "slide",
        }
    }

    /// The model called `name`.
    pub fn by_name(name: &str) -> Result<Contacts> {
        Contacts::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                Error::argument(format!("contacts must be 'stop' or 'slide', got {name:?}"))
            })
    }
}

/// The heading an episode starts with.
///
/// - `Fixed` (the default): the start pose's (the room's, or a rollout's `start=`).
/// - `Random`: `h0 = 2π · u`, `u ~ U[0, 1)` the first draw of the episode's own stream
///   ([`crate::rng::Stream::StartHeading`], keyed by `(seed, index)` like the sensor
///   noise, so individual `i` of an `evaluate` starts as `rollout(.., index = i)` does),
///   replacing the start pose's heading; the position is the start pose's. The heading
///   lattice is then `h0 + k · 30°` ([`crate::Robot`]): every episode has its own lattice,
///   on which the pose cache works as before.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum StartHeading {
    /// The start pose's heading (the default).
    #[default]
    Fixed,
    /// A uniform heading drawn from the episode's keyed stream.
    Random,
}

impl StartHeading {
    /// Every choice, in the order the names are listed (`START_HEADINGS`).
    pub const ALL: [StartHeading; 2] = [StartHeading::Fixed, StartHeading::Random];

    /// The choice's name: `"fixed"` or `"random"`.
    pub const fn name(self) -> &'static str {
        match self {
            StartHeading::Fixed => "fixed",
            StartHeading::Random => "random",
        }
    }

    /// The choice called `name`.
    pub fn by_name(name: &str) -> Result<StartHeading> {
        StartHeading::ALL
            .into_iter()
            .find(|c| c.name() == name)
            .ok_or_else(|| {
                Error::argument(format!(
                    "start_heading must be 'fixed' or 'random', got {name:?}"
                ))
            })
    }

    /// The heading of an episode `(seed, index)` whose start pose faces `heading`.
    pub fn heading(self, heading: f64, seed: u64, index: u64) -> f64 {
        match self {
            StartHeading::Fixed => heading,
            StartHeading::Random => {
                TAU * StreamRng::new(seed, index, Stream::StartHeading).next_f64()
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_round_trip_and_a_bad_name_is_an_argument_error() {
        for c in Contacts::ALL {
            assert_eq!(Contacts::by_name(c.name()), Ok(c));
        }
        assert_eq!(Contacts::default(), Contacts::Stop);
        let err = Contacts::by_name("bounce").unwrap_err();
        assert!(matches!(err, Error::Argument(_)), "{err:?}");
        assert!(err.to_string().contains("\"bounce\""), "{err}");
    }

    #[test]
    fn a_random_heading_is_the_first_draw_of_its_own_stream_and_fixed_keeps_the_pose() {
        for s in StartHeading::ALL {
            assert_eq!(StartHeading::by_name(s.name()), Ok(s));
        }
        assert!(StartHeading::by_name("north").is_err());
        assert_eq!(StartHeading::Fixed.heading(1.25, 3, 4), 1.25);
        let u = StreamRng::new(3, 4, Stream::StartHeading).next_f64();
        assert_eq!(StartHeading::Random.heading(1.25, 3, 4), TAU * u);
        let noise = StreamRng::new(3, 4, Stream::SensorNoise).next_f64();
        assert_ne!(u, noise, "not the sensor noise's draw");
        // uniform on the circle: the mean of e^{ih} over many episodes is near 0
        let (c, s) = (0..4000u64).fold((0.0, 0.0), |(c, s), i| {
            let h = StartHeading::Random.heading(0.0, 9, i);
            (c + h.cos(), s + h.sin())
        });
        assert!(c.hypot(s) / 4000.0 < 0.05, "{c}, {s}");
    }
}
