//! Outcomes at contacts do not hinge on floating-point noise: a disc slides along a wall it
//! touches whatever rounding brought it there, a disc at a wall visits no zone it only
//! touches, and so a room transformed by any symmetry of the square (the dihedral group
//! D4), driven by the transformed actions, gives the transformed path, zones and Z_max.
#![allow(clippy::unwrap_used)]

#[path = "support/episodes.rs"]
mod episodes;
#[path = "support/random_rooms.rs"]
mod random_rooms;

use aem_core::rng::{Stream, StreamRng};
use aem_core::zones::VISITED;
use aem_core::{Episode, FitnessRule, Model, Room, RoomSpec};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;
use random_rooms::{
    grid_circle, grid_wall, random_actions, random_circle, random_wall, stub, turns_and_runs,
};
use std::f64::consts::{FRAC_PI_2, FRAC_PI_6, PI, TAU};

/// Robot radius, mm.
const R: f64 = 27.5;
/// Action indices.
const FORWARD: u8 = 0;
const LEFT: u8 = 1;
const RIGHT: u8 = 2;
const TURN_BACK: u8 = 3;
/// How far a transformed path may stray from the transformed original, mm (headings: as
/// unit vectors).
const PATH_TOLERANCE: f64 = 1e-6;

/// [`episodes::run`] scored by the footprint rule.
fn run(room: &Room, actions: &[u8], start: Option<[f64; 3]>) -> Episode {
    episodes::run(room, actions, start, FitnessRule::Footprint)
}

/// The visited zones as `(ix, iy)`, sorted by index.
fn visited(ep: &Episode, n: usize) -> Vec<(usize, usize)> {
    (0..ep.zones.map.len())
        .filter(|&z| ep.zones.map[z] == VISITED)
        .map(|z| (z % n, z / n))
        .collect()
}

/// `count` copies of `action`.
fn times(action: u8, count: usize) -> Vec<u8> {
    vec![action; count]
}

/// An element of D4 acting on the room `[0, size]²`: swap x and y, then mirror x
/// (`x → size − x`), then mirror y. The eight combinations are the whole group.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Sym {
    swap: bool,
    flip_x: bool,
    flip_y: bool,
}

impl Sym {
    const IDENTITY: Sym = Sym::new(false, false, false);
    /// The mirror about the diagonal x = y.
    const DIAGONAL: Sym = Sym::new(true, false, false);

    const fn new(swap: bool, flip_x: bool, flip_y: bool) -> Sym {
        Sym {
            swap,
            flip_x,
            flip_y,
        }
    }

    /// All eight symmetries of the square.
    fn all() -> [Sym; 8] {
        let b = |i: usize| i != 0;
        std::array::from_fn(|k| Sym::new(b(k & 4), b(k & 2), b(k & 1)))
    }

