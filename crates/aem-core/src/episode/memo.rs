//! The raw-reading memo: the noise-free readings of poses already read, shared by the
//! episodes that one thread evaluates in one room.

use crate::sensor::SENSORS;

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
/// nothing.
///
/// [`SensorArray::raw`]: crate::sensor::SensorArray::raw
#[derive(Debug, Clone)]
pub(crate) struct RawMemo {
    keys: Vec<PoseKey>,
    readings: Vec<[f64; SENSORS]>,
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
            keys: vec![EMPTY; MEMO_SLOTS],
            readings: vec![[0.0; SENSORS]; MEMO_SLOTS],
        }
    }
}

impl RawMemo {
    /// The readings of `key` into `out`: the memo's, or `read`'s (then kept).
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
        memo.read(key(i), &mut out, |o| {
            *reads += 1;
            *o = readings(i);
        });
        out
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
