//! The stable fuzz harness of the room parser and validator (no nightly needed): structured
//! mutations of the bundled rooms — of their descriptions and of their TOML text — and
//! random bytes go through `room_file::parse` and `Room::new`. Every input must load (and
//! drive a short rollout) or be refused with a room error naming the source and the field,
//! without a panic, within a second (optimised build). The cargo-fuzz targets in `fuzz/`
//! run the same checks for long runs (`make fuzz`). The named regression tests at the end
//! are the inputs those runs found.
#![allow(clippy::unwrap_used)]

#[path = "support/room_inputs.rs"]
mod room_inputs;

use aem_core::{Room, RoomSpec};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use room_inputs::{
    BUNDLED_TEXTS, MAX_SECONDS, Mutation, NUMBER_TEXTS, Number, SPECIAL, TextEdit, Verdict, apply,
    bundled_spec, check_spec, check_text, edit,
};
use std::time::Instant;

/// The time an input may take: a second in an optimised build, more in a debug build
/// (CPU time of the thread where the system reports it).
fn budget() -> f64 {
    if cfg!(debug_assertions) {
        30.0 * MAX_SECONDS
    } else {
        MAX_SECONDS
    }
}

/// The calling thread's CPU time, seconds (Linux), so that a loaded machine does not fail
/// the budget; elsewhere `None` and the wall clock is used. (Room preparation runs on one
/// thread.)
fn thread_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/thread-self/schedstat").ok()?;
    let ns: f64 = stat.split_whitespace().next()?.parse().ok()?;
    Some(ns * 1e-9)
}

fn timed<T>(what: &dyn std::fmt::Debug, f: impl FnOnce() -> T) -> T {
    let (wall, cpu) = (Instant::now(), thread_seconds());
    let out = f();
    let s = match (cpu, thread_seconds()) {
        (Some(a), Some(b)) => b - a,
        _ => wall.elapsed().as_secs_f64(),
    };
    assert!(s < budget(), "{s:.2} s for {what:?}");
    out
}

fn number() -> impl Strategy<Value = Number> {
    prop_oneof![
        (0..SPECIAL.len()).prop_map(Number::Special),
        (-0.1..1.1f64).prop_map(Number::Fraction),
        (0.0..1.0f64).prop_map(Number::Fraction),
        any::<f64>().prop_map(Number::Raw),
    ]
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        number().prop_map(Mutation::Size),
        prop_oneof![0..60usize, 0..1200usize, Just(usize::MAX)].prop_map(Mutation::Zones),
        [number(), number(), number()].prop_map(Mutation::Start),
        [number(), number(), number(), number()].prop_map(Mutation::AddWall),
        [number(), number(), number()].prop_map(Mutation::AddObstacle),
        (any::<usize>(), [number(), number(), number(), number()])
            .prop_map(|(i, w)| Mutation::SetWall(i, w)),
        (any::<usize>(), [number(), number(), number()])
            .prop_map(|(i, o)| Mutation::SetObstacle(i, o)),
        any::<usize>().prop_map(Mutation::RemoveWall),
        any::<usize>().prop_map(Mutation::RemoveObstacle),
        (0..300usize, 0..300usize).prop_map(|(w, o)| Mutation::Clutter(w, o)),
        number().prop_map(Mutation::Scale),
    ]
}

fn text_edit() -> impl Strategy<Value = TextEdit> {
    prop_oneof![
        any::<usize>().prop_map(TextEdit::DeleteLine),
        (any::<usize>(), 1..50usize).prop_map(|(i, n)| TextEdit::RepeatLine(i, n)),
        (any::<usize>(), any::<usize>()).prop_map(|(i, j)| TextEdit::SwapLines(i, j)),
        (any::<usize>(), prop::sample::select(NUMBER_TEXTS.to_vec()))
            .prop_map(|(k, t)| TextEdit::Number(k, t.to_owned())),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| TextEdit::SetByte(i, b)),
        (any::<usize>(), prop::collection::vec(any::<u8>(), 1..12))
            .prop_map(|(i, b)| TextEdit::Insert(i, b)),
        any::<usize>().prop_map(TextEdit::Truncate),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..ProptestConfig::default()
    })]

    #[test]
    fn mutated_room_descriptions_load_or_name_the_field(
        n in 0..6usize,
        mutations in prop::collection::vec(mutation(), 1..6),
    ) {
        let mut spec = bundled_spec(n);
        for m in &mutations {
            apply(&mut spec, m);
        }
        timed(&mutations, || check_spec(&spec));
    }

    #[test]
    fn mutated_room_files_load_or_name_the_field(
        n in 0..6usize,
        edits in prop::collection::vec(text_edit(), 1..8),
    ) {
        let mut text = BUNDLED_TEXTS[n].to_owned();
        for e in &edits {
            text = edit(&text, e);
        }
        timed(&edits, || check_text(&text));
    }

    #[test]
    fn random_bytes_are_refused_naming_the_file(bytes in prop::collection::vec(any::<u8>(), 0..400)) {
        let text = String::from_utf8_lossy(&bytes);
        prop_assert_eq!(timed(&bytes, || check_text(&text)), Verdict::Refused);
    }
}

