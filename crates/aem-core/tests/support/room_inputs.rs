//! Room inputs for fuzzing, shared by the stable harness (`tests/fuzz_rooms.rs`, proptest)
//! and the cargo-fuzz targets (`fuzz/fuzz_targets/*.rs`, which include this file by path):
//! structured mutations of valid rooms, and the check every input must pass.
//!
//! An input passes when it loads — and a short rollout in it works under both fitness
//! rules — or fails with [`Error::Room`] naming the source and, unless the whole file is
//! at fault (invalid TOML, too large), the field. Anything else is a finding: a panic here.
#![allow(dead_code, clippy::unwrap_used)]

use aem_core::room_file;
use aem_core::{
    BUNDLED_ROOMS, Baseline, Error, FitnessRule, RolloutOptions, Room, RoomSpec, rollout,
};

/// The name every fuzzed room is loaded under.
pub const SOURCE: &str = "fuzz.toml";

/// The longest a room input may take (parse, prepare, a short rollout), seconds, in an
/// optimised build.
pub const MAX_SECONDS: f64 = 1.0;

/// What a room input did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// It loaded.
    Loaded,
    /// It was refused with a room error naming where.
    Refused,
}

/// The bundled rooms' TOML files, the seeds of the mutations.
pub const BUNDLED_TEXTS: [&str; BUNDLED_ROOMS] = [
    include_str!("../../rooms/room1.toml"),
    include_str!("../../rooms/room2.toml"),
    include_str!("../../rooms/room3.toml"),
    include_str!("../../rooms/room4.toml"),
    include_str!("../../rooms/room5.toml"),
    include_str!("../../rooms/room6.toml"),
];

/// Bundled room `i % 6`'s description (parsed, not prepared).
pub fn bundled_spec(i: usize) -> RoomSpec {
    room_file::parse(BUNDLED_TEXTS[i % BUNDLED_ROOMS], SOURCE).unwrap()
}

/// Parses and prepares room TOML `text` and checks the outcome (see the module doc).
pub fn check_text(text: &str) -> Verdict {
    match room_file::parse(text, SOURCE).and_then(|spec| Room::new(spec, SOURCE)) {
        Ok(room) => {
            drive(&room);
            Verdict::Loaded
        }
        Err(e) => {
            check_error(&e, false);
            Verdict::Refused
        }
    }
}

/// Prepares a room description and checks the outcome; its TOML reads back to it.
pub fn check_spec(spec: &RoomSpec) -> Verdict {
    let verdict = match Room::new(spec.clone(), SOURCE) {
        Ok(room) => {
            drive(&room);
            Verdict::Loaded
        }
        Err(e) => {
            check_error(&e, true);
            Verdict::Refused
        }
    };
    match room_file::parse(&room_file::write(spec), SOURCE) {
        Ok(back) => assert!(
            bits(&back) == bits(spec) || has_nan(spec),
            "{spec:?} read back as {back:?}"
        ),
        Err(e) => check_error(&e, false),
    }
    verdict
}

/// A spec's name, zones, wall and obstacle counts and every number as its bits (so that
/// -0.0 and 0.0 differ and NaN equals itself).
pub fn bits(spec: &RoomSpec) -> (String, usize, usize, usize, Vec<u64>) {
    let numbers = std::iter::once(spec.size)
        .chain(spec.start)
        .chain(spec.walls.iter().flatten().copied())
        .chain(spec.obstacles.iter().flatten().copied())
        .map(f64::to_bits)
        .collect();
    let (walls, obstacles) = (spec.walls.len(), spec.obstacles.len());
    (spec.name.clone(), spec.zones, walls, obstacles, numbers)
}

fn has_nan(spec: &RoomSpec) -> bool {
    let mut all = spec.start.iter().chain(spec.walls.iter().flatten());
    spec.size.is_nan()
        || all.any(|v| v.is_nan())
        || spec.obstacles.iter().flatten().any(|v| v.is_nan())
}

fn check_error(e: &Error, from_spec: bool) {
    match e {
        Error::Room {
            source_name,
            field,
            message,
        } => {
            assert_eq!(source_name, SOURCE, "the error names another source: {e}");
            assert!(
                !message.trim().is_empty(),
                "an error without a message: {e:?}"
            );
            let whole_file = message.starts_with("invalid TOML") || message.starts_with("file is ");
            assert!(
                !field.is_empty() || (whole_file && !from_spec),
                "an error naming no field: {e}"
            );
        }
        other => panic!("not a room error: {other:?}"),
    }
}

