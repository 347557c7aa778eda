//! The eight IR proximity sensors: three rays each, an exponential response, noise and
//! 10-bit quantisation.

use crate::geometry::{Aabb, Geometry, dir_to_parry, to_parry};
use crate::rng::StreamRng;
use nalgebra::{Isometry2, Point2, UnitComplex, Vector2};
use parry2d_f64::math::Vector;

/// Number of IR sensors.
pub const SENSORS: usize = 8;

/// Longest sensor ray an episode may ask for (`RolloutOptions::sensor_range`), mm.
pub const MAX_SENSOR_RANGE: f64 = 1000.0;

/// How the sensor noise `u ~ U[-noise, noise)` enters a reading `v` (the paper's "5% random
/// noise" does not say which). Under `Multiplicative` and `Additive` a zero reading (nothing
/// seen) takes no draw and stays 0; under `AdditiveAll` every reading takes one, so a robot
/// in the open reads small random values, as a real IR sensor does.
/// A run's default is [`crate::DEFAULT_NOISE_MODEL`] (`AdditiveAll`), the one place it is set.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum NoiseModel {
    /// `v ← clip(v · (1 + u), 0, 1)`: ±5 % of the reading.
    Multiplicative,
    /// `v ← clip(v + u, 0, 1)` for `v > 0`: ±5 % of full scale.
    Additive,
    /// `v ← clip(v + u, 0, 1)` for every reading, zero included: ±5 % of full scale (the
    /// default, [`crate::DEFAULT_NOISE_MODEL`]).
    AdditiveAll,
}

impl NoiseModel {
    /// Every model, in the order the names are listed (`NOISE_MODELS`).
    pub const ALL: [NoiseModel; 3] = [
        NoiseModel::Multiplicative,
        NoiseModel::Additive,
        NoiseModel::AdditiveAll,
    ];

    /// The model's name: `"multiplicative"`, `"additive"` or `"additive-all"`.
    pub const fn name(self) -> &'static str {
        match self {
            NoiseModel::Multiplicative => "multiplicative",
            NoiseModel::Additive => "additive",
            NoiseModel::AdditiveAll => "additive-all",
        }
    }

    /// Whether the raw reading `v` takes a noise draw (every reading under `AdditiveAll`,
    /// the non-zero ones otherwise).
    #[inline]
    pub fn draws(self, v: f64) -> bool {
        v > 0.0 || self == NoiseModel::AdditiveAll
    }

    /// The model called `name`.
    pub fn by_name(name: &str) -> crate::Result<NoiseModel> {
        NoiseModel::ALL
            .into_iter()
            .find(|m| m.name() == name)
            .ok_or_else(|| {
                crate::Error::argument(format!(
                    "noise_model must be 'multiplicative', 'additive' or 'additive-all', \
                     got {name:?}"
                ))
            })
    }

    /// `v` with the draw `u` applied, clipped to [0, 1].
    #[inline]
    fn apply(self, v: f64, u: f64) -> f64 {
        match self {
            NoiseModel::Multiplicative => (v * (1.0 + u)).clamp(0.0, 1.0),
            NoiseModel::Additive | NoiseModel::AdditiveAll => (v + u).clamp(0.0, 1.0),
        }
    }
}

/// Where one sensor sits on the robot, in the robot frame (x forward, y left).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SensorSpec {
    /// Forward offset from the robot centre, mm.
    pub x: f64,
    /// Leftward offset from the robot centre, mm.
    pub y: f64,
    /// Direction of the centre ray, radians CCW from the robot's heading.
    pub direction: f64,
}

