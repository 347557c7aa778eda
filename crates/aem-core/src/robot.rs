//! The Khepera body, its four AEM actions and its kinematics on a 30° heading lattice.

use crate::geometry::{Geometry, dir_to_parry, to_parry};
use crate::sensor::SensorModel;
use nalgebra::{Isometry2, Point2, Translation2, UnitComplex, Vector2};
use parry2d_f64::math::Vector;
use std::f64::consts::{PI, TAU};

/// Headings the robot can face: its start heading plus multiples of 30°.
pub const HEADINGS: usize = 12;

/// Smallest robot radius, mm (also at least `size / reach::MAX_LINES` for a room of side
/// `size`: [`crate::Room::with_model`]).
pub const MIN_RADIUS: f64 = 1.0;
/// Largest robot radius, mm (the start check also keeps the disc inside the room).
pub const MAX_RADIUS: f64 = 1000.0;
/// Longest forward step (action A1), mm.
pub const MAX_STEP: f64 = 1000.0;
/// Largest lattice spacing of a model, mm (the spacing used is capped by the radius and
/// the zone side anyway: [`crate::reach::spacing`]).
pub const MAX_LATTICE: f64 = 1000.0;

/// The robot body and its forward step.
///
/// A disc of `radius` mm. Action A1 moves the centre `step` mm along the heading unless the
/// disc would touch a wall or obstacle first: then it stops exactly at the contact point
/// (a swept-disc test); the step still counts. Turns are in place and never collide.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotSpec {
    /// Body radius, mm (Khepera I: 27.5).
    pub radius: f64,
    /// Length of the forward action A1, mm.
    pub step: f64,
}

impl Default for RobotSpec {
    fn default() -> Self {
        RobotSpec {
            radius: 27.5,
            step: 55.0,
        }
    }
}

/// Everything about the robot that the simulation needs: body, sensors and the lattice on
/// which Z_max is computed.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The body.
    pub robot: RobotSpec,
    /// The IR sensors.
    pub sensors: SensorModel,
    /// Spacing of the scan lines on which Z_max's free set of centres is computed exactly
    /// (`reach.rs`: free intervals on the lines and contact curves, joined by union-find),
    /// mm; [`crate::reach::spacing`] coarsens it in large rooms and caps it by the radius
    /// and the zone side.
    pub lattice: f64,
}

impl Default for Model {
    fn default() -> Self {
        Model {
            robot: RobotSpec::default(),
            sensors: SensorModel::default(),
            lattice: 2.5,
        }
    }
}

impl Model {
    /// How far from the centre a robot can sense or move in one step, mm.
    pub fn reach(&self) -> f64 {
        self.sensors
            .reach()
            .max(self.robot.radius + self.robot.step)
            + 1.0
    }
}

/// One of the four AEM actions (Yamada).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum Action {
    /// A1: forward 55 mm.
    Forward = 0,
    /// A2: turn 30° left.
    Left = 1,
    /// A3: turn 30° right.
    Right = 2,
    /// A4: turn 180° left.
    TurnBack = 3,
}

impl Action {
    /// All actions, by index.
    pub const ALL: [Action; 4] = [
        Action::Forward,
        Action::Left,
        Action::Right,
        Action::TurnBack,
    ];

    /// The action with index `i` (0..=3).
    pub fn from_index(i: u8) -> Option<Action> {
        Action::ALL.get(usize::from(i)).copied()
    }

    /// The angle this action turns by, radians CCW: 0, π/6, −π/6, π.
    pub fn angle(self) -> f64 {
        match self {
            Action::Forward => 0.0,
            Action::Left => PI / 6.0,
            Action::Right => -PI / 6.0,
            Action::TurnBack => PI,
        }
    }

    /// Heading lattice steps (30° each, CCW) this action turns by.
    pub(crate) fn turn(self) -> usize {
        match self {
            Action::Forward => 0,
            Action::Left => 1,
            Action::Right => HEADINGS - 1,
            Action::TurnBack => HEADINGS / 2,
        }
    }
}

/// An action index as a caller gives it, an integer or a float: the action when it is a whole
/// number from 0 to 3 ([`Action::from_index`]); [`Display`](std::fmt::Display) shows it in
/// the message that refuses it.
pub trait ActionIndex: Copy + std::fmt::Display {
    /// The action of this index, if it is one.
    fn action(self) -> Option<Action>;
}

macro_rules! integer_action_index {
    ($($t:ty),*) => {$(
        impl ActionIndex for $t {
            fn action(self) -> Option<Action> {
                u8::try_from(self).ok().and_then(Action::from_index)
            }
        }
    )*};
}

integer_action_index!(u8, i32, i64, u64, i128, usize);

impl ActionIndex for f64 {
    fn action(self) -> Option<Action> {
        (self == self.trunc() && (0.0..=3.0).contains(&self))
            .then(|| Action::from_index(self as u8))
            .flatten()
    }
}

/// Wraps an angle to (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = a.rem_euclid(TAU);
    if w > PI { w - TAU } else { w }
}