/// A short rollout under both rules in a loaded room: no error, f ≤ 1.
fn drive(room: &Room) {
    let zones = room.spec().zones * room.spec().zones;
    assert!(room.max_zones() >= 1 && room.max_zones() <= zones);
    for rule in FitnessRule::ALL {
        let opts = RolloutOptions {
            steps: 40,
            seed: 7,
            fitness: rule,
            ..RolloutOptions::default()
        };
        let mut ctl = Baseline::by_name("wall-follower").unwrap();
        let ep = rollout(room, &mut ctl, &opts, None).expect("a rollout in a loaded room");
        assert!(
            ep.outcome.visited <= ep.outcome.max_zones,
            "{:?}",
            ep.outcome
        );
        assert!(ep.outcome.fitness <= 1.0, "{:?}", ep.outcome);
    }
}

/// A number a mutation writes: one of the values that sit on a limit or break arithmetic,
/// or a fraction of the room's side.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Number {
    /// `SPECIAL[i % SPECIAL.len()]`.
    Special(usize),
    /// `f · size`.
    Fraction(f64),
    /// Any bits.
    Raw(f64),
}

/// Values on or next to the limits and the robot's scales, and non-finite ones.
pub const SPECIAL: [f64; 24] = [
    0.0,
    -0.0,
    1e-300,
    1e-9,
    1e-6,
    2.5,
    27.5 - 1e-6,
    27.5,
    27.5 + 1e-6,
    55.0,
    110.0,
    110.0 - 1e-9,
    2750.0,
    30_000.0,
    30_000.0 + 1e-9,
    51_100.0,
    1e6,
    1e300,
    f64::MAX,
    -1.0,
    -27.5,
    f64::INFINITY,
    f64::NEG_INFINITY,
    f64::NAN,
];

impl Number {
    fn value(self, size: f64) -> f64 {
        match self {
            Number::Special(i) => SPECIAL[i % SPECIAL.len()],
            Number::Fraction(f) => f * size,
            Number::Raw(x) => x,
        }
    }
}

/// One change to a room description.
#[derive(Debug, Clone, PartialEq)]
pub enum Mutation {
    /// Set the side (the items stay where they are).
    Size(Number),
    /// Set the zones per side.
    Zones(usize),
    /// Move the start.
    Start([Number; 3]),
    /// Add a wall.
    AddWall([Number; 4]),
    /// Add an obstacle.
    AddObstacle([Number; 3]),
    /// Replace wall `i % len`.
    SetWall(usize, [Number; 4]),
    /// Replace obstacle `i % len`.
    SetObstacle(usize, [Number; 3]),
    /// Remove wall `i % len`.
    RemoveWall(usize),
    /// Remove obstacle `i % len`.
    RemoveObstacle(usize),
    /// Repeat the walls and obstacles, shifted a little each time, up to these counts.
    Clutter(usize, usize),
    /// Scale the whole room (side, items, start) by a factor.
    Scale(Number),
}

/// Applies `m` to `spec`.
pub fn apply(spec: &mut RoomSpec, m: &Mutation) {
    let s = spec.size;
    let v = |n: &Number| n.value(s);
    match m {
        Mutation::Size(n) => spec.size = v(n),
        Mutation::Zones(z) => spec.zones = *z,
        Mutation::Start(p) => spec.start = p.each_ref().map(v),
        Mutation::AddWall(w) => spec.walls.push(w.each_ref().map(v)),
        Mutation::AddObstacle(o) => spec.obstacles.push(o.each_ref().map(v)),
        Mutation::SetWall(i, w) => {
            let len = spec.walls.len();
            if len > 0 {
                spec.walls[i % len] = w.each_ref().map(v);
            }
        }
        Mutation::SetObstacle(i, o) => {
            let len = spec.obstacles.len();
            if len > 0 {
                spec.obstacles[i % len] = o.each_ref().map(v);
            }
        }
        Mutation::RemoveWall(i) => {
            if !spec.walls.is_empty() {
                let len = spec.walls.len();
                spec.walls.remove(i % len);
            }
        }
        Mutation::RemoveObstacle(i) => {
            if !spec.obstacles.is_empty() {
                let len = spec.obstacles.len();
                spec.obstacles.remove(i % len);
            }
        }
        Mutation::Clutter(walls, obstacles) => {
            let (w0, o0) = (spec.walls.clone(), spec.obstacles.clone());
            let mut k = 1.0;
            while (!w0.is_empty() && spec.walls.len() < *walls)
                || (!o0.is_empty() && spec.obstacles.len() < *obstacles)
            {
                let d = 7.3 * k;
                for w in &w0 {
                    if spec.walls.len() < *walls {
                        spec.walls
                            .push([w[0] + d, w[1], w[2] + d, w[3]].map(|c| c.min(s)));
                    }
                }
                for o in &o0 {
                    if spec.obstacles.len() < *obstacles {
                        spec.obstacles.push([(o[0] + d).min(s), o[1], o[2]]);
                    }
                }
                k += 1.0;
            }
        }
        Mutation::Scale(n) => {
            let f = v(n) / s;
            spec.size *= f;
            spec.start[0] *= f;
            spec.start[1] *= f;
            for w in &mut spec.walls {
                w.iter_mut().for_each(|c| *c *= f);
            }
            for o in &mut spec.obstacles {
                o.iter_mut().for_each(|c| *c *= f);
            }
        }
    }
}

