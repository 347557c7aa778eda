//! Room files: every validation rule, the bundled rooms, Z_max.
#![allow(clippy::unwrap_used)]

#[path = "support/episodes.rs"]
mod episodes;

use aem_core::{FitnessRule, Room, RoomSpec};

fn err(text: &str) -> String {
    match Room::from_toml(text, "test.toml") {
        Ok(_) => panic!("accepted:\n{text}"),
        Err(e) => e.to_string(),
    }
}

fn assert_err(text: &str, parts: &[&str]) {
    let e = err(text);
    assert!(e.starts_with("test.toml: "), "{e}");
    for p in parts {
        assert!(e.contains(p), "{e:?} lacks {p:?}");
    }
}

const WALL: &str =
    "schema = 1\nname = \"x\"\n[[walls]]\nfrom = [1000.0, 0.0]\nto = [1000.0, 1200.0]\n";

#[test]
fn a_valid_room_loads_with_defaults() {
    let room = Room::from_toml(WALL, "test.toml").unwrap();
    let s = room.spec();
    assert_eq!((s.size, s.zones, s.start), (2750.0, 50, [55.0, 55.0, 0.0]));
    assert_eq!(s.all_walls().len(), 5);
    // integers are accepted where numbers are expected
    Room::from_toml(
        "schema = 1\nsize = 2000\n[start]\nx = 100\ny = 100\nheading_deg = 90\n",
        "t",
    )
    .unwrap();
}

#[test]
#[allow(clippy::too_many_lines, reason = "one case per rule")]
fn every_validation_rule_names_the_field() {
    assert_err(
        "schema = 1\nname = \"x\"\nwals = []\n",
        &["wals: unknown key"],
    );
    assert_err("schema = 2\n", &["schema: expected 1, got 2"]);
    assert_err("name = \"x\"\n", &["schema: missing"]);
    assert_err(
        "schema = \"1\"\n",
        &["schema: expected an integer, got string"],
    );
    assert_err(
        "schema = 1\nsize = nan\n",
        &["size: expected a finite number"],
    );
    assert_err(
        "schema = 1\nsize = -5.0\n",
        &["size: expected a side from 110"],
    );
    assert_err("schema = 1\nzones = 0\n", &["zones: expected 1..=1000"]);
    assert_err(
        "schema = 1\n[[walls]]\nfrom = [1.0, 2.0]\n",
        &["walls[0].to: missing"],
    );
    assert_err(
        "schema = 1\n[[walls]]\nfrom = [1.0, 2.0]\nto = [3.0]\n",
        &["walls[0].to: expected [x, y]"],
    );
    assert_err(
        "schema = 1\n[[walls]]\nfrom = [1.0, 2.0]\nto = [\"a\", 3.0]\n",
        &["walls[0].to: x: expected a number, got string"],
    );
    assert_err(
        "schema = 1\n[[walls]]\nfrom = [1.0, 2.0]\nto = [inf, 3.0]\n",
        &["walls[0].to: x: expected a finite number"],
    );
    assert_err(
        &format!("{WALL}[[walls]]\nfrom = [500.0, 500.0]\nto = [500.0, 500.0]\n"),
        &["walls[1]: zero-length wall"],
    );
    assert_err(
        &format!("{WALL}[[walls]]\nfrom = [500.0, 500.0]\nto = [3000.0, 500.0]\n"),
        &["walls[1].to: expected a point inside the room"],
    );
    assert_err(
        &format!("{WALL}[[walls]]\nfrom = [500.0, 500.0]\nto = [600.0, 500.0]\ncolor = 1\n"),
        &["walls[1].color: unknown key"],
    );
    assert_err(
        "schema = 1\n[[obstacles]]\ncenter = [-1.0, 5.0]\nradius = 3.0\n",
        &["obstacles[0].center: expected a point inside"],
    );
    assert_err(
        "schema = 1\n[[obstacles]]\ncenter = [500.0, 500.0]\nradius = 0.0\n",
        &["obstacles[0].radius: expected a radius > 0"],
    );
    assert_err(
        "schema = 1\n[[obstacles]]\ncenter = [500.0, 500.0]\n",
        &["obstacles[0].radius: missing"],
    );
    assert_err(
        "schema = 1\n[start]\nx = 10.0\n",
        &["start: ", "leaves the room"],
    );
    assert_err("schema = 1\n[start]\nz = 10.0\n", &["start.z: unknown key"]);
    assert_err("schema = 1\nstart = 3\n", &["start: expected a table"]);
    assert_err(
        "schema = 1\n[start]\nx = 500.0\ny = 500.0\n[[obstacles]]\ncenter = [540.0, 500.0]\nradius = 15.0\n",
        &["start: ", "touches obstacles[0]"],
    );
    assert_err(
        "schema = 1\n[start]\nx = 500.0\ny = 500.0\n[[walls]]\nfrom = [520.0, 0.0]\nto = [520.0, 900.0]\n",
        &["start: ", "touches walls[0]"],
    );
    assert_err(
        "schema = 1\nname = [1\n",
        &["invalid TOML at line 2, column"],
    );
    let many = "[[obstacles]]\ncenter = [500.0, 500.0]\nradius = 1.0\n".repeat(1001);
    assert_err(
        &format!("schema = 1\n{many}"),
        &["obstacles: 1001 entries, more than the 1000 allowed"],
    );
    let many = "[[walls]]\nfrom = [500.0, 500.0]\nto = [600.0, 500.0]\n".repeat(1001);
    assert_err(
        &format!("schema = 1\n{many}"),
        &["walls: 1001 entries, more than the 1000 allowed"],
    );
    assert_err(
        "schema = 1\nsize = 51100.0\nzones = 20\n",
        &["size: expected a side from 110 to 30000 mm, got 51100"],
    );
    assert_err(
        "schema = 1\nsize = 110.0\nzones = 1000\n",
        &[
            "zones: 1000 zones per side of a 110 mm room are 0.11 mm wide",
            "use at most 44",
        ],
    );
    assert_err(
        "schema = 1\n[[obstacles]]\ncenter = [500.0, 500.0]\nradius = 1e300\n",
        &["obstacles[0].radius: expected a radius > 0 mm and at most the room's side"],
    );
    let big = format!("schema = 1\n#{}\n", "x".repeat(1 << 20));
    assert_err(&big, &["more than the 1048576 bytes"]);
}

