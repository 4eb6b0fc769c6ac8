//! The health of a run: a run that ends but does not do what a vehicle should (collapsed on its
//! legs, motors at their peaks, crawling, chattering) is unhealthy, says why, and exits 1.

use crate::common::{text, wlv};
use serde_json::Value;

/// The rules a run's summary.json names as broken.
fn broken(run: &Value) -> Vec<String> {
    run["health"]["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["rule"].as_str().unwrap().to_string())
        .collect()
}

/// A 10-tonne body on the light robot's legs sinks onto them at once, every motor at its peak,
/// the body barely moving: it runs to its end, and is unhealthy for those reasons.
#[test]
fn a_body_too_heavy_for_its_legs_is_unhealthy_and_exits_1() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("heavy");
    let o = wlv(&[
        "run",
        "light-robot",
        "--set",
        "plant.body_mass_kg=10000",
        "--set",
        "duration_s=4",
        // (the stall check would end it as failed first: it barely moves, less than 5 mm in 3 s)
        "--set",
        "stall_time_s=10",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("unhealthy (collapse)"), "{stdout}");
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let run = &summary["runs"][0];
    assert_eq!(run["outcome"], "completed", "{run}");
    assert_eq!(run["health"]["healthy"], false, "{run}");
    let rules = broken(run);
    for rule in ["collapse", "saturation", "crawl"] {
        assert!(rules.iter().any(|r| r == rule), "{rule} missing: {rules:?}");
    }
    // the same robot at its own mass is not collapsed nor crawling there; its copied gains
    // make the wheels hop (lift-offs of 20 ms or more, dozens a second): that finding alone
    let o = wlv(&[
        "run",
        "light-robot",
        "--set",
        "duration_s=4",
        "--quiet",
        "--out",
        dir.path().join("light").to_str().unwrap(),
    ]);
    let summary: Value = serde_json::from_slice(
        &std::fs::read(dir.path().join("light").join("summary.json")).unwrap(),
    )
    .unwrap();
    let rules = broken(&summary["runs"][0]);
    assert!(
        !rules.iter().any(|r| r == "collapse" || r == "crawl"),
        "{rules:?}: {}",
        text(&o)
    );
    assert!(rules.iter().any(|r| r == "lift-off"), "{rules:?}");
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
}

/// A threshold is the scenario's to set: checks off, the heavy run exits 0; a threshold out
/// of its range is bad input (exit 2) naming the field and the range.
#[test]
fn health_thresholds_are_set_in_the_scenario_and_checked() {
    let dir = tempfile::tempdir().unwrap();
    let o = wlv(&[
        "run",
        "light-robot",
        "--set",
        "plant.body_mass_kg=10000",
        "--set",
        "duration_s=2",
        "--set",
        "metrics.health.check=false",
        "--quiet",
        "--out",
        dir.path().join("off").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = wlv(&[
        "run",
        "light-robot",
        "--set",
        "metrics.health.max_saturated_share=1.5",
        "--quiet",
        "--out",
        dir.path().join("bad").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("metrics.health.max_saturated_share") && err.contains("0..1"),
        "{err}"
    );
}
