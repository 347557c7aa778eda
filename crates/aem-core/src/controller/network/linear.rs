//! A linear bound on the network over a small box of readings ([`Linear`]): a step's action
//! from two dot products, exact wherever it decides.

use super::{HIDDEN, Network, OUTPUTS, tanh};
use crate::robot::Action;
use crate::sensor::SENSORS;

/// Largest `|tanh''|` (`4 / (3√3) = 0.769800…`), rounded up.
const TANH2_MAX: f64 = 0.7699;

/// A hidden unit's `1 + |b1| + Σ|w1|` from which the network gets no [`Linear`] (the sum
/// is finite: the weights are): below it, every rounding error of the bound is many orders
/// below its [`SLACK`].
const SCALE_LIMIT: f64 = 1e3;

/// Relative widening of the bound's margin, far above the rounding of its sums.
const SLACK: f64 = 1e-9;

/// The network's outputs over a box `lo..=hi` of readings, to first order: for each output
/// `k`, `L_k(x) = offset_k + Σ_i slope_ki · x_i` and a `margin_k` such that wherever
/// `|L_k(x)| > margin_k` the network's computed output `k` ([`Network::outputs`]) has the
/// sign of `L_k(x)`.
///
/// With `c` the box's centre, `r` its half-widths and `z_j(x) = b1_j + Σ_i w1_ji · x_i`,
/// Taylor's theorem with the Lagrange remainder gives, for the real-valued output
/// `F_k(x) = b2_k + Σ_j w2_kj · tanh(z_j(x))`,
/// `F_k(x) = F_k(c) + Σ_i G_ki · (x_i − c_i) + Q_k`, where
/// `G_ki = Σ_j w2_kj · tanh'(z_j(c)) · w1_ji` and
/// `|Q_k| ≤ ½ Σ_j |w2_kj| · max|tanh''| · D_j²`, `D_j = Σ_i |w1_ji| · r_i`. The margin is
/// that remainder plus the network's `centred` bound (how far a computed output may lie
/// from `F_k`, rounding and the computed tanh included), widened by [`SLACK`] times the
/// size of every term. A step whose readings the bound decides takes that action without
/// the network; elsewhere ([`Linear::decide`] is `None`) the network decides.
#[derive(Debug, Clone, Copy)]
pub struct Linear {
    offset: [f64; OUTPUTS],
    slope: [[f64; SENSORS]; OUTPUTS],
    margin: [f64; OUTPUTS],
}

impl Linear {
    /// The network's action for the readings `x` (inside the bound's box), if the bound
    /// decides both outputs' signs; `None` otherwise (or for NaN).
    #[inline]
    pub fn decide(&self, x: &[f64; SENSORS]) -> Option<Action> {
        let l: [f64; OUTPUTS] = std::array::from_fn(|k| {
            self.slope[k]
                .iter()
                .zip(x)
                .fold(self.offset[k], |acc, (g, v)| acc + g * v)
        });
        (l[0].abs() > self.margin[0] && l[1].abs() > self.margin[1]).then(|| Network::action(l))
    }
}

