//! The exact step path: moves off the pose cache — sliding contacts, and actuator noise,
//! whose headings leave the 30° lattice (so every step computes its readings and moves).

use super::{Body, EpisodeState};
use crate::controller::Controller;
use crate::episode::RolloutOptions;
use crate::fitness::FitnessRule;
use crate::motion::Contacts;
use crate::rng::{Stream, StreamRng};
use crate::robot::Action;
use crate::room::Room;
use crate::sensor::{SENSORS, SensorArray};
use parry2d_f64::math::Vector;

/// The actuator noise of an episode: a forward step of `L · (1 + u)`, a turn of
/// `θ · (1 + v)`, `u`, `v ~ U[−noise, noise)` drawn from the episode's own streams
/// ([`Stream::ActuatorStep`] for steps, [`Stream::ActuatorTurn`] for turns, keyed by
/// `(seed, index)`), one draw per move of its kind.
#[derive(Debug, Clone)]
pub(crate) struct Actuators {
    step: StreamRng,
    turn: StreamRng,
    noise: f64,
}

impl Actuators {
    /// The streams of an episode under `opts`, or `None` without actuator noise.
    pub(super) fn new(opts: &RolloutOptions) -> Option<Actuators> {
        (opts.actuator_noise > 0.0).then(|| Actuators {
            step: StreamRng::new(opts.seed, opts.index, Stream::ActuatorStep),
            turn: StreamRng::new(opts.seed, opts.index, Stream::ActuatorTurn),
            noise: opts.actuator_noise,
        })
    }
}

impl Body {
    /// A forward move of `length` mm under sliding contacts ([`Contacts::Slide`]): to the
    /// contact and along its tangent ([`Geometry::slide`](crate::geometry::Geometry::slide)),
    /// marking the zones of the path (not cached: a slide's end is not the pose cache's).
    #[inline(never)]
    pub(super) fn slide(&mut self, room: &Room, length: f64) {
        let p0 = self.robot.centre();
        let m = room.geometry().slide(p0, self.robot.direction(), length);
        self.robot.set_centre(m.end);
        self.mark_legs(room, p0, m.contact, m.end);
    }

    /// Marks the zones of a move `p0 → mid → end` (footprint: both segments' swept discs;
    /// centre: the end's zone).
    fn mark_legs(&mut self, room: &Room, p0: Vector, mid: Vector, end: Vector) {
        let (step, radius) = (self.steps as i32, room.model().robot.radius);
        let legs = match self.rule {
            FitnessRule::Footprint => [(p0, mid), (mid, end)],
            FitnessRule::Centre => [(p0, p0), (p0, end)],
        };
        for (a, b) in legs.into_iter().filter(|(a, b)| a != b) {
            self.rule
                .mark(&mut self.zones, room.grid(), a, b, radius, step);
            #[cfg(debug_assertions)]
            if self.from_room_start {
                super::assert_reachable(room, self.rule, a, b, self.steps);
            }
        }
    }

    /// Performs `action` as the next step under actuator noise: a forward move of
    /// `L · (1 + u)` (stopped or slid by the episode's contacts), a turn of `θ · (1 + v)`.
    pub(super) fn act_exact(&mut self, room: &Room, action: Action) {
        self.steps += 1;
        let Some(act) = self.actuators.as_mut() else {
            return;
        };
        if action != Action::Forward {
            let v = act.turn.symmetric(act.noise);
            self.robot.turn_by(action.angle() * (1.0 + v));
            return;
        }
        let length = room.model().robot.step * (1.0 + act.step.symmetric(act.noise));
        if self.contacts == Contacts::Slide {
            return self.slide(room, length);
        }
        let (p0, dir) = (self.robot.centre(), self.robot.direction());
        let end = p0 + dir * room.geometry().sweep(p0, dir, length);
        self.robot.set_centre(end);
        self.mark_legs(room, p0, end, end);
    }

    /// The readings at the robot's pose, computed afresh, drawing the step's noise.
    fn read_exact(&mut self, room: &Room, ranged: Option<&SensorArray>, out: &mut [f64; SENSORS]) {
        let sensors = room.sensors();
        let mut raw = [0.0; SENSORS];
        ranged
            .unwrap_or(sensors)
            .raw(room.geometry(), self.robot.pose(), &mut raw);
        let rng = self.noise_model.map(|m| (&mut self.noise, m));
        sensors.finish(&raw, rng, out);
    }
}

impl EpisodeState {
    /// One step of `controller` on the exact path: the readings (into `readings`), the
    /// action, the move.
    #[inline(never)]
    pub(super) fn step_exact<C: Controller>(
        &mut self,
        room: &Room,
        controller: &mut C,
        readings: &mut [f64; SENSORS],
    ) -> Action {
        self.sense_exact(room, readings);
        let action = controller.act(readings, &mut self.body.own);
        self.body.act_exact(room, action);
        action
    }

    /// [`EpisodeState::sense`] on the exact path.
    pub(super) fn sense_exact(&mut self, room: &Room, out: &mut [f64; SENSORS]) {
        self.body.read_exact(room, self.reader.ranged(), out);
    }
}