/// The robot's pose: an `Isometry2` (mm, radians) whose rotation is one of the twelve
/// lattice headings, precomputed once so that no step evaluates a trigonometric function.
#[derive(Debug, Clone)]
pub struct Robot {
    pose: Isometry2<f64>,
    heading: usize,
    /// The heading once a turn has left the lattice ([`Robot::turn_by`]), radians.
    off_lattice: Option<f64>,
    rotations: [UnitComplex<f64>; HEADINGS],
    angles: [f64; HEADINGS],
}

/// The twelve lattice headings of a start heading: their angles (radians, wrapped into
/// (−π, π]) and rotations, which a robot takes instead of evaluating sines and cosines.
#[derive(Debug, Clone, Copy)]
pub struct Lattice {
    heading: f64,
    rotations: [UnitComplex<f64>; HEADINGS],
    angles: [f64; HEADINGS],
}

impl Lattice {
    /// The lattice of start heading `heading` (radians CCW from +x).
    pub fn new(heading: f64) -> Self {
        let mut angles = [0.0; HEADINGS];
        let mut rotations = [UnitComplex::identity(); HEADINGS];
        for k in 0..HEADINGS {
            angles[k] = wrap_angle(heading + k as f64 * TAU / HEADINGS as f64);
            rotations[k] = UnitComplex::new(angles[k]);
        }
        Lattice {
            heading,
            rotations,
            angles,
        }
    }

    /// The start heading, radians.
    pub fn heading(&self) -> f64 {
        self.heading
    }
}

impl Robot {
    /// A robot at `(x, y)` facing `heading` (radians CCW from +x).
    pub fn new(x: f64, y: f64, heading: f64) -> Self {
        Robot::on(&Lattice::new(heading), x, y)
    }

    /// A robot at `(x, y)` facing the start heading of `lattice`.
    pub fn on(lattice: &Lattice, x: f64, y: f64) -> Self {
        Robot {
            pose: Isometry2::from_parts(Translation2::new(x, y), lattice.rotations[0]),
            heading: 0,
            off_lattice: None,
            rotations: lattice.rotations,
            angles: lattice.angles,
        }
    }

    /// The pose.
    pub fn pose(&self) -> &Isometry2<f64> {
        &self.pose
    }

    /// Index of the heading on the lattice (0 = the start heading, counting 30° CCW);
    /// meaningless once a turn has left it ([`Robot::turn_by`]).
    pub fn heading_index(&self) -> usize {
        self.heading
    }

    /// The centre, as parry's vector type.
    pub fn centre(&self) -> Vector {
        to_parry(&Point2::from(self.pose.translation.vector))
    }

    /// `[x, y, heading]` (mm, mm, radians in (-π, π]).
    pub fn state(&self) -> [f64; 3] {
        let t = self.pose.translation.vector;
        let heading = self.off_lattice.unwrap_or(self.angles[self.heading]);
        [t.x, t.y, heading]
    }

    /// Turns in place by `angle` radians CCW, off the heading lattice (actuator noise):
    /// the heading is then `wrap_angle(heading + angle)`, and [`Robot::heading_index`] no
    /// longer names it.
    pub(crate) fn turn_by(&mut self, angle: f64) {
        let [_, _, h] = self.state();
        let heading = wrap_angle(h + angle);
        self.off_lattice = Some(heading);
        self.pose.rotation = UnitComplex::new(heading);
    }

    /// Turns the robot in place to lattice heading `k` (`k < HEADINGS`; a robot on the
    /// lattice only).
    pub(crate) fn set_heading(&mut self, k: usize) {
        self.heading = k % HEADINGS;
        self.pose.rotation = self.rotations[self.heading];
    }

    /// The unit direction of the heading, as parry's vector type.
    pub fn direction(&self) -> Vector {
        dir_to_parry(&(self.pose.rotation * Vector2::x()))
    }

    /// Moves the centre to `p`, the heading unchanged (a slide's end, [`crate::motion`]).
    pub(crate) fn set_centre(&mut self, p: Vector) {
        self.pose.translation.vector = Vector2::new(p.x, p.y);
    }

    /// Performs `action`; returns the centre before and after (equal for turns).
    pub fn act(
        &mut self,
        action: Action,
        geometry: &Geometry,
        spec: &RobotSpec,
    ) -> (Vector, Vector) {
        self.act_with(action, |centre, dir| geometry.sweep(centre, dir, spec.step))
    }

    /// [`Robot::act`] with the forward travel given by `travel(centre, heading direction)`
    /// (a [`Geometry::sweep`] of the step, or its cached result for the same pose).
    #[inline]
    pub fn act_with(
        &mut self,
        action: Action,
        travel: impl FnOnce(Vector, Vector) -> f64,
    ) -> (Vector, Vector) {
        let before = self.centre();
        match action {
            Action::Forward => {
                let dir = self.pose.rotation * Vector2::x();
                let travel = travel(before, dir_to_parry(&dir));
                self.pose.translation.vector += dir * travel;
            }
            turn => {
                self.heading = (self.heading + turn.turn()) % HEADINGS;
                self.pose.rotation = self.rotations[self.heading];
            }
        }
        (before, self.centre())
    }
}
