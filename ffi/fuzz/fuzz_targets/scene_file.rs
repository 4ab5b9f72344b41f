//! Fuzzes the scene-file reader (`mgp_core::scene_file`): any text is parsed, validated and
//! built (robot, obstacles, discretization, tasks, pose goals through IK) or rejected with an
//! error, never a panic (libfuzzer-sys aborts on any panic). A description that parses must
//! survive the writer: `to_toml` then `parse` gives a description again.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    mgp_ffi_fuzz::scene_file(data);
});
