//! Room files round-trip: `room_file::write` then `parse` gives the spec back bit for bit,
//! for every heading and every other number, so that one canonical text (and so one room
//! key, its SHA-256) stands for one room.
#![allow(clippy::unwrap_used)]

#[path = "support/room_inputs.rs"]
mod room_inputs;

use aem_core::RoomSpec;
use aem_core::room_file::{exact_degrees, parse, write};
use proptest::prelude::*;
use room_inputs::bits;

/// `spec` written and read back, checked bit for bit; the text of the copy is the same.
fn round_trip(spec: &RoomSpec) -> String {
    let text = write(spec);
    let back = parse(&text, "back").unwrap();
    assert_eq!(bits(&back), bits(spec), "{text}");
    assert_eq!(write(&back), text);
    text
}

fn with_heading(deg: &str) -> RoomSpec {
    parse(&format!("schema = 1\n[start]\nheading_deg = {deg}\n"), "t").unwrap()
}

/// The defect: the heading was read with `to_radians` and written with `to_degrees`, and
/// for about 5 % of the headings given to 0.1° the spec read back was 1 ulp off while the
/// text (the room key) stayed the same.
#[test]
fn a_heading_given_to_a_tenth_of_a_degree_reads_back_bit_for_bit() {
    for k in -7200..=7200 {
        let text = round_trip(&with_heading(&format!("{:.1}", f64::from(k) / 10.0)));
        assert!(text.contains("heading_deg = "), "{text}");
    }
}

#[test]
fn headings_that_no_degree_value_gives_are_written_in_radians() {
    // the first heading above 0.1 rad that no f64 number of degrees gives
    let h = (1..100)
        .map(|k| f64::from_bits(0.1f64.to_bits() + k))
        .find(|&h| exact_degrees(h).is_none())
        .unwrap();
    for h in [0.1, h, std::f64::consts::FRAC_PI_3, -2.0, 1e-300] {
        let spec = RoomSpec {
            start: [55.0, 55.0, h],
            ..RoomSpec::default()
        };
        let text = round_trip(&spec);
        let by = if exact_degrees(h).is_some() {
            "heading_deg"
        } else {
            "heading_rad"
        };
        assert!(text.contains(by), "{h}: {text}");
    }
    let both = "schema = 1\n[start]\nheading_deg = 1.0\nheading_rad = 1.0\n";
    let e = parse(both, "t").unwrap_err().to_string();
    assert_eq!(
        e,
        "t: start.heading_rad: give heading_deg or heading_rad, not both"
    );
    let rad = parse("schema = 1\n[start]\nheading_rad = 0.5\n", "t").unwrap();
    assert_eq!(rad.start[2], 0.5);
}

#[test]
fn the_bundled_rooms_texts_are_unchanged() {
    // their heading is 0 and their numbers already read back: the canonical text (and so
    // the room key) of each is what the old writer gave
    for i in 0..aem_core::BUNDLED_ROOMS {
        let spec = room_inputs::bundled_spec(i);
        let text = round_trip(&spec);
        assert!(text.contains("heading_deg = 0.0\n"), "{text}");
    }
}

/// A number as a room file may hold it: small integers, tenths, anything finite.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        (-100_000i32..100_000).prop_map(f64::from),
        (-100_000i32..100_000).prop_map(|k| f64::from(k) / 10.0),
        -1e5..1e5f64,
        any::<f64>().prop_filter("finite", |v| v.is_finite()),
    ]
}

fn spec(heading: impl Strategy<Value = f64>) -> impl Strategy<Value = RoomSpec> {
    (
        number(),
        1usize..1000,
        (number(), number(), heading),
        prop::collection::vec([number(), number(), number(), number()], 0..6),
        prop::collection::vec([number(), number(), number()], 0..6),
    )
        .prop_map(|(size, zones, (x, y, h), walls, obstacles)| RoomSpec {
            name: "random".to_owned(),
            size,
            zones,
            start: [x, y, h],
            walls,
            obstacles,
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// Headings given to 0.1° in a file, random geometry: read, written, read back equal.
    #[test]
    fn a_room_file_round_trips_bit_for_bit(
        s in spec(Just(0.0)),
        tenths in -36_000i32..=36_000,
    ) {
        let file = write(&s).replace(
            "heading_deg = 0.0",
            &format!("heading_deg = {:.1}", f64::from(tenths) / 10.0),
        );
        round_trip(&parse(&file, "file").unwrap());
    }

    /// Any heading in radians (rooms built in code) round-trips, and two headings one ulp
    /// apart are two texts: the text names one start pose.
    #[test]
    fn a_spec_round_trips_and_its_text_names_one_heading(
        s in spec(prop_oneof![-7.0..7.0f64, any::<f64>().prop_filter("finite", |v| v.is_finite())]),
    ) {
        let text = round_trip(&s);
        let mut next = s.clone();
        next.start[2] = f64::from_bits(s.start[2].to_bits() ^ 1);
        prop_assert_ne!(write(&next), text);
    }
}
