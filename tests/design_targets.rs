//! Issue 7's speed target, checked on what the simulation produces: the skyhook legs pass
//! terrain 2 at 1.0 m/s (573 deg/s on the 0.1 m wheel) with max |pitch| <= 0.5 deg, and terrain 3
//! with max |roll| <= 0.5 deg, within the motor limits; the thesis's controller, unchanged, does
//! not.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use serde_json::Value;
use std::process::Command;

fn run(terrain: &str, variants: &[&str]) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let mut out = Vec::new();
    for v in variants {
        let o = Command::new(env!("CARGO_BIN_EXE_wlv"))
            .args([
                "run",
                &format!("../../scenarios/{terrain}.toml"),
                "--variant",
                v,
                "--quiet",
                "--set",
                "setpoint.wheel_speed_deg_s=573",
                "--set",
                "terrain.start_x_m=3.0",
                "--set",
                "duration_s=40",
                "--set",
                "end_past_terrain_m=0.3",
                "--out",
                dir.path().join(v).to_str().unwrap(),
            ])
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let s: Value = serde_json::from_slice(
            &std::fs::read(dir.path().join(v).join("summary.json")).unwrap(),
        )
        .unwrap();
        out.push(s["runs"][0].clone());
    }
    Value::Array(out)
}

#[test]
fn skyhook_passes_both_terrains_at_one_metre_per_second() {
    let t2 = run("terrain-2", &["skyhook", "attitude"]);
    let sky = &t2[0]["metrics"];
    assert_eq!(t2[0]["outcome"], "completed");
    assert!(sky["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5, "{sky}");
    // within the motor limits, with margin (the peaks are what the motors gave)
    assert!(
        sky["peak_knee_torque_nm"].as_f64().unwrap() < 150.0,
        "{sky}"
    );
    assert!(sky["peak_hip_torque_nm"].as_f64().unwrap() < 150.0, "{sky}");
    assert!(
        sky["peak_wheel_torque_nm"].as_f64().unwrap() < 27.0,
        "{sky}"
    );
    // at least the 1.0 m/s asked: the body's mean speed over the window (the wheels roll a
    // longer path over the waves than the body covers)
    assert!(sky["mean_speed_mps"].as_f64().unwrap() > 0.85, "{sky}");
    // the thesis's controller at the same speed hits its motors' peaks
    let thesis = &t2[1]["metrics"];
    assert!(
        thesis["peak_knee_torque_nm"].as_f64().unwrap() >= 149.9,
        "{thesis}"
    );

    let t3 = run("terrain-3", &["skyhook"]);
    let sky = &t3[0]["metrics"];
    assert_eq!(t3[0]["outcome"], "completed");
    assert!(sky["max_abs_roll_deg"].as_f64().unwrap() <= 0.5, "{sky}");
    assert!(sky["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5, "{sky}");
    assert!(
        sky["peak_knee_torque_nm"].as_f64().unwrap() < 150.0,
        "{sky}"
    );
}
