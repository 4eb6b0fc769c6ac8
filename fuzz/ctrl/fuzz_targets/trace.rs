//! Any bytes as a controller-I/O trace file (`checks::trace`).
#![no_main]

#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::trace(data));
