//! `wlv pose` through the binary: JSON shape, Table 5-2, exit statuses.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use std::process::{Command, Output};

fn wlv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wlv"))
        .args(args)
        .output()
        .expect("the wlv binary runs")
}

#[test]
fn pose_json_is_one_object_with_four_legs_matching_table_5_2() {
    let out = wlv(&["pose", "--pitch-deg", "10", "--json"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(text.trim().lines().count(), 1, "exactly one line: {text}");
    let v: serde_json::Value = serde_json::from_str(text.trim()).expect("valid JSON");
    let legs = v["legs"].as_array().expect("legs array");
    let names: Vec<&str> = legs
        .iter()
        .map(|l| l["leg"].as_str().unwrap_or("?"))
        .collect();
    assert_eq!(names, ["FL", "FR", "RL", "RR"]);
    let expect = [
        (142.7027, -132.39),
        (142.7027, -132.39),
        (26.0514, 106.3955),
        (26.0514, 106.3955),
    ];
    for (leg, (hip, knee)) in legs.iter().zip(expect) {
        let f = |k: &str| leg[k].as_f64().unwrap_or(f64::NAN);
        assert!((f("hip_deg") - hip).abs() < 0.01, "{leg}");
        assert!((f("knee_deg") - knee).abs() < 0.01, "{leg}");
        assert!(f("x_m").is_finite() && f("y_m") > 0.2, "{leg}");
        assert_eq!(leg.as_object().map(|o| o.len()), Some(5), "{leg}");
    }
}

#[test]
fn pose_table_prints_every_leg() {
    let out = wlv(&["pose", "--roll-deg", "-5", "--height-m", "0.3"]);
    assert!(out.status.success());
    let text = String::from_utf8_lossy(&out.stdout);
    for leg in ["FL", "FR", "RL", "RR"] {
        assert!(text.lines().any(|l| l.starts_with(leg)), "{text}");
    }
}

#[test]
fn unreachable_pose_exits_2_naming_the_leg() {
    let out = wlv(&["pose", "--height-m", "0.7"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("leg FL") && err.contains("beyond"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn bad_arguments_exit_2() {
    for args in [
        &["pose", "--pitch-deg", "abc"][..],
        &["pose", "--nope"],
        &["pose", "--height-m", "NaN"],
    ] {
        let out = wlv(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!out.stderr.is_empty());
    }
}

/// `--scenario` takes that robot's geometry (here longer legs: other angles for the same
/// posture, and FK of them reaches the same wheel points) and its controller's tilt limit.
#[test]
fn pose_uses_a_scenarios_robot() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("robot.toml");
    std::fs::write(
        &file,
        "[plant.geometry]\nthigh_length_m = 0.35\ncalf_length_m = 0.33\n",
    )
    .unwrap();
    let o = common::wlv(&["pose", "--scenario", file.to_str().unwrap(), "--json"]);
    assert!(o.status.success(), "{}", common::text(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let fl = &v["legs"][0];
    let (h, k) = (
        fl["hip_deg"].as_f64().unwrap().to_radians(),
        fl["knee_deg"].as_f64().unwrap().to_radians(),
    );
    let x = 0.35 * h.cos() + 0.33 * (h + k).cos();
    let y = 0.35 * h.sin() + 0.33 * (h + k).sin();
    assert!(
        (x - fl["x_m"].as_f64().unwrap()).abs() < 1e-9
            && (y - fl["y_m"].as_f64().unwrap()).abs() < 1e-9
    );
    assert!(
        (fl["hip_deg"].as_f64().unwrap() - 150.0).abs() > 1.0,
        "the thesis's angles: {fl}"
    );
    let o = common::wlv(&["pose", "--scenario", "terrain-2", "--pitch-deg", "30"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        common::text(&o).contains("tilt limit"),
        "{}",
        common::text(&o)
    );
}
