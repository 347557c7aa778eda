//! The evolved 8-5-2 [`Network`]: its genome layout and the interval proof of its action.

mod linear;

pub use linear::Linear;

use super::{ActionSet, BoxProof, Controller};
use crate::error::{Error, Result};
use crate::rng::StreamRng;
use crate::robot::Action;
use crate::sensor::SENSORS;

/// Inputs of the network.
pub const INPUTS: usize = SENSORS;
/// Hidden units of the network.
pub const HIDDEN: usize = 5;
/// Outputs of the network (left and right motor).
pub const OUTPUTS: usize = 2;
/// The hidden units rounded up to a whole number of 2- and 4-lane vectors.
const LANES: usize = 6;
/// Genome length: W1 (5 × 8), b1 (5), W2 (2 × 5), b2 (2).
pub const GENOME_SIZE: usize = HIDDEN * INPUTS + HIDDEN + OUTPUTS * HIDDEN + OUTPUTS;

/// Points per unit of `z` of the table [`lerp_tanh`] interpolates (a power of two, so that
/// every point `−TABLE_END + i / TABLE_DENSITY` is exact).
const TABLE_DENSITY: f64 = 32.0;
/// The table covers `z ∈ [−TABLE_END, TABLE_END]`; beyond it [`tanh`] is ±1.
const TABLE_END: f64 = 20.0;
/// Table points: `2 · TABLE_END · TABLE_DENSITY + 1`.
const TABLE_LEN: usize = 1281;

/// A bound on `|lerp_tanh(z) − tanh(z)|` (the computed [`tanh`]), every `z`: linear
/// interpolation between points `h = 1/32` apart is within `h²/8 · max |tanh''|`
/// (`max |tanh''| = 4 / (3√3) < 0.77`) of the true tanh, that is 9.4e-5; the table's points
/// are the computed [`tanh`], within 2.5e-16 of the true one, and the interpolation's own
/// rounding is below 1e-14.
const LERP_ERROR: f64 = 1e-4;

/// The widening of the hidden units' bounds in [`Network::act_in_box`]: [`LERP_ERROR`]
/// plus the computed tanh's distance from the true one (2.5e-16), rounded up.
const BOX_SLACK: f64 = 1.0001e-4;

/// [`tanh`] at the table points `−TABLE_END + i / TABLE_DENSITY`, each with the step to
/// the next point (0 at the last): `[tanh(z_i), tanh(z_{i+1}) − tanh(z_i)]`, one load.
type Table = [[f64; 2]; TABLE_LEN];

/// The table of [`lerp_tanh`], computed once.
fn table() -> &'static Table {
    static TABLE: std::sync::OnceLock<Table> = std::sync::OnceLock::new();
    TABLE.get_or_init(|| {
        let point = |i: usize| tanh(i as f64 / TABLE_DENSITY - TABLE_END);
        std::array::from_fn(|i| {
            let a = point(i);
            [a, point((i + 1).min(TABLE_LEN - 1)) - a]
        })
    })
}

/// `tanh(z)` within [`LERP_ERROR`] (NaN for a NaN `z`): linear interpolation in
/// [`table`], no `exp`, no branch. Beyond the table its end points are taken: ±1, what the
/// computed [`tanh`] gives there.
#[inline(always)]
fn lerp_tanh(table: &Table, z: f64) -> f64 {
    let last = (TABLE_LEN - 1) as f64;
    // in [0, 1280], or NaN; truncation is ⌊s⌋ (one conversion; NaN gives 0)
    let s = ((z + TABLE_END) * TABLE_DENSITY).clamp(0.0, last);
    let i = s as u32 as usize;
    let [a, step] = table[i.min(TABLE_LEN - 1)];
    a + (s - i as f64) * step
}

