//! `wlv faults` on a fresh run: the outcomes the fault study asks for, and the committed
//! docs/faults/results.json still what the matrix gives (the simulation is deterministic).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};
use serde_json::Value;

fn cell<'a>(cells: &'a [Value], fault: &str, variant: &str) -> &'a Value {
    cells
        .iter()
        .find(|c| c["fault"] == fault && c["variant"] == variant)
        .unwrap_or_else(|| panic!("no cell {fault} x {variant}"))
}

#[test]
fn the_fault_matrix_holds_its_targets_and_the_committed_report_is_current() {
    let dir = tempfile::tempdir().unwrap();
    let o = wlv(&["faults", "--quiet", "--out", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let report: Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("results.json")).unwrap()).unwrap();
    let fresh: Vec<Value> = report["cells"].as_array().unwrap().clone();
    // a plot for every fault of the matrix, shown in the report
    let md = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    let faults: std::collections::BTreeSet<&str> =
        fresh.iter().map(|c| c["fault"].as_str().unwrap()).collect();
    assert_eq!(faults.len(), 12);
    for f in faults {
        let png = std::fs::read(dir.path().join(format!("{f}.png"))).unwrap();
        assert!(png.starts_with(b"\x89PNG") && png.len() > 10_000, "{f}.png");
        assert!(
            md.contains(&format!("]({f}.png)")),
            "{f}.png not in REPORT.md"
        );
    }
    let verdict = |f: &str, v: &str| cell(&fresh, f, v)["verdict"].as_str().unwrap().to_string();
    for v in ["attitude-tuned", "skyhook-robust"] {
        assert_eq!(verdict("none", v), "survived", "{v}");
        // an IMU frozen for 50 ms is ridden out, for 1 s the supervisor stops the vehicle
        assert_eq!(verdict("imu-freeze-short", v), "survived", "{v}");
        assert_eq!(verdict("imu-freeze-long", v), "safe-stop", "{v}");
        let stopped = &cell(&fresh, "imu-freeze-long", v)["stopped"];
        assert_eq!(stopped[0], "StaleImu", "{v}");
    }
    // the push target
    assert_eq!(verdict("push-side", "skyhook-robust"), "survived");
    // a limp knee: neither controller falls (the supervisor sees the leg astray, or the leg
    // carries on as a strut)
    for v in ["attitude-tuned", "skyhook-robust"] {
        assert_ne!(verdict("knee-limp", v), "fell", "{v}");
    }
    // the largest pushes: a bracket each, and sideways beyond the 300 N of the target
    let pushes = report["pushes"].as_array().unwrap();
    assert_eq!(pushes.len(), 6);
    for p in pushes {
        let (ok, bad) = (
            p["survived_n"].as_f64().unwrap(),
            p["failed_n"].as_f64().unwrap(),
        );
        assert!(ok < bad && bad - ok < 25.0, "{p}");
    }
    let left = pushes
        .iter()
        .find(|p| p["variant"] == "skyhook-robust" && p["direction"] == "left")
        .unwrap();
    assert!(left["survived_n"].as_f64().unwrap() >= 300.0, "{left}");
    // the largest payloads: a bracket each (120 kg / 2^6), and the 20 kg of the target held
    let payloads = report["payloads"].as_array().unwrap();
    assert_eq!(payloads.len(), 2);
    for p in payloads {
        let (ok, bad) = (
            p["survived_kg"].as_f64().unwrap(),
            p["failed_kg"].as_f64().unwrap(),
        );
        assert!(ok < bad && bad - ok < 2.0, "{p}");
        assert!(ok >= 20.0, "{p}");
    }

    let committed: Value = serde_json::from_str(
        &std::fs::read_to_string("../../docs/faults/results.json").expect("committed results"),
    )
    .unwrap();
    assert_eq!(
        committed["pushes"], report["pushes"],
        "the push limits moved: regenerate docs/faults if a change meant them to, and say why"
    );
    assert_eq!(
        committed["payloads"], report["payloads"],
        "the payload limits moved: regenerate docs/faults if a change meant them to, and say why"
    );
    let committed: Vec<Value> = committed["cells"].as_array().unwrap().clone();
    assert_eq!(
        committed.len(),
        fresh.len(),
        "regenerate docs/faults (`wlv faults --out docs/faults`)"
    );
    for (a, b) in fresh.iter().zip(&committed) {
        let id = format!("{} x {}", a["fault"], a["variant"]);
        assert_eq!(
            a["verdict"], b["verdict"],
            "{id}: the verdict moved; regenerate docs/faults if a change meant it to, and say why"
        );
        for m in ["max_abs_roll_deg", "max_abs_pitch_deg"] {
            let (x, y) = (
                a["run"]["metrics"][m].as_f64().unwrap(),
                b["run"]["metrics"][m].as_f64().unwrap(),
            );
            assert!(
                (x - y).abs() <= 1e-6 + 1e-3 * y.abs(),
                "{id}: {m} {x} vs committed {y}"
            );
        }
    }
    assert!(std::path::Path::new("../../docs/faults/REPORT.md").exists());
}
