//! How an episode reads a pose's noise-free readings: its sensors (the room's, or longer
//! rays), each lattice heading's turned rays, and the memo its caller lends it.

use super::memo::{PoseKey, RawMemo};
use crate::robot::{HEADINGS, Robot};
use crate::room::Room;
use crate::sensor::{SENSORS, SensorArray, SensorModel, Turned};

/// The noise-free readings ([`SensorArray::raw`]) of an episode's poses.
///
/// The sensors are the room's, or for a `sensor_range` other than the room's model's the
/// same model with rays that long (noise and quantisation do not depend on the range).
/// Each lattice heading's sensor points and rays are turned on first use; with the room's
/// sensors, a pose near some shape is read through the memo, if one is lent.
#[derive(Debug, Clone)]
pub(super) struct Reader {
    ranged: Option<Box<SensorArray>>,
    turned: Box<[Option<Turned>; HEADINGS]>,
    memo: Option<Box<RawMemo>>,
}

impl Reader {
    /// The reader of an episode in `room` with rays `sensor_range` long (default: the
    /// room's).
    pub(super) fn new(room: &Room, sensor_range: Option<f64>) -> Reader {
        let model = &room.model().sensors;
        let ranged = sensor_range.filter(|&r| r != model.range).map(|range| {
            let longer = SensorModel {
                range,
                ..model.clone()
            };
            Box::new(longer.prepare())
        });
        Reader {
            ranged,
            turned: Box::new([None; HEADINGS]),
            memo: None,
        }
    }

    /// The sensors of a `sensor_range` other than the room's, if any.
    pub(super) fn ranged(&self) -> Option<&SensorArray> {
        self.ranged.as_deref()
    }

    /// Lends the reader `memo`; returns the one it had.
    pub(super) fn lend(&mut self, memo: Option<Box<RawMemo>>) -> Option<Box<RawMemo>> {
        std::mem::replace(&mut self.memo, memo)
    }

    /// The noise-free readings at the robot's pose (a lattice heading) into `out`.
    #[inline]
    pub(super) fn read(&mut self, room: &Room, robot: &Robot, out: &mut [f64; SENSORS]) {
        let rays = self.ranged.as_deref().unwrap_or(room.sensors());
        let centre = robot.centre();
        let t = self.turned[robot.heading_index()]
            .get_or_insert_with(|| rays.turned(&robot.pose().rotation));
        let (geometry, near) = (room.geometry(), rays.near(room.geometry(), centre));
        match self.memo.as_deref_mut() {
            Some(memo) if self.ranged.is_none() && !near.is_empty() => {
                let r = robot.pose().rotation;
                let key = PoseKey([centre.x, centre.y, r.re, r.im].map(f64::to_bits));
                memo.read(key, out, |o| rays.raw_near(geometry, near, centre, t, o));
            }
            _ => rays.raw_near(geometry, near, centre, t, out),
        }
    }
}
