//! Controllers: what picks the next action from the sensor readings. The evolved 8-5-2
//! network is one; scripted baselines and replayed action lists plug in the same way.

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

/// Picks one action per step.
pub trait Controller {
    /// The action for the readings `inputs` (values in [0, 1]); `rng` is the controller's
    /// own random stream.
    fn act(&mut self, inputs: &[f64; SENSORS], rng: &mut StreamRng) -> Action;
}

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
        };
        net.w1.iter_mut().flatten().for_each(|w| *w = next());
        net.b1.iter_mut().for_each(|w| *w = next());
        net.w2.iter_mut().flatten().for_each(|w| *w = next());
        net.b2.iter_mut().for_each(|w| *w = next());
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

    fn decide(&self, inputs: &[f64; INPUTS]) -> Action {
        let [left, right] = self.outputs(inputs);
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

/// Replays a fixed list of actions (then keeps turning left if asked for more).
#[derive(Debug, Clone)]
pub struct ActionList {
    actions: Vec<Action>,
    next: usize,
}

impl ActionList {
    /// From action indices 0..=3.
    pub fn new(indices: &[u8]) -> Result<ActionList> {
        let actions = indices
            .iter()
            .enumerate()
            .map(|(i, &a)| {
                Action::from_index(a).ok_or_else(|| {
                    Error::genome(format!("actions[{i}] is {a}, expected 0, 1, 2 or 3"))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        Ok(ActionList { actions, next: 0 })
    }

    /// Number of actions.
    pub fn len(&self) -> usize {
        self.actions.len()
    }

    /// Whether the list is empty.
    pub fn is_empty(&self) -> bool {
        self.actions.is_empty()
    }
}

impl Controller for ActionList {
    fn act(&mut self, _inputs: &[f64; SENSORS], _rng: &mut StreamRng) -> Action {
        let a = self.actions.get(self.next).copied().unwrap_or(Action::Left);
        self.next += 1;
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
