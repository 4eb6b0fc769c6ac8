//! Every file of the fuzz targets' corpora (`fuzz/*/corpus/`) and every input that once made
//! a target fail (`fuzz/*/regressions/`), through the same checks the targets make
//! (`fuzz/*/checks.rs`), in `cargo test`: so a crash found by a long fuzzing run, once its input
//! is saved under `regressions/`, stays a test without nightly or cargo-fuzz. The MCAP reader
//! must also never ask for more memory than the file could hold: one damaged length in a 95 kB
//! log once made it reserve 4 GB (fuzz/cli/regressions/mcap_log/).

#![allow(clippy::unwrap_used, clippy::expect_used, unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering};

#[path = "../fuzz/ctrl/checks.rs"]
mod ctrl_checks;

#[path = "../fuzz/cli/checks.rs"]
mod cli_checks;

/// The system allocator, noting the largest single allocation asked.
struct Largest;

static LARGEST: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every call is passed to the system allocator unchanged.
unsafe impl GlobalAlloc for Largest {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        LARGEST.fetch_max(layout.size(), Ordering::Relaxed);
        // SAFETY: as the caller's contract
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as the caller's contract
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        LARGEST.fetch_max(new_size, Ordering::Relaxed);
        // SAFETY: as the caller's contract
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOCATOR: Largest = Largest;

/// The files of `fuzz/<package>/<dir>/<target>/`, at least one.
fn inputs(package: &str, target: &str) -> Vec<(String, Vec<u8>)> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../fuzz")
        .join(package);
    let mut files = Vec::new();
    for dir in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(root.join(dir).join(target)) else {
            continue;
        };
        for e in entries {
            let path = e.unwrap().path();
            files.push((path.display().to_string(), std::fs::read(&path).unwrap()));
        }
    }
    assert!(!files.is_empty(), "no inputs for {package}/{target}");
    files.sort();
    files
}

#[test]
fn the_controller_corpora_pass_their_checks() {
    for (_, data) in inputs("ctrl", "controller") {
        ctrl_checks::controller(&data);
    }
    for (_, data) in inputs("ctrl", "trace") {
        ctrl_checks::trace(&data);
    }
}

#[test]
fn the_scenario_corpus_loads_or_is_refused() {
    for (_, data) in inputs("cli", "scenario") {
        cli_checks::scenario(&data);
    }
}

#[test]
fn the_mcap_corpus_reads_or_is_refused_within_the_files_memory() {
    let files = inputs("cli", "mcap_log");
    assert!(files.iter().any(|(name, _)| name.contains("regressions")));
    for (name, data) in files {
        LARGEST.store(0, Ordering::Relaxed);
        cli_checks::mcap_log(&data);
        let largest = LARGEST.load(Ordering::Relaxed);
        // what a chunk may state it holds (1000 times the file, at most 1 GiB), and some room
        let bound = (1000 * data.len()).min(1 << 30) + (64 << 20);
        assert!(
            largest <= bound,
            "{name}: {} bytes asked at once by a {}-byte file",
            largest,
            data.len()
        );
    }
}
