//! The motion options of an episode: what a blocked forward move does ([`Contacts`]).

use crate::error::{Error, Result};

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
}
