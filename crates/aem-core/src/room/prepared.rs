//! The prepared room ([`Room`]): a validated spec with its query geometry, zone grid and Z_max.

use super::file;
use super::spec::{RoomSpec, shape_name, validate};
use crate::error::{Error, Result};
use crate::fitness::FitnessRule;
use crate::geometry::{CONTACT_TOLERANCE, Geometry, Shape};
use crate::reach::{self, Reachability, reachability};
use crate::robot::{self, Model};
use crate::sensor::SensorArray;
use crate::zones::ZoneGrid;
use parry2d_f64::math::Vector;
use parry2d_f64::shape::{Ball, Segment};
use std::path::Path;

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
        Room::new(file::parse(text, source)?, source)
    }

    /// Loads and validates a room file.
    pub fn load(path: &Path) -> Result<Room> {
        let source = path.display().to_string();
        let meta = std::fs::metadata(path)
            .map_err(|e| Error::room(&source, "", format!("cannot read the file: {e}")))?;
        if meta.len() > file::MAX_FILE_BYTES as u64 {
            return Err(Error::room(
                &source,
                "",
                format!(
                    "file is {} bytes, more than the {} bytes a room file may have",
                    meta.len(),
                    file::MAX_FILE_BYTES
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

    /// Z_max of the footprint rule (`max_zones_for` gives either reading's).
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
        file::write(&self.spec)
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