/// The IR sensor model (docs/domain.md §2).
///
/// Each sensor casts three rays from its point, at `direction` and `direction ± spread`,
/// each at most `range` mm long, against every wall and obstacle. A ray hitting at distance
/// `d` mm responds `r(d) = min(1, exp(-decay · (d − offset)))`, a ray hitting nothing
/// `r = 0`. The reading is `v = (r_left + 2 r_centre + r_right) / 4`; with noise, one draw
/// `u ~ U[-noise, noise)` per reading that takes one ([`NoiseModel::draws`]: the non-zero
/// ones, or all eight under `additive-all`), in sensor order, and `v ← clip(v · (1 + u), 0,
/// 1)` or `v ← clip(v + u, 0, 1)` by the [`NoiseModel`] of the episode; finally
/// `v ← ⌊levels · v + ½⌋ / levels`.
#[derive(Debug, Clone, PartialEq)]
pub struct SensorModel {
    /// Sensor poses, in K-Team order (0 left 90° … 5 right 90°, 6 back-right, 7 back-left).
    pub layout: [SensorSpec; SENSORS],
    /// Ray length, mm.
    pub range: f64,
    /// Angle of the side rays from the centre ray, radians.
    pub spread: f64,
    /// Decay of the response, 1/mm.
    pub decay: f64,
    /// Distance up to which the response saturates at 1, mm.
    pub offset: f64,
    /// Half-width of the uniform noise draw `u` (0.05 = ±5 %).
    pub noise: f64,
    /// Quantisation levels (1023 for a 10-bit sensor).
    pub levels: f64,
}

impl Default for SensorModel {
    fn default() -> Self {
        let s = |x: f64, y: f64, deg: f64| SensorSpec {
            x,
            y,
            direction: deg.to_radians(),
        };
        SensorModel {
            layout: [
                s(9.5, 23.0, 90.0),
                s(18.0, 17.5, 45.0),
                s(24.5, 5.5, 10.0),
                s(24.5, -5.5, -10.0),
                s(18.0, -17.5, -45.0),
                s(9.5, -23.0, -90.0),
                s(-23.0, -9.5, 180.0),
                s(-23.0, 9.5, 180.0),
            ],
            range: 50.0,
            spread: 15f64.to_radians(),
            decay: 0.178,
            offset: 21.2,
            noise: 0.05,
            levels: 1023.0,
        }
    }
}

impl SensorModel {
    /// The response `r(d)` of one ray hitting at `d` mm.
    #[inline]
    pub fn response(&self, d: f64) -> f64 {
        if d <= self.offset && self.decay >= 0.0 {
            return 1.0; // exp of a non-negative number is at least 1: saturated, no exp call
        }
        (-self.decay * (d - self.offset)).exp().min(1.0)
    }

    /// The quantised reading `⌊levels · v + ½⌋ / levels` of `v` in [0, 1].
    #[inline]
    pub fn quantise(&self, v: f64) -> f64 {
        // v · levels + ½ ≥ 0, so truncation is ⌊·⌋ (one instruction, not a libm call)
        ((v * self.levels + 0.5) as u64) as f64 / self.levels
    }

    /// How far from the robot centre any ray can reach, mm.
    pub fn reach(&self) -> f64 {
        self.layout
            .iter()
            .map(|s| s.x.hypot(s.y) + self.range)
            .fold(0.0, f64::max)
    }

    /// Precomputes the sensor points and ray directions in the robot frame.
    pub fn prepare(&self) -> SensorArray {
        let mut points = [Point2::origin(); SENSORS];
        let mut rays = [[Vector2::zeros(); 3]; SENSORS];
        for (k, s) in self.layout.iter().enumerate() {
            points[k] = Point2::new(s.x, s.y);
            for (j, a) in [
                s.direction + self.spread,
                s.direction,
                s.direction - self.spread,
            ]
            .into_iter()
            .enumerate()
            {
                rays[k][j] = Vector2::new(a.cos(), a.sin());
            }
        }
        // every quantised value, by level: a lookup instead of a division per reading
        let top = self.levels + 0.5;
        let levels = if self.levels.fract() == 0.0 && (1.0..=65_535.0).contains(&self.levels) {
            (0..=top as usize).map(|q| q as f64 / self.levels).collect()
        } else {
            Vec::new()
        };
        SensorArray {
            model: self.clone(),
            points,
            rays,
            reach: self.reach(),
            levels,
        }
    }
}

/// A [`SensorModel`] with its geometry precomputed, ready to read.
#[derive(Debug, Clone)]
pub struct SensorArray {
    model: SensorModel,
    points: [Point2<f64>; SENSORS],
    rays: [[Vector2<f64>; 3]; SENSORS],
    reach: f64,
    /// `q / levels` for every level `q` (empty when `levels` is not a whole number).
    levels: Vec<f64>,
}

