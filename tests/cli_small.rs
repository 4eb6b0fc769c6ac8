//! The small conveniences: `scenarios --show`, `check --print-resolved`, repeated `--variant`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{text, wlv};

#[test]
fn scenarios_show_prints_the_bundled_file() {
    let o = wlv(&["scenarios", "--show", "terrain-3"]);
    assert!(o.status.success(), "{}", text(&o));
    let shown = String::from_utf8(o.stdout).unwrap();
    let file = std::fs::read_to_string("../../scenarios/terrain-3.toml").unwrap();
    assert_eq!(shown, file);
    let o = wlv(&["scenarios", "--show", "terrain-9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("terrain-3"), "{}", text(&o));
}

#[test]
fn check_prints_the_resolved_configuration_of_each_variant() {
    let o = wlv(&[
        "check",
        "step-test",
        "--print-resolved",
        "--set",
        "controller.vmc.kpz=6123",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    for v in ["vmc", "vmc-ik", "vmc-ik-tuned", "attitude"] {
        assert!(out.contains(&format!("# variant `{v}`")), "{out}");
    }
    // the set value in every variant, and the file's own fields
    assert_eq!(out.matches("kpz = 6123.0").count(), 4, "{out}");
    assert_eq!(out.matches("duration_s = 15.0").count(), 4);
}

#[test]
fn run_takes_several_variants() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = wlv(&[
        "run",
        "terrain-2",
        "--variant",
        "skyhook-robust",
        "--variant",
        "attitude",
        "--set",
        "duration_s=0.3",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let names: Vec<&str> = s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["variant"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["skyhook-robust", "attitude"]);
    assert!(out.join("overlay.png").exists());
}
