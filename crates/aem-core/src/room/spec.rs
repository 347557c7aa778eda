//! The room as described ([`RoomSpec`]), its limits, and the one validation of its fields.

use crate::error::{Error, Result};
use std::fmt::Display;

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

/// The name of shape `k` of the room (outer walls first, then `walls`, then `obstacles`), as
/// messages give it.
pub(crate) fn shape_name(spec: &RoomSpec, k: usize) -> String {
    const OUTER: [&str; 4] = ["bottom", "right", "top", "left"];
    let inner = spec.walls.len();
    match k {
        0..4 => format!("the {} outer wall", OUTER[k]),
        k if k < 4 + inner => format!("walls[{}]", k - 4),
        k => format!("obstacles[{}]", k - 4 - inner),
    }
}

/// The zones per side `zones` if it is from 1 to [`MAX_ZONES`], else a room error naming
/// `zones` in `source`: the one check of the field, for a spec and for a room file.
pub(crate) fn check_zones<T>(zones: T, source: &str) -> Result<usize>
where
    T: TryInto<usize> + Display + Copy,
{
    match zones.try_into() {
        Ok(z) if (1..=MAX_ZONES).contains(&z) => Ok(z),
        _ => Err(Error::room(
            source,
            "zones",
            format!("expected 1..={MAX_ZONES} zones per side, got {zones}"),
        )),
    }
}

/// Checks every field of `spec` (named `source` in errors) that needs no geometry; the start's
/// clearance is checked once the geometry exists.
pub(crate) fn validate(spec: &RoomSpec, source: &str) -> Result<()> {
    validate_extent(spec, source)?;
    validate_walls(spec, source)?;
    validate_obstacles(spec, source)?;
    let [x, y, h] = spec.start;
    if !(x.is_finite() && y.is_finite() && h.is_finite()) {
        return Err(Error::room(
            source,
            "start",
            format!("expected finite x, y, heading, got [{x}, {y}, {h}]"),
        ));
    }
    Ok(())
}

/// The side, the zones and the number of walls and obstacles.
fn validate_extent(spec: &RoomSpec, source: &str) -> Result<()> {
    let err = |field: &str, m: String| Err(Error::room(source, field, m));
    let size = spec.size;
    if !size.is_finite() || !(MIN_SIZE..=MAX_SIZE).contains(&size) {
        return err(
            "size",
            format!("expected a side from {MIN_SIZE} to {MAX_SIZE} mm, got {size}"),
        );
    }
    check_zones(spec.zones, source)?;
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
    Ok(())
}

/// `(x, y)` is a finite point of the room `[0, size]²`.
fn inside(size: f64, x: f64, y: f64) -> bool {
    x.is_finite() && y.is_finite() && (0.0..=size).contains(&x) && (0.0..=size).contains(&y)
}

/// Every inner wall: both ends inside the room, not of zero length.
fn validate_walls(spec: &RoomSpec, source: &str) -> Result<()> {
    let size = spec.size;
    for (i, w) in spec.walls.iter().enumerate() {
        for (end, x, y) in [("from", w[0], w[1]), ("to", w[2], w[3])] {
            if !inside(size, x, y) {
                return Err(Error::room(
                    source,
                    &format!("walls[{i}].{end}"),
                    format!("expected a point inside the room [0, {size}] mm, got [{x}, {y}]"),
                ));
            }
        }
        if (w[2] - w[0]).hypot(w[3] - w[1]) < 1e-9 {
            return Err(Error::room(
                source,
                &format!("walls[{i}]"),
                "zero-length wall: from and to are the same point".to_owned(),
            ));
        }
    }
    Ok(())
}

/// Every obstacle: its centre inside the room, a radius in (0, size].
fn validate_obstacles(spec: &RoomSpec, source: &str) -> Result<()> {
    let size = spec.size;
    for (i, o) in spec.obstacles.iter().enumerate() {
        if !inside(size, o[0], o[1]) {
            return Err(Error::room(
                source,
                &format!("obstacles[{i}].center"),
                format!(
                    "expected a point inside the room [0, {size}] mm, got [{}, {}]",
                    o[0], o[1]
                ),
            ));
        }
        if !(o[2].is_finite() && o[2] > 0.0 && o[2] <= size) {
            return Err(Error::room(
                source,
                &format!("obstacles[{i}].radius"),
                format!(
                    "expected a radius > 0 mm and at most the room's side {size} mm, got {}",
                    o[2]
                ),
            ));
        }
    }
    Ok(())
}
