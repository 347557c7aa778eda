//! The evolved 8-5-2 [`Network`]: its genome layout and the interval proof of its action.

use super::Controller;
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
/// Genome length: W1 (5 × 8), b1 (5), W2 (2 × 5), b2 (2).
pub const GENOME_SIZE: usize = HIDDEN * INPUTS + HIDDEN + OUTPUTS * HIDDEN + OUTPUTS;

/// Slack, absolute, on the hidden units' bounds in [`Network::act_in_box`]: the computed
/// tanh need not be monotone to the last bit (it is within 2.5e-16 of the true one).
const TANH_SLACK: f64 = 1e-12;

/// The 8-5-2 network of the paper, with biases and tanh units.
///
/// `h = tanh(W1 · s + b1)`, `o = tanh(W2 · h + b2)`; output 0 drives the left motor,
/// output 1 the right, `o ≥ 0` meaning forward: (+,+) → A1, (−,+) → A2 (left),
/// (+,−) → A3 (right), (−,−) → A4. Because tanh is odd and increasing, `o ≥ 0` exactly when
/// its argument is ≥ 0, so the outputs' tanh is not evaluated. With all inputs 0 (nothing in
/// range, the common case) the action is fixed per genome and computed once.
#[derive(Debug, Clone)]
pub struct Network {
    w1: [[f64; INPUTS]; HIDDEN],
    b1: [f64; HIDDEN],
    w2: [[f64; HIDDEN]; OUTPUTS],
    b2: [f64; OUTPUTS],
    blind: Action,
    /// Hidden units by decreasing influence `|w2[0][j]| + |w2[1][j]|`.
    order: [usize; HIDDEN],
    /// `rest[i][k]`: `Σ |w2[k][j]|` over the units after position `i` of `order`.
    rest: [[f64; OUTPUTS]; HIDDEN + 1],
    /// `margin[k]`: `1e-9 · (|b2[k]| + Σ_j |w2[k][j]|)`, far above any rounding error.
    margin: [f64; OUTPUTS],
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
            b1: [0.0; HIDDEN],
            w2: [[0.0; HIDDEN]; OUTPUTS],
            b2: [0.0; OUTPUTS],
            blind: Action::Forward,
            order: [0, 1, 2, 3, 4],
            rest: [[0.0; OUTPUTS]; HIDDEN + 1],
            margin: [0.0; OUTPUTS],
        };
        net.w1.iter_mut().flatten().for_each(|w| *w = next());
        net.b1.iter_mut().for_each(|w| *w = next());
        net.w2.iter_mut().flatten().for_each(|w| *w = next());
        net.b2.iter_mut().for_each(|w| *w = next());
        let influence = |j: usize| net.w2[0][j].abs() + net.w2[1][j].abs();
        net.order
            .sort_by(|&a, &b| influence(b).total_cmp(&influence(a)));
        for i in (0..HIDDEN).rev() {
            let j = net.order[i];
            for k in 0..OUTPUTS {
                net.rest[i][k] = net.rest[i + 1][k] + net.w2[k][j].abs();
            }
        }
        for k in 0..OUTPUTS {
            net.margin[k] = 1e-9 * (net.b2[k].abs() + net.rest[0][k]);
        }
        net.blind = net.decide(&[0.0; INPUTS]);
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

    /// The action for `inputs`: the signs of [`Network::outputs`], found lazily.
    ///
    /// Hidden units are evaluated in decreasing influence; as soon as each output's partial
    /// sum exceeds what the units left could add (`|tanh| ≤ 1`) by a margin far above
    /// rounding error, its sign is settled. Otherwise the outputs are summed exactly as
    /// [`Network::outputs`] does, so the action is always that of the full evaluation.
    fn decide(&self, inputs: &[f64; INPUTS]) -> Action {
        let mut h = [0.0; HIDDEN];
        let mut part = self.b2;
        for (i, &j) in self.order.iter().enumerate() {
            let settled = (0..OUTPUTS).all(|k| part[k].abs() > self.rest[i][k] + self.margin[k]);
            if settled {
                return Self::action(part);
            }
            let z = self.w1[j]
                .iter()
                .zip(inputs)
                .fold(self.b1[j], |acc, (w, x)| acc + w * x);
            h[j] = tanh(z);
            for (p, row) in part.iter_mut().zip(&self.w2) {
                *p += row[j] * h[j];
            }
        }
        let mut o = [0.0; OUTPUTS];
        for (ok, (row, b)) in o.iter_mut().zip(self.w2.iter().zip(self.b2)) {
            *ok = row.iter().zip(&h).fold(b, |acc, (w, x)| acc + w * x);
        }
        Self::action(o)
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
        if inputs.iter().all(|&x| x == 0.0) {
            self.blind
        } else {
            self.decide(inputs)
        }
    }

    /// Interval bounds on [`Network::outputs`] over the box: `act` is the signs of the
    /// outputs for every input (the blind action too, `decide` of the zero input), so one
    /// action for the whole box is proven when neither output's bounds straddle 0.
    ///
    /// The bounds on `W1 · s + b1` and on `W2 · h + b2` are exact for the floating-point
    /// sums `outputs` computes: each term takes the box end that minimises (maximises) it
    /// for the weight's sign, and rounding is monotone in every operand, so the same sums
    /// in the same order bound the computed value at every point of the box. The hidden
    /// units' bounds are widened by `TANH_SLACK`.
    fn act_in_box(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> Option<Action> {
        let (mut hl, mut hh) = ([0.0; HIDDEN], [0.0; HIDDEN]);
        for j in 0..HIDDEN {
            let (mut zl, mut zh) = (self.b1[j], self.b1[j]);
            for ((&w, &l), &u) in self.w1[j].iter().zip(lo).zip(hi) {
                let (a, b) = if w >= 0.0 { (l, u) } else { (u, l) };
                zl += w * a;
                zh += w * b;
            }
            hl[j] = tanh(zl) - TANH_SLACK;
            hh[j] = tanh(zh) + TANH_SLACK;
        }
        let mut forward = [false; OUTPUTS];
        for (k, f) in forward.iter_mut().enumerate() {
            let (mut ol, mut oh) = (self.b2[k], self.b2[k]);
            for ((&w, &l), &u) in self.w2[k].iter().zip(&hl).zip(&hh) {
                let (a, b) = if w >= 0.0 { (l, u) } else { (u, l) };
                ol += w * a;
                oh += w * b;
            }
            *f = match (ol >= 0.0, oh >= 0.0) {
                (true, _) => true,
                (false, false) => false,
                (false, true) => return None,
            };
        }
        Some(Self::action(forward.map(|f| if f { 1.0 } else { -1.0 })))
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
    fn full(net: &Network, x: &[f64; INPUTS]) -> Action {
        Network::action(net.outputs(x))
    }

    #[test]
    fn lazy_decisions_equal_the_full_evaluation() {
        let mut rng = StreamRng::new(42, 0, Stream::Controller);
        let (mut early, mut total) = (0usize, 0usize);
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
                // count how often fewer than all hidden units were needed
                let mut part = net.b2;
                for (i, &j) in net.order.iter().enumerate() {
                    if (0..OUTPUTS).all(|k| part[k].abs() > net.rest[i][k] + net.margin[k]) {
                        early += 1;
                        break;
                    }
                    let hj = tanh(
                        net.w1[j]
                            .iter()
                            .zip(&x)
                            .fold(net.b1[j], |a, (w, v)| a + w * v),
                    );
                    for (p, row) in part.iter_mut().zip(&net.w2) {
                        *p += row[j] * hj;
                    }
                }
            }
        }
        assert!(early > total / 10, "{early} of {total} settled early");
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
    }
}
