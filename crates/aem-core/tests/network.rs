//! The network's lazy decision (hidden units in decreasing influence, stopping once each
//! output's sign is settled) gives the action of the full evaluation, also when the units
//! left could cancel an output to within rounding.
#![allow(clippy::unwrap_used)]

use aem_core::rng::{Stream, StreamRng};
use aem_core::{Action, Controller, GENOME_SIZE, Network};

/// Every hidden unit saturated (`tanh(40) = 1`); the left output `b = 5 − 10⁻¹²` minus the
/// five units (weights −1) is −10⁻¹²: negative, though before any unit its partial sum is
/// within 2·10⁻¹² of the most the units can subtract. The right output is 1. So the action
/// is (−, +): turn left, for any readings (the first layer's weights are 0).
#[test]
fn an_output_cancelled_to_within_rounding_by_saturated_units_is_decided_on_the_full_sum() {
    let mut genome = vec![0.0; GENOME_SIZE];
    // layout: W1 (5 × 8), b1 (5), W2 (2 × 5), b2 (2)
    genome[40..45].fill(40.0);
    genome[45..50].fill(-1.0);
    genome[50..55].fill(0.0);
    genome[55] = 5.0 - 1e-12;
    genome[56] = 1.0;
    let mut net = Network::new(&genome).unwrap();
    let mut rng = StreamRng::new(0, 0, Stream::Controller);
    let some = [0.5; 8];
    let out = net.outputs(&some);
    assert!(out[0] < 0.0 && out[0] > -2e-12, "{out:?}");
    assert_eq!(out[1], 1.0);
    assert_eq!(net.act(&some, &mut rng), Action::Left, "readings");
    assert_eq!(net.act(&[0.0; 8], &mut rng), Action::Left, "blind");
}