    /// What the symmetry is, for messages.
    fn name(self) -> &'static str {
        match (self.swap, self.flip_x, self.flip_y) {
            (false, false, false) => "identity",
            (false, true, true) => "rotation by 180°",
            (true, true, false) => "rotation by 90°",
            (true, false, true) => "rotation by 270°",
            (false, true, false) => "mirror about x = size/2",
            (false, false, true) => "mirror about y = size/2",
            (true, false, false) => "mirror about x = y",
            (true, true, true) => "mirror about x + y = size",
        }
    }

    /// Whether it reverses orientation (a reflection): then left and right turns swap.
    fn reflects(self) -> bool {
        self.swap ^ self.flip_x ^ self.flip_y
    }

    /// The image of the point `(x, y)` in a room of side `size`.
    fn point(self, size: f64, [x, y]: [f64; 2]) -> [f64; 2] {
        let [x, y] = if self.swap { [y, x] } else { [x, y] };
        [
            if self.flip_x { size - x } else { x },
            if self.flip_y { size - y } else { y },
        ]
    }

    /// The image of a direction vector.
    fn vector(self, [dx, dy]: [f64; 2]) -> [f64; 2] {
        let [dx, dy] = if self.swap { [dy, dx] } else { [dx, dy] };
        [
            if self.flip_x { -dx } else { dx },
            if self.flip_y { -dy } else { dy },
        ]
    }

    /// The image of a heading (radians CCW from +x), in closed form so that axis headings
    /// map to axis headings: swapping gives π/2 − h, mirroring x gives π − h, y gives −h.
    fn heading(self, h: f64) -> f64 {
        let h = if self.swap { FRAC_PI_2 - h } else { h };
        let h = if self.flip_x { PI - h } else { h };
        if self.flip_y { -h } else { h }
    }

    /// The image of a pose `[x, y, heading]`.
    fn pose(self, size: f64, [x, y, h]: [f64; 3]) -> [f64; 3] {
        let [x, y] = self.point(size, [x, y]);
        [x, y, self.heading(h)]
    }

    /// The image of an action: turns change sense under a reflection.
    fn action(self, a: u8) -> u8 {
        match a {
            LEFT if self.reflects() => RIGHT,
            RIGHT if self.reflects() => LEFT,
            a => a,
        }
    }

    fn actions(self, actions: &[u8]) -> Vec<u8> {
        actions.iter().map(|&a| self.action(a)).collect()
    }

    /// The index of the image of zone `z` on an `n × n` grid (zone `(ix, iy)` at `iy·n + ix`).
    fn zone(self, n: usize, z: usize) -> usize {
        let (ix, iy) = (z % n, z / n);
        let (ix, iy) = if self.swap { (iy, ix) } else { (ix, iy) };
        let ix = if self.flip_x { n - 1 - ix } else { ix };
        let iy = if self.flip_y { n - 1 - iy } else { iy };
        iy * n + ix
    }

    /// The transformed room: walls, obstacles and start pose.
    fn spec(self, spec: &RoomSpec) -> RoomSpec {
        let s = spec.size;
        let p = |x, y| self.point(s, [x, y]);
        RoomSpec {
            name: format!("{} ({})", spec.name, self.name()),
            start: self.pose(s, spec.start),
            walls: spec
                .walls
                .iter()
                .map(|w| {
                    let ([x0, y0], [x1, y1]) = (p(w[0], w[1]), p(w[2], w[3]));
                    [x0, y0, x1, y1]
                })
                .collect(),
            obstacles: spec
                .obstacles
                .iter()
                .map(|o| {
                    let [x, y] = p(o[0], o[1]);
                    [x, y, o[2]]
                })
                .collect(),
            ..spec.clone()
        }
    }
}

fn unit(h: f64) -> [f64; 2] {
    [h.cos(), h.sin()]
}

fn far(a: [f64; 2], b: [f64; 2]) -> bool {
    (a[0] - b[0]).abs() > PATH_TOLERANCE || (a[1] - b[1]).abs() > PATH_TOLERANCE
}

fn zone_list(zones: &[usize], n: usize) -> Vec<(usize, usize)> {
    zones.iter().map(|&z| (z % n, z / n)).collect()
}

