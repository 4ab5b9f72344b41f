//! Fuzzes the C entry points that take arrays, shapes and descriptions: raw input bytes become
//! f64 bit patterns (every NaN, infinity and subnormal), lengths, kinds and flags. No input may
//! panic (libfuzzer-sys aborts on any panic, even one the guard would catch) and an OK answer
//! must be meaningful.
#![no_main]

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    mgp_ffi_fuzz::entry_points(data);
});
