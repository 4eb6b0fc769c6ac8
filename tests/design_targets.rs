//! The design study's speed target, checked on what the simulation produces: the skyhook legs pass
//! terrain 2 at 1.0 m/s (573 deg/s on the 0.1 m wheel) with max |pitch| <= 0.5 deg, and terrain 3
//! with max |roll| <= 0.5 deg, within the motor limits; the thesis's controller, unchanged, does
//! not.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use serde_json::Value;
use std::process::Command;

/// The speed runs of the study: 573 deg/s, the waves 3 m out.
const AT_SPEED: &[&str] = &[
    "setpoint.wheel_speed_deg_s=573",
    "terrain.start_x_m=3.0",
    "duration_s=40",
    "end_past_terrain_m=0.3",
];

fn run(terrain: &str, variants: &[&str]) -> Value {
    run_with(terrain, variants, AT_SPEED)
}

fn run_with(terrain: &str, variants: &[&str], sets: &[&str]) -> Value {
    run_checked(terrain, variants, sets, true)
}

/// As [`run_with`]; `must_complete` false accepts a failed run (exit status 1).
fn run_checked(terrain: &str, variants: &[&str], sets: &[&str], must_complete: bool) -> Value {
    let dir = tempfile::tempdir().unwrap();
    let mut out = Vec::new();
    for v in variants {
        let mut args = vec![
            "run".to_string(),
            format!("../../scenarios/{terrain}.toml"),
            "--variant".into(),
            v.to_string(),
            "--quiet".into(),
            "--out".into(),
            dir.path().join(v).to_str().unwrap().into(),
        ];
        for s in sets {
            args.extend(["--set".to_string(), s.to_string()]);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_wlv"))
            .args(&args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .unwrap();
        assert!(
            o.status.success() || (!must_complete && o.status.code() == Some(1)),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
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
    // the thesis's controller may be unhealthy at this speed (exit 1): it is the point
    let t2 = run_checked("terrain-2", &["skyhook", "attitude"], AT_SPEED, false);
    let sky = &t2[0]["metrics"];
    assert_eq!(t2[0]["outcome"], "completed");
    assert_eq!(t2[0]["health"]["healthy"], true, "{}", t2[0]["health"]);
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

/// The same on both terrains with the robot's own sensors: the on-board estimator
/// (accelerometer and legs), 2 ms latency, 14-bit encoders, IMU noise, an accelerometer bias.
#[test]
fn robust_skyhook_passes_both_terrains_with_the_robots_sensors() {
    let mut sets = AT_SPEED.to_vec();
    sets.extend_from_slice(ROBOT_SENSORS);
    sets.extend([
        "controller.estimator.source=\"inertial\"",
        "sensors.accel_bias_m_s2=[0.1, 0.0, 0.1]",
    ]);
    for terrain in ["terrain-2", "terrain-3"] {
        let r = run_with(terrain, &["skyhook-robust"], &sets);
        let m = &r[0]["metrics"];
        assert_eq!(r[0]["outcome"], "completed", "{terrain}");
        assert!(
            m["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5,
            "{terrain}: {m}"
        );
        if terrain == "terrain-3" {
            assert!(
                m["max_abs_roll_deg"].as_f64().unwrap() <= 0.5,
                "{terrain}: {m}"
            );
        }
        assert!(
            m["peak_knee_torque_nm"].as_f64().unwrap() < 150.0,
            "{terrain}: {m}"
        );
        assert!(
            m["peak_hip_torque_nm"].as_f64().unwrap() < 150.0,
            "{terrain}: {m}"
        );
        assert!(
            m["mean_speed_mps"].as_f64().unwrap() > 0.85,
            "{terrain}: {m}"
        );
    }
}

/// On an 8 deg ramp (0.28 m up), holding the world height of an external estimator folds the
/// legs onto their knee stops (and the body then scrapes the ground: the run fails); the
/// on-board estimator's height follows the ground and the legs stay near their stand height.
#[test]
fn skyhook_on_a_slope_needs_the_on_board_estimator() {
    let slope = "terrain={kind=\"slope\", start_x_m=1.0, angle_deg=8.0, length_m=2.0}";
    let base = [slope, "duration_s=14", "setpoint.wheel_speed_deg_s=300"];
    let mut results = Vec::new();
    for source in ["imu", "inertial"] {
        let est = format!("controller.estimator.source=\"{source}\"");
        let mut sets = base.to_vec();
        sets.push(&est);
        let r = run_checked("terrain-2", &["skyhook-robust"], &sets, source != "imu");
        results.push(r[0]["metrics"].clone());
    }
    let (imu, inertial) = (&results[0], &results[1]);
    // 0.335 m at the start; folded on the knee stops (20 deg from fully folded) the stand
    // height is 0.15 m
    assert!(imu["min_stand_height_m"].as_f64().unwrap() < 0.16, "{imu}");
    let lo = inertial["min_stand_height_m"].as_f64().unwrap();
    let hi = inertial["max_stand_height_m"].as_f64().unwrap();
    assert!(lo > 0.29 && hi < 0.38, "{inertial}");
    assert!(
        inertial["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5,
        "{inertial}"
    );
    // and the body did climb the ramp
    assert!(
        inertial["height_rise_m"].as_f64().unwrap() > 0.25,
        "{inertial}"
    );
}

/// The figure eight (two 3 m loops at 1.0 m/s) with `skyhook-robust` guided on the true pose:
/// within 0.05 m of the course (RMS), the body within 0.5 deg, no motor held at its peak (at
/// most five 10 ms samples: the wheels touch their peak in the fastest part of the turn, and
/// how long is a matter of rounding: the course's speed 1e-5 higher or lower moves it between
/// 0 and 0.03 s on the true pose and 0.02 and 0.04 s on odometry, measured). The same on
/// odometry, as the bundled scenario drives it (wheels, gyro and accelerometer: the dead
/// reckoning drifts 0.05 m over the 38 m, docs/steering.md).
#[test]
fn the_figure_eight_is_followed_within_five_centimetres_and_half_a_degree() {
    let truth = run_with(
        "course-figure-eight",
        &["skyhook-robust"],
        &["course.localization=\"truth\""],
    );
    let m = &truth[0]["metrics"];
    assert_eq!(truth[0]["outcome"], "completed");
    assert!(m["course_time_s"].is_number(), "course not finished: {m}");
    assert!(m["path_rms_error_m"].as_f64().unwrap() <= 0.05, "{m}");
    assert!(m["max_abs_roll_deg"].as_f64().unwrap() <= 0.5, "{m}");
    assert!(m["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5, "{m}");
    assert!(m["time_at_peak_torque_s"].as_f64().unwrap() <= 0.05, "{m}");
    let odometry = run_with("course-figure-eight", &["skyhook-robust"], &[]);
    let m = &odometry[0]["metrics"];
    assert_eq!(odometry[0]["outcome"], "completed");
    assert!(m["course_time_s"].is_number(), "course not finished: {m}");
    assert!(m["path_rms_error_m"].as_f64().unwrap() <= 0.05, "{m}");
    assert!(m["max_abs_roll_deg"].as_f64().unwrap() <= 0.5, "{m}");
    assert!(m["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5, "{m}");
    assert!(m["time_at_peak_torque_s"].as_f64().unwrap() <= 0.05, "{m}");
}

/// The rough course (terrain 2 and 3, obstacles, a class D road, a cross slope, ice, 2 m
/// turns): both variants finish it; `skyhook-robust`, on its own dead reckoning, keeps within
/// 0.10 m of the course (RMS) and the body within 1 deg, a healthy run; `attitude-tuned` strays
/// more than the track width from the course: unhealthy (exit 1).
#[test]
fn the_rough_course_is_finished_level_within_a_degree() {
    let runs = run_checked(
        "course-rough",
        &["skyhook-robust", "attitude-tuned"],
        &[],
        false,
    );
    for r in runs.as_array().unwrap() {
        assert_eq!(r["outcome"], "completed", "{r}");
        assert!(r["metrics"]["course_time_s"].is_number(), "{r}");
    }
    assert_eq!(runs[0]["health"]["healthy"], true, "{}", runs[0]["health"]);
    let lost = &runs[1]["health"];
    assert_eq!(lost["healthy"], false, "{lost}");
    let rules: Vec<&str> = lost["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["rule"].as_str().unwrap())
        .collect();
    assert!(rules.contains(&"course"), "{lost}");
    let m = &runs[0]["metrics"];
    assert!(m["path_rms_error_m"].as_f64().unwrap() <= 0.10, "{m}");
    assert!(m["max_abs_roll_deg"].as_f64().unwrap() <= 1.0, "{m}");
    assert!(m["max_abs_pitch_deg"].as_f64().unwrap() <= 1.0, "{m}");
}

/// The push target: a 300 N sideways push for 0.2 s on terrain 2 at 1.0 m/s, on the
/// waves (t = 4 s, the body 1 m onto them), given as `--set event=[...]`: `skyhook-robust`
/// survives (completed, |roll| and |pitch| within 5 deg), and the push is what rolled it (the
/// same run without it rolls far less).
#[test]
fn skyhook_robust_survives_a_300_n_sideways_push() {
    let push = "event=[{t_s=4.0, kind=\"push\", force_n=[0.0, 300.0, 0.0], duration_s=0.2}]";
    let mut sets = AT_SPEED.to_vec();
    let calm = run_with("terrain-2", &["skyhook-robust"], &sets);
    sets.push(push);
    let pushed = run_with("terrain-2", &["skyhook-robust"], &sets);
    let (m, c) = (&pushed[0]["metrics"], &calm[0]["metrics"]);
    assert_eq!(pushed[0]["outcome"], "completed", "{m}");
    assert!(m["max_abs_roll_deg"].as_f64().unwrap() <= 5.0, "{m}");
    assert!(m["max_abs_pitch_deg"].as_f64().unwrap() <= 5.0, "{m}");
    assert!(
        m["max_abs_roll_deg"].as_f64().unwrap() > 3.0 * c["max_abs_roll_deg"].as_f64().unwrap(),
        "the push did not show: pushed {m}, calm {c}"
    );
}

/// The robot's sensors of the design study's `skyhook` part, less the accelerometer's bias.
const ROBOT_SENSORS: &[&str] = &[
    "sensors.seed=3",
    "sensors.attitude_noise_deg=0.05",
    "sensors.gyro_noise_deg_s=0.5",
    "sensors.encoder_resolution_deg=0.022",
    "sensors.latency_s=0.002",
    "sensors.accel_noise_m_s2=0.05",
];

/// The robot's own sensors, honestly: the design study's whole sensor set, its accelerometer
/// bias (0.1 m/s^2 on x and z) included, roll and pitch from the AHRS, level-calibrated while
/// the robot stands its first 0.3 s (the wheels then driven to 1.0 m/s). On terrains 2 and 3
/// the body stays within 0.5 deg, and its pitch within 2x of the same run fed the true attitude
/// (plus the IMU's noise). Measured on seeds 1-5: terrain 2 0.215-0.277 deg against 0.237-0.246
/// truth-fed, terrain 3 roll 0.219-0.292 against 0.216-0.223.
#[test]
fn the_ahrs_calibrated_standing_holds_the_body_as_the_truth_does() {
    let mut sets = vec![
        "setpoint.wheel_speed_deg_s=[[0.3, 0.0], [0.31, 573.0]]",
        "terrain.start_x_m=3.0",
        "duration_s=40",
        "end_past_terrain_m=0.3",
        "sensors.accel_bias_m_s2=[0.1, 0.0, 0.1]",
    ];
    sets.extend_from_slice(ROBOT_SENSORS);
    let pitch = |r: &Value| r[0]["metrics"]["max_abs_pitch_deg"].as_f64().unwrap();
    for terrain in ["terrain-2", "terrain-3"] {
        let truth = run_with(terrain, &["skyhook-robust"], &sets);
        let mut own = sets.clone();
        own.extend([
            "controller.attitude_source=\"ahrs\"",
            "controller.ahrs.level_calibration_s=0.25",
        ]);
        let r = run_with(terrain, &["skyhook-robust"], &own);
        let m = &r[0]["metrics"];
        assert_eq!(r[0]["outcome"], "completed", "{terrain}: {m}");
        assert!(pitch(&r) <= 0.5, "{terrain}: {m}");
        assert!(
            m["max_abs_roll_deg"].as_f64().unwrap() <= 0.5,
            "{terrain}: {m}"
        );
        assert!(
            pitch(&r) <= 2.0 * pitch(&truth),
            "{terrain}: {} deg on the AHRS, {} fed the truth",
            pitch(&r),
            pitch(&truth)
        );
        // and nothing of the truth is read
        assert_eq!(
            r[0]["ground_truth_read"],
            serde_json::json!([]),
            "{terrain}"
        );
    }
}

/// The AHRS's target: `skyhook-robust` with its roll and pitch from wlv-ctrl's AHRS (gyro
/// and accelerometer only) and the robot's sensor imperfections passes terrains 2 and 3 at
/// 1.0 m/s within 0.5 deg. An accelerometer bias is the limit: no filter tells it from a tilt,
/// so 0.1 m/s^2 along x holds the body atan(0.1 / 9.81) = 0.58 deg pitched.
#[test]
fn skyhook_robust_on_the_ahrs_passes_both_terrains() {
    let mut sets = AT_SPEED.to_vec();
    sets.extend_from_slice(ROBOT_SENSORS);
    sets.push("controller.attitude_source=\"ahrs\"");
    for terrain in ["terrain-2", "terrain-3"] {
        let r = run_with(terrain, &["skyhook-robust"], &sets);
        let m = &r[0]["metrics"];
        assert_eq!(r[0]["outcome"], "completed", "{terrain}: {m}");
        assert!(
            m["max_abs_pitch_deg"].as_f64().unwrap() <= 0.5,
            "{terrain}: {m}"
        );
        assert!(
            m["max_abs_roll_deg"].as_f64().unwrap() <= 0.5,
            "{terrain}: {m}"
        );
    }
    // the bias's tilt: on flat ground, standing, the body held within 0.1 deg of 0.58 deg
    let flat = [
        "terrain={kind=\"flat\"}",
        "duration_s=40",
        "controller.attitude_source=\"ahrs\"",
        "sensors.accel_bias_m_s2=[0.1, 0.0, 0.0]",
        "metrics.from_s=30",
    ];
    let r = run_with("terrain-2", &["skyhook-robust"], &flat);
    let pitch = r[0]["metrics"]["max_abs_pitch_deg"].as_f64().unwrap();
    let bias_tilt = (0.1f64 / 9.80665).atan().to_degrees();
    assert!(
        (pitch - bias_tilt).abs() < 0.1,
        "pitch {pitch}, bias tilt {bias_tilt}"
    );
}
