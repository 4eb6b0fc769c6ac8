//! What the file-reading fuzz targets check, shared with `tests/fuzz_corpus.rs`, which runs
//! every file of their corpora and of `regressions/` through the same checks in `cargo test`.

use std::path::Path;

/// Any text as a scenario file: it loads (every run's configuration validated) or is refused
/// with an error that renders, never a panic.
pub fn scenario(data: &[u8]) {
    let text = String::from_utf8_lossy(data).into_owned();
    if let Err(e) = wlv_cli::scenario::from_text(Path::new("fuzz.toml"), text, &[], None) {
        assert!(!e.to_string().is_empty());
    }
}

/// Any bytes as the MCAP log `wlv replay` reads: its controller-I/O records and configuration
/// are read or refused with an error, never a panic (an abort on a huge allocation is what
/// libFuzzer's memory limit and the test's allocator catch).
pub fn mcap_log(data: &[u8]) {
    if let Ok((records, _)) = wlv_cli::replay::read_log_bytes(data, Path::new("fuzz.mcap")) {
        for record in &records {
            assert_eq!(record.output.len(), wlv_ctrl::trace::OUTPUT_WORDS);
        }
    }
}
