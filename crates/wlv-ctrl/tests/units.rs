//! wlv-ctrl's small parts against hand computations: what a mutation trial found untested in
//! the crate's own tests (`cargo mutants -p wlv-ctrl`).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_ctrl::trace::{input_is_f32, output_is_f32, OUTPUT_NAMES};
use wlv_ctrl::{
    motor_index, Mode, ParamError, Params, PidConfig, PidState, VerticalEstimator, VerticalSource,
    VerticalState, GRAVITY_M_S2,
};
use wlv_kin::LegId;

#[test]
fn word_kinds_of_the_trace_layout() {
    // torques and times are f32; the status words between them are integers
    for (i, name) in OUTPUT_NAMES.iter().enumerate() {
        let float = name.ends_with("_nm") || name.ends_with("_over_s");
        assert_eq!(output_is_f32(i), float, "{i} {name}");
    }
    assert!(!input_is_f32(12) && !input_is_f32(14) && !input_is_f32(39) && !input_is_f32(43));
    assert!(input_is_f32(0) && input_is_f32(13) && input_is_f32(40) && input_is_f32(42));
    assert!(!input_is_f32(44));
}

#[test]
fn motors_are_numbered_leg_by_leg() {
    let mut seen = Vec::new();
    for leg in LegId::ALL {
        for j in 0..3 {
            seen.push(motor_index(leg, j));
        }
    }
    assert_eq!(seen, (0..12).collect::<Vec<_>>());
    assert_eq!(motor_index(LegId::RearLeft, 1), 7);
}

#[test]
fn modes_have_their_scenario_names() {
    let names: Vec<&str> = Mode::ALL.iter().map(|m| m.name()).collect();
    assert_eq!(
        names,
        [
            "position",
            "ground-relative",
            "vmc",
            "vmc-ik",
            "attitude",
            "skyhook"
        ]
    );
}

/// Each range check of the parameters, at its boundary (the boundary itself is outside for
/// strict limits) and one step beyond, names its field.
#[test]
fn every_parameter_check_names_its_field_at_the_boundary() {
    type Set = fn(&mut Params<f64>);
    let cases: &[(&str, Set)] = &[
        ("vmc.kpz", |p| p.vmc.kpz = 0.0),
        ("vmc.kpx", |p| p.vmc.kpx = -1.0),
        ("position.kp_nm_per_rad", |p| p.position.kp_nm_per_rad = 0.0),
        ("position.kd_nm_s_per_rad", |p| {
            p.position.kd_nm_s_per_rad = -1.0
        }),
        ("position.ki_nm_per_rad_s", |p| {
            p.position.ki_nm_per_rad_s = -1.0
        }),
        ("skyhook.kpz", |p| p.skyhook.kpz = -1.0),
        ("skyhook.kdz", |p| p.skyhook.kdz = -1.0),
        ("skyhook.leg_kdz", |p| p.skyhook.leg_kdz = -1.0),
        ("skyhook.supported_mass_kg", |p| {
            p.skyhook.supported_mass_kg = -1.0
        }),
        ("skyhook.ki", |p| p.skyhook.ki = -1.0),
        ("estimator.crossover_hz", |p| p.estimator.crossover_hz = 0.0),
        ("estimator.crossover_hz", |p| {
            p.estimator.crossover_hz = 50.1
        }),
        ("estimator.damping", |p| p.estimator.damping = 0.0),
        ("estimator.damping", |p| p.estimator.damping = 10.1),
        ("estimator.bias_crossover_hz", |p| {
            p.estimator.bias_crossover_hz = -0.01
        }),
        ("estimator.bias_crossover_hz", |p| {
            p.estimator.bias_crossover_hz = 0.3
        }),
        ("attitude.pitch.d_filter_hz", |p| {
            p.attitude.pitch.d_filter_hz = 0.0
        }),
        ("attitude.roll.output_limit", |p| {
            p.attitude.roll.output_limit = 0.0
        }),
        ("wheel.kp_nm_s_per_rad", |p| p.wheel.kp_nm_s_per_rad = -1.0),
        ("wheel.ki_nm_per_rad", |p| p.wheel.ki_nm_per_rad = -1.0),
        ("wheel.max_accel_rad_s2", |p| {
            p.wheel.max_accel_rad_s2 = -1.0
        }),
        ("joint_motor.peak_torque_nm", |p| {
            p.joint_motor.peak_torque_nm = 0.0
        }),
        ("joint_motor.continuous_torque_nm", |p| {
            p.joint_motor.continuous_torque_nm = 0.0
        }),
        ("joint_motor.continuous_torque_nm", |p| {
            p.joint_motor.continuous_torque_nm = 151.0
        }),
        ("joint_motor.no_load_speed_rad_s", |p| {
            p.joint_motor.no_load_speed_rad_s = 0.0
        }),
        ("posture_limits.max_tilt_rad", |p| {
            p.posture_limits.max_tilt_rad = 0.0
        }),
        ("posture_limits.max_tilt_rad", |p| {
            p.posture_limits.max_tilt_rad = std::f64::consts::FRAC_PI_2
        }),
        ("posture_limits.min_stand_height_m", |p| {
            p.posture_limits.min_stand_height_m = 0.0
        }),
        ("posture_limits.max_stand_height_m", |p| {
            p.posture_limits.max_stand_height_m = 0.12
        }),
        ("ik_margin_rad", |p| p.ik_margin_rad = 0.5),
        ("ik_margin_rad", |p| p.ik_margin_rad = -0.01),
    ];
    for (field, set) in cases {
        let mut p = Params::<f64>::default();
        set(&mut p);
        match p.validate() {
            Err(ParamError::Invalid { field: f, .. }) => assert_eq!(f, *field),
            other => panic!("{field}: {other:?}"),
        }
    }
    // the limits themselves where they are inclusive
    let mut p = Params::<f64>::default();
    p.joint_motor.continuous_torque_nm = p.joint_motor.peak_torque_nm;
    p.ik_margin_rad = 0.0;
    p.estimator.bias_crossover_hz = 0.0;
    p.estimator.crossover_hz = 50.0;
    p.estimator.damping = 10.0;
    assert!(p.validate().is_ok());
}