#[test]
fn the_bundled_rooms_and_their_extremes_pass() {
    for text in BUNDLED_TEXTS {
        assert_eq!(check_text(text), Verdict::Loaded);
    }
    // the largest room the limits allow, the most items, the finest zones (a debug build
    // checks a tenth of the items)
    let items = if cfg!(debug_assertions) { 100 } else { 1000 };
    let mut spec = RoomSpec {
        size: 30_000.0,
        zones: 1000,
        ..RoomSpec::default()
    };
    assert_eq!(timed(&"30 m room", || check_spec(&spec)), Verdict::Loaded);
    for k in 0..items {
        let a = k as f64 * std::f64::consts::PI / items as f64;
        let (c, l) = (15_000.0, 13_000.0);
        spec.walls.push([
            c - l * a.cos(),
            c - l * a.sin(),
            c + l * a.cos(),
            c + l * a.sin(),
        ]);
        spec.obstacles.push([
            1000.0 + (k % 40) as f64 * 700.0,
            20_000.0 + (k / 40) as f64 * 390.0,
            150.0,
        ]);
    }
    assert_eq!(
        timed(&"most walls and obstacles", || check_spec(&spec)),
        Verdict::Loaded
    );
    spec.walls.resize(1001, [1.0, 1.0, 2.0, 2.0]);
    assert_eq!(check_spec(&spec), Verdict::Refused);
}

// ---------------------------------------------------------------------------------------
// Regression tests: inputs the fuzz runs found (see docs/model.md, Limits).

/// The room: `size = 51100.0` with 20 zones took 62 s to load (a 2.5 mm lattice
/// over the whole room); now refused at once, naming the size.
#[test]
fn a_51_m_room_is_refused_at_once() {
    let text = "schema = 1\nsize = 51100.0\nzones = 20\n[start]\nx = 100.0\ny = 100.0\n";
    let e = timed(&text, || Room::from_toml(text, "big.toml")).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("big.toml: size: expected a side from 110 to 30000 mm, got 51100"),
        "{e}"
    );
    // the largest allowed side loads in well under a second
    let text = "schema = 1\nsize = 30000.0\nzones = 20\n[start]\nx = 100.0\ny = 100.0\n";
    timed(&text, || Room::from_toml(text, "big.toml")).unwrap();
}

/// 1000 zones per side of a 110 mm room (0.11 mm zones) took 9 s to prepare (every scan
/// line swept hundreds of thousands of zones); zones are now at least 2.5 mm wide.
#[test]
fn zones_finer_than_the_lattice_are_refused_at_once() {
    let text = "schema = 1\nsize = 110.0\nzones = 1000\n";
    let e = timed(&text, || Room::from_toml(text, "tiny.toml")).unwrap_err();
    assert!(
        e.to_string()
            .contains("tiny.toml: zones: 1000 zones per side"),
        "{e}"
    );
    let text = "schema = 1\nsize = 110.0\nzones = 44\n";
    timed(&text, || Room::from_toml(text, "tiny.toml")).unwrap();
}

/// A grid of 500 horizontal and 500 vertical walls 60 mm apart in a 30 m room (250 000
/// cells the robot fits in, a million contact portions) took 2 s: matching the portions'
/// corners compared every pair of ends on the same line.
#[test]
fn a_grid_of_walls_with_a_cell_per_robot_loads_within_a_second() {
    let k = if cfg!(debug_assertions) { 100 } else { 500 };
    let (size, step) = (30_000.0, (30_000.0 - 200.0) / 500.0);
    let mut spec = RoomSpec {
        size,
        zones: 50,
        start: [50.0, 50.0, 0.0],
        ..RoomSpec::default()
    };
    for i in 0..k {
        let v = 150.0 + i as f64 * step;
        spec.walls.push([150.0, v, size - 1.0, v]);
        spec.walls.push([v, 150.0, v, size - 1.0]);
    }
    let room = timed(&"grid", || Room::new(spec, "grid")).unwrap();
    assert!(room.max_zones() > 1);
}
