#![allow(clippy::unwrap_used, missing_docs)]
use aem_core::{GENOME_SIZE, Network, RolloutOptions, Room, rollout};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let bytes = std::fs::read(&args[1]).unwrap();
    let header = u16::from_le_bytes([bytes[8], bytes[9]]) as usize;
    let g: Vec<f64> = bytes[10 + header..]
        .chunks_exact(8)
        .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
        .collect();
    let room = Room::bundled(args[2].parse().unwrap()).unwrap();
    let (mut moved, mut blocked, mut turns, mut zero, mut nz) = (0, 0, 0, 0, 0usize);
    for (i, c) in g.chunks(GENOME_SIZE).enumerate() {
        let o = RolloutOptions {
            index: i as u64,
            ..RolloutOptions::default()
        };
        let ep = rollout(&room, &mut Network::new(c).unwrap(), &o, None).unwrap();
        let t = &ep.trace;
        for s in 0..t.actions.len() {
            let n = t.sensors[s].iter().filter(|&&v| v > 0.0).count();
            nz += n;
            if n == 0 {
                zero += 1;
            }
            if t.actions[s] != 0 {
                turns += 1
            } else if t.poses[s][..2] == t.poses[s + 1][..2] {
                blocked += 1
            } else {
                moved += 1
            }
        }
    }
    let n = (g.len() / GENOME_SIZE * 1000) as f64;
    println!(
        "moved {:.2} blocked {:.2} turns {:.2} blind {:.2} nonzero/step {:.2}",
        moved as f64 / n,
        blocked as f64 / n,
        turns as f64 / n,
        zero as f64 / n,
        nz as f64 / n
    );
}
