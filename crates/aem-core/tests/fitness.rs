//! The centre fitness rule against hand-computed episodes (docs/domain.md §3).
#![allow(clippy::unwrap_used)]

use aem_core::zones::ZoneGrid;
#[path = "support/episodes.rs"]
mod episodes;

use aem_core::{Episode, FitnessRule, RolloutOptions, Room, RoomSpec};
use parry2d_f64::math::Vector;

fn centre_run(room: &Room, actions: &[u8], start: [f64; 3]) -> Episode {
    episodes::run(room, actions, Some(start), FitnessRule::Centre)
}

fn empty() -> Room {
    Room::new(RoomSpec::default(), "empty").unwrap()
}

#[test]
fn a_straight_run_along_a_row_visits_one_new_zone_per_step() {
    // from the middle of zone (1, 1), ten steps of 55 mm along +x: zones (1..=11, 1)
    let ep = centre_run(&empty(), &[0; 10], [82.5, 82.5, 0.0]);
    assert_eq!(ep.outcome.rule, FitnessRule::Centre);
    assert_eq!(ep.outcome.visited, 11);
    assert_eq!(
        ep.outcome.max_zones, 11,
        "min(steps + 1, reachable centre zones)"
    );
    assert_eq!(ep.outcome.fitness, 1.0);
    for k in 0..=10 {
        assert_eq!(
            ep.zones.first_visit[50 + 1 + k],
            k as i32,
            "zone ({}, 1)",
            1 + k
        );
    }
    assert!(
        ep.zones.map[..50].iter().all(|&z| z == 0),
        "row 0 is untouched"
    );
}

#[test]
fn turns_in_place_visit_no_new_zone() {
    let ep = centre_run(&empty(), &[1, 1, 2, 3, 3, 1], [500.0, 500.0, 0.0]);
    assert_eq!(ep.outcome.visited, 1);
    assert_eq!(ep.outcome.max_zones, 7);
}

#[test]
fn a_step_that_stays_inside_its_zone_visits_nothing_new() {
    // heading 30° from (57, 57): the step ends at (57 + 47.63, 57 + 27.5), still in (1, 1)
    let ep = centre_run(&empty(), &[0], [57.0, 57.0, 30f64.to_radians()]);
    assert_eq!(ep.outcome.visited, 1);
    // a step cut short by the top wall: from y = 2712.5 to 2722.5, both in row 49
    let ep = centre_run(&empty(), &[0], [82.5, 2712.5, 90f64.to_radians()]);
    assert!((ep.trace.poses[1][1] - 2722.5).abs() < 1e-9);
    assert_eq!(ep.outcome.visited, 1);
}

#[test]
fn z_max_is_the_reachable_centre_zones_when_fewer_than_steps_plus_one() {
    // a 275 mm room of 5 x 5 zones, a wall at x = 110 from the floor to y = 221: the 54 mm
    // gap above it is narrower than the disc; the centre reaches x in [27.5, 82.5], y in
    // [27.5, 247.5]: columns 0 and 1, five rows (a 55 mm gap is passable: see
    // `tests/reach.rs`)
    let spec = RoomSpec {
        name: "split".into(),
        size: 275.0,
        zones: 5,
        start: [55.0, 55.0, 0.0],
        walls: vec![[110.0, 0.0, 110.0, 221.0]],
        obstacles: vec![],
    };
    let room = Room::new(spec, "split").unwrap();
    assert_eq!(
        room.reachability().centre_zones,
        10,
        "columns 0 and 1, all five rows"
    );
    assert_eq!(room.max_zones_for(FitnessRule::Centre, 1000), 10);
    assert_eq!(room.max_zones_for(FitnessRule::Centre, 3), 4);
    let ep = centre_run(&room, &[0; 20], [55.0, 55.0, 0.0]);
    assert_eq!(ep.outcome.max_zones, 10);
    // (55, 55) is on the corner of zones (0,0), (1,0), (0,1), (1,1): it belongs to (1, 1);
    // the forward moves are blocked by the wall at x = 110 - 27.5 = 82.5, still column 1
    assert_eq!(ep.zones.first_visit[5 + 1], 0);
    assert_eq!(ep.outcome.visited, 1);
    // the whole empty room: 2500 zones hold a reachable centre
    assert_eq!(empty().reachability().centre_zones, 2500);
    assert_eq!(empty().max_zones_for(FitnessRule::Centre, 5000), 2500);
}

#[test]
fn a_centre_on_or_just_below_an_edge_belongs_to_the_zone_above_right() {
    let g = ZoneGrid::new(2750.0, 50);
    let v = Vector::new;
    assert_eq!(g.zone_of(v(55.0, 55.0)), 50 + 1);
    // rounding noise below the edge does not move the centre into the zone below / left
    assert_eq!(g.zone_of(v(55.0 - 4e-15, 110.0 - 1e-12)), 2 * 50 + 1);
    assert_eq!(g.zone_of(v(54.99, 54.99)), 0);
    // clamped inside the room
    assert_eq!(g.zone_of(v(2750.0, 2750.0)), 50 * 50 - 1);
    assert_eq!(g.zone_of(v(-1.0, -1.0)), 0);
}

#[test]
fn a_runs_defaults_are_the_options_defaults() {
    // the one definition of the defaults (the fidelity study's): centre, additive-all
    let opts = RolloutOptions::default();
    assert_eq!(opts.fitness, FitnessRule::Centre);
    assert_eq!(opts.fitness, aem_core::DEFAULT_FITNESS);
    assert_eq!(opts.noise_model, aem_core::NoiseModel::AdditiveAll);
    assert_eq!(opts.noise_model, aem_core::DEFAULT_NOISE_MODEL);
    assert!(opts.noise);
    assert_eq!(opts.steps, 1000);
    let room = empty();
    assert_eq!(
        room.max_zones_for(FitnessRule::Footprint, 10),
        room.max_zones()
    );
}
