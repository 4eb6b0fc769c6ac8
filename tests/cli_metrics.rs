//! summary.json's metrics recomputed from the CSV of the same run, independently of the code
//! that computed them: the same window, the same numbers.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{distance_to_closed, text, wlv};
use std::collections::HashMap;

fn close(name: &str, got: f64, want: f64) {
    assert!(
        (got - want).abs() <= 1e-9 * want.abs().max(1.0),
        "{name}: summary.json {got} vs recomputed {want}"
    );
}

#[test]
fn summary_metrics_match_the_csv() {
    check_run("terrain-2", "attitude", &[]);
}

/// A set pitch that is not zero (the pitch test's 10 deg, here with the roll set too), so
/// that the attitude errors are differences, not the attitude itself.
#[test]
fn the_attitude_errors_are_against_the_set_attitude() {
    check_run(
        "pitch-test",
        "default",
        &["setpoint.roll_deg=[[0.0, 0.0], [3.0, 5.0]]"],
    );
}

/// A course that the tuned attitude loops drive with the wheels at their peak at times when
/// no joint is (so the wheels' own rating is what counts them), while turning.
#[test]
fn the_metrics_of_a_turning_run_match_its_csv() {
    check_run("course-figure-eight", "attitude-tuned", &[]);
}

fn check_run(scenario: &str, variant: &str, sets: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m");
    // (the metrics, not the run's health: an unhealthy run's are checked too)
    let mut args = vec![
        "run",
        scenario,
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--set",
        "metrics.health.check=false",
    ];
    if variant != "default" {
        args.extend(["--variant", variant]);
    }
    for s in sets {
        args.extend(["--set", s]);
    }
    let o = wlv(&args);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let m = &summary["runs"][0]["metrics"];
    let get = |k: &str| m[k].as_f64().unwrap_or_else(|| panic!("no metric {k}"));
    let mut r = csv::Reader::from_path(out.join(format!("{variant}.csv"))).unwrap();
    let header: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
    let col: HashMap<&str, usize> = header
        .iter()
        .enumerate()
        .map(|(i, h)| (h.as_str(), i))
        .collect();
    let rows: Vec<Vec<f64>> = r
        .records()
        .map(|rec| rec.unwrap().iter().map(|v| v.parse().unwrap()).collect())
        .collect();
    let (from, to) = (get("window_from_s"), get("window_to_s"));
    assert!(to > from + 5.0, "the window spans the run: {from}..{to}");
    let inside: Vec<&Vec<f64>> = rows
        .iter()
        .filter(|row| row[col["t_s"]] >= from - 1e-9 && row[col["t_s"]] <= to + 1e-9)
        .collect();
    let v = |row: &Vec<f64>, k: &str| row[col[k]];
    let range = |k: &str| {
        inside
            .iter()
            .map(|r| v(r, k))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                (lo.min(x), hi.max(x))
            })
    };
    let (p_lo, p_hi) = range("pitch_deg");
    close(
        "max_abs_pitch_deg",
        get("max_abs_pitch_deg"),
        p_lo.abs().max(p_hi.abs()),
    );
    close("pitch_ptp_deg", get("pitch_ptp_deg"), p_hi - p_lo);
    let (r_lo, r_hi) = range("roll_deg");
    close(
        "max_abs_roll_deg",
        get("max_abs_roll_deg"),
        r_lo.abs().max(r_hi.abs()),
    );
    close("roll_ptp_deg", get("roll_ptp_deg"), r_hi - r_lo);
    for (axis, metric) in [
        ("pitch", "max_pitch_error_deg"),
        ("roll", "max_roll_error_deg"),
    ] {
        let worst = inside
            .iter()
            .map(|r| (v(r, &format!("{axis}_deg")) - v(r, &format!("desired_{axis}_deg"))).abs())
            .fold(0.0, f64::max);
        close(metric, get(metric), worst);
    }
    let (z_lo, z_hi) = range("z_m");
    close("height_range_m", get("height_range_m"), z_hi - z_lo);
    let mean_z = inside.iter().map(|r| v(r, "z_m")).sum::<f64>() / inside.len() as f64;
    close("mean_height_m", get("mean_height_m"), mean_z);
    let z0 = v(inside[0], "z_m");
    close("height_rise_m", get("height_rise_m"), (z_hi - z0).max(0.0));
    for (joint, metric, p999) in [
        ("hip", "peak_hip_torque_nm", "p999_hip_torque_nm"),
        ("knee", "peak_knee_torque_nm", "p999_knee_torque_nm"),
        ("wheel", "peak_wheel_torque_nm", "p999_wheel_torque_nm"),
    ] {
        let mut all: Vec<f64> = inside
            .iter()
            .flat_map(|r| {
                ["fl", "fr", "rl", "rr"].map(|l| v(r, &format!("{l}_{joint}_torque_nm")).abs())
            })
            .collect();
        all.sort_by(f64::total_cmp);
        close(metric, get(metric), *all.last().unwrap());
        // nearest rank: the smallest value with 99.9 % of the samples at or below it
        let rank = (0.999 * all.len() as f64).ceil() as usize;
        close(p999, get(p999), all[rank - 1]);
        assert!(get(p999) <= get(metric));
    }
    // the motors' ratings (joints 150 N m peak, 50 continuous; wheels 27 and 9), each row one
    // log period
    let period = v(inside[1], "t_s") - v(inside[0], "t_s");
    let rows_where = |pass: &dyn Fn(f64, f64, f64) -> bool| {
        inside
            .iter()
            .filter(|r| {
                ["fl", "fr", "rl", "rr"].iter().any(|l| {
                    ["hip", "knee", "wheel"].iter().any(|j| {
                        let t = v(r, &format!("{l}_{j}_torque_nm")).abs();
                        let (peak, cont) = if *j == "wheel" {
                            (27.0, 9.0)
                        } else {
                            (150.0, 50.0)
                        };
                        pass(t, peak, cont)
                    })
                })
            })
            .count() as f64
            * period
    };
    close(
        "time_over_continuous_torque_s",
        get("time_over_continuous_torque_s"),
        rows_where(&|t, _, cont| t > cont),
    );
    close(
        "time_at_peak_torque_s",
        get("time_at_peak_torque_s"),
        rows_where(&|t, peak, _| t >= peak * (1.0 - 1e-6)),
    );
    let (first, last) = (inside[0], inside[inside.len() - 1]);
    // forward, or on a course along the centre of mass's track in the plane
    let distance = if m["path_rms_error_m"].is_number() {
        inside
            .windows(2)
            .map(|w| (v(w[1], "x_m") - v(w[0], "x_m")).hypot(v(w[1], "y_m") - v(w[0], "y_m")))
            .sum::<f64>()
    } else {
        v(last, "x_m") - v(first, "x_m")
    };
    close(
        "mean_speed_mps",
        get("mean_speed_mps"),
        distance / (v(last, "t_s") - v(first, "t_s")),
    );
}

