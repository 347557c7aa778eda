//! The raw-reading memo: what one thread keeps for the episodes it evaluates in one room —
//! the noise-free readings of poses already read, each heading's turned rays, the start
//! lattice.

use crate::robot::{HEADINGS, Lattice};
use crate::sensor::{SENSORS, Turned};
use nalgebra::UnitComplex;

/// Slots of a memo (a power of two): 96 bytes each, so that it stays in a core's cache.
pub(crate) const MEMO_SLOTS: usize = 1 << 12;

/// The noise-free readings ([`SensorArray::raw`]) of poses that earlier steps read, by
/// exact pose (the bits of the centre and of the heading's rotation), in a direct-mapped
/// table of [`MEMO_SLOTS`] slots: a pose lands in the slot its hash names and replaces
/// what was there.
///
/// Readings depend on the pose alone (with the room's sensors), so a pose read again —
/// by a later episode of the population, robots that bump into the same spot of a wall,
/// or the same episode coming back — takes its readings from here instead of casting 24
/// rays; the results are the same bit for bit, only fewer rays are cast. One memo serves
/// the episodes that one thread runs in one room during one evaluation, so threads share
/// nothing. The memo also keeps each lattice heading's turned rays ([`TurnedRays`]) and
/// the start heading's [`Lattice`], which the thread's next episodes share.
///
/// [`SensorArray::raw`]: crate::sensor::SensorArray::raw
#[derive(Debug, Clone)]
pub(crate) struct RawMemo {
    table: ReadingTable,
    turned: TurnedRays,
    lattice: Option<Lattice>,
}

/// The memo's table of readings by pose.
#[derive(Debug, Clone)]
pub(crate) struct ReadingTable {
    keys: Vec<PoseKey>,
    readings: Vec<[f64; SENSORS]>,
}

/// The sensors' turned rays ([`SensorArray::turned`]) of each lattice heading an episode
/// of the memo's thread read at, by the bits of the heading's rotation: the episodes of an
/// evaluation share their start heading, so its lattice's rays are turned once.
///
/// [`SensorArray::turned`]: crate::sensor::SensorArray::turned
#[derive(Debug, Clone)]
pub(crate) struct TurnedRays(Box<[Option<KeptRays>; HEADINGS]>);

/// Turned rays and the bits of the rotation they were turned by.
type KeptRays = ([u64; 2], Turned);

impl TurnedRays {
    /// Heading `k`'s rays for `rotation`, turned by `turn` unless kept for it.
    #[inline]
    pub(crate) fn get(
        &mut self,
        k: usize,
        rotation: &UnitComplex<f64>,
        turn: impl FnOnce() -> Turned,
    ) -> &Turned {
        let key = [rotation.re.to_bits(), rotation.im.to_bits()];
        let slot = &mut self.0[k];
        if slot.as_ref().is_some_and(|(at, _)| *at != key) {
            *slot = None;
        }
        &slot.get_or_insert_with(|| (key, turn())).1
    }
}

/// A pose as the bits of `[x, y, cos θ, sin θ]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PoseKey(pub(crate) [u64; 4]);

impl PoseKey {
    /// The key's slot: a multiply–rotate hash of its words, mixed.
    #[inline]
    fn slot(&self) -> usize {
        let h = self.0.iter().fold(0u64, |h, &w| {
            (h ^ w).wrapping_mul(0x9e37_79b9_7f4a_7c15).rotate_left(29)
        });
        (crate::rng::mix64(h) as usize) & (MEMO_SLOTS - 1)
    }
}

/// No pose: NaN bits in every word (a robot's centre is finite).
const EMPTY: PoseKey = PoseKey([u64::MAX; 4]);

impl Default for RawMemo {
    fn default() -> Self {
        RawMemo {
            table: ReadingTable {
                keys: vec![EMPTY; MEMO_SLOTS],
                readings: vec![[0.0; SENSORS]; MEMO_SLOTS],
            },
            turned: TurnedRays(Box::new([None; HEADINGS])),
            lattice: None,
        }
    }
}

impl RawMemo {
    /// The turned rays and the table of readings.
    #[inline]
    pub(crate) fn parts(&mut self) -> (&mut TurnedRays, &mut ReadingTable) {
        (&mut self.turned, &mut self.table)
    }

    /// The lattice of start heading `heading` (the last one asked for is kept).
    pub(crate) fn lattice(&mut self, heading: f64) -> &Lattice {
        let kept = self.lattice.as_ref().map(|l| l.heading().to_bits());
        if kept.is_some_and(|h| h != heading.to_bits()) {
            self.lattice = None;
        }
        self.lattice.get_or_insert_with(|| Lattice::new(heading))
    }
}

impl ReadingTable {
    /// The readings of the pose `key` into `out`: the kept ones, or `read`'s (then kept).
    #[inline]
    pub(crate) fn read(
        &mut self,
        key: PoseKey,
        out: &mut [f64; SENSORS],
        read: impl FnOnce(&mut [f64; SENSORS]),
    ) {
        let s = key.slot();
        if self.keys[s] == key {
            *out = self.readings[s];
            return;
        }
        read(out);
        self.keys[s] = key;
        self.readings[s] = *out;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(i: u64) -> PoseKey {
        PoseKey([i, 2 * i, 3 * i, 4 * i])
    }

    fn readings(i: u64) -> [f64; SENSORS] {
        std::array::from_fn(|k| (i * 8 + k as u64) as f64)
    }

    /// Reads pose `i` through `memo`, counting the reads it could not skip.
    fn read(memo: &mut RawMemo, i: u64, reads: &mut u32) -> [f64; SENSORS] {
        let mut out = [0.0; SENSORS];
        memo.parts().1.read(key(i), &mut out, |o| {
            *reads += 1;
            *o = readings(i);
        });
        out
    }

    #[test]
    fn turned_rays_and_the_lattice_are_kept_for_their_rotation_only() {
        let sensors = crate::sensor::SensorModel::default().prepare();
        let mut memo = RawMemo::default();
        let (a, b) = (UnitComplex::new(0.5), UnitComplex::new(-2.0));
        let mut turns = 0;
        for r in [a, a, b, a] {
            let t = *memo.parts().0.get(3, &r, || {
                turns += 1;
                sensors.turned(&r)
            });
            assert_eq!(format!("{t:?}"), format!("{:?}", sensors.turned(&r)));
        }
        assert_eq!(turns, 3, "a, then b replacing it, then a again");
        assert_eq!(memo.lattice(0.5).heading(), 0.5);
        let other = *memo.lattice(1.5);
        assert_eq!(other.heading(), 1.5);
        let fresh = crate::robot::Lattice::new(1.5);
        assert_eq!(format!("{other:?}"), format!("{fresh:?}"));
    }

    #[test]
    fn a_pose_read_again_is_not_read_and_a_replaced_one_is_read_afresh() {
        let (mut memo, mut reads) = (RawMemo::default(), 0);
        assert_eq!(read(&mut memo, 1, &mut reads), readings(1));
        assert_eq!(read(&mut memo, 1, &mut reads), readings(1));
        assert_eq!(reads, 1, "the second read is the memo's");
        // a pose whose slot is pose 1's replaces it: each then reads what it is
        let rival = (2..).find(|&i| key(i).slot() == key(1).slot()).unwrap_or(0);
        assert_eq!(read(&mut memo, rival, &mut reads), readings(rival));
        assert_eq!(read(&mut memo, 1, &mut reads), readings(1));
        assert_eq!(reads, 3, "pose 1 was replaced, so read again");
        assert_eq!(read(&mut memo, 1, &mut reads), readings(1));
        assert_eq!(reads, 3);
    }
}
