//! Counter-keyed random streams: one stream per (seed, index, purpose), no global RNG.

/// Purpose of a stream, so that sensor noise and a controller's own choices never share draws.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u64)]
pub enum Stream {
    /// Multiplicative sensor noise.
    SensorNoise = 1,
    /// A scripted controller's random choices (baselines).
    Controller = 2,
    /// The start heading of an episode (`StartHeading::Random`).
    StartHeading = 3,
    /// The relative error of each forward step under actuator noise.
    ActuatorStep = 4,
    /// The relative error of each turn under actuator noise.
    ActuatorTurn = 5,
}

/// SplitMix64 finaliser: a bijective 64-bit mix.
#[inline]
pub(crate) fn mix64(mut z: u64) -> u64 {
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// One unit in the last of 53 bits: `2^-53`.
const ULP_53: f64 = 1.0 / (1u64 << 53) as f64;

/// The top 53 bits of `bits` as a number in [0, 1).
#[inline]
fn to_unit(bits: u64) -> f64 {
    (bits >> 11) as f64 * ULP_53
}

/// [`to_unit`] without an integer-to-float conversion (which vector units lack): the same
/// bits, by [`exact_f64`].
#[inline(always)]
fn to_unit_exact(bits: u64) -> f64 {
    exact_f64(bits >> 11) * ULP_53
}

/// A number `u` in [0, 1) as a draw in [-a, a).
#[inline(always)]
fn symmetric_of(u: f64, a: f64) -> f64 {
    (2.0 * u - 1.0) * a
}

/// `m as f64` for `m < 2^53` (exact), by bit operations and exact float arithmetic: the
/// upper 52 bits through the float of bits `2^52 + m >> 1` less `2^52`, doubled, plus the
/// last bit as 0.0 or 1.0.
#[inline(always)]
fn exact_f64(m: u64) -> f64 {
    const TWO_52: u64 = 0x4330_0000_0000_0000; // the bits of 2^52
    let half = f64::from_bits(TWO_52 | (m >> 1)) - f64::from_bits(TWO_52);
    let last = f64::from_bits(0u64.wrapping_sub(m & 1) & 1f64.to_bits());
    2.0 * half + last
}

/// The Weyl increment of the state per draw (SplitMix64's golden gamma).
const GAMMA: u64 = 0x9e37_79b9_7f4a_7c15;

/// A SplitMix64 generator keyed by `(seed, index, stream)`.
///
/// The state is `mix64(seed ^ mix64(index ^ mix64(stream)))`; each draw adds the golden
/// gamma and mixes. The sequence depends on nothing but the key, so an individual's draws
/// are the same whichever thread runs it and in whatever order.
#[derive(Debug, Clone)]
pub struct StreamRng {
    state: u64,
}

impl StreamRng {
    /// The stream for `(seed, index, stream)`.
    pub fn new(seed: u64, index: u64, stream: Stream) -> Self {
        let key = mix64(seed ^ mix64(index ^ mix64(stream as u64)));
        StreamRng { state: key }
    }

    /// Next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        self.state = self.state.wrapping_add(GAMMA);
        mix64(self.state)
    }

    /// Skips `draws` draws of any kind (each takes one `next_u64`) in O(1): the stream is
    /// then where it would be after them.
    #[inline]
    pub fn skip(&mut self, draws: u64) {
        self.state = self.state.wrapping_add(GAMMA.wrapping_mul(draws));
    }

    /// The `k`-th draw ahead (`k = 0`: the next) as [`StreamRng::symmetric`] would give it
    /// after `k` draws, without advancing the stream: the stream is a counter, so a draw
    /// costs the same wherever it is, and one never looked at costs nothing.
    #[inline]
    pub fn peek_symmetric(&self, k: u64, a: f64) -> f64 {
        let bits = mix64(self.state.wrapping_add(GAMMA.wrapping_mul(k + 1)));
        symmetric_of(to_unit(bits), a)
    }

    /// The next `N` draws as [`StreamRng::symmetric`] would give them, without advancing
    /// the stream: [`StreamRng::peek_symmetric`] of `k = 0..N`, the same bits, with
    /// [`to_unit_exact`], so that the compiler can compute the lanes side by side.
    #[inline(always)]
    pub fn peek_symmetric_n<const N: usize>(&self, a: f64) -> [f64; N] {
        let counters: [u64; N] =
            std::array::from_fn(|k| self.state.wrapping_add(GAMMA.wrapping_mul(k as u64 + 1)));
        counters.map(|z| symmetric_of(to_unit_exact(mix64(z)), a))
    }

    /// The largest value [`StreamRng::symmetric`] draws for `a ≥ 0` (the smallest is `−a`).
    #[inline]
    pub fn symmetric_max(a: f64) -> f64 {
        symmetric_of(to_unit(u64::MAX), a)
    }

    /// Uniform in [0, 1), 53 bits.
    #[inline]
    pub fn next_f64(&mut self) -> f64 {
        to_unit(self.next_u64())
    }

    /// Uniform in [-a, a).
    #[inline]
    pub fn symmetric(&mut self, a: f64) -> f64 {
        symmetric_of(self.next_f64(), a)
    }

    /// Uniform integer in `0..n` (`n > 0`), by Lemire's multiply-shift (bias < 2^-60 here).
    #[inline]
    pub fn below(&mut self, n: u32) -> u32 {
        ((u128::from(self.next_u64()) * u128::from(n)) >> 64) as u32
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_key_same_stream_other_key_other_stream() {
        let mut a = StreamRng::new(7, 3, Stream::SensorNoise);
        let mut b = StreamRng::new(7, 3, Stream::SensorNoise);
        let mut c = StreamRng::new(7, 4, Stream::SensorNoise);
        let mut d = StreamRng::new(7, 3, Stream::Controller);
        let xs: Vec<u64> = (0..8).map(|_| a.next_u64()).collect();
        let ys: Vec<u64> = (0..8).map(|_| b.next_u64()).collect();
        assert_eq!(xs, ys);
        assert_ne!(xs[0], c.next_u64());
        assert_ne!(xs[0], d.next_u64());
    }

    #[test]
    fn skip_lands_where_the_draws_would() {
        let mut a = StreamRng::new(3, 1, Stream::SensorNoise);
        let mut b = a.clone();
        for _ in 0..5 {
            a.symmetric(0.05);
        }
        b.skip(5);
        assert_eq!(a.next_u64(), b.next_u64());
    }

    #[test]
    fn a_peeked_draw_is_the_draw_and_the_largest_draw_is_symmetric_max() {
        let mut a = StreamRng::new(9, 4, Stream::SensorNoise);
        let ahead: Vec<f64> = (0..8).map(|k| a.peek_symmetric(k, 0.05)).collect();
        let drawn: Vec<f64> = (0..8).map(|_| a.symmetric(0.05)).collect();
        assert_eq!(ahead, drawn);
        let top = StreamRng::symmetric_max(0.05);
        assert!(top < 0.05 && top > 0.05 - 1e-15);
    }

    #[test]
    fn the_draws_peeked_side_by_side_are_the_draws_one_by_one() {
        for (seed, index) in [(9, 4), (0, 0), (u64::MAX, 7)] {
            let a = StreamRng::new(seed, index, Stream::SensorNoise);
            for skip in [0, 1, 1 << 40] {
                let mut b = a.clone();
                b.skip(skip);
                let one: Vec<u64> = (0..8)
                    .map(|k| b.peek_symmetric(k, 0.05).to_bits())
                    .collect();
                let side: Vec<u64> = b.peek_symmetric_n::<8>(0.05).map(f64::to_bits).into();
                assert_eq!(one, side, "seed {seed}, index {index}, skip {skip}");
            }
        }
    }

    #[test]
    fn exact_f64_converts_every_53_bit_integer_as_a_cast_does() {
        let top = (1u64 << 53) - 1;
        let edges = [
            0,
            1,
            2,
            3,
            (1 << 52) - 1,
            1 << 52,
            (1 << 52) + 1,
            top - 1,
            top,
        ];
        let mut r = StreamRng::new(5, 5, Stream::SensorNoise);
        let random = (0..10_000).map(|_| r.next_u64() >> 11);
        for m in edges.into_iter().chain(random) {
            assert_eq!(exact_f64(m).to_bits(), (m as f64).to_bits(), "m = {m}");
        }
    }

    #[test]
    fn uniform_draws_stay_in_range_and_average_out() {
        let mut r = StreamRng::new(1, 2, Stream::SensorNoise);
        let n = 100_000;
        let mut sum = 0.0;
        for _ in 0..n {
            let u = r.symmetric(0.05);
            assert!((-0.05..0.05).contains(&u));
            sum += u;
        }
        assert!((sum / n as f64).abs() < 1e-3);
        let mut counts = [0u32; 4];
        for _ in 0..40_000 {
            counts[r.below(4) as usize] += 1;
        }
        assert!(
            counts.iter().all(|&c| (9_000..11_000).contains(&c)),
            "{counts:?}"
        );
    }
}