/// Checks that `image` (room `room` transformed by `sym`) driven by the transformed
/// `actions` gives the transformed path, visited zones, Z_max and reachability map.
fn compare(room: &Room, image: &Room, sym: Sym, actions: &[u8]) -> Result<(), String> {
    let (size, n) = (room.spec().size, room.spec().zones);
    let what = sym.name();
    let a = run(room, actions, None);
    let b = run(image, &sym.actions(actions), None);
    let (pa, pb) = (&a.trace.poses, &b.trace.poses);
    if pa.len() != pb.len() {
        return Err(format!("{what}: {} vs {} poses", pa.len(), pb.len()));
    }
    for (i, (&p, &q)) in pa.iter().zip(pb).enumerate() {
        let want = sym.point(size, [p[0], p[1]]);
        let dir = sym.vector(unit(p[2]));
        if far(want, [q[0], q[1]]) || far(dir, unit(q[2])) {
            let act = i.checked_sub(1).map(|k| actions[k]);
            return Err(format!(
                "{what}: the paths part after step {i} (action {act:?}): original {:?} \
                 (transformed {:?}), transformed room {q:?}",
                pa[i.saturating_sub(1)..=i].to_vec(),
                sym.pose(size, p),
            ));
        }
    }
    let (za, zb) = (&a.zones, &b.zones);
    let only_a: Vec<usize> = (0..za.map.len())
        .filter(|&z| za.map[z] == VISITED && zb.map[sym.zone(n, z)] != VISITED)
        .collect();
    let only_b: Vec<usize> = (0..za.map.len())
        .filter(|&z| za.map[z] != VISITED && zb.map[sym.zone(n, z)] == VISITED)
        .collect();
    if !only_a.is_empty() || !only_b.is_empty() {
        return Err(format!(
            "{what}: zones (ix, iy) of the original room visited only there {:?}, only in the \
             transformed room {:?}",
            zone_list(&only_a, n),
            zone_list(&only_b, n)
        ));
    }
    if let Some(z) =
        (0..za.map.len()).find(|&z| za.first_visit[z] != zb.first_visit[sym.zone(n, z)])
    {
        return Err(format!(
            "{what}: zone {:?} first visited after step {} vs {}",
            (z % n, z / n),
            za.first_visit[z],
            zb.first_visit[sym.zone(n, z)]
        ));
    }
    if za.visited != zb.visited || a.outcome.visited != b.outcome.visited {
        return Err(format!(
            "{what}: visited {} vs {}",
            a.outcome.visited, b.outcome.visited
        ));
    }
    if room.max_zones() != image.max_zones() {
        return Err(format!(
            "{what}: Z_max {} vs {}",
            room.max_zones(),
            image.max_zones()
        ));
    }
    let (ma, mb) = (
        &room.reachability().base_map,
        &image.reachability().base_map,
    );
    let differ: Vec<usize> = (0..ma.len())
        .filter(|&z| ma[z] != mb[sym.zone(n, z)])
        .collect();
    if !differ.is_empty() {
        return Err(format!(
            "{what}: the reachability maps differ at zones {:?} (of the original room)",
            zone_list(&differ, n)
        ));
    }
    // The centre rule puts a centre on a zone edge in the zone above / right: symmetric under
    // the mirror about x = y (which swaps "above" and "right"), not under the others.
    if sym == Sym::DIAGONAL {
        compare_centre(room, image, sym, actions)?;
    }
    Ok(())
}

/// The centre rule's visited zones, first visits, Z_max and map map onto each other.
fn compare_centre(room: &Room, image: &Room, sym: Sym, actions: &[u8]) -> Result<(), String> {
    let n = room.spec().zones;
    let what = format!("{} (centre rule)", sym.name());
    let a = episodes::run(room, actions, None, FitnessRule::Centre);
    let b = episodes::run(image, &sym.actions(actions), None, FitnessRule::Centre);
    if let Some(z) = (0..a.zones.map.len()).find(|&z| {
        a.zones.map[z] != b.zones.map[sym.zone(n, z)]
            || a.zones.first_visit[z] != b.zones.first_visit[sym.zone(n, z)]
    }) {
        return Err(format!(
            "{what}: zone {:?}: map {} / first visit {} vs {} / {}",
            (z % n, z / n),
            a.zones.map[z],
            a.zones.first_visit[z],
            b.zones.map[sym.zone(n, z)],
            b.zones.first_visit[sym.zone(n, z)]
        ));
    }
    if a.outcome != b.outcome {
        return Err(format!("{what}: {:?} vs {:?}", a.outcome, b.outcome));
    }
    let (ca, cb) = (
        &room.reachability().centre_map,
        &image.reachability().centre_map,
    );
    if (0..ca.len()).any(|z| ca[z] != cb[sym.zone(n, z)]) {
        return Err(format!("{what}: the reachable centre zones differ"));
    }
    Ok(())
}