/// A change to room TOML text: line edits and byte edits.
#[derive(Debug, Clone, PartialEq)]
pub enum TextEdit {
    /// Delete line `i % lines`.
    DeleteLine(usize),
    /// Repeat line `i % lines` `n` times.
    RepeatLine(usize, usize),
    /// Swap lines `i` and `j` (mod lines).
    SwapLines(usize, usize),
    /// Replace the `k`-th number of the text by `text`.
    Number(usize, String),
    /// Put byte `b` at offset `i % len` (replacing it).
    SetByte(usize, u8),
    /// Insert `bytes` at offset `i % (len + 1)`.
    Insert(usize, Vec<u8>),
    /// Cut the text at `i % (len + 1)`.
    Truncate(usize),
}

/// Applies `e` to `text` (bytes may become invalid UTF-8: read lossily, as a file would be
/// refused).
pub fn edit(text: &str, e: &TextEdit) -> String {
    let lines: Vec<&str> = text.lines().collect();
    let n = lines.len().max(1);
    let join = |v: Vec<&str>| v.join("\n") + "\n";
    match e {
        TextEdit::DeleteLine(i) => {
            let mut v = lines.clone();
            if !v.is_empty() {
                v.remove(i % n);
            }
            join(v)
        }
        TextEdit::RepeatLine(i, times) => {
            let mut v = lines.clone();
            if let Some(&l) = lines.get(i % n) {
                for _ in 0..*times {
                    v.insert(i % n, l);
                }
            }
            join(v)
        }
        TextEdit::SwapLines(i, j) => {
            let mut v = lines.clone();
            if !v.is_empty() {
                v.swap(i % n, j % n);
            }
            join(v)
        }
        TextEdit::Number(k, with) => {
            // the k-th maximal run of number characters
            let bytes = text.as_bytes();
            let is_num = |b: u8| b.is_ascii_digit() || b == b'.' || b == b'-' || b == b'e';
            let mut runs = Vec::new();
            let mut i = 0;
            while i < bytes.len() {
                if bytes[i].is_ascii_digit() {
                    let mut a = i;
                    while a > 0 && is_num(bytes[a - 1]) {
                        a -= 1;
                    }
                    let mut b = i;
                    while b < bytes.len() && is_num(bytes[b]) {
                        b += 1;
                    }
                    runs.push((a, b));
                    i = b;
                } else {
                    i += 1;
                }
            }
            match runs.get(k % runs.len().max(1)) {
                Some(&(a, b)) => format!("{}{with}{}", &text[..a], &text[b..]),
                None => text.to_owned(),
            }
        }
        TextEdit::SetByte(i, b) => {
            let mut v = text.as_bytes().to_vec();
            if !v.is_empty() {
                let len = v.len();
                v[i % len] = *b;
            }
            String::from_utf8_lossy(&v).into_owned()
        }
        TextEdit::Insert(i, bytes) => {
            let mut v = text.as_bytes().to_vec();
            let at = i % (v.len() + 1);
            v.splice(at..at, bytes.iter().copied());
            String::from_utf8_lossy(&v).into_owned()
        }
        TextEdit::Truncate(i) => {
            let v = text.as_bytes();
            String::from_utf8_lossy(&v[..i % (v.len() + 1)]).into_owned()
        }
    }
}

/// Number texts a [`TextEdit::Number`] writes.
pub const NUMBER_TEXTS: [&str; 16] = [
    "0",
    "-0.0",
    "1e-300",
    "27.5",
    "27.500001",
    "1e6",
    "1e308",
    "1.8e308",
    "inf",
    "-inf",
    "nan",
    "9223372036854775807",
    "-9223372036854775808",
    "99999999999999999999",
    "0x10",
    "\"x\"",
];
