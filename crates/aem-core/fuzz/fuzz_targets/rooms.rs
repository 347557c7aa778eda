//! Raw bytes → `room_file::parse` → `Room::new` (→ a short rollout): every input loads or
//! is refused with a room error naming the source and field (see the shared checks).
#![no_main]

#[path = "../../tests/support/room_inputs.rs"]
mod room_inputs;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    // a file that is not UTF-8 is refused when read; parse what a lossy read would see
    let text = String::from_utf8_lossy(data);
    room_inputs::check_text(&text);
});