/// The box of every noisy reading of a pose as quantisation levels
/// ([`SensorArray::level_box`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct LevelBox {
    /// Lowest level of each reading.
    pub(crate) lo: [u16; SENSORS],
    /// Highest level of each reading.
    pub(crate) hi: [u16; SENSORS],
    /// Each reading's index among the step's draws (meaningful where it draws).
    pub(crate) draw_at: [u8; SENSORS],
    /// Draws the step takes.
    pub(crate) draws: u64,
}

/// The sensors' points and rays of a robot at one heading, relative to its centre
/// ([`SensorArray::turned`]).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Turned {
    /// Each sensor's point, mm from the centre.
    points: [Vector; SENSORS],
    /// Each sensor's three unit ray directions.
    dirs: [[Vector; 3]; SENSORS],
    /// Each ray's far end from its sensor point (direction × range), mm.
    ends: [[Vector; 3]; SENSORS],
    /// Each sensor's box of its three rays relative to the centre, grown by [`FAN_SLACK`]:
    /// moved to a centre, it holds the box [`SensorArray::raw_near`] computes there. Kept
    /// by coordinate (`[lo.x, lo.y, hi.x, hi.y]`, each over the sensors), so that the eight
    /// sensors are tested against a shape side by side.
    fans: [[f64; SENSORS]; 4],
}

/// How much a sensor's relative box of rays is grown, mm: moved to a centre it differs
/// from the box computed at that centre by a few rounding errors of the coordinates
/// (about 1e-13 mm in a room of metres).
const FAN_SLACK: f64 = 1e-9;

/// Most shapes considered at once before falling back to the whole culling list.
const MAX_CANDIDATES: usize = 64;

impl SensorArray {
    /// The model.
    pub fn model(&self) -> &SensorModel {
        &self.model
    }

    /// Reads all sensors of a robot at `pose` into `out` (values in [0, 1]).
    pub fn read(
        &self,
        geometry: &Geometry,
        pose: &Isometry2<f64>,
        noise: Option<(&mut StreamRng, NoiseModel)>,
        out: &mut [f64; SENSORS],
    ) {
        let mut raw = [0.0; SENSORS];
        self.raw(geometry, pose, &mut raw);
        self.finish(&raw, noise, out);
    }

    /// The noise-free, unquantised readings `v` at `pose`: they depend on the pose alone,
    /// so a rollout may reuse them while the robot stays put.
    pub fn raw(&self, geometry: &Geometry, pose: &Isometry2<f64>, out: &mut [f64; SENSORS]) {
        let centre = to_parry(&Point2::from(pose.translation.vector));
        self.raw_turned(geometry, centre, &self.turned(&pose.rotation), out);
    }

    /// The sensor points and rays of a robot turned by `rotation` (its heading), relative to
    /// its centre: what [`SensorArray::raw`] computes first, kept by a rollout per lattice
    /// heading. The same arithmetic as turning them at every read, so the same bits.
    pub(crate) fn turned(&self, rotation: &UnitComplex<f64>) -> Turned {
        let range = self.model.range;
        let points = self.points.map(|p| to_parry(&rotation.transform_point(&p)));
        let dirs = self
            .rays
            .map(|rays| rays.map(|r| dir_to_parry(&rotation.transform_vector(&r))));
        let ends = dirs.map(|d| d.map(|d| d * range));
        let boxes: [Aabb; SENSORS] = std::array::from_fn(|k| {
            let p = points[k];
            ends[k]
                .iter()
                .fold(Aabb::of(p, p), |b, &e| b.with(p + e))
                .grown(FAN_SLACK)
        });
        let fans = [
            boxes.map(|b| b.lo.x),
            boxes.map(|b| b.lo.y),
            boxes.map(|b| b.hi.x),
            boxes.map(|b| b.hi.y),
        ];
        Turned {
            points,
            dirs,
            ends,
            fans,
        }
    }

    /// [`SensorArray::raw`] of a robot centred at `centre` and turned as `turned`.
    pub(crate) fn raw_turned(
        &self,
        geometry: &Geometry,
        centre: Vector,
        turned: &Turned,
        out: &mut [f64; SENSORS],
    ) {
        self.raw_near(geometry, self.near(geometry, centre), centre, turned, out);
    }