/// One step of the vertical filter from rest with the legs 10 mm above its estimate: the
/// height, the bias and the speed move by their gains k1, k3, k2 (Eq of the third-order
/// filter, `(s^2 + 2 zeta wc s + wc^2)(s + wb)`) times the error and the step.
#[test]
fn the_vertical_filter_moves_by_its_gains() {
    let e = VerticalEstimator::<f64> {
        source: VerticalSource::Inertial,
        ..VerticalEstimator::default()
    };
    let mut st = VerticalState::default();
    e.update(&mut st, GRAVITY_M_S2, 0.4, 0.001);
    let s = e.update(&mut st, GRAVITY_M_S2, 0.41, 0.001);
    let tau = 2.0 * std::f64::consts::PI;
    let (wc, wb, z2) = (
        tau * e.crossover_hz,
        tau * e.bias_crossover_hz,
        2.0 * e.damping,
    );
    let (k1, k2, k3) = (z2 * wc + wb, wc * wc + z2 * wc * wb, wc * wc * wb);
    let err = 0.01;
    assert!(
        (s.height_m - (0.4 + k1 * err * 0.001)).abs() < 1e-15,
        "{}",
        s.height_m
    );
    assert!((s.accel_bias_m_s2 + k3 * err * 0.001).abs() < 1e-15);
    // the speed uses this step's bias
    let v = (k3 * err * 0.001 + k2 * err) * 0.001;
    assert!(
        (s.velocity_m_s - v).abs() < 1e-15,
        "{} vs {v}",
        s.velocity_m_s
    );
}

/// The PID's integral stops while the output saturates the way the error pushes, and runs
/// again as soon as it pushes back.
#[test]
fn the_pid_integral_stops_only_when_saturated_the_way_it_pushes() {
    let pid = PidConfig::<f64> {
        kp: 10.0,
        ki: 100.0,
        kd: 0.0,
        d_filter_hz: 4.0,
        output_limit: 5.0,
    };
    let mut st = PidState::default();
    // error +1: p = 10 saturates upward, the integral must not grow
    let t = pid.update(&mut st, 1.0, 0.0, 0.01);
    assert_eq!(t.i, 0.0);
    assert_eq!(t.output, 5.0);
    // error -0.1: p = -1, unsaturated: the integral runs, -100 * 0.1 * 0.01 = -0.1
    let t = pid.update(&mut st, 0.0, 0.1, 0.01);
    assert!((t.i + 0.1).abs() < 1e-12, "{}", t.i);
    // error -1: p = -10 saturates downward: the integral stops at -0.1
    let t = pid.update(&mut st, 0.0, 1.0, 0.01);
    assert!((t.i + 0.1).abs() < 1e-12, "{}", t.i);
    assert_eq!(t.output, -5.0);
    // exactly at the limit from below with the error pushing up: not saturated, it runs
    let mut st = PidState::default();
    let pid = PidConfig { kp: 5.0, ..pid };
    let t = pid.update(&mut st, 1.0, 0.0, 0.01);
    assert_eq!(
        t.i, 0.0,
        "p = 5 is at the limit: saturated the way it pushes"
    );
    let t = pid.update(&mut st, 0.5, 0.0, 0.01);
    assert!((t.i - 0.5).abs() < 1e-12, "{}", t.i);
}

