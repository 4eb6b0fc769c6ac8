//! Each control law against a hand computation, the safety rules, and parameter validation.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use wlv_ctrl::{
    sensors_at_rest, Command, Controller, HeightReference, Mode, MotorLimits, ParamError, Params,
    PidConfig, PidState, Sensors, Setpoint,
};
use wlv_kin::{Attitude, JointAngles, LegId, VehicleGeometry};

const DEG: f64 = std::f64::consts::PI / 180.0;

fn default_angles() -> [JointAngles<f64>; 4] {
    let g = VehicleGeometry::<f64>::default();
    wlv_kin::LegId::ALL.map(|l| g.default_angles(l))
}

fn at_rest() -> Sensors<f64> {
    sensors_at_rest(&default_angles(), Attitude::default(), 0.001)
}

fn step(mode: Mode, s: &Sensors<f64>, sp: &Setpoint<f64>) -> Command<f64> {
    let mut c = Controller::new(Params {
        mode,
        ..Params::default()
    })
    .unwrap();
    c.step(s, sp)
}

/// Hand-computed VMC (Eq 4-6, 4-7, 4-10) for the front-left leg in its default pose
/// (t1 = 150 deg, t2 = -120 deg): `x = -l1 cos 30 + l2 cos 30 = -8.660 mm`, `y = 0.285 m`,
/// `J = [[-l1 s1 - l2 s12, -l2 s12], [l1 c1 + l2 c12, l2 c12]]` with s1 = sin 150 = 0.5,
/// c1 = -0.8660, s12 = sin 30 = 0.5, c12 = 0.8660.
#[test]
fn vmc_matches_hand_computation() {
    let (l1, l2) = (0.29, 0.28);
    let (s1, c1, s12, c12) = (0.5, -(3f64.sqrt()) / 2.0, 0.5, 3f64.sqrt() / 2.0);
    let j = [
        [-l1 * s1 - l2 * s12, -l2 * s12],
        [l1 * c1 + l2 * c12, l2 * c12],
    ];
    let jt = |f: (f64, f64)| (j[0][0] * f.0 + j[1][0] * f.1, j[0][1] * f.0 + j[1][1] * f.1);

    // 1. The set stand height 10 mm above the measured one: Fz = kPZ (zd - z) = 5000 *
    //    (-0.295 + 0.285) = -50 N (z up), i.e. 50 N pushed down; no x force.
    let mut sp = Setpoint::standing(0.345);
    let cmd = step(Mode::Vmc, &at_rest(), &sp);
    let (hip, knee) = jt((0.0, 50.0));
    assert!(
        (cmd.legs[0].hip_nm - hip).abs() < 1e-9,
        "{} vs {hip}",
        cmd.legs[0].hip_nm
    );
    assert!(
        (cmd.legs[0].knee_nm - knee).abs() < 1e-9,
        "{} vs {knee}",
        cmd.legs[0].knee_nm
    );
    assert!((knee - 12.1244).abs() < 1e-4);

    // 2. At the set point, the hip turning at 1 rad/s: wheel velocity = first column of J,
    //    (-0.285, -0.00866) m/s in (x, down). Fx = -kDX vx = 114 N; Fz = -kDZ z' with
    //    z' = +0.00866 m/s, so Fz = -12.99 N: (114, 12.99) in (x, down).
    sp = Setpoint::standing(0.335);
    let mut s = at_rest();
    s.legs[0].hip_rad_s = 1.0;
    let cmd = step(Mode::Vmc, &s, &sp);
    let (vx, vdown) = (j[0][0], j[1][0]);
    let (hip, knee) = jt((-400.0 * vx, -1500.0 * vdown));
    assert!((cmd.legs[0].hip_nm - hip).abs() < 1e-9 && (cmd.legs[0].knee_nm - knee).abs() < 1e-9);
    assert!((hip - -32.60).abs() < 0.01, "{hip}");
    // the other legs are at rest on their set points: no torque
    assert!(cmd.legs[1].hip_nm.abs() < 1e-9 && cmd.legs[3].knee_nm.abs() < 1e-9);
}