// ---------------------------------------------------------------------------------------
// (a) Regression tests: what broke.

/// A disc pressed against the left wall of the empty room, turned to face down, slides
/// along the wall into the corner, whichever start height, start heading (π, −π, π ± a few
/// ulps, or reached by turns) and turn sequence brought it there. It used to be refused
/// whenever `outward · dir` at the touched wall rounded a hair below 0.
#[test]
fn sliding_along_a_touched_wall_does_not_hinge_on_heading_rounding() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    // start heading and the turns that then face the disc towards −x
    let to_the_wall: [(&str, f64, Vec<u8>); 10] = [
        ("π", PI, vec![]),
        ("−π", -PI, vec![]),
        ("π − 1e-15", PI - 1e-15, vec![]),
        ("π + 1e-15", PI + 1e-15, vec![]),
        ("π − 4e-16", PI - 4e-16, vec![]),
        ("0, turn back", 0.0, vec![TURN_BACK]),
        ("0, 6 lefts", 0.0, times(LEFT, 6)),
        ("0, 6 rights", 0.0, times(RIGHT, 6)),
        ("π/2, 3 lefts", FRAC_PI_2, times(LEFT, 3)),
        ("−π/2, 3 rights", -FRAC_PI_2, times(RIGHT, 3)),
    ];
    // turns from −x to −y (down, along the wall, towards the corner)
    let to_face_down: [(&str, Vec<u8>); 3] = [
        ("3 lefts", times(LEFT, 3)),
        ("9 rights", times(RIGHT, 9)),
        (
            "turn back, 3 rights",
            [vec![TURN_BACK], times(RIGHT, 3)].concat(),
        ),
    ];
    let mut stuck = Vec::new();
    let mut cases = 0;
    for y in [
        55.0,
        55.00000000000012,
        110.00000000000014,
        100.123,
        1234.5678,
    ] {
        for (start, h, pre) in &to_the_wall {
            for (turn, down) in &to_face_down {
                let actions = [
                    pre.clone(),
                    times(FORWARD, 3),
                    down.clone(),
                    times(FORWARD, 50),
                ]
                .concat();
                let poses = run(&room, &actions, Some([100.0, y, *h])).trace.poses;
                let at_wall = poses[pre.len() + 3];
                let end = *poses.last().unwrap();
                cases += 1;
                if (end[0] - R).abs() > 1e-9 || (end[1] - R).abs() > 1e-9 {
                    stuck.push(format!(
                        "y0 {y:?}, heading {start}, {turn}: at the wall {at_wall:?}, end {end:?}"
                    ));
                }
            }
        }
    }
    assert!(
        stuck.is_empty(),
        "{} of {cases} slides down the left wall stop short of the corner (27.5, 27.5):\n{}",
        stuck.len(),
        stuck.join("\n")
    );
}

/// The case seen in room 1: reaching the left wall by a forward move, a turn back and two
/// forward moves leaves the disc at (27.5, 55.00000000000001); facing down it must slide to
/// the corner, as it does when it reaches the wall by a turn back alone.
#[test]
fn a_room_1_script_slides_down_the_left_wall_into_the_corner() {
    let room = Room::bundled_in("structured", 1).unwrap();
    let scripts: [&[u8]; 4] = [
        &[0, 3, 0, 0, 1, 1, 1, 0],
        &[3, 0, 1, 1, 1, 0],
        &[1, 1, 1, 1, 1, 1, 0, 1, 1, 1, 0],
        &[0, 3, 0, 0, 0, 2, 2, 2, 2, 2, 2, 2, 2, 2, 0],
    ];
    for actions in scripts {
        let poses = run(&room, actions, None).trace.poses;
        let end = *poses.last().unwrap();
        assert!(
            (end[0] - R).abs() < 1e-9 && (end[1] - R).abs() < 1e-9,
            "{actions:?}: the last forward move goes from {:?} to {end:?}, not to the corner",
            poses[poses.len() - 2]
        );
    }
}

