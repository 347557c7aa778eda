//! Rooms: a validated description ([`RoomSpec`]) and the prepared room ([`Room`]) with its
//! query geometry, zone grid and Z_max.

use crate::error::{Error, Result};
use crate::fitness::FitnessRule;
use crate::geometry::{CONTACT_TOLERANCE, Geometry, Shape};
use crate::reach::{self, Reachability, reachability};
use crate::robot::{self, Model};
use crate::room_file;
use crate::sensor::SensorArray;
use crate::zones::ZoneGrid;
use parry2d_f64::math::Vector;
use parry2d_f64::shape::{Ball, Segment};
use std::path::Path;

/// Smallest side of a room, mm (two robot diameters).
pub const MIN_SIZE: f64 = 110.0;
/// Largest side of a room, mm: the Z_max lattice stays at most `reach::MAX_LINES` lines per
/// side with a spacing below the robot radius.
pub const MAX_SIZE: f64 = 30_000.0;
/// Most zones per side.
pub const MAX_ZONES: usize = 1000;
/// Narrowest zone, mm (`size / zones`): the Z_max lattice's default spacing.
pub const MIN_ZONE_SIDE: f64 = 2.5;
/// Most inner walls in a room.
pub const MAX_WALLS: usize = 1000;
/// Most obstacles in a room.
pub const MAX_OBSTACLES: usize = 1000;

/// A room as described: a square of side `size` mm (origin at the lower-left corner, y up),
/// inner walls (segments), circular obstacles and the robot's start pose.
#[derive(Debug, Clone, PartialEq)]
pub struct RoomSpec {
    /// Display name.
    pub name: String,
    /// Side of the square, mm.
    pub size: f64,
    /// Zones per side.
    pub zones: usize,
    /// Start `[x, y, heading]`: mm, mm, radians CCW from +x.
    pub start: [f64; 3],
    /// Inner walls `[x0, y0, x1, y1]`, mm (the four outer walls are implied).
    pub walls: Vec<[f64; 4]>,
    /// Obstacles `[x, y, radius]`, mm.
    pub obstacles: Vec<[f64; 3]>,
}

impl Default for RoomSpec {
    /// The empty 2750 mm room with 50 × 50 zones, start at (55, 55) facing +x.
    fn default() -> Self {
        RoomSpec {
            name: "empty room".to_owned(),
            size: 2750.0,
            zones: 50,
            start: [55.0, 55.0, 0.0],
            walls: Vec::new(),
            obstacles: Vec::new(),
        }
    }
}

impl RoomSpec {
    /// Every wall, the four outer walls first (bottom, right, top, left), then the inner ones.
    pub fn all_walls(&self) -> Vec<[f64; 4]> {
        let s = self.size;
        let mut walls = vec![
            [0.0, 0.0, s, 0.0],
            [s, 0.0, s, s],
            [s, s, 0.0, s],
            [0.0, s, 0.0, 0.0],
        ];
        walls.extend_from_slice(&self.walls);
        walls
    }
}

/// A validated room, ready to simulate in.
#[derive(Debug, Clone)]
pub struct Room {
    spec: RoomSpec,
    source: String,
    model: Model,
    sensors: SensorArray,
    geometry: Geometry,
    grid: ZoneGrid,
    reach: Reachability,
}

impl Room {
    /// Validates `spec` (named `source` in errors) for the default robot model.
    pub fn new(spec: RoomSpec, source: &str) -> Result<Room> {
        Room::with_model(spec, source, Model::default())
    }

    /// Validates `spec` for a given robot model.
    pub fn with_model(spec: RoomSpec, source: &str, model: Model) -> Result<Room> {
        let radius = model.robot.radius;
        validate(&spec, source)?;
        validate_model(&model, spec.size)?;
        let mut shapes: Vec<Shape> = spec
            .all_walls()
            .iter()
            .map(|w| {
                Shape::Wall(Segment::new(
                    Vector::new(w[0], w[1]),
                    Vector::new(w[2], w[3]),
                ))
            })
            .collect();
        shapes.extend(spec.obstacles.iter().map(|o| Shape::Circle {
            center: Vector::new(o[0], o[1]),
            ball: Ball::new(o[2]),
        }));
        let geometry = Geometry::new(shapes, spec.size, radius, model.reach());
        let [x, y, _] = spec.start;
        let start = Vector::new(x, y);
        if let Some(problem) = disc_problem(&spec, &geometry, radius, start, Clearance::Start) {
            return Err(Error::room(
                source,
                "start",
                format!(
                    "the robot disc (radius {radius} mm) at ({x}, {y}) {problem}; \
                     move the start into free space"
                ),
            ));
        }
        let grid = ZoneGrid::new(spec.size, spec.zones);
        let h = reach::spacing(spec.size, model.lattice, radius, grid.side);
        let reach = reachability(&geometry, &grid, spec.size, start, radius, h);
        Ok(Room {
            sensors: model.sensors.prepare(),
            spec,
            source: source.to_owned(),
            model,
            geometry,
            grid,
            reach,
        })
    }

