//! Puts memory.x where the linker finds it, and picks the trace the image replays: `WLV_TRACE`
//! (a path) if set, else `trace.bin` beside this file (written by run.sh; if it is missing, an
//! empty trace). Rebuilds when either changes.
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::copy("memory.x", out.join("memory.x")).expect("memory.x");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    let here = PathBuf::from(env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets it"));
    let trace = env::var_os("WLV_TRACE").map_or_else(|| here.join("trace.bin"), PathBuf::from);
    println!("cargo:rerun-if-env-changed=WLV_TRACE");
    // no trace yet (a fresh clone; run.sh writes one): an empty one, which the image refuses at
    // run time, so that the panic-never image (which replays nothing) still builds
    let trace = fs::canonicalize(&trace).unwrap_or_else(|_| {
        let empty = out.join("no-trace.bin");
        fs::write(&empty, b"").expect("OUT_DIR is writable");
        empty
    });
    println!("cargo:rerun-if-changed={}", trace.display());
    println!("cargo:rustc-env=WLV_TRACE_PATH={}", trace.display());
}
