//! Every range check of a scenario's validation, one out-of-range value at a time: `wlv run`
//! exits 2, names the field by its path and writes nothing.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};

/// `(scenario, the --set that breaks it, the field the error must name)`.
const CASES: &[(&str, &str, &str)] = &[
    // the run
    ("step-test", "physics_dt_s=0.0", "physics_dt_s"),
    ("step-test", "physics_dt_s=0.02", "physics_dt_s"),
    ("step-test", "control_dt_s=0.0015", "control_dt_s"),
    ("step-test", "duration_s=-1", "duration_s"),
    ("step-test", "duration_s=0", "duration_s"),
    ("step-test", "duration_s=4000", "duration_s"),
    ("step-test", "log_rate_hz=0", "log_rate_hz"),
    ("step-test", "log_rate_hz=5000", "log_rate_hz"),
    ("step-test", "start_x_m=nan", "start_x_m"),
    ("step-test", "solver_iterations=65", "solver_iterations"),
    ("step-test", "end_past_terrain_m=-1", "end_past_terrain_m"),
    ("step-test", "drop_height_m=-0.1", "drop_height_m"),
    ("step-test", "drop_height_m=2", "drop_height_m"),
    ("step-test", "max_tilt_deg=0", "max_tilt_deg"),
    ("step-test", "max_tilt_deg=91", "max_tilt_deg"),
    ("step-test", "stall_time_s=0", "stall_time_s"),
    // the plant
    ("step-test", "plant.body_mass_kg=0", "plant.body_mass_kg"),
    (
        "step-test",
        "plant.body_mass_kg=20000",
        "plant.body_mass_kg",
    ),
    ("step-test", "plant.thigh_mass_kg=-1", "plant.thigh_mass_kg"),
    ("step-test", "plant.calf_mass_kg=0", "plant.calf_mass_kg"),
    ("step-test", "plant.wheel_mass_kg=0", "plant.wheel_mass_kg"),
    (
        "step-test",
        "plant.contact_natural_frequency_hz=0",
        "plant.contact_natural_frequency_hz",
    ),
    (
        "step-test",
        "plant.contact_damping_ratio=200",
        "plant.contact_damping_ratio",
    ),
    (
        "step-test",
        "plant.body_size_m=[0.8, 0.0, 0.1]",
        "plant.body_size_m[1]",
    ),
    ("step-test", "plant.payload_kg=-5", "plant.payload_kg"),
    (
        "step-test",
        "plant.payload_position_m=[0.9, 0.0, 0.0]",
        "plant.payload_position_m[0]",
    ),
    ("step-test", "plant.friction=-0.1", "plant.friction"),
    ("step-test", "plant.friction=4", "plant.friction"),
    (
        "step-test",
        "plant.wheel.crown_radius_m=0",
        "plant.wheel.crown_radius_m",
    ),
    (
        "step-test",
        "plant.wheel.crown_radius_m=0.05",
        "plant.wheel.crown_radius_m",
    ),
    (
        "step-test",
        "plant.wheel.tread_stiffness_n_m=0",
        "plant.wheel.tread_stiffness_n_m",
    ),
    (
        "step-test",
        "plant.wheel.rolling_resistance=-0.01",
        "plant.wheel.rolling_resistance",
    ),
    (
        "step-test",
        "plant.wheel.rolling_resistance=0.6",
        "plant.wheel.rolling_resistance",
    ),
    (
        "step-test",
        "plant.joint_motor.peak_torque_nm=0",
        "plant.joint_motor.peak_torque_nm",
    ),
    (
        "step-test",
        "plant.joint_motor.continuous_torque_nm=200",
        "plant.joint_motor.continuous_torque_nm",
    ),
    (
        "step-test",
        "plant.joint_motor.no_load_speed_rad_s=0",
        "plant.joint_motor.no_load_speed_rad_s",
    ),
    (
        "step-test",
        "plant.wheel_motor.peak_torque_nm=-1",
        "plant.wheel_motor.peak_torque_nm",
    ),
    (
        "step-test",
        "plant.geometry.thigh_length_m=0",
        "plant.geometry.thigh_length_m",
    ),
    (
        "step-test",
        "plant.geometry.wheel_radius_m=0",
        "plant.geometry.wheel_radius_m",
    ),
    // the set points
    ("step-test", "setpoint.roll_deg=45", "setpoint.roll_deg[0]"),
    (
        "step-test",
        "setpoint.pitch_deg=[[0.0, 0.0], [1.0, -40.0]]",
        "setpoint.pitch_deg[1]",
    ),
    (
        "step-test",
        "setpoint.pitch_deg=[[1.0, 0.0], [0.5, 1.0]]",
        "setpoint.pitch_deg[1]",
    ),
    (
        "step-test",
        "setpoint.height_m=0.01",
        "setpoint.height_m[0]",
    ),
    ("step-test", "setpoint.height_m=2", "setpoint.height_m[0]"),
    (
        "step-test",
        "setpoint.wheel_speed_deg_s=9000",
        "setpoint.wheel_speed_deg_s[0]",
    ),
    // the sensors
    ("step-test", "sensors.latency_s=2", "sensors.latency_s"),
    (
        "step-test",
        "sensors.accel_rate_hz=-100",
        "sensors.accel_rate_hz",
    ),
    (
        "step-test",
        "sensors.gyro_resolution_deg_s=nan",
        "sensors.gyro_resolution_deg_s",
    ),
    (
        "step-test",
        "sensors.attitude_noise_deg=-1",
        "sensors.attitude_noise_deg",
    ),
    (
        "step-test",
        "sensors.gyro_noise_deg_s=-1",
        "sensors.gyro_noise_deg_s",
    ),
    (
        "step-test",
        "sensors.velocity_noise_m_s=-1",
        "sensors.velocity_noise_m_s",
    ),
    (
        "step-test",
        "sensors.encoder_noise_deg=100",
        "sensors.encoder_noise_deg",
    ),
    (
        "step-test",
        "sensors.encoder_resolution_deg=-1",
        "sensors.encoder_resolution_deg",
    ),
    (
        "step-test",
        "sensors.joint_speed_noise_deg_s=-1",
        "sensors.joint_speed_noise_deg_s",
    ),
    (
        "step-test",
        "sensors.wheel_speed_noise_deg_s=-1",
        "sensors.wheel_speed_noise_deg_s",
    ),
    (
        "step-test",
        "sensors.attitude_bias_deg=[nan, 0.0, 0.0]",
        "sensors.attitude_bias_deg",
    ),
    // the controller
    ("step-test", "controller.vmc.kpx=-1", "controller.vmc.kpx"),
    ("step-test", "controller.vmc.kdx=-1", "controller.vmc.kdx"),
    ("step-test", "controller.vmc.kpz=0", "controller.vmc.kpz"),
    ("step-test", "controller.vmc.kdz=-1", "controller.vmc.kdz"),
    (
        "step-test",
        "controller.ik_comp_kp_nm_per_deg=-1",
        "controller.ik_comp_kp_nm_per_deg",
    ),
    (
        "step-test",
        "controller.position.kp_nm_per_rad=0",
        "controller.position.kp_nm_per_rad",
    ),
    (
        "step-test",
        "controller.position.kd_nm_s_per_rad=-1",
        "controller.position.kd_nm_s_per_rad",
    ),
    (
        "step-test",
        "controller.position.ki_nm_per_rad_s=-1",
        "controller.position.ki_nm_per_rad_s",
    ),
    (
        "step-test",
        "controller.skyhook.kpz=-1",
        "controller.skyhook.kpz",
    ),
    (
        "step-test",
        "controller.skyhook.supported_mass_kg=-1",
        "controller.skyhook.supported_mass_kg",
    ),
    (
        "step-test",
        "controller.estimator.crossover_hz=0",
        "controller.estimator.crossover_hz",
    ),
    (
        "step-test",
        "controller.estimator.crossover_hz=60",
        "controller.estimator.crossover_hz",
    ),
    (
        "step-test",
        "controller.estimator.damping=0",
        "controller.estimator.damping",
    ),
    (
        "step-test",
        "controller.estimator.bias_crossover_hz=0.5",
        "controller.estimator.bias_crossover_hz",
    ),
    (
        "step-test",
        "controller.attitude.pitch.kp=-1",
        "controller.attitude.pitch.kp",
    ),
    (
        "step-test",
        "controller.attitude.roll.d_filter_hz=0",
        "controller.attitude.roll.d_filter_hz",
    ),
    (
        "step-test",
        "controller.attitude.height.output_limit=0",
        "controller.attitude.height.output_limit",
    ),
    (
        "step-test",
        "controller.wheel.kp_nm_s_per_rad=-1",
        "controller.wheel.kp_nm_s_per_rad",
    ),
    (
        "step-test",
        "controller.wheel.ki_nm_per_rad=-1",
        "controller.wheel.ki_nm_per_rad",
    ),
    (
        "step-test",
        "controller.wheel.max_accel_rad_s2=-1",
        "controller.wheel.max_accel_rad_s2",
    ),
    (
        "step-test",
        "controller.joint_motor.peak_torque_nm=0",
        "controller.joint_motor.peak_torque_nm",
    ),
    (
        "step-test",
        "controller.wheel_motor.continuous_torque_nm=50",
        "controller.wheel_motor.continuous_torque_nm",
    ),
    (
        "step-test",
        "controller.posture_limits.max_tilt_rad=2",
        "controller.posture_limits.max_tilt_rad",
    ),
    (
        "step-test",
        "controller.posture_limits.min_stand_height_m=0",
        "controller.posture_limits.min_stand_height_m",
    ),
    (
        "step-test",
        "controller.posture_limits.max_stand_height_m=0.1",
        "controller.posture_limits.max_stand_height_m",
    ),
    (
        "step-test",
        "controller.ik_margin_rad=0.6",
        "controller.ik_margin_rad",
    ),
    // the terrains
    (
        "terrain-2",
        "terrain.wavelength_m=0.01",
        "terrain.wavelength_m",
    ),
    (
        "terrain-2",
        "terrain.amplitude_m=0.6",
        "terrain.amplitude_m",
    ),
    (
        "terrain-2",
        "terrain.left_lead_periods=101",
        "terrain.left_lead_periods",
    ),
    (
        "terrain-1",
        "terrain.height_range_m=[0.05, 0.01]",
        "terrain.height_range_m",
    ),
    (
        "terrain-1",
        "terrain.radius_range_m=[0.01, 0.2]",
        "terrain.radius_range_m",
    ),
    ("terrain-1", "terrain.length_m=0", "terrain.length_m"),
    (
        "terrain-1",
        "terrain.half_width_m=3",
        "terrain.half_width_m",
    ),
    ("terrain-1", "terrain.count=20000", "terrain.count"),
    ("iso-road-c", "terrain.length_m=1", "terrain.length_m"),
    (
        "iso-road-c",
        "terrain.track_correlation=1.5",
        "terrain.track_correlation",
    ),
    ("iso-road-c", "terrain.components=4", "terrain.components"),
    ("iso-road-c", "terrain.class=\"Z\"", "terrain.class"),
    (
        "step-test",
        "terrain={kind=\"slope\", start_x_m=1.0, angle_deg=50.0, length_m=2.0}",
        "terrain.angle_deg",
    ),
    (
        "step-test",
        "terrain={kind=\"slope\", start_x_m=1.0, angle_deg=5.0, length_m=0.0}",
        "terrain.length_m",
    ),
    (
        "step-test",
        "terrain={kind=\"step\", x_m=1.0, height_m=0.6, edge_m=0.01}",
        "terrain.height_m",
    ),
    (
        "step-test",
        "terrain={kind=\"step\", x_m=1.0, height_m=0.05, edge_m=0.0}",
        "terrain.edge_m",
    ),
    // the course
    (
        "course-figure-eight",
        "course.speed_m_s=0",
        "course.speed_m_s",
    ),
    ("course-figure-eight", "course.laps=0", "course.laps"),
    (
        "course-figure-eight",
        "course.start_s=-1.0",
        "course.start_s",
    ),
    (
        "course-figure-eight",
        "course.localization=\"gps\"",
        "course.localization",
    ),
    (
        "course-figure-eight",
        "course.odometry.error_time_s=0",
        "course.odometry.error_time_s",
    ),
    (
        "course-figure-eight",
        "course.odometry.accel_noise=-0.01",
        "course.odometry.accel_noise",
    ),
    (
        "course-figure-eight",
        "course.lookahead_min_m=0",
        "course.lookahead_min_m",
    ),
    (
        "course-figure-eight",
        "course.max_yaw_rate_deg_s=0",
        "course.max_yaw_rate_deg_s",
    ),
    (
        "course-figure-eight",
        "course.waypoints_m=[[0.0, 0.0]]",
        "course.waypoints_m",
    ),
    (
        "course-figure-eight",
        "course.circle_radius_m=0.1",
        "course.circle_radius_m",
    ),
    (
        "course-figure-eight",
        "course.stanley_gain_per_s=0",
        "course.stanley_gain_per_s",
    ),
    (
        "course-figure-eight",
        "course.stanley_softening_m_s=0",
        "course.stanley_softening_m_s",
    ),
    (
        "course-figure-eight",
        "course.stanley_heading_time_s=20",
        "course.stanley_heading_time_s",
    ),
    (
        "course-figure-eight",
        "course.stanley_offset_m=-0.1",
        "course.stanley_offset_m",
    ),
    // the supervisor's parameters (the day scenario has a supervisor)
    (
        "day",
        "supervisor.params.astray_m=0",
        "supervisor.params.astray_m",
    ),
    (
        "day",
        "supervisor.params.astray_s=-0.1",
        "supervisor.params.astray_s",
    ),
    (
        "day",
        "supervisor.params.collapse_m=0",
        "supervisor.params.collapse_m",
    ),
    (
        "day",
        "supervisor.params.derate_factor=1.5",
        "supervisor.params.derate_factor",
    ),
    (
        "day",
        "supervisor.params.overload_stop_s=1",
        "supervisor.params.overload_stop_s",
    ),
    (
        "day",
        "supervisor.params.blend_s=-1",
        "supervisor.params.blend_s",
    ),
];

