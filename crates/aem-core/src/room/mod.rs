//! Rooms: the description and its limits, the TOML file format, the prepared room, bundled sets.

pub mod file;
mod prepared;
pub mod sets;
mod spec;

pub use prepared::{Clearance, Room};
pub use spec::{MAX_OBSTACLES, MAX_SIZE, MAX_WALLS, MAX_ZONES, MIN_SIZE, MIN_ZONE_SIDE, RoomSpec};