/// IK compensation (6.3): 1 deg of hip error adds Kp * 1 deg = 2 N m against it.
#[test]
fn ik_compensation_adds_kp_times_the_angle_error() {
    let mut s = at_rest();
    s.legs[2].hip_rad += DEG;
    let sp = Setpoint::standing(0.335);
    let vmc = step(Mode::Vmc, &s, &sp);
    let ik = step(Mode::VmcIk, &s, &sp);
    assert!((ik.legs[2].hip_nm - vmc.legs[2].hip_nm - -2.0).abs() < 1e-9);
    assert!((ik.legs[2].knee_nm - vmc.legs[2].knee_nm).abs() < 1e-9);
    // ground-relative is the same law
    let gr = step(Mode::GroundRelative, &s, &sp);
    assert_eq!(gr.legs, ik.legs);
}

/// Position mode: a stiff PID on the IK angles, 2000 N m/rad, 50 N m s/rad and 20000 N m/(rad
/// s): on the first step the integral holds ki e dt.
#[test]
fn position_mode_is_a_joint_pid() {
    let mut s = at_rest();
    s.legs[1].knee_rad -= 0.01;
    s.legs[1].hip_rad_s = 0.2;
    let cmd = step(Mode::Position, &s, &Setpoint::standing(0.335));
    let integral = 20000.0 * 0.01 * s.dt_s;
    assert!(
        (cmd.legs[1].knee_nm - (20.0 + integral)).abs() < 1e-9,
        "{}",
        cmd.legs[1].knee_nm
    );
    assert!((cmd.legs[1].hip_nm - -10.0).abs() < 1e-9);
    // the integral grows while the error stays, and is held within the motor's peak
    let mut c = wlv_ctrl::Controller::new(wlv_ctrl::Params {
        mode: Mode::Position,
        ..wlv_ctrl::Params::default()
    })
    .unwrap();
    let mut last = 0.0;
    for k in 0..5000 {
        let cmd = c.step(&s, &Setpoint::standing(0.335));
        if k == 1 {
            assert!((cmd.legs[1].knee_nm - (20.0 + 2.0 * integral)).abs() < 1e-9);
        }
        last = cmd.legs[1].knee_nm;
    }
    assert!((last - 150.0).abs() < 1e-9, "{last}");
}

/// Wheel speed PI: 1 rad/s of error gives kp + ki dt = 8 + 40 * 0.001 N m on the first step.
#[test]
fn wheel_speed_loop_matches_hand_computation() {
    let mut sp = Setpoint::standing(0.335);
    sp.wheel_speed_rad_s = 1.0;
    let cmd = step(Mode::Attitude, &at_rest(), &sp);
    for l in cmd.legs {
        assert!((l.wheel_nm - 8.04).abs() < 1e-12, "{}", l.wheel_nm);
    }
}

/// The rate limit turns a step of the wheel speed set point into a ramp of max_accel * dt per
/// step: with the wheels still, the first steps ask kp times the ramp's value (plus the integral).
#[test]
fn wheel_speed_set_point_is_rate_limited() {
    let mut c = wlv_ctrl::Controller::new(wlv_ctrl::Params {
        wheel: wlv_ctrl::WheelGains {
            max_accel_rad_s2: 100.0,
            ..wlv_ctrl::Params::<f64>::default().wheel
        },
        ..wlv_ctrl::Params::default()
    })
    .unwrap();
    let mut sp = Setpoint::standing(0.335);
    sp.wheel_speed_rad_s = 50.0;
    let s = at_rest();
    let mut integral = 0.0;
    for k in 1..=3 {
        let cmd = c.step(&s, &sp);
        let target = 100.0 * s.dt_s * k as f64;
        integral += 40.0 * target * s.dt_s;
        let want = 8.0 * target + integral;
        assert!(
            (cmd.legs[0].wheel_nm - want).abs() < 1e-9,
            "step {k}: {}",
            cmd.legs[0].wheel_nm
        );
    }
    assert!((c.state().wheel_speed_target_rad_s - 0.3).abs() < 1e-12);
    // and it reaches the set point and stays there
    for _ in 0..1000 {
        c.step(&s, &sp);
    }
    assert_eq!(c.state().wheel_speed_target_rad_s, 50.0);
}

