//! Proptest strategies for random rooms and action lists, shared by the property tests
//! (`reach.rs`, `symmetry.rs`, `motion.rs`): the pieces of a room (walls, stubs, circles)
//! for a room of side `size` with `n` zones per side, and the action lists that drive a
//! robot into walls and along them.
#![allow(dead_code)]

use aem_core::RoomSpec;
use proptest::prelude::*;
use std::f64::consts::TAU;
use std::ops::Range;

/// A wall from a uniform point of the room, `lengths` (fractions of `size`) long at a
/// uniform angle, clamped into the room.
pub fn random_wall(size: f64, lengths: Range<f64>) -> impl Strategy<Value = [f64; 4]> + Clone {
    (0.0..1.0f64, 0.0..1.0f64, lengths, 0.0..TAU).prop_map(move |(u, v, l, a)| {
        let (x, y, l) = (u * size, v * size, l * size);
        [
            x,
            y,
            (x + l * a.cos()).clamp(0.0, size),
            (y + l * a.sin()).clamp(0.0, size),
        ]
    })
}

/// An axis-aligned wall on a zone boundary, from a zone corner over 1 to `n / 2` zones.
pub fn grid_wall(size: f64, n: usize) -> impl Strategy<Value = [f64; 4]> + Clone {
    let side = size / n as f64;
    (any::<bool>(), 1..n, 0..n, 1..n / 2).prop_map(move |(horizontal, at, from, len)| {
        let (c, a, b) = (
            at as f64 * side,
            from as f64 * side,
            (from + len).min(n) as f64 * side,
        );
        if horizontal {
            [a, c, b, c]
        } else {
            [c, a, c, b]
        }
    })
}

/// A stub from one of the outer walls (bottom, right, top, left) at `at` mm along it,
/// `length` mm into the room.
pub fn stub(
    size: f64,
    at: impl Strategy<Value = f64> + Clone,
    length: impl Strategy<Value = f64> + Clone,
) -> impl Strategy<Value = [f64; 4]> + Clone {
    (0..4usize, at, length).prop_map(move |(outer, c, l)| match outer {
        0 => [c, 0.0, c, l],
        1 => [size, c, size - l, c],
        2 => [c, size, c, size - l],
        _ => [0.0, c, l, c],
    })
}

/// A circle centred at `centres` (fractions of `size` on each axis), of `radii` mm.
pub fn random_circle(
    size: f64,
    centres: Range<f64>,
    radii: Range<f64>,
) -> impl Strategy<Value = [f64; 3]> + Clone {
    (centres.clone(), centres, radii).prop_map(move |(u, v, r)| [u * size, v * size, r])
}

/// A circle centred on an inner zone corner, of one of `radii` mm.
pub fn grid_circle(
    size: f64,
    n: usize,
    radii: Vec<f64>,
) -> impl Strategy<Value = [f64; 3]> + Clone {
    let side = size / n as f64;
    (1..n, 1..n, prop::sample::select(radii))
        .prop_map(move |(i, j, r)| [i as f64 * side, j as f64 * side, r])
}

/// `runs` runs of a turn (`turns`) followed by `0..run` forward moves (action 0), so that
/// the disc reaches walls, presses on them and slides along them.
pub fn turns_and_runs(
    turns: Vec<u8>,
    run: usize,
    runs: Range<usize>,
) -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec((prop::sample::select(turns), 0..run), runs).prop_map(|runs| {
        runs.into_iter()
            .flat_map(|(turn, run)| std::iter::once(turn).chain(std::iter::repeat_n(0, run)))
            .collect::<Vec<u8>>()
    })
}

/// Random actions, half of them forward moves.
pub fn random_actions(lengths: Range<usize>) -> impl Strategy<Value = Vec<u8>> {
    prop::collection::vec(prop::sample::select(vec![0u8, 0, 0, 1, 2, 3]), lengths)
}

/// A 2000 mm room with up to 12 random walls and 12 circles, the start anywhere (it may
/// be refused as not clear: callers skip those).
pub fn arb_room() -> impl Strategy<Value = RoomSpec> {
    let size = 2000.0;
    (
        prop::collection::vec(random_wall(size, 0.01..0.3), 0..12),
        prop::collection::vec(random_circle(size, 0.05..0.95, 5.0..150.0), 0..12),
        (40.0..1960.0f64, 40.0..1960.0f64, 0.0..6.3f64),
    )
        .prop_map(move |(walls, obstacles, (x, y, h))| RoomSpec {
            name: "random".into(),
            size,
            zones: 40,
            start: [x, y, h],
            walls,
            obstacles,
        })
}

/// The distance from `p` to the segment `a`–`b`, mm.
pub fn dist_point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let len2 = abx * abx + aby * aby;
    let t = if len2 > 0.0 {
        (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / len2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * abx).hypot(p[1] - a[1] - t * aby)
}

/// The first wall or circle of `spec` nearer than `min` mm to the centre `p`, as a message
/// (`None`: every shape is at least `min` away).
pub fn too_close(spec: &RoomSpec, p: [f64; 2], min: f64) -> Option<String> {
    for s in &spec.all_walls() {
        let d = dist_point_segment(p, [s[0], s[1]], [s[2], s[3]]);
        if d < min {
            return Some(format!("wall {s:?} at {d} from {p:?}"));
        }
    }
    spec.obstacles.iter().find_map(|o| {
        let d = (p[0] - o[0]).hypot(p[1] - o[1]) - o[2];
        (d < min).then(|| format!("circle {o:?} at {d} from {p:?}"))
    })
}