    /// The shapes a robot centred at `centre` may see: the culling list of its cell, or
    /// every shape for rays longer than the culling grid was built for.
    #[inline]
    pub(crate) fn near<'g>(&self, geometry: &'g Geometry, centre: Vector) -> &'g [u32] {
        geometry.near_within(centre, self.reach)
    }

    /// [`SensorArray::raw_turned`] given the shapes [`SensorArray::near`] lists.
    pub(crate) fn raw_near(
        &self,
        geometry: &Geometry,
        near: &[u32],
        centre: Vector,
        turned: &Turned,
        out: &mut [f64; SENSORS],
    ) {
        *out = [0.0; SENSORS];
        let reach = Aabb::of(centre, centre).grown(self.reach);
        let mut cand = [0u32; MAX_CANDIDATES];
        let mut n = 0;
        for &k in near {
            if geometry.aabb(k).overlaps(&reach) {
                if n == MAX_CANDIDATES {
                    n = usize::MAX;
                    break;
                }
                cand[n] = k;
                n += 1;
            }
        }
        let cand: &[u32] = match n {
            0 => return,
            usize::MAX => near,
            _ => &cand[..n],
        };
        // most sensors face away from every shape: the relative boxes, moved to the centre
        // (the same sums as `Aabb::translated`), rule them out, all eight side by side
        let [lx, ly, hx, hy] = &turned.fans;
        let mut facing = 0u32;
        for &s in cand {
            let b = geometry.aabb(s);
            let lanes: [bool; SENSORS] = std::array::from_fn(|k| {
                (b.lo.x <= hx[k] + centre.x)
                    & (lx[k] + centre.x <= b.hi.x)
                    & (b.lo.y <= hy[k] + centre.y)
                    & (ly[k] + centre.y <= b.hi.y)
            });
            facing |= lanes
                .iter()
                .enumerate()
                .fold(0, |m, (k, &l)| m | (u32::from(l) << k));
        }
        let m = &self.model;
        while facing != 0 {
            let k = facing.trailing_zeros() as usize;
            facing &= facing - 1;
            let (o, point, dirs, ends) = (
                &mut out[k],
                &turned.points[k],
                &turned.dirs[k],
                &turned.ends[k],
            );
            // the isometry's point: the turned offset plus the translation
            let p = *point + centre;
            // the box of each ray: a shape outside it is not hit
            let ray_box = ends.map(|e| Aabb::of(p, p + e));
            let mut hit = [f64::INFINITY; 3];
            for &k in cand {
                let shape_box = geometry.aabb(k);
                let crossed = ray_box.map(|r| shape_box.overlaps(&r));
                for j in 0..3 {
                    if crossed[j] {
                        let max = hit[j].min(m.range);
                        if let Some(t) = geometry.ray_distance(k, p, dirs[j], max) {
                            hit[j] = t;
                        }
                    }
                }
            }
            if hit == [f64::INFINITY; 3] {
                continue; // no ray hit: the reading stays 0
            }
            let r = hit.map(|d| if d.is_finite() { m.response(d) } else { 0.0 });
            *o = (r[0] + 2.0 * r[1] + r[2]) / 4.0;
        }
    }

    /// Applies noise (when a stream and model are given) and quantisation to raw readings.
    #[inline]
    pub fn finish(
        &self,
        raw: &[f64; SENSORS],
        mut noise: Option<(&mut StreamRng, NoiseModel)>,
        out: &mut [f64; SENSORS],
    ) {
        let table = !self.levels.is_empty();
        if let Some((rng, NoiseModel::AdditiveAll)) = noise.as_mut().filter(|_| table) {
            // every reading draws, in sensor order: the draws peeked from the counter (each
            // independent of the others) and then skipped, the same numbers as drawn one by
            // one; with a table of levels (a whole number of them), so that its division
            // below is `quantised`'s (else the loop below, one reading at a time)
            let (a, levels) = (self.model.noise, self.model.levels);
            let u: [f64; SENSORS] = rng.peek_symmetric_n(a);
            rng.skip(SENSORS as u64);
            // `quantised` lane by lane: the level `⌊levels · v + ½⌋` (v in [0, 1] after the
            // clamp) over the levels, the table's own division
            for ((o, &v), u) in out.iter_mut().zip(raw).zip(u) {
                let v = NoiseModel::AdditiveAll.apply(v, u);
                *o = (v * levels + 0.5).trunc() / levels;
            }
            return;
        }
        for (o, &v) in out.iter_mut().zip(raw) {
            *o = match noise.as_mut() {
                Some((rng, model)) if model.draws(v) => {
                    let u = rng.symmetric(self.model.noise);
                    self.quantised(model.apply(v, u))
                }
                _ => self.quantised(v),
            };
        }
    }

    /// The box every reading [`SensorArray::finish`] can make of `raw` lies in, whatever
    /// the noise draws `u ∈ [−noise, noise)`: noise and quantisation are monotone in `u`
    /// (so is their rounding), so the ends are the readings at `u = ∓noise`. Also returns
    /// how many draws `finish` takes (one per reading that [`NoiseModel::draws`]).
    pub fn bounds(
        &self,
        raw: &[f64; SENSORS],
        noise: Option<NoiseModel>,
    ) -> ([f64; SENSORS], [f64; SENSORS], u64) {
        let (mut lo, mut hi, mut draws) = ([0.0; SENSORS], [0.0; SENSORS], 0);
        let a = self.model.noise;
        for ((l, h), &v) in lo.iter_mut().zip(&mut hi).zip(raw) {
            (*l, *h) = match noise {
                Some(model) if model.draws(v) => {
                    draws += 1;
                    let ends = [-a, a].map(|u| self.quantised(model.apply(v, u)));
                    (ends[0].min(ends[1]), ends[0].max(ends[1]))
                }
                _ => (self.quantised(v), self.quantised(v)),
            };
        }
        (lo, hi, draws)
    }

    /// The box of [`SensorArray::bounds`] as quantisation levels `q` (a reading is
    /// `q / levels`), exact at its ends: the levels of the smallest and the largest draw
    /// ([`StreamRng::symmetric_max`]); with each reading's draw index (its place among the
    /// step's draws) and the number of draws. `None` when the levels are not a whole
    /// number up to 65 535 (no lookup table).
    pub(crate) fn level_box(
        &self,
        raw: &[f64; SENSORS],
        noise: Option<NoiseModel>,
    ) -> Option<LevelBox> {
        if self.levels.is_empty() {
            return None;
        }
        let a = self.model.noise;
        let ends = [-a, StreamRng::symmetric_max(a)];
        let mut b = LevelBox {
            lo: [0; SENSORS],
            hi: [0; SENSORS],
            draw_at: [0; SENSORS],
            draws: 0,
        };
        for (i, &v) in raw.iter().enumerate() {
            b.draw_at[i] = b.draws as u8;
            (b.lo[i], b.hi[i]) = match noise {
                Some(model) if model.draws(v) => {
                    b.draws += 1;
                    let [l, h] = ends.map(|u| self.level(model.apply(v, u)));
                    (l.min(h), l.max(h))
                }
                _ => (self.level(v), self.level(v)),
            };
        }
        Some(b)
    }

    /// The level of the reading `v` of sensor `i` with the step's noise (`rng` before the
    /// step's first draw, `draw_at` its index among the step's draws), as
    /// [`SensorArray::finish`] would make it, without advancing the stream.
    #[inline]
    pub(crate) fn noisy_level(
        &self,
        v: f64,
        noise: Option<(&StreamRng, NoiseModel)>,
        draw_at: u8,
    ) -> u16 {
        match noise {
            Some((rng, model)) if model.draws(v) => {
                let u = rng.peek_symmetric(u64::from(draw_at), self.model.noise);
                self.level_at(v, model, u)
            }
            _ => self.level(v),
        }
    }

    /// The level of the reading `v` with the draw `u` under `model`.
    #[inline]
    pub(crate) fn level_at(&self, v: f64, model: NoiseModel, u: f64) -> u16 {
        self.level(model.apply(v, u))
    }

    /// A level that splits the reading `v`'s levels `lo..=hi` (`lo < hi`) under `model`
    /// near the middle of the draws that give them (a guess, for the noise tree: any level
    /// in `lo..hi` is correct): the draw halfway between the draws of `lo` and `hi` by the
    /// model's inverse, ignoring the rounding.
    pub(crate) fn split_level(&self, v: f64, model: NoiseModel, lo: u16, hi: u16) -> u16 {
        let (a, levels) = (self.model.noise, self.model.levels);
        let to_u = |q: f64| match model {
            NoiseModel::Multiplicative if v > 0.0 => q / (levels * v) - 1.0,
            _ => q / levels - v,
        };
        let u0 = to_u(f64::from(lo) - 0.5).max(-a);
        let u1 = to_u(f64::from(hi) + 0.5).min(a);
        let t = self.level_at(v, model, (u0 + u1) / 2.0);
        t.clamp(lo, hi - 1)
    }

    /// The reading of level `q`: [`SensorArray::quantised`] of any `v` of that level.
    #[inline]
    pub(crate) fn value(&self, q: u16) -> f64 {
        self.levels[usize::from(q)]
    }

    /// The level `⌊levels · v + ½⌋` of `v` in [0, 1] (a lookup table exists).
    #[inline]
    fn level(&self, v: f64) -> u16 {
        (v * self.model.levels + 0.5) as u16
    }

    /// `v` (in [0, 1]) quantised: [`SensorModel::quantise`], by lookup.
    #[inline]
    fn quantised(&self, v: f64) -> f64 {
        // v · levels + ½ is in [0, levels + ½]: i64 truncation is ⌊·⌋ (one instruction)
        let q = (v * self.model.levels + 0.5) as i64;
        match usize::try_from(q).ok().and_then(|q| self.levels.get(q)) {
            Some(&level) => level,
            None => self.model.quantise(v),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    /// `finish` under `additive-all` computes the eight readings side by side; each must be
    /// the reading of the level [`SensorArray::noisy_level`] gives it one at a time (the
    /// noise trees' path), and the stream must end eight draws on. Levels that are not a
    /// whole number (no table) take the loop of one reading at a time: its readings are the
    /// quantised draws too.
    #[test]
    fn additive_all_readings_side_by_side_are_each_readings_level() {
        let odd = SensorModel {
            levels: 1023.5,
            ..SensorModel::default()
        }
        .prepare();
        assert!(odd.levels.is_empty());
        let sensors = SensorModel::default().prepare();
        let edges = [
            0.0,
            1e-300,
            0.5 / 1023.0,
            0.25,
            0.5,
            1.0 - 1e-16,
            1.0,
            0.049,
            0.951,
        ];
        let mut pick = StreamRng::new(1, 1, Stream::Controller);
        for trial in 0..2000u64 {
            let raw: [f64; SENSORS] = std::array::from_fn(|k| match (trial + k as u64) % 3 {
                0 => edges[(trial as usize + k) % edges.len()],
                _ => pick.next_f64(),
            });
            let rng = StreamRng::new(trial, 3, Stream::SensorNoise);
            let model = NoiseModel::AdditiveAll;
            let mut out = [0.0; SENSORS];
            let mut drawn = rng.clone();
            sensors.finish(&raw, Some((&mut drawn, model)), &mut out);
            for k in 0..SENSORS {
                let q = sensors.noisy_level(raw[k], Some((&rng, model)), k as u8);
                let each = sensors.value(q);
                assert_eq!(
                    out[k].to_bits(),
                    each.to_bits(),
                    "raw {:?}, sensor {k}",
                    raw[k]
                );
            }
            let mut after = rng.clone();
            after.skip(SENSORS as u64);
            assert_eq!(drawn.next_u64(), after.next_u64());
            let mut drawn = rng.clone();
            odd.finish(&raw, Some((&mut drawn, model)), &mut out);
            for k in 0..SENSORS {
                let u = rng.peek_symmetric(k as u64, odd.model.noise);
                let each = odd.quantised(model.apply(raw[k], u));
                assert_eq!(
                    out[k].to_bits(),
                    each.to_bits(),
                    "1023.5 levels, sensor {k}"
                );
            }
            let mut after = rng.clone();
            after.skip(SENSORS as u64);
            assert_eq!(drawn.next_u64(), after.next_u64());
        }
    }
}
