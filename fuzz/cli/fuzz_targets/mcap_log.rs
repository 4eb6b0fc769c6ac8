//! Any bytes as the MCAP log `wlv replay` reads (`checks::mcap_log`).
#![no_main]

#[path = "../checks.rs"]
mod checks;

libfuzzer_sys::fuzz_target!(|data: &[u8]| checks::mcap_log(data));