#[test]
fn load_names_the_file_and_reports_io_errors() {
    let dir = std::env::temp_dir().join(format!("aem-rooms-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.toml");
    std::fs::write(&path, "schema = 1\nsize = \"big\"\n").unwrap();
    let e = Room::load(&path).unwrap_err().to_string();
    assert!(
        e.starts_with(&path.display().to_string()) && e.contains("size: expected a number"),
        "{e}"
    );
    let e = Room::load(&dir.join("missing.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("missing.toml: cannot read the file"), "{e}");
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn to_toml_round_trips() {
    for n in 1..=6 {
        let room = Room::bundled_in("structured", n).unwrap();
        let again = Room::from_toml(&room.to_toml(), "again").unwrap();
        assert_eq!(again.spec(), room.spec());
        assert_eq!(again.max_zones(), room.max_zones());
    }
}

#[test]
fn empty_room_has_all_2500_zones() {
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    assert_eq!(room.max_zones(), 2500);
    assert!(room.reachability().base_map.iter().all(|&z| z == 0));
}

#[test]
fn a_sealed_pocket_is_not_reachable() {
    // a closed 550 mm box of walls in the middle: its 100 zones inside are out of reach,
    // as are the zones the walls' neighbours cannot overlap; the outside stays reachable
    let mut spec = RoomSpec::default();
    let (a, b) = (1100.0, 1650.0);
    spec.walls = vec![[a, a, b, a], [b, a, b, b], [b, b, a, b], [a, b, a, a]];
    let room = Room::new(spec, "pocket").unwrap();
    let map = &room.reachability().base_map;
    for iy in 20..30 {
        for ix in 20..30 {
            assert_eq!(map[iy * 50 + ix], -1, "zone ({ix}, {iy}) inside the box");
        }
    }
    assert_eq!(room.max_zones(), 2500 - 100);
    assert!(room.reachability().free_points > room.reachability().reachable_points);
}

#[test]
fn bundled_rooms_load_and_every_free_place_is_reachable() {
    for n in 1..=6 {
        let room = Room::bundled_in("structured", n).unwrap();
        let r = room.reachability();
        assert_eq!(
            r.free_points, r.reachable_points,
            "room {n} has a sealed pocket"
        );
        assert!(
            room.max_zones() > 2300 && room.max_zones() <= 2500,
            "room {n}"
        );
        assert!(
            room.spec().name.starts_with(&format!("Room {n}")),
            "room {n}"
        );
        assert_eq!(room.source(), format!("structured:{n}"));
    }
    assert!(
        Room::bundled_in("structured", 0).is_err() && Room::bundled_in("structured", 7).is_err()
    );
    // a plain number is the default set's room: `paper` since the fidelity study
    assert_eq!(Room::bundled(1).unwrap().source(), "paper:1");
    assert!(Room::bundled(0).is_err() && Room::bundled(7).is_err());
}

#[test]
fn straight_run_marks_the_swept_zones() {
    // from (55, 55) ten steps along +x: the disc covers x in (27.5, 632.5), y in (27.5, 82.5)
    // -> columns 0..=11, rows 0 and 1
    let room = Room::new(RoomSpec::default(), "empty").unwrap();
    let ep = episodes::run(&room, &[0; 10], None, FitnessRule::Footprint);
    assert_eq!(ep.outcome.visited, 24);
    assert_eq!(ep.outcome.fitness, 24.0 / 2500.0);
    for iy in 0..2 {
        for ix in 0..12 {
            assert_eq!(ep.zones.map[iy * 50 + ix], 1);
        }
    }
    assert_eq!(ep.zones.first_visit[0], 0);
    assert_eq!(ep.zones.first_visit[11], 10);
}
