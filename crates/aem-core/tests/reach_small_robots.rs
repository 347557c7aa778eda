//! Z_max for robots near the core's minimum radius (1 mm), where the scan lines are at most
//! the radius apart and a zone's reach is barely wider than a line spacing: a zone reached
//! only through the corner of two mostly horizontal contact lines, and a start between two
//! scan lines whose line below lies behind a barrier. Counted by hand; 110 mm rooms of
//! 11 × 11 zones of 10 mm.
#![allow(clippy::unwrap_used)]

use aem_core::zones::{UNREACHABLE, UNVISITED};
use aem_core::{Model, RobotSpec, Room, RoomSpec};

fn small_room(radius: f64, start: [f64; 2], walls: Vec<[f64; 4]>) -> Room {
    let spec = RoomSpec {
        name: "small robot".into(),
        size: 110.0,
        zones: 11,
        start: [start[0], start[1], 0.0],
        walls,
        obstacles: vec![],
    };
    let model = Model {
        robot: RobotSpec { radius, step: 5.0 },
        ..Model::default()
    };
    Room::with_model(spec, "small robot", model).unwrap()
}

/// A robot of radius 1 mm (scan lines every 1 mm). A wall across the room at y = 9.9 keeps
/// the centres at y ≥ 10.9; a wall of slope 1/2 from (8, 8.9) to the right side (110, 59.9)
/// keeps them above its side line, which meets y = 10.9 at x = 12 − √5 = 9.7639. That corner
/// is 0.2361 mm left of and 0.9 mm above zone (1, 0) ([10, 20] × [0, 10]): the disc there
/// overlaps it (0.930 mm < 1 mm). The column line x = 10 meets the slope at y = 11.018 and
/// the column x = 9 ends 1 mm left of the zone, and the row line y = 11 ends at x = 9.964:
/// none overlaps it, so only the two mostly horizontal contact lines through the corner
/// (y = 10.9 and the slope) reach zone (1, 0). Zone row 0: (0, 0) (the columns x = 1..9
/// end on y = 10.9) and (1, 0); the rest lie under the slope or in the closed wedge
/// below it. The centres stay above y = 10.9.
#[test]
fn a_small_robot_reaches_the_zone_row_below_two_mostly_horizontal_contact_lines() {
    let walls = vec![[0.0, 9.9, 110.0, 9.9], [8.0, 8.9, 110.0, 59.9]];
    let room = small_room(1.0, [30.0, 80.0], walls);
    let r = room.reachability();
    assert_eq!(r.spacing, 1.0);
    let corner = 12.0 - 5f64.sqrt();
    assert!(
        (10.0 - corner).hypot(0.9) < 1.0 - 1e-3,
        "the corner overlaps zone (1, 0)"
    );
    for z in 0..11 {
        let want = if z < 2 { UNVISITED } else { UNREACHABLE };
        assert_eq!(r.base_map[z], want, "footprint, zone ({z}, 0)");
        assert_eq!(r.centre_map[z], UNREACHABLE, "centre, zone ({z}, 0)");
    }
}

/// A robot of radius 1.0625 mm (scan lines every 1.0625 mm, y = j · 1.0625) starting at
/// y = 17.0625, between the lines y = 17 (j = 16) and y = 18.0625 (j = 17), 1 mm below the
/// line above (so y − ⌊y / h⌋ = h). Two walls along y = 17.03125 from the sides end 1.06225
/// mm either side of x = 55: their grown end caps (radius 1.0625) overlap on x = 55 between
/// y = 17.0082 and 17.0543, a barrier between the start and the point (55, 17) just below
/// it (both 1.0627 mm from the caps' centres, free). The start reaches only the free set
/// above the walls (centres y ≥ 18.09, discs down to y = 17.03: zone rows 1 to 10); what
/// lies below the walls (zone row 0 too) is not reached, though the line y = 17 at x = 55
/// is free and 0.0625 mm away.
#[test]
fn a_start_just_above_a_barrier_between_two_scan_lines_is_not_joined_to_the_line_below() {
    let (r, y_wall, gap) = (1.0625, 17.03125, 1.06225);
    let walls = vec![
        [0.0, y_wall, 55.0 - gap, y_wall],
        [55.0 + gap, y_wall, 110.0, y_wall],
    ];
    let start = [55.0, 17.0625];
    let room = small_room(r, start, walls);
    let res = room.reachability();
    assert_eq!(res.spacing, r);
    let h = res.spacing;
    let below = (start[1] / h).floor();
    assert_eq!(below, 16.0);
    assert!(
        below * h != start[1] && below + h == start[1],
        "the start is the tie"
    );
    // the caps overlap (a barrier), and leave the start and (55, 17) free
    assert!(gap < r && gap.hypot(start[1] - y_wall) > r && gap.hypot(17.0 - y_wall) > r);
    assert_eq!((res.max_zones, res.centre_zones), (110, 110));
    for z in 0..121 {
        let want = if z < 11 { UNREACHABLE } else { UNVISITED };
        assert_eq!(res.base_map[z], want, "footprint, zone {z}");
        assert_eq!(res.centre_map[z], want, "centre, zone {z}");
    }
}
