//! Structured mutations of a bundled room's description (sizes, counts, extreme floats,
//! clutter, scaling) → `Room::new` and, written back as TOML, → `room_file::parse`.
#![no_main]

#[path = "../../tests/support/room_inputs.rs"]
mod room_inputs;

use arbitrary::{Result, Unstructured};
use libfuzzer_sys::fuzz_target;
use room_inputs::{Mutation, Number, SPECIAL, apply, bundled_spec, check_spec};

fn number(u: &mut Unstructured) -> Result<Number> {
    Ok(match u.int_in_range(0..=3)? {
        0 => Number::Special(u.choose_index(SPECIAL.len())?),
        1 => Number::Fraction(f64::from(u.int_in_range(0..=10_000u32)?) / 10_000.0),
        2 => Number::Fraction(f64::from(u.arbitrary::<i16>()?) / 8192.0),
        _ => Number::Raw(u.arbitrary()?),
    })
}

fn numbers<const N: usize>(u: &mut Unstructured) -> Result<[Number; N]> {
    let mut out = [Number::Special(0); N];
    for n in &mut out {
        *n = number(u)?;
    }
    Ok(out)
}

fn mutation(u: &mut Unstructured) -> Result<Mutation> {
    Ok(match u.int_in_range(0..=10)? {
        0 => Mutation::Size(number(u)?),
        1 => Mutation::Zones(match u.int_in_range(0..=2)? {
            0 => u.int_in_range(0..=60)?,
            1 => u.int_in_range(0..=1200)?,
            _ => u.arbitrary()?,
        }),
        2 => Mutation::Start(numbers(u)?),
        3 => Mutation::AddWall(numbers(u)?),
        4 => Mutation::AddObstacle(numbers(u)?),
        5 => Mutation::SetWall(u.arbitrary()?, numbers(u)?),
        6 => Mutation::SetObstacle(u.arbitrary()?, numbers(u)?),
        7 => Mutation::RemoveWall(u.arbitrary()?),
        8 => Mutation::RemoveObstacle(u.arbitrary()?),
        9 => Mutation::Clutter(u.int_in_range(0..=1100)?, u.int_in_range(0..=1100)?),
        _ => Mutation::Scale(number(u)?),
    })
}

fuzz_target!(|data: &[u8]| {
    let mut u = Unstructured::new(data);
    let Ok(room) = u.choose_index(6) else { return };
    let mut spec = bundled_spec(room);
    while !u.is_empty() {
        match mutation(&mut u) {
            Ok(m) => apply(&mut spec, &m),
            Err(_) => break,
        }
    }
    check_spec(&spec);
});
