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

/// Distance from a point to the closed polyline through `w` (a course), by brute force over its
/// segments.
pub fn distance_to_closed(w: &[[f64; 2]], p: [f64; 2]) -> f64 {
    (0..w.len())
        .map(|i| {
            let (a, b) = (w[i], w[(i + 1) % w.len()]);
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let s =
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (p[0] - a[0] - s * dx).hypot(p[1] - a[1] - s * dy)
        })
        .fold(f64::MAX, f64::min)
}
