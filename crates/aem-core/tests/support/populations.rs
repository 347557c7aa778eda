//! Populations for tests: random genomes and the evolved ones saved in `bench/data/`.
#![allow(dead_code, clippy::unwrap_used)]

use aem_core::{GENOME_SIZE, rng::Stream, rng::StreamRng};

/// A population saved by `np.save` in `bench/data/` (float64, C order, `P × GENOME_SIZE`).
pub fn npy(name: &str) -> Vec<f64> {
    npy_file(&format!(
        "{}/../../bench/data/{name}",
        env!("CARGO_MANIFEST_DIR")
    ))
}

/// A population saved by `np.save` at `path`.
pub fn npy_file(path: &str) -> Vec<f64> {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[..6], b"\x93NUMPY", "{path}: not an .npy file");
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let text = std::str::from_utf8(&bytes[10..10 + header]).unwrap();
    assert!(
        text.contains("'<f8'") && text.contains("False"),
        "{path}: {text}"
    );
    bytes[10 + header..]
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect()
}

/// The last population of `aemrs train --case N --seed 0` (N = 1 or 2).
pub fn evolved(case: u8) -> Vec<f64> {
    npy(&format!("case{case}_seed0_population.npy"))
}

/// The last population of `aemrs train --case CASE --seed SEED --fitness centre
/// --noise-model additive-all` (CASE = 1 or 2, SEED = 0 or 1), the run defaults.
pub fn defaults(case: u8, seed: u8) -> Vec<f64> {
    npy(&format!(
        "centre-additive-all/case{case}_seed{seed}_population.npy"
    ))
}

/// `p` genomes uniform in [-1, 1) from the controller stream of `seed`.
pub fn random(p: usize, seed: u64) -> Vec<f64> {
    let mut rng = StreamRng::new(seed, 0, Stream::Controller);
    (0..p * GENOME_SIZE).map(|_| rng.symmetric(1.0)).collect()
}

/// Every `every`-th genome of `pop`.
pub fn thin(pop: &[f64], every: usize) -> Vec<f64> {
    pop.chunks(GENOME_SIZE)
        .step_by(every)
        .flatten()
        .copied()
        .collect()
}