impl Network {
    /// The network's [`Linear`] bound over the box `lo..=hi` (readings in [0, 1]); `None`
    /// for a network with a hidden unit's `1 + |b1| + Σ|w1|` of [`SCALE_LIMIT`] or more.
    #[allow(clippy::needless_range_loop)] // matrix indices: clearer than zipped iterators
    pub(crate) fn linear(&self, lo: &[f64; SENSORS], hi: &[f64; SENSORS]) -> Option<Linear> {
        let scale: [f64; HIDDEN] = std::array::from_fn(|j| {
            1.0 + self.b1[j].abs() + self.w1[j].iter().map(|w| w.abs()).sum::<f64>()
        });
        if scale.iter().any(|&s| s >= SCALE_LIMIT) {
            return None;
        }
        let mut c = [0.0; SENSORS];
        let mut r = [0.0; SENSORS];
        for i in 0..SENSORS {
            c[i] = lo[i] + (hi[i] - lo[i]) / 2.0;
            r[i] = (hi[i] - c[i]).max(c[i] - lo[i]) * (1.0 + 1e-12);
        }
        let mut t = [0.0; HIDDEN]; // tanh(z_j(c))
        let mut d = [0.0; HIDDEN]; // D_j
        for j in 0..HIDDEN {
            let z = self.w1[j]
                .iter()
                .zip(&c)
                .fold(self.b1[j], |acc, (w, x)| acc + w * x);
            t[j] = tanh(z);
            d[j] = self.w1[j].iter().zip(&r).map(|(w, r)| w.abs() * r).sum();
        }
        let mut out = Linear {
            offset: [0.0; OUTPUTS],
            slope: [[0.0; SENSORS]; OUTPUTS],
            margin: [0.0; OUTPUTS],
        };
        for k in 0..OUTPUTS {
            let w2 = &self.w2[k];
            let mid = w2
                .iter()
                .zip(&t)
                .fold(self.b2[k], |acc, (w, h)| acc + w * h);
            let mut offset = mid;
            let mut size = mid.abs() + self.b2[k].abs();
            for i in 0..SENSORS {
                let g: f64 = (0..HIDDEN)
                    .map(|j| w2[j] * (1.0 - t[j] * t[j]) * self.w1[j][i])
                    .sum();
                out.slope[k][i] = g;
                offset -= g * c[i];
                size += g.abs() * (c[i].abs() + hi[i].abs() + 1.0);
            }
            let mut remainder = 0.0;
            for j in 0..HIDDEN {
                remainder += 0.5 * w2[j].abs() * TANH2_MAX * d[j] * d[j];
                size += w2[j].abs() * scale[j];
            }
            out.offset[k] = offset;
            size += offset.abs();
            out.margin[k] = (remainder + self.centred[k]) * (1.0 + SLACK) + SLACK * size;
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::super::tests::full;
    use super::*;
    use crate::controller::GENOME_SIZE;
    use crate::rng::{Stream, StreamRng};

    fn network(rng: &mut StreamRng, gain: f64) -> Network {
        let g: Vec<f64> = (0..GENOME_SIZE)
            .map(|_| gain * rng.symmetric(1.0))
            .collect();
        Network::new(&g).unwrap()
    }

    /// Levels `0..=top` of 1023, uniformly: a reading of the box `[0, top / 1023]`.
    fn level(rng: &mut StreamRng, lo: u32, hi: u32) -> f64 {
        let span = f64::from(hi - lo + 1);
        let q = lo + ((rng.symmetric(0.5) + 0.5) * span).min(span - 1.0) as u32;
        f64::from(q) / 1023.0
    }

    #[test]
    fn the_bound_decides_as_the_network_does_wherever_it_decides() {
        let mut rng = StreamRng::new(7, 0, Stream::Controller);
        let (mut decided, mut points) = (0u32, 0u32);
        for n in 0..400 {
            let gain = [1.0, 3.0, 10.0][n % 3];
            let net = network(&mut rng, gain);
            // the all-zero box of `additive-all` (levels 0..=51), or a box elsewhere
            let (lo, hi) = if n % 2 == 0 {
                ([0; SENSORS], [51; SENSORS])
            } else {
                let lo: [u32; SENSORS] =
                    std::array::from_fn(|_| (level(&mut rng, 0, 900) * 1023.0) as u32);
                (lo, lo.map(|q| q + 102))
            };
            let (lo_v, hi_v) = (
                lo.map(|q| f64::from(q) / 1023.0),
                hi.map(|q| f64::from(q) / 1023.0),
            );
            let bound = net.linear(&lo_v, &hi_v).unwrap();
            for _ in 0..200 {
                let x: [f64; SENSORS] = std::array::from_fn(|i| level(&mut rng, lo[i], hi[i]));
                points += 1;
                if let Some(a) = bound.decide(&x) {
                    decided += 1;
                    assert_eq!(a, full(&net, &x), "network {n} at {x:?}");
                }
            }
        }
        // most points of these boxes are decided: the test is not vacuous
        assert!(decided > points / 2, "{decided} of {points} decided");
    }

    #[test]
    fn a_reading_where_an_output_crosses_zero_is_left_to_the_network() {
        // one hidden unit h = tanh(x0 − 0.025), outputs h and −h + 0.5: output 0 is 0 at
        // x0 = 0.025, inside the box [0, 0.05]
        let mut g = vec![0.0; GENOME_SIZE];
        g[0] = 1.0; // W1[0][0]
        g[40] = -0.025; // b1[0]
        g[45] = 1.0; // W2[0][0]
        g[50] = -1.0; // W2[1][0]
        g[56] = 0.5; // b2[1]
        let net = Network::new(&g).unwrap();
        let hi = [0.05; SENSORS];
        let bound = net.linear(&[0.0; SENSORS], &hi).unwrap();
        let at = |x0: f64| {
            let mut x = [0.0; SENSORS];
            x[0] = x0;
            x
        };
        assert_eq!(bound.decide(&at(0.025)), None, "output 0 is 0 there");
        assert_eq!(bound.decide(&at(0.0249)), None, "within the margin");
        assert_eq!(bound.decide(&at(0.05)), Some(full(&net, &at(0.05))));
        assert_eq!(bound.decide(&at(0.0)), Some(full(&net, &at(0.0))));
        assert_eq!(bound.decide(&at(f64::NAN)), None);
    }

    #[test]
    fn a_network_with_large_hidden_weights_gets_no_bound() {
        let mut g = vec![0.1; GENOME_SIZE];
        g[3] = 2e3; // W1[0][3]
        let net = Network::new(&g).unwrap();
        assert!(net.linear(&[0.0; SENSORS], &[0.05; SENSORS]).is_none());
    }
}