    /// Parses and validates room TOML `text`; `source` names it in errors.
    pub fn from_toml(text: &str, source: &str) -> Result<Room> {
        Room::new(room_file::parse(text, source)?, source)
    }

    /// Loads and validates a room file.
    pub fn load(path: &Path) -> Result<Room> {
        let source = path.display().to_string();
        let meta = std::fs::metadata(path)
            .map_err(|e| Error::room(&source, "", format!("cannot read the file: {e}")))?;
        if meta.len() > room_file::MAX_FILE_BYTES as u64 {
            return Err(Error::room(
                &source,
                "",
                format!(
                    "file is {} bytes, more than the {} bytes a room file may have",
                    meta.len(),
                    room_file::MAX_FILE_BYTES
                ),
            ));
        }
        let text = std::fs::read_to_string(path)
            .map_err(|e| Error::room(&source, "", format!("cannot read the file: {e}")))?;
        Room::from_toml(&text, &source)
    }

    /// The description.
    pub fn spec(&self) -> &RoomSpec {
        &self.spec
    }

    /// Where the room came from.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The robot model the room was prepared for.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// The prepared sensors.
    pub fn sensors(&self) -> &SensorArray {
        &self.sensors
    }

    /// Query geometry.
    pub fn geometry(&self) -> &Geometry {
        &self.geometry
    }

    /// The zone grid.
    pub fn grid(&self) -> &ZoneGrid {
        &self.grid
    }

    /// Z_max and the reachability map.
    pub fn reachability(&self) -> &Reachability {
        &self.reach
    }

    /// Z_max of the footprint rule (the default).
    pub fn max_zones(&self) -> usize {
        self.reach.max_zones
    }

    /// Z_max of an episode of `steps` steps under `rule` ([`crate::fitness`]).
    pub fn max_zones_for(&self, rule: FitnessRule, steps: usize) -> usize {
        match rule {
            FitnessRule::Footprint => self.reach.max_zones,
            FitnessRule::Centre => self.reach.centre_zones.min(steps.saturating_add(1)),
        }
    }

    /// Per zone, `-1` where `rule` can never count a visit, else `0`.
    pub fn base_map(&self, rule: FitnessRule) -> &[i8] {
        match rule {
            FitnessRule::Footprint => &self.reach.base_map,
            FitnessRule::Centre => &self.reach.centre_map,
        }
    }

    /// The room as TOML text (schema 1).
    pub fn to_toml(&self) -> String {
        room_file::write(&self.spec)
    }

    /// `pose` (`[x, y, heading]`) if the robot can stand there with the given clearance,
    /// else an [`Error::Argument`] naming the pose as `what` (e.g. `"start"`, `"pose"`) and
    /// what the disc leaves or touches.
    pub fn check_pose(&self, what: &str, pose: [f64; 3], clearance: Clearance) -> Result<[f64; 3]> {
        let [x, y, h] = pose;
        if !(x.is_finite() && y.is_finite() && h.is_finite()) {
            return Err(Error::argument(format!(
                "{what} must be finite (x, y, heading), got ({x}, {y}, {h})"
            )));
        }
        let r = self.model.robot.radius;
        match disc_problem(&self.spec, &self.geometry, r, Vector::new(x, y), clearance) {
            None => Ok(pose),
            Some(problem) => Err(Error::argument(format!(
                "{what} ({x}, {y}, {h}): the robot disc (radius {r} mm) {problem}"
            ))),
        }
    }
}

/// How clear of the room's shapes a robot disc must be at a pose ([`Room::check_pose`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Clearance {
    /// Clear of every shape by more than the contact tolerance, as a start pose must be
    /// (a room file's `start`, a rollout's `start`).
    Start,
    /// Overlapping no shape by more than the contact tolerance: any pose the robot can take,
    /// at contact included (`sense`).
    Contact,
}

/// What is wrong with a robot disc of radius `r` centred at `p` in the room, if anything:
/// it leaves the room, or it touches (`Start`) / overlaps (`Contact`) a shape, named.
fn disc_problem(
    spec: &RoomSpec,
    geometry: &Geometry,
    r: f64,
    p: Vector,
    clearance: Clearance,
) -> Option<String> {
    let size = spec.size;
    let (x, y) = (p.x, p.y);
    let inside = match clearance {
        Clearance::Start => x > r && y > r && x < size - r && y < size - r,
        Clearance::Contact => {
            let (lo, hi) = (r - CONTACT_TOLERANCE, size - r + CONTACT_TOLERANCE);
            x >= lo && y >= lo && x <= hi && y <= hi
        }
    };
    if !inside {
        return Some(format!("leaves the room [0, {size}] mm"));
    }
    // inside the room, the culling list of the cell holds every shape within reach
    let hit = geometry.near(p).iter().copied().find(|&k| {
        let d = geometry.shape(k).distance(p);
        match clearance {
            Clearance::Start => d <= r + CONTACT_TOLERANCE,
            Clearance::Contact => d < r - CONTACT_TOLERANCE,
        }
    })?;
    let name = shape_name(spec, hit as usize);
    Some(match clearance {
        Clearance::Start => format!("touches {name}"),
        Clearance::Contact => format!("overlaps {name}"),
    })
}

