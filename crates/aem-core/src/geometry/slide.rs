//! Sliding contacts: a blocked forward move continues along the contact tangent
//! ([`Geometry::slide`], the model of [`crate::motion::Contacts::Slide`]).

use super::culling::Geometry;
use super::shape::CONTACT_TOLERANCE;
use parry2d_f64::math::Vector;

/// A blocked move does not slide when the tangential part of its direction,
/// `|d − (d·n) n|` (the sine of the angle between the move and the contact normal), is at
/// most this: a head-on contact, within rounding of the lattice headings (a move along a
/// lattice heading straight into a wall has a tangential part of ~1e-16, not 0).
pub const SLIDE_HEAD_ON: f64 = 1e-9;

/// Where a forward move under sliding contacts goes ([`Geometry::slide`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SlideMove {
    /// The contact point, where the slide starts (the end when the move is not blocked or
    /// does not slide).
    pub contact: Vector,
    /// Where the move ends.
    pub end: Vector,
}

impl Geometry {
    /// The forward move of the robot disc at `centre` along the unit `dir`, `length` mm,
    /// under sliding contacts ([`crate::motion::Contacts::Slide`], whose doc has the
    /// model): to the first contact `c` ([`Geometry::sweep_hit`]), then along the contact
    /// tangent for the rest of the length, stopping at the slide's own first contact.
    pub fn slide(&self, centre: Vector, dir: Vector, length: f64) -> SlideMove {
        let (travel, hit) = self.sweep_hit(centre, dir, length);
        let contact = centre + dir * travel;
        let stop = SlideMove {
            contact,
            end: contact,
        };
        let Some(k) = hit else {
            return stop;
        };
        let rest = length - travel;
        let away = contact - self.shape(k).closest_point(contact);
        if rest <= CONTACT_TOLERANCE || away.length() == 0.0 {
            return stop;
        }
        let n = away / away.length();
        let tangent = dir - n * dir.dot(n);
        let sine = tangent.length();
        if sine <= SLIDE_HEAD_ON {
            return stop;
        }
        let tau = tangent / sine;
        SlideMove {
            contact,
            end: contact + tau * self.sweep(contact, tau, rest),
        }
    }
}