/// The 8-5-2 network of the paper, with biases and tanh units.
///
/// `h = tanh(W1 · s + b1)`, `o = tanh(W2 · h + b2)`; output 0 drives the left motor,
/// output 1 the right, `o ≥ 0` meaning forward: (+,+) → A1, (−,+) → A2 (left),
/// (+,−) → A3 (right), (−,−) → A4. Because tanh is odd and increasing, `o ≥ 0` exactly when
/// its argument is ≥ 0, so the outputs' tanh is not evaluated. The hidden units' tanh is
/// first taken from an interpolated table ([`LERP_ERROR`]): when each output's
/// value is farther from 0 than that error can move it, its sign is the full evaluation's;
/// else the network is evaluated in full.
#[derive(Debug, Clone)]
pub struct Network {
    w1: [[f64; INPUTS]; HIDDEN],
    /// `w1` transposed, by input, each row padded to [`LANES`] with zeros: the hidden
    /// sums of [`Network::decide`] computed side by side.
    w1t: [[f64; LANES]; INPUTS],
    b1: [f64; HIDDEN],
    w2: [[f64; HIDDEN]; OUTPUTS],
    b2: [f64; OUTPUTS],
    /// `settled[k]`: `LERP_ERROR · Σ_j |w2[k][j]|` plus `1e-9 · (|b2[k]| + Σ_j |w2[k][j]|)`
    /// (far above any rounding error of the sums): how far the interpolated output may lie
    /// from the computed one.
    settled: [f64; OUTPUTS],
    /// `centred[k]`: how far output `k`'s interpolated value at a point may lie from the
    /// network's real-valued output there, rounding of the hidden sums passed on included
    /// (for the mean-value bounds of [`Network::prove_box`]).
    centred: [f64; OUTPUTS],
    table: &'static Table,
}

impl Network {
    /// The network of `genome` (layout in [`GENOME_SIZE`]); every weight must be finite.
    pub fn new(genome: &[f64]) -> Result<Network> {
        if genome.len() != GENOME_SIZE {
            return Err(Error::genome(format!(
                "a genome has {GENOME_SIZE} numbers, got {}",
                genome.len()
            )));
        }
        if let Some(i) = genome.iter().position(|w| !w.is_finite()) {
            return Err(Error::genome(format!(
                "genome[{i}] is {}, expected a finite number",
                genome[i]
            )));
        }
        let mut g = genome.iter().copied();
        let mut next = || g.next().unwrap_or(0.0);
        let mut net = Network {
            w1: [[0.0; INPUTS]; HIDDEN],
            w1t: [[0.0; LANES]; INPUTS],
            b1: [0.0; HIDDEN],
            w2: [[0.0; HIDDEN]; OUTPUTS],
            b2: [0.0; OUTPUTS],
            settled: [0.0; OUTPUTS],
            centred: [0.0; OUTPUTS],
            table: table(),
        };
        net.w1.iter_mut().flatten().for_each(|w| *w = next());
        for (j, row) in net.w1.iter().enumerate() {
            for (i, &w) in row.iter().enumerate() {
                net.w1t[i][j] = w;
            }
        }
        net.b1.iter_mut().for_each(|w| *w = next());
        net.w2.iter_mut().flatten().for_each(|w| *w = next());
        net.b2.iter_mut().for_each(|w| *w = next());
        for k in 0..OUTPUTS {
            let weights: f64 = net.w2[k].iter().map(|w| w.abs()).sum();
            net.settled[k] = LERP_ERROR * weights + 1e-9 * (net.b2[k].abs() + weights);
            let hidden: f64 = (0..HIDDEN)
                .map(|j| {
                    let scale =
                        1.0 + net.b1[j].abs() + net.w1[j].iter().map(|w| w.abs()).sum::<f64>();
                    net.w2[k][j].abs() * (BOX_SLACK + 1e-9 * scale)
                })
                .sum();
            net.centred[k] = hidden + 1e-9 * (net.b2[k].abs() + weights);
        }
        // the widening of the hidden bounds covers the hidden sums' rounding, which the
        // mean-value bounds need, for sums of magnitude below 1e6 (far beyond any evolved
        // genome): larger ones get no mean-value bounds
        let large = (0..HIDDEN)
            .any(|j| net.b1[j].abs() + net.w1[j].iter().map(|w| w.abs()).sum::<f64>() >= 1e6);
        if large {
            net.centred = [f64::INFINITY; OUTPUTS];
        }
        Ok(net)
    }

    /// The output pre-activations `W2 · h + b2` for `inputs`.
    pub fn outputs(&self, inputs: &[f64; INPUTS]) -> [f64; OUTPUTS] {
        let mut h = [0.0; HIDDEN];
        for (hj, (row, b)) in h.iter_mut().zip(self.w1.iter().zip(self.b1)) {
            let z = row.iter().zip(inputs).fold(b, |acc, (w, x)| acc + w * x);
            *hj = tanh(z);
        }
        let mut o = [0.0; OUTPUTS];
        for (ok, (row, b)) in o.iter_mut().zip(self.w2.iter().zip(self.b2)) {
            *ok = row.iter().zip(&h).fold(b, |acc, (w, x)| acc + w * x);
        }
        o
    }