fn at_rest() -> wlv_ctrl::Sensors<f64> {
    let g = wlv_kin::VehicleGeometry::<f64>::default();
    wlv_ctrl::sensors_at_rest(
        &LegId::ALL.map(|l| g.default_angles(l)),
        wlv_kin::Attitude::default(),
        0.001,
    )
}

/// The roll loop adds its output (degrees) to the set roll, as the pitch loop to the pitch.
#[test]
fn the_roll_loop_tilts_the_virtual_posture() {
    let mut c = wlv_ctrl::Controller::new(Params::<f64>::default()).unwrap();
    let mut s = at_rest();
    s.imu.attitude.roll_rad = 1f64.to_radians();
    c.step(&s, &wlv_ctrl::Setpoint::standing(0.335));
    let v = c.diagnostics().virtual_posture;
    // kp 8 and ki 10 of Table 6-1 on a -1 deg error, the D term starting at zero
    assert!(
        (v.roll_rad.to_degrees() + 8.01).abs() < 1e-9,
        "{}",
        v.roll_rad.to_degrees()
    );
}

/// The skyhook damps each hip's vertical speed, the body's rates included: a roll rate w_x
/// moves the left hips up at w_x y_hip, and the legs' forces change by kdz times that.
#[test]
fn the_skyhook_damps_the_hips_speed_from_the_body_rates() {
    let p = Params {
        mode: Mode::Skyhook,
        ..Params::<f64>::default()
    };
    let fz = |wx: f64, wy: f64| {
        let mut c = wlv_ctrl::Controller::new(p).unwrap();
        let mut s = at_rest();
        s.imu.angular_velocity_rad_s = wlv_kin::Vec3::new(wx, wy, 0.0);
        c.step(&s, &wlv_ctrl::Setpoint::standing(0.335));
        c.diagnostics().legs.map(|l| l.virtual_force_n.y)
    };
    let (still, turning) = (fz(0.0, 0.0), fz(0.1, 0.2));
    let g = p.geometry;
    for (i, leg) in LegId::ALL.iter().enumerate() {
        let h = g.hip_frame_origin_in_body(*leg);
        // the wheel force is minus the hip's lift: -(-kdz v_hip)
        let want = p.skyhook.kdz * (0.1 * h.y - 0.2 * h.x);
        assert!(
            (turning[i] - still[i] - want).abs() < 1e-9,
            "{leg}: {} vs {want}",
            turning[i] - still[i]
        );
    }
}

/// A trace header wrong in any one of its fields (magic, file version, record layout, word
/// count, record count, parameter words) is refused.
#[test]
fn a_trace_header_wrong_in_one_field_is_refused() {
    use wlv_ctrl::trace::{trace_header, trace_params, trace_records, ROBOT_INPUT_WORDS};
    let mut good = trace_header(1, &Params::default(), None, None).to_vec();
    good.extend(std::iter::repeat_n(0u8, ROBOT_INPUT_WORDS * 4));
    assert_eq!(trace_records(&good).map(Iterator::count), Some(1));
    assert_eq!(trace_params(&good), Some(Params::default()));
    for (at, what) in [
        (0, "magic"),
        (4, "file version"),
        (8, "record layout"),
        (12, "words"),
        (16, "count"),
        (20, "parameter words"),
    ] {
        let mut bad = good.clone();
        bad[at] ^= 0x01;
        assert!(trace_records(&bad).is_none(), "{what} changed and accepted");
        assert!(
            at == 16 || trace_params(&bad).is_none(),
            "{what} changed and its parameters accepted"
        );
    }
}