/// A disc driven down onto the bottom wall (it stops at y ≈ 27.5, its top at y ≈ 55, the
/// bottom edge of zone row 1) and then along the wall visits row 0 only, apart from the
/// column it came down: it only touches row 1. A stop at y = 27.500000000000004 used to let
/// a 4e-15 mm sliver count as a visit of the whole row. The mirror case (the left wall,
/// column 1) is checked too.
#[test]
fn a_disc_stopped_at_a_wall_does_not_visit_zones_it_only_touches() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let n = room.spec().zones;
    // start heading and turns that face the disc down
    let face_down: [(&str, f64, Vec<u8>); 5] = [
        ("−π/2", -FRAC_PI_2, vec![]),
        ("0, 9 lefts", 0.0, times(LEFT, 9)),
        ("0, 3 rights", 0.0, times(RIGHT, 3)),
        ("π, 3 lefts", PI, times(LEFT, 3)),
        ("π/2, turn back", FRAC_PI_2, vec![TURN_BACK]),
    ];
    // zone-centred columns (the disc spans exactly the column) and start heights that stop
    // a hair off y = 27.5
    let starts = [
        (357.5, 649.1256915662489),
        (1127.5, 1018.772243507495),
        (137.5, 326.0123000498189),
        (1457.5, 1338.6488869173554),
        (412.5, 1838.2736638138858),
    ];
    let mut wrong = Vec::new();
    let mut cases = 0;
    for sym in [Sym::IDENTITY, Sym::DIAGONAL] {
        for &(x0, y0) in &starts {
            for (name, h, pre) in &face_down {
                // down onto the wall, turn to +x, ten moves along it
                let actions = sym.actions(
                    &[
                        pre.clone(),
                        times(FORWARD, 50),
                        times(LEFT, 3),
                        times(FORWARD, 10),
                    ]
                    .concat(),
                );
                let start = sym.pose(2750.0, [x0, y0, *h]);
                let ep = run(&room, &actions, Some(start));
                // by hand: the start column from row 0 up to the row the start disc reaches
                // into, and row 0 from that column to ten columns on
                let col = ((x0 - R) / 55.0) as usize;
                let top = ((y0 + R) / 55.0).ceil() as usize - 1;
                let mut want: Vec<(usize, usize)> = (0..=top)
                    .map(|iy| (col, iy))
                    .chain((col + 1..=col + 10).map(|ix| (ix, 0)))
                    .map(|(ix, iy)| {
                        let z = sym.zone(n, iy * n + ix);
                        (z % n, z / n)
                    })
                    .collect();
                want.sort_by_key(|&(ix, iy)| iy * n + ix);
                let got = visited(&ep, n);
                cases += 1;
                if got != want {
                    let extra: Vec<_> = got.iter().filter(|z| !want.contains(z)).collect();
                    let missing: Vec<_> = want.iter().filter(|z| !got.contains(z)).collect();
                    wrong.push(format!(
                        "{} start {start:?} ({name}): stopped at {:?}, ended at {:?}; \
                         visited but only touched {extra:?}, missing {missing:?}",
                        sym.name(),
                        ep.trace.poses[pre.len() + 50],
                        ep.trace.poses.last().unwrap()
                    ));
                }
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "{} of {cases} runs along a wall visit other zones than the swept ones:\n{}",
        wrong.len(),
        wrong.join("\n")
    );
}

/// From the bundled rooms' start (55, 55), a zone corner, a left turn and a forward move go
/// to (55 + 55 cos 30°, 55 + 55 sin 30°): the move passes the corner (110, 55) of zone (2, 0)
/// at exactly R = 55 sin 30°, so it only touches that zone. Whether rounding put the distance
/// a hair below R used to depend on the room's orientation; checked in all eight.
#[test]
fn a_move_that_passes_a_zone_corner_at_the_radius_only_touches_that_zone() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let (size, n) = (room.spec().size, room.spec().zones);
    // the start disc covers the four zones around (55, 55); the move reaches into (2, 1)
    let swept = [(0, 0), (1, 0), (0, 1), (1, 1), (2, 1)];
    let mut wrong = Vec::new();
    for sym in Sym::all() {
        let start = sym.pose(size, [55.0, 55.0, 0.0]);
        let ep = run(&room, &sym.actions(&[LEFT, FORWARD]), Some(start));
        let mut want: Vec<(usize, usize)> = swept
            .iter()
            .map(|&(ix, iy)| {
                let z = sym.zone(n, iy * n + ix);
                (z % n, z / n)
            })
            .collect();
        want.sort_by_key(|&(ix, iy)| iy * n + ix);
        let got = visited(&ep, n);
        if got != want {
            wrong.push(format!(
                "{} (start {start:?}, end {:?}): visited {got:?}, want {want:?}",
                sym.name(),
                ep.trace.poses[2]
            ));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Distance from `p` to the segment `[a, b]`.
fn point_segment_distance(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (abx, aby) = (b[0] - a[0], b[1] - a[1]);
    let t = (((p[0] - a[0]) * abx + (p[1] - a[1]) * aby) / (abx * abx + aby * aby)).clamp(0.0, 1.0);
    (p[0] - a[0] - t * abx).hypot(p[1] - a[1] - t * aby)
}

/// A disc that touches a wall (stopped there at exact contact) and is driven into it stays
/// put: it neither creeps in by the contact tolerance nor passes through. A ray cast from a
/// centre on the surface of the wall grown by R may, as rounding falls, miss it or report
/// its far side; these scripts (found by the symmetry property) hit both.
#[test]
#[allow(clippy::too_many_lines, reason = "a table of scripts")]
fn a_disc_touching_a_wall_stays_put_when_driven_into_it() {
    let room = |size: f64, start: [f64; 3], walls: Vec<[f64; 4]>| RoomSpec {
        name: "contact".into(),
        size,
        zones: 40,
        start,
        walls,
        obstacles: vec![],
    };
    let cases: [(&str, Sym, RoomSpec, Vec<u8>); 3] = [
        (
            "a horizontal wall, pressed at 20° to it: the grown wall missed",
            Sym::new(true, true, false),
            room(
                2000.0,
                [1451.1854163571613, 1283.850287077318, 4.54848898141008],
                vec![[
                    1381.0377455215828,
                    758.0692761972099,
                    1381.0377455215828,
                    1446.1421738553931,
                ]],
            ),
            vec![1, 2, 1, 1, 3, 1, 1, 3, 1, 3, 2, 1, 1, 0, 3, 1, 0, 0, 0],
        ),
        (
            "a horizontal wall, pressed at −120°: its far side reported",
            Sym::new(false, true, false),
            room(
                2200.0,
                [962.5, 852.5, 5.23598775598299],
                vec![
                    [
                        850.737832226829,
                        801.0891591691089,
                        1443.6957473038628,
                        801.0891591691089,
                    ],
                    [715.0, 660.0, 715.0, 1375.0],
                ],
            ),
            [
                &[2u8, 2, 1, 1, 3][..],
                &times(FORWARD, 5),
                &[1, 0, 2, 1, 0, 1, 1, 2, 2, 2, 2, 0, 0, 0, 1, 1, 3],
                &times(FORWARD, 11),
                &[2, 0, 0, 0, 0, 2, 3, 0, 1, 3, 0, 0, 0],
            ]
            .concat(),
        ),
        (
            "a slanted wall, pressed at 119°: its far side reported",
            Sym::IDENTITY,
            room(
                2200.0,
                [1050.4140339203043, 1813.8966250149158, 4.170799763344416],
                vec![[
                    694.6275705912693,
                    1268.853720166961,
                    708.6070666600699,
                    1612.203879883226,
                ]],
            ),
            [
                &[2u8][..],
                &times(FORWARD, 7),
                &[1, 1, 2, 2, 2, 1, 2, 3],
                &times(FORWARD, 21),
                &[1, 0, 0, 0, 0, 3, 0, 0, 0, 2],
                &times(FORWARD, 18),
                &[1, 0, 0, 0, 0, 0, 2, 2, 2, 0],
            ]
            .concat(),
        ),
    ];
    let model = Model {
        lattice: 20.0,
        ..Model::default()
    };
    for (what, sym, spec, actions) in cases {
        let (spec, actions) = (sym.spec(&spec), sym.actions(&actions));
        let room = Room::with_model(spec.clone(), "contact", model.clone()).unwrap();
        let poses = run(&room, &actions, None).trace.poses;
        // the last action presses the disc, at contact, into the wall
        let (before, after) = (poses[poses.len() - 2], poses[poses.len() - 1]);
        assert_eq!(actions.last(), Some(&FORWARD));
        assert!(
            (before[0] - after[0]).hypot(before[1] - after[1]) < 1e-9,
            "{what}: driven into the wall it touches, the disc moves from {before:?} to {after:?}"
        );
        for (i, p) in poses.iter().enumerate() {
            for w in spec.all_walls() {
                let d = point_segment_distance([p[0], p[1]], [w[0], w[1]], [w[2], w[3]]);
                assert!(
                    d > R - 1e-6 - 1e-9,
                    "{what}: after step {i} the disc at {p:?} overlaps wall {w:?} by {} mm",
                    R - d
                );
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// (b) The eight symmetries of the square, on random rooms.

/// Rooms whose zones are 55 mm (the bundled rooms' 2750 / 50: a disc spans exactly one
/// zone) or 50 mm, with walls at random angles, axis-aligned walls on zone boundaries or
/// anywhere, stubs from the outer walls, circles, and starts at zone corners (like the
/// bundled rooms' (55, 55)) or centres with axis headings, or anywhere.
fn arb_room() -> impl Strategy<Value = RoomSpec> {
    prop::sample::select(vec![(2200.0, 40usize), (1100.0, 20), (2000.0, 40)])
        .prop_flat_map(|(size, n)| {
            let side = size / n as f64;
            let k = 1..n;
            let axis_wall = (any::<bool>(), 0.05..0.95f64, 0.0..0.9f64, 0.02..0.4f64).prop_map(
                move |(horizontal, c, a, l)| {
                    let (c, a, b) = (c * size, a * size, ((a + l) * size).min(size));
                    if horizontal {
                        [a, c, b, c]
                    } else {
                        [c, a, c, b]
                    }
                },
            );
            let wall = prop_oneof![
                random_wall(size, 0.01..0.3),
                grid_wall(size, n),
                axis_wall,
                stub(
                    size,
                    k.clone().prop_map(move |at| at as f64 * side),
                    (1..n / 3).prop_map(move |len| len as f64 * side)
                ),
            ];
            let circle = prop_oneof![
                random_circle(size, 0.05..0.95, 5.0..150.0),
                grid_circle(size, n, vec![R, 55.0, 80.0]),
            ];
            let axis_heading = (0..12u32).prop_map(|k| {
                let h = [0.0, FRAC_PI_2, PI, -FRAC_PI_2];
                if k < 4 {
                    h[k as usize]
                } else {
                    f64::from(k) * FRAC_PI_6
                }
            });
            let start = prop_oneof![
                (k.clone(), k.clone(), axis_heading.clone()).prop_map(move |(i, j, h)| [
                    i as f64 * side,
                    j as f64 * side,
                    h
                ]),
                (0..n, 0..n, axis_heading).prop_map(move |(i, j, h)| [
                    (i as f64 + 0.5) * side,
                    (j as f64 + 0.5) * side,
                    h
                ]),
                prop::sample::select(vec![0.0, FRAC_PI_2]).prop_map(move |h| [side, side, h]),
                (R + 1.0..size - R - 1.0, R + 1.0..size - R - 1.0, 0.0..TAU)
                    .prop_map(|(x, y, h)| [x, y, h]),
            ];
            (
                Just((size, n)),
                prop::collection::vec(wall, 0..10),
                prop::collection::vec(circle, 0..8),
                start,
            )
        })
        .prop_map(|((size, zones), walls, obstacles, start)| RoomSpec {
            name: "random".into(),
            size,
            zones,
            start,
            walls,
            obstacles,
        })
}

/// Turns followed by runs of forward moves, so that the disc reaches walls, presses on
/// them and slides along them; or plain random actions.
fn arb_actions() -> impl Strategy<Value = Vec<u8>> {
    prop_oneof![
        turns_and_runs(vec![LEFT, LEFT, RIGHT, RIGHT, TURN_BACK], 25, 1..30),
        random_actions(1..400)
    ]
}

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 128,
        failure_persistence: Some(Box::new(FileFailurePersistence::Off)),
        ..ProptestConfig::default()
    })]

    #[test]
    fn every_symmetry_of_the_square_maps_paths_zones_and_z_max(
        spec in arb_room(),
        actions in arb_actions(),
    ) {
        let model = Model { lattice: 20.0, ..Model::default() };
        let room = Room::with_model(spec.clone(), "random", model.clone());
        prop_assume!(room.is_ok()); // the start touches something: not a valid room
        let room = room.unwrap();
        for sym in Sym::all() {
            // rounding may put the transformed start in contact where the original is not
            let Ok(image) = Room::with_model(sym.spec(&spec), "image", model.clone()) else {
                continue;
            };
            if let Err(e) = compare(&room, &image, sym, &actions) {
                return Err(TestCaseError::fail(e));
            }
        }
    }
}

// ---------------------------------------------------------------------------------------
// (c) The bundled rooms and their mirror images about x = y.

/// The mirror image of a room about the diagonal x = y: coordinates swapped (exactly),
/// start `(y, x, π/2 − h)`.
fn diagonal_mirror(spec: &RoomSpec) -> RoomSpec {
    let [x, y, h] = spec.start;
    RoomSpec {
        name: format!("{} mirrored about x = y", spec.name),
        start: [y, x, FRAC_PI_2 - h],
        walls: spec
            .walls
            .iter()
            .map(|w| [w[1], w[0], w[3], w[2]])
            .collect(),
        obstacles: spec.obstacles.iter().map(|o| [o[1], o[0], o[2]]).collect(),
        ..spec.clone()
    }
}

/// Each bundled room (start (55, 55) facing +x) and its mirror image about x = y (start
/// facing +y), driven by the same 1000 pseudo-random actions with left and right swapped.
#[test]
fn each_bundled_room_mirrored_about_the_diagonal_gives_the_mirrored_run() {
    let mut failures = Vec::new();
    for n in 1..=6 {
        let room = Room::bundled_in("structured", n).unwrap();
        let mirror = diagonal_mirror(room.spec());
        let generic = Sym::DIAGONAL.spec(room.spec());
        assert_eq!(
            mirror,
            RoomSpec {
                name: mirror.name.clone(),
                ..generic
            }
        );
        let image = Room::new(mirror, "mirror").unwrap();
        let mut rng = StreamRng::new(2024, n as u64, Stream::Controller);
        let choices = [FORWARD, FORWARD, FORWARD, LEFT, RIGHT, TURN_BACK];
        let actions: Vec<u8> = (0..1000)
            .map(|_| choices[rng.below(choices.len() as u32) as usize])
            .collect();
        if let Err(e) = compare(&room, &image, Sym::DIAGONAL, &actions) {
            failures.push(format!("room {n}: {e}"));
        }
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