    /// The action for `inputs`: the signs of [`Network::outputs`].
    ///
    /// The hidden sums are [`Network::outputs`]'s; their tanh is interpolated
    /// ([`lerp_tanh`]), and when each output sum is farther from 0 than `settled` (the
    /// interpolation error through the output weights, plus a margin far above rounding
    /// error) its sign is the full evaluation's. Otherwise (rarely: an output within about
    /// 1e-4 of 0, or a NaN) the outputs are evaluated exactly as [`Network::outputs`] does,
    /// so the action is always that of the full evaluation.
    #[inline]
    fn decide(&self, inputs: &[f64; INPUTS]) -> Action {
        // each unit's sum b + w0·x0 + w1·x1 + … in that order, as `outputs` adds it; the
        // units side by side (lanes past the fifth add zeros and are not used)
        let mut lanes = [0.0; LANES];
        lanes[..HIDDEN].copy_from_slice(&self.b1);
        for (row, &x) in self.w1t.iter().zip(inputs) {
            for (l, &w) in lanes.iter_mut().zip(row) {
                *l += w * x;
            }
        }
        let z: [f64; HIDDEN] = std::array::from_fn(|j| lanes[j]);
        let h = z.map(|zj| lerp_tanh(self.table, zj));
        let mut o = [0.0; OUTPUTS];
        for (ok, (row, b)) in o.iter_mut().zip(self.w2.iter().zip(self.b2)) {
            *ok = row.iter().zip(&h).fold(b, |acc, (w, x)| acc + w * x);
        }
        if o[0].abs() > self.settled[0] && o[1].abs() > self.settled[1] {
            return Self::action(o);
        }
        let h = z.map(tanh);
        for (ok, (row, b)) in o.iter_mut().zip(self.w2.iter().zip(self.b2)) {
            *ok = row.iter().zip(&h).fold(b, |acc, (w, x)| acc + w * x);
        }
        Self::action(o)
    }

    /// Mean-value bounds on each output over the box `lo..=hi`, given the hidden units'
    /// bounds `hl..=hh` (each a tanh of its sum's bounds, widened).
    ///
    /// With `c` the box's centre and `r` its half-widths, the real-valued output `F` obeys
    /// `|F(x) − F(c)| ≤ Σ_i r_i · |∂F/∂x_i|` somewhere in the box, and
    /// `∂F/∂x_i = Σ_j w2[k][j] · tanh'(z_j) · w1[j][i]`, with `tanh' = 1 − tanh²` between its
    /// values at the ends of unit `j`'s range (largest at the end nearest 0, 1 if the range
    /// holds 0). `F(c)` is taken with the interpolated tanh; `centred` bounds that error,
    /// and the distance from the computed output at a reading to `F` there (rounding of the
    /// sums, the computed tanh); the slopes are widened by 1e-9, the spread by a relative
    /// 1e-9, far above their rounding. Unlike plain interval bounds these keep the hidden
    /// units' correlation (terms of opposite sign cancel), so they are much tighter on
    /// small boxes.
    #[allow(clippy::needless_range_loop)] // matrix indices: clearer than zipped iterators
    fn centred_bounds(
        &self,
        lo: &[f64; SENSORS],
        hi: &[f64; SENSORS],
        hl: &[f64; HIDDEN],
        hh: &[f64; HIDDEN],
    ) -> [(f64, f64); OUTPUTS] {
        let mut c = [0.0; SENSORS];
        let mut r = [0.0; SENSORS];
        for i in 0..SENSORS {
            c[i] = lo[i] + (hi[i] - lo[i]) / 2.0;
            r[i] = (hi[i] - c[i]).max(c[i] - lo[i]) * (1.0 + 1e-12);
        }
        let mut slope = [(0.0, 0.0); HIDDEN];
        let mut hc = [0.0; HIDDEN];
        for j in 0..HIDDEN {
            let z = self.w1[j]
                .iter()
                .zip(&c)
                .fold(self.b1[j], |acc, (w, x)| acc + w * x);
            hc[j] = lerp_tanh(self.table, z);
            // |tanh| is smallest at the range's end nearest 0 (0 if it holds 0)
            let (near, far) = if hl[j] <= 0.0 && hh[j] >= 0.0 {
                (0.0, hl[j].abs().max(hh[j].abs()))
            } else {
                let (a, b) = (hl[j].abs(), hh[j].abs());
                (a.min(b), a.max(b))
            };
            let far = far.min(1.0);
            slope[j] = ((1.0 - far * far) - 1e-9, (1.0 - near * near) + 1e-9);
        }
        let mut out = [(f64::NEG_INFINITY, f64::INFINITY); OUTPUTS];
        for (k, o) in out.iter_mut().enumerate() {
            let mid = self.w2[k]
                .iter()
                .zip(&hc)
                .fold(self.b2[k], |acc, (w, h)| acc + w * h);
            let mut spread = 0.0;
            for i in 0..SENSORS {
                let (mut gl, mut gh) = (0.0, 0.0);
                for j in 0..HIDDEN {
                    let w = self.w2[k][j] * self.w1[j][i];
                    let (a, b) = if w >= 0.0 {
                        slope[j]
                    } else {
                        (slope[j].1, slope[j].0)
                    };
                    gl += w * a;
                    gh += w * b;
                }
                spread += r[i] * gl.abs().max(gh.abs());
            }
            let spread = spread * (1.0 + 1e-9) + self.centred[k];
            if spread.is_finite() && mid.is_finite() {
                *o = (mid - spread, mid + spread);
            }
        }
        out
    }