/// The anti-windup looks at p + i + d: a D term that pulls the sum back inside the limit lets
/// the integral run although p alone is at the limit.
#[test]
fn the_d_term_counts_in_the_anti_windup() {
    let pid = PidConfig::<f64> {
        kp: 5.0,
        ki: 100.0,
        kd: 1.0,
        d_filter_hz: 1000.0,
        output_limit: 5.0,
    };
    let mut st = PidState::default();
    // start still at 0 with the set point 1: p = 5 (at the limit), d = 0: saturated, no integral
    let t = pid.update(&mut st, 1.0, 0.0, 0.01);
    assert_eq!(t.i, 0.0);
    // the measurement rising at 10 /s: d = -kd * (filtered rate) < 0 pulls p + d below the
    // limit, so the integral runs
    let t = pid.update(&mut st, 1.1, 0.1, 0.01);
    assert!(t.d < -1.0, "{}", t.d);
    assert!(t.i > 0.0, "{}", t.i);
}

proptest::proptest! {
    /// The legs' kinematics the robot hands over are the ones the controller and dead reckoning
    /// would compute: with them, both answer bit for bit as without them, over postures and
    /// joint speeds; kinematics of other links are not taken.
    #[test]
    fn shared_leg_kinematics_change_nothing(
        hip in proptest::array::uniform4(0.3f32..2.8),
        knee in proptest::array::uniform4(-2.6f32..2.6),
        rates in proptest::array::uniform4(-3.0f32..3.0),
        pitch in -0.3f32..0.3,
        yaw in -40.0f32..40.0,
    ) {
        use wlv_ctrl::guidance::{Odometry, OdometryTuning, Pose2};
        use wlv_ctrl::{Controller, LegKinematics, Mode, Params, Sensors, Setpoint};
        let mut s = Sensors::<f32> { dt_s: 0.001, ..Sensors::default() };
        s.imu.attitude = wlv_kin::Attitude::new(0.02, pitch, yaw);
        s.imu.linear_acceleration_m_s2 = wlv_kin::Vec3::new(0.1, -0.2, 9.8);
        for (i, l) in s.legs.iter_mut().enumerate() {
            (l.hip_rad, l.knee_rad) = (hip[i], knee[i]);
            (l.hip_rad_s, l.knee_rad_s, l.wheel_rad_s) = (rates[i], -rates[i], 2.0 * rates[i]);
        }
        let sp = Setpoint { yaw_control: true, yaw_rate_rad_s: 0.3, ..Setpoint::standing(0.4) };
        for mode in [Mode::Attitude, Mode::Skyhook, Mode::Position] {
            let p = Params::<f32> { mode, ..Params::default() };
            let legs = LegKinematics::of(p.geometry.links(), &s);
            let (mut a, mut b) = (Controller::new(p).unwrap(), Controller::new(p).unwrap());
            proptest::prop_assert_eq!(a.step(&s, &sp), b.step_with_legs(&s, &sp, &legs));
            let mut other = legs;
            other.links.thigh_m += 0.01;
            other.wheel_m = [wlv_kin::Vec2::new(9.0, 9.0); 4];
            proptest::prop_assert_eq!(a.step(&s, &sp), b.step_with_legs(&s, &sp, &other));
            let tuning = OdometryTuning { inertial: true, ..OdometryTuning::default() };
            let (mut x, mut y) = (
                Odometry::with_tuning(Pose2::default(), tuning),
                Odometry::with_tuning(Pose2::default(), tuning),
            );
            proptest::prop_assert_eq!(
                x.update(&p.geometry, &s),
                y.update_with_legs(&p.geometry, &s, &legs)
            );
        }
    }
}