#[test]
fn motor_limits_table() {
    let j = MotorLimits::<f64>::thesis_joint();
    let w0 = 250.0 * std::f64::consts::TAU / 60.0;
    // (torque asked, speed) -> (torque given, cut, by speed)
    let table = [
        (100.0, 0.0, 100.0, false, false),
        (200.0, 0.0, 150.0, true, false),
        (-200.0, 0.0, -150.0, true, false),
        (100.0, w0 * 0.5, 75.0, true, true),
        (100.0, -w0 * 0.5, 100.0, false, false),
        (-160.0, w0 * 0.5, -150.0, true, false),
        (10.0, w0 * 1.2, 0.0, true, true),
    ];
    for (ask, speed, give, cut, by_speed) in table {
        let (t, c, b) = j.limit(ask, speed);
        assert!(
            (t - give).abs() < 1e-9 && c == cut && b == by_speed,
            "{ask} at {speed}: {t} {c} {b}"
        );
    }
    assert!((MotorLimits::<f64>::thesis_wheel().no_load_speed_rad_s - 104.7198).abs() < 1e-4);
}

/// The PID step by step: P 2, I 1, D 0.5, filter 10 Hz, dt 0.1 s.
#[test]
fn pid_matches_hand_computation() {
    let pid = PidConfig::<f64> {
        kp: 2.0,
        ki: 1.0,
        kd: 0.5,
        d_filter_hz: 10.0,
        output_limit: 5.0,
    };
    let mut s = PidState::default();
    let t = pid.update(&mut s, 1.0, 0.0, 0.1);
    assert_eq!((t.p, t.d), (2.0, 0.0));
    assert!((t.i - 0.1).abs() < 1e-12 && (t.output - 2.1).abs() < 1e-12);
    // measurement rises by 0.2: raw rate 2/s, alpha = 0.1 / (0.1 + 1/(20 pi)) = 0.8627
    let t = pid.update(&mut s, 1.0, 0.2, 0.1);
    let alpha = 0.1 / (0.1 + 1.0 / (20.0 * std::f64::consts::PI));
    assert!((t.p - 1.6).abs() < 1e-12);
    assert!((t.d - -0.5 * alpha * 2.0).abs() < 1e-12, "{}", t.d);
    assert!((t.i - (0.1 + 0.08)).abs() < 1e-12);
    // a large error saturates the output, and the integrator stops growing
    let before = s.integral;
    let t = pid.update(&mut s, 100.0, 0.2, 0.1);
    assert_eq!(t.output, 5.0);
    assert_eq!(s.integral, before);
    // the integral alone never exceeds the limit
    let mut s = PidState::default();
    let pi = PidConfig { kp: 0.0, ..pid };
    for _ in 0..1000 {
        pi.update(&mut s, 10.0, 0.0, 0.1);
    }
    assert!(s.integral <= 5.0);
}

#[test]
fn world_height_reference_integrates_vertical_velocity() {
    let mut c = Controller::new(Params::default()).unwrap();
    let mut s = at_rest();
    s.imu.has_velocity = true;
    let mut sp = Setpoint::standing(0.435);
    sp.height_reference = HeightReference::World;
    c.step(&s, &sp);
    // starts from the kinematic height on flat ground: 0.335 + 0.1
    assert!((c.diagnostics().world_height_estimate_m - 0.435).abs() < 1e-12);
    s.imu.velocity_m_s.z = 0.5;
    for _ in 0..100 {
        c.step(&s, &sp);
    }
    assert!((c.diagnostics().world_height_estimate_m - 0.485).abs() < 1e-9);
    // the body is too high in the world: the virtual stand height comes down
    assert!(c.diagnostics().virtual_posture.stand_height_m < 0.335);
}

