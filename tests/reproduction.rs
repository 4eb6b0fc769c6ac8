//! The thesis's experiments, run through `wlv reproduce`: the reproduction's targets hold, and the
//! committed report (docs/reproduction/results.json) matches a fresh run's numbers.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use serde_json::Value;
use std::process::Command;

fn reproduce(out: &std::path::Path) -> Value {
    let o = Command::new(env!("CARGO_BIN_EXE_wlv"))
        .args(["reproduce", "--out", out.to_str().unwrap(), "--quiet"])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    serde_json::from_slice(&std::fs::read(out.join("results.json")).unwrap()).unwrap()
}

/// `(experiment, check name prefix) -> (value, pass)`.
fn checks(v: &Value) -> Vec<(String, String, f64, Option<bool>)> {
    let mut out = Vec::new();
    for e in v["experiments"].as_array().unwrap() {
        for c in e["checks"].as_array().unwrap() {
            out.push((
                e["id"].as_str().unwrap().to_string(),
                c["name"].as_str().unwrap().to_string(),
                c["value"].as_f64().unwrap(),
                c["pass"].as_bool(),
            ));
        }
    }
    for c in v["motor_limits"].as_array().unwrap() {
        out.push((
            "motor".into(),
            c["name"].as_str().unwrap().to_string(),
            c["value"].as_f64().unwrap(),
            c["pass"].as_bool(),
        ));
    }
    out
}

fn value(all: &[(String, String, f64, Option<bool>)], id: &str, name: &str) -> f64 {
    all.iter()
        .find(|(e, n, _, _)| e == id && n.starts_with(name))
        .unwrap_or_else(|| panic!("no check {id}: {name}"))
        .2
}

#[test]
fn thesis_targets_hold_and_the_committed_report_is_current() {
    let dir = tempfile::tempdir().unwrap();
    let fresh = reproduce(dir.path());
    let all = checks(&fresh);
    // the reproduction's targets, read from what the simulation produced
    assert!(value(&all, "pitch-test", "pitch tracking error once") < 0.1);
    assert!(
        value(
            &all,
            "pitch-test",
            "largest joint-angle difference from Table 5-2"
        ) < 0.05
    );
    assert!(value(&all, "roll-test", "roll tracking error once") < 0.1);
    let gr2 = value(&all, "terrain-2", "ground-relative: max |pitch|");
    assert!(
        (6.0..=9.0).contains(&gr2),
        "terrain 2 without control: {gr2}"
    );
    assert!(value(&all, "terrain-2", "attitude-tuned: max |pitch|") <= 0.5);
    assert!(value(&all, "terrain-3", "ground-relative: max |roll|") >= 3.0);
    assert!(value(&all, "terrain-3", "attitude-tuned: max |roll|") <= 0.2);
    assert!(value(&all, "terrain-3", "attitude-tuned: max |pitch|") <= 0.3);
    assert!(value(&all, "terrain-3", "attitude-tuned: rise") <= 6.0);
    assert!(value(&all, "step-test", "attitude: steady pitch error") < 0.1);
    assert!(value(&all, "step-test", "attitude: steady height error") < 2.0);
    assert!(value(&all, "terrain-1", "peak hip torque asked") < 150.0);
    assert!(value(&all, "terrain-1", "peak knee torque asked") < 150.0);
    assert!(
        value(
            &all,
            "motor",
            "largest applied torque over its motor's peak"
        ) <= 1.0 + 1e-9
    );
    assert!(value(&all, "motor", "largest joint speed") <= 1.0);
    // every target but those of the thesis's own gains (reported as missed, with the reason)
    for (id, name, v, pass) in &all {
        let thesis_gains = name.contains("Table 6-1");
        if pass == &Some(false) {
            assert!(thesis_gains, "{id}: {name} = {v} missed");
        }
    }
    // the committed report has the same numbers (the simulation is deterministic; wall-clock
    // figures are not compared)
    let committed: Value = serde_json::from_str(
        &std::fs::read_to_string("../../docs/reproduction/results.json")
            .expect("committed results.json"),
    )
    .unwrap();
    let old = checks(&committed);
    assert_eq!(
        old.len(),
        all.len(),
        "the set of checks changed: regenerate docs/reproduction with `wlv reproduce`"
    );
    for ((id, name, a, pa), (_, name_b, b, pb)) in all.iter().zip(&old) {
        assert_eq!(
            name, name_b,
            "{id}: checks reordered: regenerate docs/reproduction"
        );
        assert!((a - b).abs() <= 1e-6 + 1e-3 * b.abs(), "{id}: {name}: fresh {a} vs committed {b}. A result moved: if a change to the physics or the controller meant it to, regenerate docs/reproduction (`cargo run --release -p wlv-cli -- reproduce`) and say why in the commit; if nothing should have moved it, this is a regression to find, not a file to regenerate");
        assert_eq!(pa, pb, "{id}: {name}");
    }
    assert!(std::path::Path::new("../../docs/reproduction/REPORT.md").exists());
}