/// A controller of one's own drives the robot: its answer is the robot's command (by the
/// trait's default `step_into`, which assigns it), with and without the robot's legs'
/// kinematics (a course), and its `step_with_legs` is the one called on a course.
#[test]
fn a_users_controller_answers_through_the_robot() {
    use wlv_ctrl::guidance::{Guidance, GuidanceParams, OdometryTuning, Path, Pose2};
    use wlv_ctrl::{
        Command, CoursePlan, LegKinematics, Params, Robot, RobotInput, Sensors, Setpoint,
        VehicleController,
    };

    /// Answers its calls' count as the front-left hip's torque, and on a course (legs given)
    /// also the front-left wheel centre's distance from its hip as its knee's.
    #[derive(Default)]
    struct Counter(u32);
    impl VehicleController<f64> for Counter {
        fn step(&mut self, _: &Sensors<f64>, _: &Setpoint<f64>) -> Command<f64> {
            self.0 += 1;
            let mut c = Command::default();
            c.legs[0].hip_nm = f64::from(self.0);
            c
        }
        fn step_with_legs(
            &mut self,
            s: &Sensors<f64>,
            sp: &Setpoint<f64>,
            legs: &LegKinematics<f64>,
        ) -> Command<f64> {
            let mut c = self.step(s, sp);
            c.legs[0].knee_nm = legs.wheel_m[0].x.hypot(legs.wheel_m[0].y);
            c
        }
    }
    let vehicle = Params::<f64>::default().vehicle();
    let mut input = RobotInput::default();
    input.sensors.dt_s = 0.001;
    let mut robot = Robot::with_controller(Counter::default(), vehicle);
    for n in 1..=3 {
        let out = robot.step(&input);
        assert_eq!(out.command.legs[0].hip_nm, f64::from(n));
        assert_eq!(out.command.legs[0].knee_nm, 0.0);
    }
    // on a course the robot hands over the legs it computed: at zero angles a straight leg
    let path = Path::<f64>::new(&[[0.0, 0.0], [5.0, 0.0]], false).unwrap();
    let plan = CoursePlan {
        guidance: Guidance::new(path, GuidanceParams::default()).unwrap(),
        odometry: OdometryTuning::default(),
        start_pose: Pose2::default(),
        start_step: 0,
    };
    let mut robot = Robot::with_controller(Counter::default(), vehicle).driving(plan);
    let out = robot.step(&input);
    assert_eq!(out.command.legs[0].hip_nm, 1.0);
    let links = vehicle.geometry.links();
    assert!(
        (out.command.legs[0].knee_nm - (links.thigh_m + links.calf_m)).abs() < 1e-9,
        "{}",
        out.command.legs[0].knee_nm
    );
    // under the supervisor, standing up on the course: the legs are handed on through it
    let mut robot = Robot::with_controller(Counter::default(), vehicle)
        .supervised(wlv_ctrl::SupervisorParams::default())
        .unwrap()
        .driving(plan);
    input.request = wlv_ctrl::Request::StandUp;
    let out = robot.step(&input);
    assert_eq!(out.command.legs[0].hip_nm, 1.0);
    assert!(
        (out.command.legs[0].knee_nm - (links.thigh_m + links.calf_m)).abs() < 1e-9,
        "{}",
        out.command.legs[0].knee_nm
    );
}

/// The controller's AHRS with the level calibration reads the body's tilt from the legs while
/// it calibrates: a body posed at a roll and pitch against level ground (its legs at the IK of
/// that posture's leg vectors, Eq 2-8), its accelerometer biased, comes out at the posed tilt;
/// without the calibration, off by about the bias over g.
#[test]
fn the_ahrs_calibrates_against_the_posed_legs() {
    use wlv_ctrl::{AttitudeSource, Controller, LegSensors, Params, Sensors, Setpoint};
    use wlv_kin::{Attitude, LegId, Posture, Vec3};
    let (roll, pitch) = (0.03_f64, -0.04_f64);
    let params = Params::<f64>::default();
    let g = params.geometry;
    let posture = Posture {
        roll_rad: roll,
        pitch_rad: pitch,
        stand_height_m: g.stand_height_m,
    };
    let vectors = g.leg_vectors(posture).unwrap();
    let mut s = Sensors {
        dt_s: 0.001,
        ..Sensors::default()
    };
    for leg in LegId::ALL {
        let q = g
            .links()
            .ik_geometric(leg.branch(), vectors[leg.index()].in_hip_m)
            .unwrap();
        s.legs[leg.index()] = LegSensors {
            hip_rad: q.hip_rad,
            knee_rad: q.knee_rad,
            ..LegSensors::default()
        };
    }
    let tilt = Attitude::new(roll, pitch, 0.0);
    let up = tilt.world_from_body().transpose() * Vec3::new(0.0, 0.0, wlv_ctrl::GRAVITY_M_S2);
    s.imu.attitude = tilt;
    s.imu.linear_acceleration_m_s2 = up + Vec3::new(0.15, -0.1, 0.05);
    let attitude_after = |level_calibration_s: f64| {
        let mut p = params;
        p.attitude_source = AttitudeSource::Ahrs;
        p.ahrs.level_calibration_s = level_calibration_s;
        let mut c = Controller::new(p).unwrap();
        let sp = Setpoint::standing(g.stand_height_m);
        for _ in 0..1500 {
            c.step(&s, &sp);
        }
        c.diagnostics().attitude
    };
    let a = attitude_after(1.0);
    assert!(
        (a.roll_rad - roll).abs() < 1e-6 && (a.pitch_rad - pitch).abs() < 1e-6,
        "{a:?}"
    );
    let a = attitude_after(0.0);
    assert!((a.pitch_rad - pitch).abs() > 0.01, "{a:?}");
}