#[test]
fn non_finite_input_holds_joint_torques_then_recovers() {
    let mut c = Controller::new(Params::default()).unwrap();
    let mut sp = Setpoint::standing(0.36);
    sp.wheel_speed_rad_s = 2.0;
    let good = c.step(&at_rest(), &sp);
    assert!(!good.status.input_rejected && good.legs[0].wheel_nm != 0.0);
    for bad in [f64::NAN, f64::INFINITY] {
        let mut s = at_rest();
        s.legs[3].knee_rad_s = bad;
        let held = c.step(&s, &sp);
        assert!(held.status.input_rejected);
        for (h, g) in held.legs.iter().zip(good.legs.iter()) {
            assert_eq!(
                (h.hip_nm, h.knee_nm, h.wheel_nm),
                (g.hip_nm, g.knee_nm, 0.0)
            );
        }
        let mut s = at_rest();
        s.imu.attitude.pitch_rad = bad;
        assert!(c.step(&s, &sp).status.input_rejected);
    }
    let mut bad_sp = sp;
    bad_sp.height_m = f64::NAN;
    assert!(c.step(&at_rest(), &bad_sp).status.input_rejected);
    let mut zero_dt = at_rest();
    zero_dt.dt_s = 0.0;
    assert!(c.step(&zero_dt, &sp).status.input_rejected);
    // sane input again: back to normal
    let again = c.step(&at_rest(), &sp);
    assert!(!again.status.input_rejected && again.torques().iter().all(|t| t.is_finite()));
    // held for at most max_hold_steps, then limp
    let mut s = at_rest();
    s.dt_s = f64::NAN;
    let mut last = c.step(&s, &sp);
    for _ in 0..Params::<f64>::default().max_hold_steps {
        last = c.step(&s, &sp);
    }
    assert!(last.torques().iter().all(|t| *t == 0.0));
}