/// A model the simulation can run in a room of side `size`: a radius from
/// [`robot::MIN_RADIUS`] to [`robot::MAX_RADIUS`] and at least `size / reach::MAX_LINES`
/// (so that Z_max's scan lines, spaced at most the radius, stay at most `MAX_LINES + 1` per
/// axis), a step in (0, [`robot::MAX_STEP`]] and a lattice in (0, [`robot::MAX_LATTICE`]].
fn validate_model(model: &Model, size: f64) -> Result<()> {
    let (r, step, h) = (model.robot.radius, model.robot.step, model.lattice);
    let (min_r, max_r) = (robot::MIN_RADIUS, robot::MAX_RADIUS);
    if !(min_r..=max_r).contains(&r) {
        return Err(Error::argument(format!(
            "model: robot radius must be from {min_r} to {max_r} mm, got {r}"
        )));
    }
    let lines = reach::MAX_LINES as f64;
    if r < size / lines {
        return Err(Error::argument(format!(
            "model: robot radius {r} mm is below the {} mm (size / {lines}) a {size} mm room \
             needs (Z_max's scan lines are spaced at most the radius)",
            size / lines
        )));
    }
    if !(step > 0.0 && step <= robot::MAX_STEP) {
        return Err(Error::argument(format!(
            "model: robot step must be in (0, {}] mm, got {step}",
            robot::MAX_STEP
        )));
    }
    if !(h > 0.0 && h <= robot::MAX_LATTICE) {
        return Err(Error::argument(format!(
            "model: lattice must be in (0, {}] mm, got {h}",
            robot::MAX_LATTICE
        )));
    }
    Ok(())
}

fn shape_name(spec: &RoomSpec, k: usize) -> String {
    const OUTER: [&str; 4] = ["bottom", "right", "top", "left"];
    let inner = spec.walls.len();
    match k {
        0..4 => format!("the {} outer wall", OUTER[k]),
        k if k < 4 + inner => format!("walls[{}]", k - 4),
        k => format!("obstacles[{}]", k - 4 - inner),
    }
}

fn validate(spec: &RoomSpec, source: &str) -> Result<()> {
    let err = |field: &str, m: String| Err(Error::room(source, field, m));
    let size = spec.size;
    if !size.is_finite() || !(MIN_SIZE..=MAX_SIZE).contains(&size) {
        return err(
            "size",
            format!("expected a side from {MIN_SIZE} to {MAX_SIZE} mm, got {size}"),
        );
    }
    if !(1..=MAX_ZONES).contains(&spec.zones) {
        return err(
            "zones",
            format!(
                "expected 1..={MAX_ZONES} zones per side, got {}",
                spec.zones
            ),
        );
    }
    let side = size / spec.zones as f64;
    if side < MIN_ZONE_SIDE {
        return err(
            "zones",
            format!(
                "{} zones per side of a {size} mm room are {side} mm wide, less than the \
                 {MIN_ZONE_SIDE} mm a zone may be; use at most {}",
                spec.zones,
                (size / MIN_ZONE_SIDE).floor()
            ),
        );
    }
    for (field, count, max) in [
        ("walls", spec.walls.len(), MAX_WALLS),
        ("obstacles", spec.obstacles.len(), MAX_OBSTACLES),
    ] {
        if count > max {
            return err(
                field,
                format!("{count} entries, more than the {max} allowed"),
            );
        }
    }
    let inside = |x: f64, y: f64| {
        x.is_finite() && y.is_finite() && (0.0..=size).contains(&x) && (0.0..=size).contains(&y)
    };
    for (i, w) in spec.walls.iter().enumerate() {
        for (end, x, y) in [("from", w[0], w[1]), ("to", w[2], w[3])] {
            if !inside(x, y) {
                return err(
                    &format!("walls[{i}].{end}"),
                    format!("expected a point inside the room [0, {size}] mm, got [{x}, {y}]"),
                );
            }
        }
        if (w[2] - w[0]).hypot(w[3] - w[1]) < 1e-9 {
            return err(
                &format!("walls[{i}]"),
                "zero-length wall: from and to are the same point".to_owned(),
            );
        }
    }
    for (i, o) in spec.obstacles.iter().enumerate() {
        if !inside(o[0], o[1]) {
            return err(
                &format!("obstacles[{i}].center"),
                format!(
                    "expected a point inside the room [0, {size}] mm, got [{}, {}]",
                    o[0], o[1]
                ),
            );
        }
        if !(o[2].is_finite() && o[2] > 0.0 && o[2] <= size) {
            return err(
                &format!("obstacles[{i}].radius"),
                format!(
                    "expected a radius > 0 mm and at most the room's side {size} mm, got {}",
                    o[2]
                ),
            );
        }
    }
    let [x, y, h] = spec.start;
    if !(x.is_finite() && y.is_finite() && h.is_finite()) {
        return err(
            "start",
            format!("expected finite x, y, heading, got [{x}, {y}, {h}]"),
        );
    }
    // the start's clearance is checked once the geometry exists (`disc_problem`)
    Ok(())
}