    /// Bounds on each output over the box `lo..=hi` (the interval bounds of
    /// [`Controller::prove_box`] intersected with [`Network::centred_bounds`]; NaN where a
    /// sum overflows), and each hidden unit's slope of its bounds (`(hh − hl) / (zh − zl)`).
    #[allow(clippy::needless_range_loop)] // matrix indices: clearer than zipped iterators
    fn output_bounds(
        &self,
        lo: &[f64; SENSORS],
        hi: &[f64; SENSORS],
    ) -> ([(f64, f64); OUTPUTS], [f64; HIDDEN]) {
        let (mut hl, mut hh) = ([0.0; HIDDEN], [0.0; HIDDEN]);
        let mut slope = [0.0; HIDDEN];
        for j in 0..HIDDEN {
            let (mut zl, mut zh) = (self.b1[j], self.b1[j]);
            for ((&w, &l), &u) in self.w1[j].iter().zip(lo).zip(hi) {
                let (a, b) = if w >= 0.0 { (l, u) } else { (u, l) };
                zl += w * a;
                zh += w * b;
            }
            hl[j] = lerp_tanh(self.table, zl) - BOX_SLACK;
            hh[j] = lerp_tanh(self.table, zh) + BOX_SLACK;
            if zh > zl {
                slope[j] = (hh[j] - hl[j]) / (zh - zl);
            }
        }
        let mut bounds = [(0.0, 0.0); OUTPUTS];
        for (k, b) in bounds.iter_mut().enumerate() {
            let (mut ol, mut oh) = (self.b2[k], self.b2[k]);
            for ((&w, &l), &u) in self.w2[k].iter().zip(&hl).zip(&hh) {
                let (a, b) = if w >= 0.0 { (l, u) } else { (u, l) };
                ol += w * a;
                oh += w * b;
            }
            *b = (ol, oh);
        }
        // when the interval bounds give each output's sign, tighter bounds give the same
        // signs (the same proof, the same allowed actions): the mean-value bounds are
        // needed only where an output's straddle 0 (or are NaN)
        if bounds.iter().all(|&(ol, oh)| ol >= 0.0 || oh < 0.0) {
            return (bounds, slope);
        }
        let centred = self.centred_bounds(lo, hi, &hl, &hh);
        for (b, c) in bounds.iter_mut().zip(centred) {
            // both bounds hold: the tighter of each
            *b = (b.0.max(c.0), b.1.min(c.1));
        }
        (bounds, slope)
    }

    fn action([left, right]: [f64; OUTPUTS]) -> Action {
        match (left >= 0.0, right >= 0.0) {
            (true, true) => Action::Forward,
            (false, true) => Action::Left,
            (true, false) => Action::Right,
            (false, false) => Action::TurnBack,
        }
    }
}

impl Controller for Network {
    #[inline]
    fn act(&mut self, inputs: &[f64; SENSORS], _rng: &mut StreamRng) -> Action {
        self.decide(inputs)
    }