#[test]
fn bad_params_name_the_field() {
    let d = Params::<f64>::default();
    let mut cases: Vec<(Params<f64>, &str)> = Vec::new();
    let mut p = d;
    p.vmc.kdz = -1.0;
    cases.push((p, "vmc.kdz"));
    let mut p = d;
    p.attitude.pitch.d_filter_hz = 0.0;
    cases.push((p, "attitude.pitch.d_filter_hz"));
    let mut p = d;
    p.joint_motor.continuous_torque_nm = 200.0;
    cases.push((p, "joint_motor.continuous_torque_nm"));
    let mut p = d;
    p.posture_limits.max_stand_height_m = 0.1;
    cases.push((p, "posture_limits.max_stand_height_m"));
    let mut p = d;
    p.ik_comp_kp_nm_per_deg = f64::NAN;
    cases.push((p, "ik_comp_kp_nm_per_deg"));
    for (p, field) in cases {
        match Controller::new(p) {
            Err(ParamError::Invalid { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    let mut p = d;
    p.geometry.calf_length_m = 0.0;
    let e = Controller::new(p).unwrap_err();
    assert!(
        matches!(e, ParamError::Geometry(_)) && e.to_string().contains("calf_length_m"),
        "{e}"
    );
}

fn finite() -> impl Strategy<Value = f64> {
    prop_oneof![-1e3..1e3f64, -1.0..1.0f64, Just(0.0)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// Any finite sensor reading gives finite torques within the motor limits, in every mode.
    #[test]
    fn finite_sensors_give_finite_limited_torques(
        angles in proptest::collection::vec(finite(), 20),
        mode in prop_oneof![Just(Mode::Position), Just(Mode::Vmc), Just(Mode::VmcIk), Just(Mode::Attitude)],
        world in any::<bool>(),
        steps in 1usize..4,
    ) {
        let mut s = at_rest();
        let a = &angles;
        s.imu.attitude = Attitude::new(a[0], a[1], a[2]);
        s.imu.angular_velocity_rad_s = wlv_kin::Vec3::new(a[3], a[4], a[5]);
        s.imu.velocity_m_s.z = a[6];
        s.imu.has_velocity = true;
        for (k, l) in s.legs.iter_mut().enumerate() {
            l.hip_rad = a[7 + 3 * k];
            l.knee_rad = a[8 + 3 * k];
            l.hip_rad_s = a[9 + 3 * k];
            l.wheel_rad_s = a[7 + 3 * k] * 10.0;
        }
        let mut sp = Setpoint::standing(0.335 + a[19] * 1e-4);
        sp.wheel_speed_rad_s = a[19];
        if world { sp.height_reference = HeightReference::World; }
        let params = Params::<f64> { mode, ..Params::default() };
        let mut c = Controller::new(params).unwrap();
        for _ in 0..steps {
            let cmd = c.step(&s, &sp);
            prop_assert!(!cmd.status.input_rejected);
            for (i, t) in cmd.torques().iter().enumerate() {
                let peak = if i % 3 == 2 { 27.0 } else { 150.0 };
                prop_assert!(t.is_finite() && t.abs() <= peak, "motor {i}: {t}");
            }
        }
        // f32 too
        let mut c32 = Controller::<f32>::new(Params { mode, ..Params::default() }).unwrap();
        let mut s32 = sensors_at_rest(&default_angles().map(|q| JointAngles::new(q.hip_rad as f32, q.knee_rad as f32)), Attitude::default(), 0.001f32);
        s32.imu.attitude = Attitude::new(a[0] as f32, a[1] as f32, a[2] as f32);
        for (k, l) in s32.legs.iter_mut().enumerate() { l.hip_rad = a[7 + 3 * k] as f32; l.knee_rad_s = a[8 + 3 * k] as f32; }
        let cmd = c32.step(&s32, &Setpoint::standing(0.335f32));
        let within = |(i, t): (usize, &f32)| t.is_finite() && t.abs() <= if i % 3 == 2 { 27.0 } else { 150.0 };
        prop_assert!(cmd.torques().iter().enumerate().all(within));
    }

    /// A NaN anywhere sets the flag and never gives a NaN torque.
    #[test]
    fn nan_anywhere_sets_the_flag(field in 0usize..24) {
        let mut c = Controller::new(Params::<f64>::default()).unwrap();
        let mut s = at_rest();
        c.step(&s, &Setpoint::standing(0.335));
        let nan = f64::NAN;
        match field {
            0 => s.imu.attitude.roll_rad = nan,
            1 => s.imu.attitude.pitch_rad = nan,
            2 => s.imu.attitude.yaw_rad = nan,
            3 => s.imu.angular_velocity_rad_s.x = nan,
            4 => s.imu.linear_acceleration_m_s2.z = nan,
            5 => s.dt_s = nan,
            6 => { s.imu.has_velocity = true; s.imu.velocity_m_s.z = nan }
            7 => { s.imu.has_height = true; s.imu.height_m = nan }
            k => {
                let l = &mut s.legs[(k - 8) / 4];
                match (k - 8) % 4 { 0 => l.hip_rad = nan, 1 => l.knee_rad = nan, 2 => l.knee_rad_s = nan, _ => l.wheel_rad_s = nan }
            }
        }
        let cmd = c.step(&s, &Setpoint::standing(0.335));
        prop_assert!(cmd.status.input_rejected);
        prop_assert!(cmd.torques().iter().all(|t| t.is_finite()));
    }
}

/// Skyhook: with the body at its reference world height, level and still, each leg pushes with
/// exactly a quarter of the supported weight; a body 10 mm too low adds kpz x 10 mm; a body
/// sinking at 0.1 m/s adds kdz x 0.1 m/s. (The force on the wheel is up-positive: the leg pushes
/// the body up with its negative.)
/// The weight's feed-forward follows the static moment balance: with the rear hips at -0.2 m
/// and the front ones at +0.32 m, the front pair carries 0.2 / 0.52 of it. The integral on each
/// hip's tilt error adds ki * error * dt a step, held within the leg's share.
#[test]
fn skyhook_shares_the_weight_by_the_hips_and_integrates_the_tilt_error() {
    let mut params = Params {
        mode: Mode::Skyhook,
        ..Params::default()
    };
    params.geometry.hip_rear_x_m = -0.2;
    params.skyhook.ki = 2000.0;
    let sk = params.skyhook;
    let w = sk.supported_mass_kg * 9.80665;
    let front = w / 2.0 * 0.2 / 0.52;
    let rear = w / 2.0 * 0.32 / 0.52;
    let mut c = Controller::new(params).unwrap();
    let mut s = at_rest();
    s.imu.has_velocity = true;
    // at the world height asked (0.335 + 0.1), 0.01 rad nose down asked: the tilt error of a
    // hip is its height in the wanted pose less its height now
    let mut sp = Setpoint::standing(0.435);
    sp.height_reference = wlv_ctrl::HeightReference::World;
    sp.pitch_rad = 0.01;
    let want = Attitude::new(0.0, 0.01, 0.0).world_from_body();
    for k in 1..=3 {
        c.step(&s, &sp);
        let f = c.diagnostics().legs.map(|l| -l.virtual_force_n.y);
        for (i, (leg, carried)) in [
            (LegId::FrontLeft, front),
            (LegId::FrontRight, front),
            (LegId::RearLeft, rear),
            (LegId::RearRight, rear),
        ]
        .into_iter()
        .enumerate()
        {
            let h = params.geometry.hip_frame_origin_in_body(leg);
            let tilt = (want * h).z - h.z;
            let want_f = carried + sk.kpz * tilt + sk.ki * tilt * s.dt_s * k as f64;
            assert!(
                (f[i] - want_f).abs() < 1e-6,
                "step {k} leg {i}: {} vs {want_f}",
                f[i]
            );
        }
    }
    // a large tilt error for long: each integral stops at its leg's share
    sp.pitch_rad = 0.2;
    for _ in 0..100_000 {
        c.step(&s, &sp);
    }
    let held = c.state().skyhook_integral_n;
    assert!(
        (held[0] + front).abs() < 1e-9 && (held[3] - rear).abs() < 1e-9,
        "{held:?}"
    );
}

#[test]
fn skyhook_legs_hold_the_body_to_its_world_reference() {
    let params = Params {
        mode: Mode::Skyhook,
        ..Params::default()
    };
    let sk = params.skyhook;
    let weight = sk.supported_mass_kg * 9.80665 / 4.0;
    let force = |height_offset: f64, v_z: f64| {
        let mut c = Controller::new(params).unwrap();
        let mut s = at_rest();
        s.imu.has_velocity = true;
        s.imu.velocity_m_s.z = v_z;
        // the first step takes the kinematic height as the world height: 0.335 + 0.1
        let mut sp = Setpoint::standing(0.435 + height_offset);
        sp.height_reference = wlv_ctrl::HeightReference::World;
        c.step(&s, &sp);
        c.diagnostics().legs.map(|l| l.virtual_force_n.y)
    };
    for f in force(0.0, 0.0) {
        assert!((f + weight).abs() < 1e-6, "{f} vs {weight}");
    }
    for f in force(0.01, 0.0) {
        assert!((f + weight + sk.kpz * 0.01).abs() < 1e-6, "{f}");
    }
    // a sinking body (v_z < 0) is pushed up harder; the leg's own rate is zero here
    for f in force(0.0, -0.1) {
        assert!((f + weight + sk.kdz * 0.1).abs() < 1e-6, "{f}");
    }
}

/// What a mutation trial found untested in the step: the wheel error's sign with the wheels
/// turning, the IK-clamp status bits, the skyhook leg's own damper, and `reset`.
#[test]
fn the_wheel_loop_brakes_a_wheel_turning_faster_than_asked() {
    let mut s = at_rest();
    for l in &mut s.legs {
        l.wheel_rad_s = 2.0;
    }
    // asked 0, turning at 2 rad/s: kp (0 - 2) + ki (0 - 2) dt = -16 - 0.08
    let cmd = step(Mode::Attitude, &s, &Setpoint::standing(0.335));
    for l in cmd.legs {
        assert!((l.wheel_nm + 16.08).abs() < 1e-9, "{}", l.wheel_nm);
    }
}

#[test]
fn legs_out_of_reach_set_their_clamp_bits() {
    // nose down 25 deg at the tallest stand height: the rear hips rise 0.32 sin 25 = 0.135 m
    // and their legs cannot reach the ground's points; the front ones can
    let mut sp = Setpoint::standing(0.55);
    sp.pitch_rad = 25.0 * DEG;
    let cmd = step(Mode::Vmc, &at_rest(), &sp);
    let rear = (1 << LegId::RearLeft.index()) | (1 << LegId::RearRight.index());
    assert_eq!(cmd.status.ik_clamped, rear, "{:04b}", cmd.status.ik_clamped);
    let level = step(Mode::Vmc, &at_rest(), &Setpoint::standing(0.335));
    assert_eq!(level.status.ik_clamped, 0);
}

#[test]
fn the_skyhook_leg_damps_its_own_extension() {
    let mut s = at_rest();
    for l in &mut s.legs {
        l.knee_rad_s = 0.5;
    }
    let fz = |leg_kdz: f64| {
        let mut p = Params {
            mode: Mode::Skyhook,
            ..Params::default()
        };
        p.skyhook.leg_kdz = leg_kdz;
        let mut c = Controller::new(p).unwrap();
        c.step(&s, &Setpoint::standing(0.335));
        c.diagnostics().legs[0].virtual_force_n.y
    };
    let g = VehicleGeometry::<f64>::default();
    let q = g.default_angles(LegId::FrontLeft);
    let v = g
        .links()
        .wheel_velocity_in_hip(q, JointAngles::new(0.0, 0.5));
    // fz (up) grows by leg_kdz times the wheel's downward speed in the hip frame
    let d = fz(100.0) - fz(0.0);
    assert!((d - 100.0 * v.y).abs() < 1e-9, "{d} vs {}", 100.0 * v.y);
    assert!(v.y.abs() > 0.01);
}

#[test]
fn reset_clears_the_integrators() {
    let mut c = Controller::new(Params::<f64>::default()).unwrap();
    let mut sp = Setpoint::standing(0.335);
    sp.wheel_speed_rad_s = 3.0;
    sp.pitch_rad = 5.0 * DEG;
    for _ in 0..50 {
        c.step(&at_rest(), &sp);
    }
    assert_ne!(c.state().wheel_integral_nm, [0.0; 4]);
    c.reset();
    assert_eq!(*c.state(), wlv_ctrl::ControllerState::default());
}

/// Skid steering's wheel targets: with the gyro reading exactly the yaw rate asked, the
/// differential is the feed-forward alone, `(1 + (ff - 1) share^2) (hip_y + outboard) r_asked`,
/// `share` the wheelbase left after this step's inset (`inset_rate dt` of it), the left wheels
/// slowed and the right sped up by it about the forward speed's target.
#[test]
fn the_steering_differential_is_its_feed_forward_when_the_yaw_rate_is_met() {
    let p = Params::<f64>::default();
    let g = p.geometry;
    let mut s = at_rest();
    let yaw_rate = 0.4;
    s.imu.angular_velocity_rad_s.z = yaw_rate;
    let sp = Setpoint {
        speed_m_s: 0.5,
        yaw_rate_rad_s: yaw_rate,
        yaw_control: true,
        ..Setpoint::standing(0.335)
    };
    let mut c = Controller::new(p).unwrap();
    let cmd = c.step(&s, &sp);
    let st = &p.steering;
    let inset = st.inset_rate_m_s * s.dt_s;
    assert!((c.state().turn_inset_m - inset).abs() < 1e-15);
    let half_base = (g.hip_front_x_m - g.hip_rear_x_m) / 2.0;
    let share = (half_base - inset) / half_base;
    let want = (1.0 + (st.feedforward - 1.0) * share * share)
        * (g.hip_y_m + g.wheel_outboard_m)
        * yaw_rate;
    let d = c.diagnostics().wheel_differential_m_s;
    assert!((d - want).abs() < 1e-12, "{d} vs {want}");
    // the wheels at rest: each wheel's torque follows its target, the right ones' higher
    let wheel = |leg: LegId| cmd.legs[leg.index()].wheel_nm;
    for (left, right) in [
        (LegId::FrontLeft, LegId::FrontRight),
        (LegId::RearLeft, LegId::RearRight),
    ] {
        assert!(wheel(right) > wheel(left), "{cmd:?}");
        assert!(wheel(right) + wheel(left) > 0.0, "forward: {cmd:?}");
    }
    // the same step without yaw control: no differential, every wheel alike
    let mut c = Controller::new(p).unwrap();
    let cmd = c.step(
        &s,
        &Setpoint {
            yaw_control: false,
            ..sp
        },
    );
    assert_eq!(c.diagnostics().wheel_differential_m_s, 0.0);
    let w: Vec<f64> = cmd.legs.iter().map(|l| l.wheel_nm).collect();
    assert!(w.iter().all(|t| *t == w[0] && *t > 0.0), "{w:?}");
}

/// After a turn the wheels move back out at `inset_rate_m_s`, to zero.
#[test]
fn the_turn_inset_returns_to_zero_after_the_turn() {
    let p = Params::<f64>::default();
    let mut s = at_rest();
    s.imu.angular_velocity_rad_s.z = 0.6;
    let turning = Setpoint {
        yaw_rate_rad_s: 0.6,
        yaw_control: true,
        ..Setpoint::standing(0.335)
    };
    let mut c = Controller::new(p).unwrap();
    for _ in 0..1000 {
        c.step(&s, &turning);
    }
    let full = p.steering.turn_inset_m;
    assert!(
        (c.state().turn_inset_m - full).abs() < 1e-12,
        "{}",
        c.state().turn_inset_m
    );
    s.imu.angular_velocity_rad_s.z = 0.0;
    let straight = Setpoint {
        yaw_control: false,
        ..turning
    };
    c.step(&s, &straight);
    let step = p.steering.inset_rate_m_s * s.dt_s;
    assert!((c.state().turn_inset_m - (full - step)).abs() < 1e-12);
    for _ in 0..1000 {
        c.step(&s, &straight);
    }
    assert_eq!(c.state().turn_inset_m, 0.0);
}

#[test]
fn every_steering_gain_out_of_range_is_named() {
    use wlv_ctrl::SteeringGains;
    let ok = SteeringGains::<f64>::default();
    let check = |bad: SteeringGains<f64>| match (Params {
        steering: bad,
        ..Params::default()
    })
    .validate()
    {
        Err(ParamError::Invalid { field, .. }) => field,
        other => panic!("{bad:?}: {other:?}"),
    };
    for (bad, field) in [
        (
            SteeringGains {
                kp_m_s_per_rad_s: -0.1,
                ..ok
            },
            "kp_m_s_per_rad_s",
        ),
        (
            SteeringGains {
                ki_m_s_per_rad: -1.0,
                ..ok
            },
            "ki_m_s_per_rad",
        ),
        (
            SteeringGains {
                feedforward: -0.1,
                ..ok
            },
            "feedforward",
        ),
        (
            SteeringGains {
                feedforward: 10.5,
                ..ok
            },
            "feedforward",
        ),
        (
            SteeringGains {
                max_differential_m_s: 0.0,
                ..ok
            },
            "max_differential_m_s",
        ),
        (
            SteeringGains {
                max_differential_m_s: 21.0,
                ..ok
            },
            "max_differential_m_s",
        ),
        (
            SteeringGains {
                turn_inset_m: -0.01,
                ..ok
            },
            "turn_inset_m",
        ),
        (
            SteeringGains {
                turn_inset_m: 0.31,
                ..ok
            },
            "turn_inset_m",
        ),
        (
            SteeringGains {
                inset_full_rate_rad_s: 0.0,
                ..ok
            },
            "inset_full_rate_rad_s",
        ),
        (
            SteeringGains {
                inset_full_rate_rad_s: 11.0,
                ..ok
            },
            "inset_full_rate_rad_s",
        ),
        (
            SteeringGains {
                inset_rate_m_s: 0.0,
                ..ok
            },
            "inset_rate_m_s",
        ),
        (
            SteeringGains {
                inset_rate_m_s: 5.5,
                ..ok
            },
            "inset_rate_m_s",
        ),
    ] {
        assert_eq!(check(bad).strip_prefix("steering."), Some(field));
    }
    // the closed ends
    let edges = SteeringGains {
        feedforward: 10.0,
        max_differential_m_s: 20.0,
        turn_inset_m: 0.3,
        inset_full_rate_rad_s: 10.0,
        inset_rate_m_s: 5.0,
        ..ok
    };
    assert!(Params {
        steering: edges,
        ..Params::default()
    }
    .validate()
    .is_ok());
}
