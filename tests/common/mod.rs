//! What the end-to-end tests share: running the `wlv` binary from the wlv-cli package's folder.

#![allow(dead_code, clippy::expect_used)]

use std::process::{Command, Output};

/// Runs `wlv` with `args` (paths relative to crates/wlv-cli) and waits for it.
pub fn wlv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wlv"))
        .args(args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .expect("wlv runs")
}

/// Its stdout and stderr, for assertion messages.
pub fn text(o: &Output) -> String {
    format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    )
}