    fn linear(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> Option<Linear> {
        Network::linear(self, lo, hi)
    }

    /// Interval bounds on [`Network::outputs`] over the box: `act` is the signs of the
    /// outputs for every input, so one action for the whole box is proven when neither
    /// output's bounds straddle 0.
    ///
    /// The bounds on `W1 · s + b1` and on `W2 · h + b2` are exact for the floating-point
    /// sums `outputs` computes: each term takes the box end that minimises (maximises) it
    /// for the weight's sign, and rounding is monotone in every operand, so the same sums
    /// in the same order bound the computed value at every point of the box. The hidden
    /// units' bounds are the interpolated tanh of the sums' bounds widened by [`BOX_SLACK`]:
    /// the true tanh is increasing, the interpolation is within [`LERP_ERROR`] of the
    /// computed tanh and that within 2.5e-16 of the true one, so the computed tanh at any
    /// sum between the bounds lies between them.
    fn act_in_box(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> Option<Action> {
        match self.prove_box(lo, hi) {
            BoxProof::Action(a) => Some(a),
            _ => None,
        }
    }

    /// The actions of every sign pattern the outputs' bounds over the box allow (the
    /// bounds of [`Controller::prove_box`], sound for the computed outputs): an output may
    /// be `≥ 0` unless its upper bound is `< 0`, and `< 0` unless its lower bound is `≥ 0`
    /// (a NaN bound allows both).
    fn may_act(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> ActionSet {
        let ([(l0, h0), (l1, h1)], _) = self.output_bounds(lo, hi);
        // [may be ≥ 0, may be < 0]
        let signs = |l: f64, h: f64| [h >= 0.0 || h.is_nan(), l < 0.0 || l.is_nan()];
        let (s0, s1) = (signs(l0, h0), signs(l1, h1));
        let mut set = 0;
        for (a, b) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            if s0[a] && s1[b] {
                let sign = |neg: usize| if neg == 0 { 1.0 } else { -1.0 };
                set |= 1 << Self::action([sign(a), sign(b)]) as u8;
            }
        }
        set
    }

    /// [`Network::act_in_box`]'s bounds; when an output's straddle 0, the input to split
    /// on is the one whose range moves the undecided outputs most: its width times
    /// `Σ_k Σ_j |w2[k][j]| · s_j · |w1[j][i]|` over the undecided outputs `k`, `s_j` the
    /// slope of unit `j`'s bounds (`(hh − hl) / (zh − zl)`, how much of its range the tanh
    /// passes on).
    #[allow(clippy::needless_range_loop)] // matrix indices: clearer than zipped iterators
    fn prove_box(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> BoxProof {
        let (bounds, slope) = self.output_bounds(lo, hi);
        let mut forward = [false; OUTPUTS];
        let mut undecided = [false; OUTPUTS];
        for (k, (ol, oh)) in bounds.into_iter().enumerate() {
            forward[k] = ol >= 0.0;
            // a NaN bound (sums overflowing) proves nothing
            undecided[k] = !(ol >= 0.0 || oh < 0.0);
        }
        if !undecided.contains(&true) {
            return BoxProof::Action(Self::action(forward.map(|f| if f { 1.0 } else { -1.0 })));
        }
        let mut best = (0.0, None);
        for i in 0..SENSORS {
            let width = hi[i] - lo[i];
            if width <= 0.0 {
                continue;
            }
            let mut pull = 0.0;
            for j in 0..HIDDEN {
                let out: f64 = (0..OUTPUTS)
                    .filter(|&k| undecided[k])
                    .map(|k| self.w2[k][j].abs())
                    .sum();
                pull += out * slope[j] * self.w1[j][i].abs();
            }
            let score = width * pull;
            if score > best.0 || best.1.is_none() {
                best = (score, Some(i));
            }
        }
        best.1.map_or(BoxProof::Open, BoxProof::Split)
    }
}

/// `tanh(z) = (e^{2z} − 1) / (e^{2z} + 1)`, with one `exp` (about three times cheaper than
/// libm's `tanh`); within 2e-16 absolute of `f64::tanh`, exactly ±1 beyond |z| = 20.
#[inline]
pub fn tanh(z: f64) -> f64 {
    if z.abs() > 20.0 {
        return z.signum();
    }
    let e = (2.0 * z).exp();
    (e - 1.0) / (e + 1.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rng::Stream;

    /// The action from the full evaluation, as the model defines it.
    pub(super) fn full(net: &Network, x: &[f64; INPUTS]) -> Action {
        Network::action(net.outputs(x))
    }

    #[test]
    fn interpolated_decisions_equal_the_full_evaluation() {
        let mut rng = StreamRng::new(42, 0, Stream::Controller);
        let (mut exact, mut total) = (0usize, 0usize);
        for g in 0..2000 {
            let scale = [0.01, 1.0, 5.0][g % 3];
            let genome: Vec<f64> = (0..GENOME_SIZE).map(|_| rng.symmetric(scale)).collect();
            let net = Network::new(&genome).unwrap();
            for _ in 0..200 {
                let mut x = [0.0; INPUTS];
                for v in x.iter_mut() {
                    // mostly zeros, some quantised readings, some saturated
                    *v = match rng.below(4) {
                        0 | 1 => 0.0,
                        2 => f64::from(rng.below(1024)) / 1023.0,
                        _ => 1.0,
                    };
                }
                let want = full(&net, &x);
                assert_eq!(net.decide(&x), want, "genome {g}, inputs {x:?}");
                total += 1;
                // count how often the interpolation could not settle an output
                let o = net.outputs(&x);
                exact += usize::from((0..OUTPUTS).any(|k| o[k].abs() <= net.settled[k] * 2.0));
            }
        }
        // the fallback is exercised, and rare
        assert!(exact > 0 && exact < total / 20, "{exact} of {total} near 0");
    }

    #[test]
    fn the_interpolated_tanh_is_within_its_error_bound() {
        let t = table();
        let mut z = -25.0;
        let mut worst = 0.0f64;
        while z < 25.0 {
            worst = worst.max((lerp_tanh(t, z) - tanh(z)).abs());
            z += 0.000_37;
        }
        assert!(worst <= LERP_ERROR && worst > LERP_ERROR / 2.0, "{worst}");
        // the largest z below TABLE_END: z + TABLE_END rounds to 2 · TABLE_END, so the
        // interpolation starts at the table's last point (and must not read past it)
        let last = f64::from_bits(TABLE_END.to_bits() - 1);
        assert_eq!((last + TABLE_END) * TABLE_DENSITY, (TABLE_LEN - 1) as f64);
        for z in [last, -last] {
            assert!((lerp_tanh(t, z) - tanh(z)).abs() <= LERP_ERROR, "{z}");
        }
        assert!(lerp_tanh(t, f64::NAN).is_nan());
        assert_eq!(lerp_tanh(t, f64::INFINITY), 1.0);
    }

    #[test]
    fn outputs_within_the_interpolation_error_of_zero_are_evaluated_exactly() {
        // b2[0] cancels the hidden contribution but for 1e-6, less than the interpolation
        // error: the sign must be the full evaluation's, whichever side the error lies on
        for delta in [-1e-6, -1e-9, 0.0, 1e-9, 1e-6] {
            for z in [0.013, 0.5, 1.37, 3.0] {
                let mut genome = vec![0.0; GENOME_SIZE];
                genome[40] = z; // b1[0]
                genome[45] = 1.0; // W2[0][0]
                genome[55] = -tanh(z) + delta; // b2[0]
                genome[56] = 0.5; // b2[1]
                let net = Network::new(&genome).unwrap();
                let x = [0.0; INPUTS];
                assert_eq!(net.decide(&x), full(&net, &x), "z {z} delta {delta}");
            }
        }
    }

    #[test]
    fn a_knife_edge_output_is_summed_exactly() {
        // b2[0] cancels the hidden contribution exactly: the lazy path must fall back to the
        // full sum and agree with it on the sign of an output that is (nearly) zero
        let mut genome = vec![0.0; GENOME_SIZE];
        genome[40] = 1.0; // b1[0]
        genome[45] = 1.0; // W2[0][0]
        genome[55] = -(1.0f64).tanh(); // b2[0]
        genome[56] = 0.5; // b2[1]
        let net = Network::new(&genome).unwrap();
        let x = [0.0; INPUTS];
        assert_eq!(net.decide(&x), full(&net, &x));
    }

    #[test]
    fn tanh_matches_std_within_two_ulps_of_one() {
        let mut z = -25.0;
        while z < 25.0 {
            assert!((tanh(z) - z.tanh()).abs() <= 2.5e-16, "z = {z}");
            z += 0.000_37;
        }
        assert_eq!(tanh(0.0), 0.0);
        assert_eq!(tanh(30.0), 1.0);
        assert_eq!(tanh(-30.0), -1.0);
        // beyond where e^{2z} overflows the formula would give NaN
        for (z, want) in [
            (1e3, 1.0),
            (-1e3, -1.0),
            (f64::INFINITY, 1.0),
            (f64::MIN, -1.0),
        ] {
            assert_eq!(tanh(z), want, "{z}");
        }
    }

    /// Two hidden units on the same input that partly cancel: output 0 is
    /// `tanh(x0) − tanh(x0) / 2 + b`, with `b` putting it at 0.0537 at x0 = 0.5. Over x0
    /// in [0.4, 0.6] plain interval bounds give [−0.066, 0.170] and prove nothing. The
    /// mean-value bounds, with each unit's slope in [1 − tanh² 0.6, 1 − tanh² 0.4] =
    /// [0.7116, 0.8556], give 0.0537 ± 0.1 · 0.4999 (+ the interpolation's slack) and prove
    /// it positive; a lower slope bound of 1 (the mutant `far * far` → `far + far`) widens
    /// that to ± 0.057 and does not.
    #[test]
    fn the_mean_value_bounds_prove_a_box_where_cancelling_units_defeat_intervals() {
        let mut genome = vec![0.0; GENOME_SIZE];
        genome[0] = 1.0; // W1[0][0]
        genome[8] = 1.0; // W1[1][0]
        genome[45] = 1.0; // W2[0][0]
        genome[46] = -0.5; // W2[0][1]
        genome[55] = 0.0537 - 0.5 * tanh(0.5); // b2[0]
        genome[56] = 1.0; // b2[1]
        let net = Network::new(&genome).unwrap();
        let (mut lo, mut hi) = ([0.0; INPUTS], [0.0; INPUTS]);
        (lo[0], hi[0]) = (0.4, 0.6);
        let want = full(&net, &[0.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]);
        assert_eq!(net.prove_box(&lo, &hi), BoxProof::Action(want));
        // and the proof is right: every reading of the box takes that action
        for t in 0..=100 {
            let x0 = 0.4 + 0.2 * f64::from(t) / 100.0;
            assert_eq!(full(&net, &[x0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]), want);
        }
    }

    /// Output 0 is `tanh(2 x2 + x6) − 0.3`, undecided over x2 in [0, 0.05], x6 in [0, 0.5]
    /// (the other inputs fixed at 0). Each input's pull is its width times |w2| · slope ·
    /// |w1|: 0.05 · 2s for x2, 0.5 · s for x6, so the box is split on x6 (a sum of width
    /// and pull would pick x2, and so would slopes left at 0: the first input with a width).
    #[test]
    fn an_undecided_box_is_split_on_the_input_that_moves_the_output_most() {
        let mut genome = vec![0.0; GENOME_SIZE];
        genome[2] = 2.0; // W1[0][2]
        genome[6] = 1.0; // W1[0][6]
        genome[45] = 1.0; // W2[0][0]
        genome[55] = -0.3; // b2[0]
        genome[56] = 1.0; // b2[1]
        let net = Network::new(&genome).unwrap();
        let (lo, mut hi) = ([0.0; INPUTS], [0.0; INPUTS]);
        (hi[2], hi[6]) = (0.05, 0.5);
        assert_eq!(net.prove_box(&lo, &hi), BoxProof::Split(6));
    }

    /// An input whose reading is fixed (a box of width 0) is never split on, however much
    /// it weighs: here x4 = 0.9 with weight 3 in `tanh(2 x2 + x6 + 3 x4) − 0.994`, undecided
    /// over x2 in [0, 0.05], x6 in [0, 0.5] (a width taken as `hi + lo` would pick x4).
    #[test]
    fn a_fixed_reading_is_never_split_on() {
        let mut genome = vec![0.0; GENOME_SIZE];
        genome[2] = 2.0; // W1[0][2]
        genome[4] = 3.0; // W1[0][4]
        genome[6] = 1.0; // W1[0][6]
        genome[45] = 1.0; // W2[0][0]
        genome[55] = -0.994; // b2[0]
        genome[56] = 1.0; // b2[1]
        let net = Network::new(&genome).unwrap();
        let (mut lo, mut hi) = ([0.0; INPUTS], [0.0; INPUTS]);
        (lo[4], hi[4]) = (0.9, 0.9);
        (hi[2], hi[6]) = (0.05, 0.5);
        assert_eq!(net.prove_box(&lo, &hi), BoxProof::Split(6));
    }
}
