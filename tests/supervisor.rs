//! The supervisor's day and faults, on fresh runs of the bundled `day` scenario (resting on the
//! folded legs, stand up, drive terrain 2 at 0.5 m/s with `skyhook-robust`, sit down):
//! the supervisor's states in order, stand-up within 3 s, the body on the ground only at rest,
//! a soft landing; a frozen IMU survived for 50 ms and a safe stop for 1 s; a limp knee a safe
//! stop, never a fall.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};
use serde_json::Value;

/// The vehicle's weight, N: body 60 kg, four legs of 0.3 + 0.3 + 2.5 kg (docs/vehicle.md).
const WEIGHT_N: f64 = (60.0 + 4.0 * 3.1) * 9.81;

/// Runs `day` with `sets`; its summary.json run and its /events (time, message).
fn day(sets: &[&str]) -> (Value, Vec<(f64, String)>) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("day");
    let mut args = vec![
        "run",
        "../../scenarios/day.toml",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ];
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = wlv(&args);
    assert!(o.status.success(), "{}", text(&o));
    let summary: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let mcap = std::fs::read(out.join("default.mcap")).unwrap();
    let mut events = Vec::new();
    for m in mcap::MessageStream::new(&mcap).unwrap() {
        let m = m.unwrap();
        if m.channel.topic == "/events" {
            let v: Value = serde_json::from_slice(&m.data).unwrap();
            events.push((
                m.log_time as f64 * 1e-9,
                v["message"].as_str().unwrap().to_string(),
            ));
        }
    }
    (summary["runs"][0].clone(), events)
}

/// The supervisor's states in order, with their times.
fn states(run: &Value) -> Vec<(f64, String)> {
    run["supervisor"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            (
                c["t_s"].as_f64().unwrap(),
                c["state"].as_str().unwrap().to_string(),
            )
        })
        .collect()
}

#[test]
fn the_day_stands_up_drives_and_sits_down_softly() {
    let (run, events) = day(&[]);
    assert_eq!(run["outcome"], "completed", "{run}");
    let s = states(&run);
    let names: Vec<&str> = s.iter().map(|(_, n)| n.as_str()).collect();
    assert_eq!(
        names,
        ["passive", "stand-up", "drive", "sit-down", "passive"],
        "{run}"
    );
    // stand-up: asked at 0.5 s, driving (the ramp done) within 3 s
    assert!(s[2].0 - s[1].0 <= 3.0, "{s:?}");
    let m = &run["metrics"];
    // driving terrain 2 level, within the motors
    assert!(m["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5, "{m}");
    assert!(m["peak_hip_torque_nm"].as_f64().unwrap() < 150.0, "{m}");
    assert!(m["peak_knee_torque_nm"].as_f64().unwrap() < 150.0, "{m}");
    // the body and the links on the ground only at rest: before standing up, after sitting down
    let (up, down) = (s[1].0, s[3].0);
    for (t, msg) in &events {
        if msg.contains("touches the ground") {
            assert!(*t <= up || *t >= down, "{msg} at {t} s, driving");
        }
    }
    assert!(
        events.iter().any(|(_, m)| m.contains("touches the ground")),
        "the folded legs never rested on the ground: nothing tested"
    );
    let peak = run["peak_body_ground_force_n"].as_f64().unwrap();
    assert!(
        peak < 2.0 * WEIGHT_N,
        "landing {peak} N, 2 m g is {}",
        2.0 * WEIGHT_N
    );
}

#[test]
fn a_frozen_imu_is_survived_for_50_ms_and_a_safe_stop_for_1_s() {
    let freeze =
        |d: f64| format!("event=[{{t_s=12.0, kind=\"imu\", fault=\"freeze\", duration_s={d}}}]");
    let (short, _) = day(&[&freeze(0.05)]);
    let names: Vec<String> = states(&short).into_iter().map(|(_, n)| n).collect();
    assert!(!names.contains(&"fault".to_string()), "{short}");
    assert!(short["metrics"]["max_abs_pitch_deg"].as_f64().unwrap() <= 5.0);
    assert!(short["metrics"]["max_abs_roll_deg"].as_f64().unwrap() <= 5.0);

    let (long, _) = day(&[&freeze(1.0)]);
    assert_eq!(long["outcome"], "completed", "{long}");
    let s = states(&long);
    let fault = long["supervisor"]
        .as_array()
        .unwrap()
        .iter()
        .find(|c| c["state"] == "fault")
        .unwrap_or_else(|| panic!("no fault: {long}"));
    assert_eq!(fault["fault"], "StaleImu", "{long}");
    // within the stale limit (0.2 s) of the freeze
    let t = fault["t_s"].as_f64().unwrap();
    assert!((12.0..=12.3).contains(&t), "{s:?}");
    let peak = long["peak_body_ground_force_n"].as_f64().unwrap();
    assert!(peak < 2.0 * WEIGHT_N, "it came down hard: {peak} N");
}

#[test]
fn a_limp_knee_ends_in_a_safe_stop_not_a_fall() {
    let (run, _) = day(&["event=[{t_s=12.0, kind=\"motor\", joint=\"FL.knee\", fault=\"limp\"}]"]);
    // not tipped over (the run would fail), stopped by the supervisor, landed softly
    assert_eq!(run["outcome"], "completed", "{run}");
    let names: Vec<String> = states(&run).into_iter().map(|(_, n)| n).collect();
    assert!(names.contains(&"fault".to_string()), "{run}");
    let peak = run["peak_body_ground_force_n"].as_f64().unwrap();
    assert!(peak < 2.0 * WEIGHT_N, "it came down hard: {peak} N");
}
