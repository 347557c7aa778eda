//! Bundled rooms, in named sets: `structured` (the six rooms aemrs started with) and
//! `paper` (six rooms designed from the paper's text and calibrated on its case-2 column,
//! see docs/rooms.md). Compiled in, so that [`Room::bundled_in`] works in any install.

use super::prepared::Room;
use crate::error::{Error, Result};

/// Rooms per bundled set, numbered 1 to `BUNDLED_ROOMS`.
pub const BUNDLED_ROOMS: usize = 6;

/// The set a plain room number refers to.
pub const DEFAULT_ROOM_SET: &str = "paper";

/// A named set of bundled rooms.
#[derive(Debug, Clone, Copy)]
pub struct RoomSet {
    /// The set's name, as in `SET:N`.
    pub name: &'static str,
    /// One line on what the set is.
    pub about: &'static str,
    /// The rooms' TOML texts, room 1 first.
    texts: [&'static str; BUNDLED_ROOMS],
}

/// Every bundled set, the default first.
pub const ROOM_SETS: [RoomSet; 2] = [
    RoomSet {
        name: "paper",
        about: "walls and circular obstacles designed from the paper's text, calibrated on its \
                case-2 column",
        texts: [
            include_str!("../../rooms/paper/room1.toml"),
            include_str!("../../rooms/paper/room2.toml"),
            include_str!("../../rooms/paper/room3.toml"),
            include_str!("../../rooms/paper/room4.toml"),
            include_str!("../../rooms/paper/room5.toml"),
            include_str!("../../rooms/paper/room6.toml"),
        ],
    },
    RoomSet {
        name: "structured",
        about: "partitions, offices and a maze with narrow doors, from an open hall (1) to a \
                maze (6)",
        texts: [
            include_str!("../../rooms/room1.toml"),
            include_str!("../../rooms/room2.toml"),
            include_str!("../../rooms/room3.toml"),
            include_str!("../../rooms/room4.toml"),
            include_str!("../../rooms/room5.toml"),
            include_str!("../../rooms/room6.toml"),
        ],
    },
];

impl RoomSet {
    /// The set called `name`.
    pub fn by_name(name: &str) -> Result<&'static RoomSet> {
        ROOM_SETS.iter().find(|s| s.name == name).ok_or_else(|| {
            let names: Vec<&str> = ROOM_SETS.iter().map(|s| s.name).collect();
            Error::argument(format!(
                "room set must be one of {}, got {name:?}",
                names.join(", ")
            ))
        })
    }

    /// The TOML text of room `n` (1-based).
    pub fn text(&self, n: i64) -> Result<&'static str> {
        usize::try_from(n)
            .ok()
            .and_then(|n| n.checked_sub(1))
            .and_then(|i| self.texts.get(i))
            .copied()
            .ok_or_else(|| {
                Error::room(
                    &format!("{}:{n}", self.name),
                    "",
                    format!(
                        "the bundled rooms of the {} set are numbered 1 to {BUNDLED_ROOMS}, \
                         got {n}",
                        self.name
                    ),
                )
            })
    }
}

impl Room {
    /// Bundled room `n` (1..=6) of the default set ([`DEFAULT_ROOM_SET`]).
    pub fn bundled(n: usize) -> Result<Room> {
        Room::bundled_in(DEFAULT_ROOM_SET, i64::try_from(n).unwrap_or(i64::MAX))
    }

    /// Bundled room `n` (1..=6) of the set called `set`; its source is `SET:N`.
    pub fn bundled_in(set: &str, n: i64) -> Result<Room> {
        let set = RoomSet::by_name(set)?;
        Room::from_toml(set.text(n)?, &format!("{}:{n}", set.name))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn negative_room_number_is_refused_by_its_own_number() {
        let err = Room::bundled_in("structured", -1).unwrap_err().to_string();
        assert!(
            err.contains("structured:-1") && err.contains("got -1"),
            "{err}"
        );
        assert!(Room::bundled_in("structured", 0).is_err());
        assert!(Room::bundled_in("structured", 7).is_err());
    }

    #[test]
    fn unknown_set_is_an_argument_error_naming_the_sets() {
        let err = Room::bundled_in("nope", 1).unwrap_err();
        assert!(matches!(err, Error::Argument(_)), "{err:?}");
        assert!(err.to_string().contains("paper, structured"), "{err}");
    }

    #[test]
    fn every_set_has_six_valid_rooms_named_by_set_and_number() {
        for set in ROOM_SETS {
            for n in 1..=BUNDLED_ROOMS as i64 {
                let room = Room::bundled_in(set.name, n).unwrap();
                assert_eq!(room.source(), format!("{}:{n}", set.name));
            }
        }
        assert_eq!(ROOM_SETS[0].name, DEFAULT_ROOM_SET);
    }
}