/// The course metrics (path errors, yaw-rate error, lateral acceleration, the time guidance
/// finished, odometry's drift at the end) recomputed from the run's `/guidance` messages (the
/// true and the estimated pose, the yaw rate and its set point, every sample) and the course's
/// waypoints as the scenario file gives them, by brute force over the segments.
#[test]
fn the_course_metrics_match_the_log() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("c");
    let o = wlv(&[
        "run",
        "course-figure-eight",
        "--variant",
        "skyhook-robust",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let m = &summary["runs"][0]["metrics"];
    let get = |k: &str| m[k].as_f64().unwrap_or_else(|| panic!("no metric {k}"));
    let scenario: toml::Table = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("../../scenarios/course-figure-eight.toml"),
    )
    .unwrap()
    .parse()
    .unwrap();
    let waypoints: Vec<[f64; 2]> = scenario["course"]["waypoints_m"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| {
            let p = p.as_array().unwrap();
            [p[0].as_float().unwrap(), p[1].as_float().unwrap()]
        })
        .collect();
    assert_eq!(scenario["course"]["closed"].as_bool(), Some(true));

    let bytes = std::fs::read(out.join("skyhook-robust.mcap")).unwrap();
    let guidance: Vec<(f64, serde_json::Value)> = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .filter(|msg| msg.channel.topic == "/guidance")
        .map(|msg| {
            (
                msg.log_time as f64 * 1e-9,
                serde_json::from_slice(&msg.data).unwrap(),
            )
        })
        .collect();
    assert!(guidance.len() > 1000, "{} messages", guidance.len());
    let f = |g: &serde_json::Value, k: &str| g[k].as_f64().unwrap_or_else(|| panic!("no {k}"));
    let (from, to) = (get("window_from_s"), get("window_to_s"));
    let inside: Vec<&serde_json::Value> = guidance
        .iter()
        .filter(|(t, _)| *t >= from - 1e-9 && *t <= to + 1e-9)
        .map(|(_, g)| g)
        .collect();
    assert!(
        inside.len() > 1000,
        "{} samples in the window",
        inside.len()
    );
    let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len() as f64).sqrt();

    let distance: Vec<f64> = inside
        .iter()
        .map(|g| distance_to_closed(&waypoints, [f(g, "x_m"), f(g, "y_m")]))
        .collect();
    // the course's own projection and this brute force agree to rounding
    let near = |name: &str, got: f64, want: f64| {
        assert!(
            (got - want).abs() < 1e-9,
            "{name}: summary.json {got} vs recomputed {want}"
        );
    };
    near("path_rms_error_m", get("path_rms_error_m"), rms(&distance));
    near(
        "path_max_error_m",
        get("path_max_error_m"),
        distance.iter().copied().fold(0.0, f64::max),
    );
    // guidance asks for a yaw rate until it is done (the window runs on a second past that)
    let steering: Vec<&serde_json::Value> = inside
        .iter()
        .copied()
        .filter(|g| !g["done"].as_bool().unwrap())
        .collect();
    assert!(
        steering.len() + 50 < inside.len(),
        "the window goes past the course's end"
    );
    let yaw_errors: Vec<f64> = steering
        .iter()
        .map(|g| f(g, "yaw_rate_deg_s") - f(g, "yaw_rate_set_deg_s"))
        .collect();
    close(
        "yaw_rate_rms_error_deg_s",
        get("yaw_rate_rms_error_deg_s"),
        rms(&yaw_errors),
    );
    let lateral = steering
        .iter()
        .map(|g| (f(g, "speed_m_s") * f(g, "yaw_rate_deg_s").to_radians()).abs())
        .fold(0.0, f64::max);
    close(
        "max_lateral_accel_m_s2",
        get("max_lateral_accel_m_s2"),
        lateral,
    );
    // the lateral acceleration of 3 m loops at 1 m/s, with the yaw loop's wobble on it
    assert!((0.2..1.5).contains(&lateral), "{lateral} m/s^2");
    let done = guidance
        .iter()
        .find(|(_, g)| g["done"].as_bool().unwrap())
        .map(|(t, _)| *t)
        .expect("guidance finishes the figure eight in 45 s");
    close("course_time_s", get("course_time_s"), done);
    let (_, last) = guidance.last().unwrap();
    let heading =
        (f(last, "estimated_yaw_deg") - f(last, "yaw_deg") + 180.0).rem_euclid(360.0) - 180.0;
    close("heading_drift_deg", get("heading_drift_deg"), heading);
    close(
        "position_drift_m",
        get("position_drift_m"),
        (f(last, "estimated_x_m") - f(last, "x_m"))
            .hypot(f(last, "estimated_y_m") - f(last, "y_m")),
    );
    assert!(
        get("position_drift_m") > 0.0,
        "odometry drifts, however little"
    );
}