#[test]
fn every_range_check_is_exit_2_naming_the_field_and_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let mut failures = Vec::new();
    for (i, (scenario, set, field)) in CASES.iter().enumerate() {
        let out = dir.path().join(format!("case-{i}"));
        let o = wlv(&[
            "run",
            scenario,
            "--set",
            set,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        let err = String::from_utf8_lossy(&o.stderr);
        let named = err.contains(&format!("field `{field}`"));
        let written = out.exists() && std::fs::read_dir(&out).unwrap().next().is_some();
        if o.status.code() != Some(2) || !named || written {
            failures.push(format!(
                "{scenario} --set {set}: exit {:?}, field `{field}` named: {named}, written: {written}\n{}",
                o.status.code(),
                text(&o)
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} cases:\n{}",
        failures.len(),
        CASES.len(),
        failures.join("\n")
    );
}

/// Regression: a `--set` of one field of the controller's motor or geometry tables was
/// overwritten by the plant's values, because the table's own span stayed at the defaults (the
/// loader copies the plant into the controller unless the file writes those tables). Found by
/// the table above: `--set controller.joint_motor.peak_torque_nm=0` ran instead of failing.
#[test]
fn a_set_controller_motor_field_is_kept() {
    use std::path::Path;
    let sets = [
        "controller.joint_motor.peak_torque_nm=100".to_string(),
        "controller.geometry.thigh_length_m=0.3".to_string(),
    ];
    let s = wlv_cli::scenario::load(Path::new("step-test"), &sets, Some("vmc")).unwrap();
    let c = &s.runs[0].config.controller;
    assert_eq!(c.joint_motor.peak_torque_nm, 100.0);
    assert!((c.geometry.thigh_length_m - 0.3).abs() < 1e-7);
    // the fields not set still follow the plant
    assert_eq!(c.wheel_motor.peak_torque_nm, 27.0);
    let plain = wlv_cli::scenario::load(Path::new("step-test"), &[], Some("vmc")).unwrap();
    assert_eq!(
        plain.runs[0].config.controller.joint_motor.peak_torque_nm,
        150.0
    );
}

/// An error names a variant only when the field is one that variant sets, and a choice's value
/// is shown as written (`"Z"`, not its character code).
#[test]
fn errors_name_the_variant_only_when_it_is_at_fault() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("v.toml");
    std::fs::write(
        &file,
        "name = \"v\"\n[[variant]]\nname = \"a\"\ncontroller.vmc.kpz = -1.0\n[[variant]]\nname = \"b\"\n",
    )
    .unwrap();
    let o = wlv(&["check", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o).contains("variant `a`: field `controller.vmc.kpz`"),
        "{}",
        text(&o)
    );
    let o = wlv(&[
        "check",
        file.to_str().unwrap(),
        "--set",
        "controller.vmc.kpz=5000",
        "--set",
        "duration_s=-1",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!text(&o).contains("variant `"), "{}", text(&o));
    assert!(text(&o).contains("field `duration_s`"), "{}", text(&o));
    let o = wlv(&["check", "iso-road-c", "--set", "terrain.class=\"Z\""]);
    assert!(text(&o).contains("\"Z\" is out of range"), "{}", text(&o));
    assert!(!text(&o).contains("variant `"), "{}", text(&o));
}

/// `wlv check` warns (exit 0) where the controller's model differs from the plant, naming the
/// field and both values, and not where the file marks the difference deliberate.
#[test]
fn check_warns_where_the_controller_model_differs_from_the_plant() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("light.toml");
    // a lighter robot with the thesis's skyhook block and motors copied into it
    std::fs::write(
        &file,
        r#"
duration_s = 1.0
[plant]
body_mass_kg = 30.0
geometry = { thigh_length_m = 0.35, calf_length_m = 0.33, wheel_radius_m = 0.08 }
[[variant]]
name = "copied"
controller.mode = "skyhook"
controller.skyhook = { kpz = 30000.0, kdz = 2000.0, supported_mass_kg = 62.4 }
controller.geometry.wheel_radius_m = 0.1
controller.wheel_motor.peak_torque_nm = 40.0
[[variant]]
name = "studied"
model_mismatch_deliberate = true
controller.mode = "skyhook"
controller.skyhook = { kpz = 30000.0, kdz = 2000.0, supported_mass_kg = 62.4 }
controller.geometry.wheel_radius_m = 0.1
[[variant]]
name = "vmc"
controller.mode = "vmc"
"#,
    )
    .unwrap();
    let o = wlv(&["check", file.to_str().unwrap()]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let warnings: Vec<&str> = out.lines().filter(|l| l.starts_with("warning:")).collect();
    // the fields of `controller.geometry` not written follow the plant: no thigh or calf here
    assert_eq!(warnings.len(), 3, "{out}");
    assert!(
        warnings.iter().all(|w| w.contains("variant `copied`")),
        "{out}"
    );
    // 62.4 kg against 30 + 4 x (0.3 + 0.3) = 32.4 kg
    assert!(
        out.contains("supported_mass_kg = 62.4 but the plant's legs carry 32.40 kg"),
        "{out}"
    );
    assert!(out.contains("+93 %"), "{out}");
    assert!(
        out.contains("controller.geometry.wheel_radius_m = 0.1 but the plant's is 0.08"),
        "{out}"
    );
    assert!(
        out.contains("controller.wheel_motor.peak_torque_nm = 40 but the plant's is 27"),
        "{out}"
    );
    // the same supported mass within 5 % of the plant's: no warning
    let o = wlv(&[
        "check",
        file.to_str().unwrap(),
        "--set",
        "controller.skyhook.supported_mass_kg=33",
        "--set",
        "controller.geometry.wheel_radius_m=0.08",
        "--set",
        "controller.wheel_motor.peak_torque_nm=27",
    ]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(!out.contains("warning:"), "{out}");
}

/// The skyhook's supported mass follows the plant (body, payload, thighs, calves) unless
/// written; the thesis's vehicle gives exactly the old default.
#[test]
fn the_supported_mass_follows_the_plant_unless_written() {
    use std::path::Path;
    let load = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        wlv_cli::scenario::load(Path::new("terrain-2"), &sets, Some("skyhook-robust"))
            .unwrap()
            .runs[0]
            .config
            .clone()
    };
    assert_eq!(load(&[]).controller.skyhook.supported_mass_kg, 62.4);
    let c = load(&[
        "plant.body_mass_kg=30",
        "plant.payload_kg=5",
        "plant.calf_mass_kg=0.5",
    ]);
    // 30 + 5 + 4 x (0.3 + 0.5)
    assert!((c.controller.skyhook.supported_mass_kg - 38.2).abs() < 1e-5);
    let c = load(&[
        "plant.body_mass_kg=30",
        "controller.skyhook.supported_mass_kg=50",
    ]);
    assert_eq!(c.controller.skyhook.supported_mass_kg, 50.0);
}

/// A leg suspension given as a natural frequency and a damping ratio sets kpz = m w^2 and
/// kdz = 2 zeta m w with m a quarter of the mass the controller's model carries; both are
/// needed, neither with kpz or kdz, within range.
#[test]
fn a_suspension_given_as_a_frequency_scales_with_the_mass() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("nf.toml");
    let write = |variant: &str| {
        std::fs::write(
            &file,
            format!("duration_s = 1.0\n[plant]\nbody_mass_kg = 30.0\n[[variant]]\nname = \"a\"\n{variant}\n"),
        )
        .unwrap();
    };
    let resolve = || wlv_cli::scenario::load(&file, &[], Some("a")).map_err(|e| e.to_string());
    let w = 2.0 * std::f64::consts::PI * 7.0;
    // the legs carry 30 + 4 x 0.6 = 32.4 kg: 8.1 kg each
    write("controller.mode = \"skyhook\"\ncontroller.skyhook = { natural_frequency_hz = 7.0, damping_ratio = 1.5 }");
    let c = resolve().unwrap().runs[0].config.controller;
    assert!(
        (f64::from(c.skyhook.kpz) / (8.1 * w * w) - 1.0).abs() < 1e-6,
        "{}",
        c.skyhook.kpz
    );
    assert!((f64::from(c.skyhook.kdz) / (2.0 * 1.5 * 8.1 * w) - 1.0).abs() < 1e-6);
    // the skyhook's own model of the mass is what it scales with
    write("controller.mode = \"skyhook\"\ncontroller.skyhook = { natural_frequency_hz = 7.0, damping_ratio = 1.5, supported_mass_kg = 40.0 }\nmodel_mismatch_deliberate = true");
    let c = resolve().unwrap().runs[0].config.controller;
    assert!((f64::from(c.skyhook.kpz) / (10.0 * w * w) - 1.0).abs() < 1e-6);
    write("controller.mode = \"vmc\"\ncontroller.vmc = { natural_frequency_hz = 7.0, damping_ratio = 1.5 }");
    let c = resolve().unwrap().runs[0].config.controller;
    assert!((f64::from(c.vmc.kpz) / (8.1 * w * w) - 1.0).abs() < 1e-6);
    assert_eq!(c.skyhook.kpz, 5000.0, "the other block keeps its gains");
    for (variant, says) in [
        ("controller.vmc.natural_frequency_hz = 7.0", "give both"),
        ("controller.vmc.damping_ratio = 1.0", "give both"),
        (
            "controller.vmc = { natural_frequency_hz = 7.0, damping_ratio = 1.5, kdz = 100.0 }",
            "controller.vmc.kdz",
        ),
        (
            "controller.vmc = { natural_frequency_hz = 0.0, damping_ratio = 1.5 }",
            "allowed a number in (0, 30]",
        ),
        (
            "controller.vmc = { natural_frequency_hz = 3.0, damping_ratio = 9.0 }",
            "allowed a number in (0, 5]",
        ),
    ] {
        write(variant);
        let e = resolve()
            .err()
            .unwrap_or_else(|| panic!("{variant}: accepted"))
            .to_string();
        assert!(e.contains(says), "{variant}: {e}");
    }
}

/// The height set point follows the plant's stand height unless written: hip plane to wheel
/// centres above the ground, plus the wheel radius in the world.
#[test]
fn the_height_set_point_follows_the_stand_height_unless_written() {
    use std::path::Path;
    let height = |sets: &[&str]| {
        let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
        let s = wlv_cli::scenario::load(Path::new("step-test"), &sets, Some("vmc")).unwrap();
        s.runs[0].config.setpoint.height_m.at(0.0)
    };
    assert_eq!(height(&[]), 0.335);
    assert_eq!(height(&["plant.geometry.stand_height_m=0.4"]), 0.4);
    let world = height(&[
        "plant.geometry.stand_height_m=0.4",
        "plant.geometry.wheel_radius_m=0.08",
        "setpoint.height_reference=\"world\"",
    ]);
    assert!((world - 0.48).abs() < 1e-12, "{world}");
    assert_eq!(
        height(&["plant.geometry.stand_height_m=0.4", "setpoint.height_m=0.3"]),
        0.3
    );
}
