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
    /// Each heading's turned rays, when the memo does not keep them (allocated on use).
    turned: Option<Box<[Option<Turned>; HEADINGS]>>,
    memo: Option<Box<RawMemo>>,
}

impl Reader {
    /// The reader of an episode in `room` with rays `sensor_range` long (default: the
    /// room's), lent `memo`.
    pub(super) fn new(
        room: &Room,
        sensor_range: Option<f64>,
        memo: Option<Box<RawMemo>>,
    ) -> Reader {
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
            turned: None,
            memo,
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

    /// The noise-free readings at the robot's pose (a lattice heading) into `out`: 0
    /// where no shape is near; else cast, or with the room's sensors and a lent memo read
    /// through it (and its turned rays kept in it, for the next episodes too).
    #[inline]
    pub(super) fn read(&mut self, room: &Room, robot: &Robot, out: &mut [f64; SENSORS]) {
        let rays = self.ranged.as_deref().unwrap_or(room.sensors());
        let centre = robot.centre();
        let (geometry, near) = (room.geometry(), rays.near(room.geometry(), centre));
        if near.is_empty() {
            *out = [0.0; SENSORS]; // what a cast with nothing near gives
            return;
        }
        let (k, r) = (robot.heading_index(), &robot.pose().rotation);
        match self.memo.as_deref_mut() {
            Some(memo) if self.ranged.is_none() => {
                let key = PoseKey([centre.x, centre.y, r.re, r.im].map(f64::to_bits));
                let (turned, table) = memo.parts();
                let t = turned.get(k, r, || rays.turned(r));
                table.read(key, out, |o| rays.raw_near(geometry, near, centre, t, o));
            }
            _ => {
                let turned = self
                    .turned
                    .get_or_insert_with(|| Box::new([None; HEADINGS]));
                let t = turned[k].get_or_insert_with(|| rays.turned(r));
                rays.raw_near(geometry, near, centre, t, out);
            }
        }
    }
}
