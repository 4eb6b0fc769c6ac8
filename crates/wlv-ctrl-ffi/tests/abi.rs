//! The C ABI: its structs are the trace's words under the right names, and its functions give
//! the controller's answers or the documented error codes.

#![allow(clippy::unwrap_used, clippy::expect_used)]
// The C functions are called as C would.
#![allow(unsafe_code)]

use proptest::prelude::*;
use std::mem::size_of;
use std::ptr::{null, null_mut};
use wlv_ctrl::guidance::Pose2;
use wlv_ctrl::trace::{
    decode_input, encode_input, encode_output, encode_robot_input, trace_header, INPUT_WORDS,
};
use wlv_ctrl::{Controller, Params, Request, RobotInput, Sensors, Setpoint, SupervisorParams};
use wlv_ctrl_ffi::*;

fn controller() -> Box<WlvController> {
    Box::new(WlvController {
        storage: [0; WLV_CONTROLLER_WORDS],
        initialised: 0,
    })
}

proptest! {
    /// The C structs read from a record's words give the values the trace's decoder does.
    #[test]
    fn c_structs_are_the_trace_words(w in prop::array::uniform32(any::<u32>()), rest in prop::array::uniform12(any::<u32>()), flags in any::<u8>()) {
        let mut words = [0u32; INPUT_WORDS];
        words[..32].copy_from_slice(&w);
        words[32..].copy_from_slice(&rest);
        // the flag words as the C side might write them: 0, 1 or anything
        for (k, i) in [12usize, 14, 39, 43].into_iter().enumerate() {
            words[i] = u32::from(flags >> (2 * k) & 3);
        }
        let (s, sp) = from_input_words(words);
        let (want_s, want_sp) = decode_input(&words);
        prop_assert_eq!(encode_input(&s.to_sensors(), &sp.to_setpoint()), encode_input(&want_s, &want_sp));
        prop_assert_eq!(input_words(&s, &sp), words);
    }
}

/// A few fields by name, against the Rust structs: the C names sit on the right words.
#[test]
fn c_fields_have_the_rust_meaning() {
    let mut s = WlvSensors::default();
    s.imu.pitch_rad = 0.1;
    s.imu.angular_velocity_rad_s[2] = 0.2;
    s.imu.has_height = 1;
    s.imu.height_m = 0.4;
    s.legs[2].knee_rad_s = 0.3;
    s.legs[3].wheel_rad_s = 0.5;
    s.dt_s = 0.001;
    let sp = WlvSetpoint {
        yaw_rate_rad_s: 0.6,
        yaw_control: 1,
        height_reference: 1,
        ..WlvSetpoint::default()
    };
    let (rs, rsp) = decode_input(&input_words(&s, &sp));
    assert_eq!(rs.imu.attitude.pitch_rad, 0.1);
    assert_eq!(rs.imu.angular_velocity_rad_s.z, 0.2);
    assert!(rs.imu.has_height && !rs.imu.has_velocity);
    assert_eq!(rs.imu.height_m, 0.4);
    assert_eq!(rs.legs[2].knee_rad_s, 0.3);
    assert_eq!(rs.legs[3].wheel_rad_s, 0.5);
    assert_eq!(rs.dt_s, 0.001);
    assert_eq!(rsp.yaw_rate_rad_s, 0.6);
    assert!(rsp.yaw_control);
    assert_eq!(rsp.height_reference, wlv_ctrl::HeightReference::World);

    let p = Params::<f32>::default();
    let c = WlvParams::from_params(&p);
    assert_eq!(c.thigh_length_m, p.geometry.thigh_length_m);
    assert_eq!(c.rear_default_knee_rad, p.geometry.rear_default.knee_rad);
    assert_eq!(c.stand_height_m, p.geometry.stand_height_m);
    assert_eq!(c.mode, WLV_MODE_ATTITUDE);
    assert_eq!(c.vmc_kdz, p.vmc.kdz);
    assert_eq!(c.position_ki_nm_per_rad_s, p.position.ki_nm_per_rad_s);
    assert_eq!(c.roll.d_filter_hz, p.attitude.roll.d_filter_hz);
    assert_eq!(c.height.output_limit, p.attitude.height.output_limit);
    assert_eq!(c.height_enabled, 1);
    assert_eq!(c.wheel_ki_nm_per_rad, p.wheel.ki_nm_per_rad);
    assert_eq!(c.steering_inset_rate_m_s, p.steering.inset_rate_m_s);
    assert_eq!(
        c.joint_motor.no_load_speed_rad_s,
        p.joint_motor.no_load_speed_rad_s
    );
    assert_eq!(c.wheel_motor.peak_torque_nm, 27.0);
    assert_eq!(c.max_stand_height_m, p.posture_limits.max_stand_height_m);
    assert_eq!(c.skyhook_supported_mass_kg, p.skyhook.supported_mass_kg);
    assert_eq!(c.estimator_source, 0);
    assert_eq!(c.estimator_bias_crossover_hz, p.estimator.bias_crossover_hz);
    assert_eq!(c.ik_margin_rad, p.ik_margin_rad);
    assert_eq!(c.max_hold_steps, p.max_hold_steps);
    assert_eq!(c.to_params(), Some(p));
    let sky = WlvParams {
        mode: WLV_MODE_SKYHOOK,
        estimator_source: 1,
        ..c
    };
    let back = sky.to_params().unwrap();
    assert_eq!(back.mode, wlv_ctrl::Mode::Skyhook);
    assert_eq!(back.estimator.source, wlv_ctrl::VerticalSource::Inertial);
}

/// The functions: the controller's own answers, and each error code where documented.
#[test]
fn the_functions_answer_as_the_controller_and_refuse_as_documented() {
    unsafe {
        let mut p = WlvParams::default();
        assert_eq!(wlv_params_default(&mut p), WLV_OK);
        assert_eq!(wlv_params_default(null_mut()), WLV_ERR_NULL);
        let mut c = controller();
        let (s, sp) = (WlvSensors::default(), WlvSetpoint::default());
        let mut out = WlvCommand::default();
        // not initialised yet
        assert_eq!(
            wlv_controller_step(&mut *c, &s, &sp, &mut out),
            WLV_ERR_NOT_INITIALISED
        );
        assert_eq!(wlv_controller_reset(&mut *c), WLV_ERR_NOT_INITIALISED);
        assert_eq!(
            wlv_controller_init(null_mut(), &p, null_mut()),
            WLV_ERR_NULL
        );
        assert_eq!(
            wlv_controller_init(&mut *c, null(), null_mut()),
            WLV_ERR_NULL
        );
        // a bad mode word, then a gain out of range: refused, with the field named
        let mut err = WlvError {
            message: [0xff; 128],
        };
        let bad_mode = WlvParams { mode: 9, ..p };
        assert_eq!(
            wlv_controller_init(&mut *c, &bad_mode, &mut err),
            WLV_ERR_PARAM_WORDS
        );
        let bad_gain = WlvParams { vmc_kpz: -1.0, ..p };
        assert_eq!(
            wlv_controller_init(&mut *c, &bad_gain, &mut err),
            WLV_ERR_PARAMS
        );
        let end = err
            .message
            .iter()
            .position(|&b| b == 0)
            .expect("NUL-terminated");
        let msg = std::str::from_utf8(&err.message[..end]).unwrap();
        assert!(msg.starts_with("vmc.kpz: allowed"), "{msg}");
        assert_eq!(
            wlv_controller_step(&mut *c, &s, &sp, &mut out),
            WLV_ERR_NOT_INITIALISED,
            "a refused init leaves it uninitialised"
        );
        // a good one: the same commands as the Rust controller, step for step
        assert_eq!(wlv_controller_init(&mut *c, &p, null_mut()), WLV_OK);
        let mut rust = Controller::new(Params::<f32>::default()).unwrap();
        let g = Params::<f32>::default().geometry;
        let rest = wlv_ctrl::sensors_at_rest(
            &[
                g.front_default,
                g.front_default,
                g.rear_default,
                g.rear_default,
            ],
            wlv_ctrl::wlv_kin::Attitude::new(0.01, -0.02, 0.0),
            0.001,
        );
        let setpoint = Setpoint::standing(0.335f32);
        let (cs, csp) = from_input_words(encode_input(&rest, &setpoint));
        for _ in 0..50 {
            assert_eq!(wlv_controller_step(&mut *c, &cs, &csp, &mut out), WLV_OK);
            assert_eq!(
                command_words(&out),
                encode_output(&rust.step(&rest, &setpoint))
            );
        }
        // a NaN reading: rejected, the safe output, as in Rust
        let mut nan = cs;
        nan.legs[1].hip_rad = f32::NAN;
        assert_eq!(
            wlv_controller_step(&mut *c, &nan, &csp, &mut out),
            WLV_INPUT_REJECTED
        );
        let mut rust_nan: Sensors<f32> = rest;
        rust_nan.legs[1].hip_rad = f32::NAN;
        assert_eq!(
            command_words(&out),
            encode_output(&rust.step(&rust_nan, &setpoint))
        );
        assert_eq!(
            wlv_controller_step(&mut *c, &cs, null(), &mut out),
            WLV_ERR_NULL
        );
        // reset: back to the first step's answer
        assert_eq!(wlv_controller_reset(&mut *c), WLV_OK);
        rust.reset();
        assert_eq!(wlv_controller_step(&mut *c, &cs, &csp, &mut out), WLV_OK);
        assert_eq!(
            command_words(&out),
            encode_output(&rust.step(&rest, &setpoint))
        );
    }
}

fn rest() -> Sensors<f32> {
    let g = Params::<f32>::default().geometry;
    wlv_ctrl::sensors_at_rest(
        &[
            g.front_default,
            g.front_default,
            g.rear_default,
            g.rear_default,
        ],
        wlv_ctrl::wlv_kin::Attitude::default(),
        0.001f32,
    )
}

/// The robot's input at record `k`: at rest with the wheels turning, a stand-up at 2, a pose
/// fix every third.
fn robot_input(k: u32) -> RobotInput<f32> {
    let mut sensors = rest();
    for l in &mut sensors.legs {
        l.wheel_rad_s = 1.5;
    }
    // a live IMU (an unchanging one is stale to the supervisor)
    sensors.imu.angular_velocity_rad_s.x = 1e-4 * (k % 7) as f32;
    RobotInput {
        sensors,
        setpoint: Setpoint::standing(0.335),
        request: if k == 2 {
            Request::StandUp
        } else {
            Request::None
        },
        pose_fix: (k % 3 == 0).then_some(Pose2 {
            x_m: 0.001 * k as f32,
            y_m: 0.0,
            yaw_rad: 0.01,
        }),
    }
}

fn course() -> WlvCourse {
    let mut c = WlvCourse::default();
    unsafe { assert_eq!(wlv_course_default(&mut c), WLV_OK) };
    c.waypoint_count = 3;
    c.waypoints_m[1] = [2.0, 0.0];
    c.waypoints_m[2] = [2.0, 2.0];
    c.guidance.speed_m_s = 0.5;
    c.start_step = 4;
    c
}

fn new_robot() -> Box<WlvRobot> {
    Box::new(WlvRobot {
        storage: [0; WLV_ROBOT_WORDS],
        initialised: 0,
    })
}

/// A trace of `n` records of the software of `p`, the default supervisor (stand-up in 0.01 s)
/// and `course()`.
fn robot_trace(p: &Params<f32>, n: u32) -> Vec<u8> {
    let sup = SupervisorParams {
        stand_up_s: 0.01,
        ..SupervisorParams::default()
    };
    let plan = course().to_plan().unwrap();
    let mut bytes = trace_header(n, p, Some(&sup), Some(&plan)).to_vec();
    for k in 0..n {
        bytes.extend(
            encode_robot_input(&robot_input(k))
                .iter()
                .flat_map(|w| w.to_le_bytes()),
        );
    }
    bytes
}

/// Traces: their parameters and records, and refusals of what is not one.
#[test]
fn traces_are_read_and_foreign_bytes_refused() {
    let p = Params::<f32> {
        mode: wlv_ctrl::Mode::Skyhook,
        ..Params::default()
    };
    let bytes = robot_trace(&p, 2);
    unsafe {
        let mut got = WlvParams::default();
        assert_eq!(
            wlv_trace_params(bytes.as_ptr(), bytes.len(), &mut got),
            WLV_OK
        );
        assert_eq!(got.to_params(), Some(p));
        let mut rec = WlvRobotInput::default();
        assert_eq!(
            wlv_trace_record(bytes.as_ptr(), bytes.len(), 1, &mut rec),
            WLV_OK
        );
        assert_eq!(rec.to_input(), Some(robot_input(1)));
        assert_eq!(rec.to_words(), encode_robot_input(&robot_input(1)));
        assert_eq!(
            wlv_trace_record(bytes.as_ptr(), bytes.len(), 2, &mut rec),
            WLV_ERR_INDEX
        );
        // a cut record is past the end; a cut header is no trace
        assert_eq!(
            wlv_trace_record(bytes.as_ptr(), bytes.len() - 1, 1, &mut rec),
            WLV_ERR_INDEX
        );
        assert_eq!(
            wlv_trace_params(bytes.as_ptr(), 20, &mut got),
            WLV_ERR_NOT_A_TRACE
        );
        assert_eq!(wlv_trace_params(null(), 0, &mut got), WLV_ERR_NULL);
        assert_eq!(WLV_TRACE_RECORD_BYTES, size_of::<WlvRobotInput>());
    }
}

/// The robot through the C ABI: initialised from its parts or from a trace's header alone, each
/// step the same answer as wlv-ctrl's `Robot` (the supervisor standing up at record 2,
/// guidance driving from record 4), and the documented refusals.
#[test]
fn the_robot_answers_as_the_rust_robot_and_refuses_as_documented() {
    let p = Params::<f32>::default();
    let n = 40;
    let bytes = robot_trace(&p, n);
    let mut host = wlv_ctrl::trace::trace_robot(&bytes).unwrap();
    let sup = WlvSupervisorParams::from_params(&SupervisorParams {
        stand_up_s: 0.01,
        ..SupervisorParams::default()
    });
    unsafe {
        let (mut from_parts, mut from_trace) = (new_robot(), new_robot());
        // the motor loop's step: the command alone, the report read after it
        let mut command_only = new_robot();
        let wp = WlvParams::from_params(&p);
        let c = course();
        assert_eq!(
            wlv_robot_init(&mut *from_parts, &wp, &sup, &c, null_mut()),
            WLV_OK
        );
        assert_eq!(
            wlv_robot_init_trace(
                &mut *from_trace,
                bytes.as_ptr(),
                WLV_TRACE_HEADER_BYTES,
                null_mut()
            ),
            WLV_OK
        );
        assert_eq!(
            wlv_robot_init_trace(&mut *command_only, bytes.as_ptr(), bytes.len(), null_mut()),
            WLV_OK
        );
        let mut drove = false;
        for k in 0..n {
            let mut rec = WlvRobotInput::default();
            assert_eq!(
                wlv_trace_record(bytes.as_ptr(), bytes.len(), k, &mut rec),
                WLV_OK
            );
            let (mut a, mut b) = (WlvRobotOutput::default(), WlvRobotOutput::default());
            assert_eq!(wlv_robot_step(&mut *from_parts, &rec, &mut a), WLV_OK);
            assert_eq!(wlv_robot_step(&mut *from_trace, &rec, &mut b), WLV_OK);
            let want = WlvRobotOutput::from_output(host.step(&robot_input(k)));
            assert_eq!((a, b), (want, want), "record {k}");
            let (mut cmd, mut report) = (WlvCommand::default(), WlvRobotOutput::default());
            assert_eq!(
                wlv_robot_step_command(&mut *command_only, &rec, &mut cmd),
                WLV_OK
            );
            assert_eq!(wlv_robot_output(&*command_only, &mut report), WLV_OK);
            assert_eq!((cmd, report), (want.command, want), "record {k}");
            assert_eq!(a.has_guidance, u32::from(k >= 4), "record {k}");
            assert_eq!((a.has_pose, a.has_supervisor), (1, 1));
            drove |= a.guidance.speed_m_s > 0.0;
            if k == 3 {
                assert_eq!(a.supervisor.state, WLV_STATE_STAND_UP);
            }
        }
        assert!(drove, "guidance never drove");
        let mut out = WlvRobotOutput::default();
        assert_eq!(out.supervisor.state, WLV_STATE_PASSIVE);
        // without a supervisor or a course: the controller's answer alone
        let mut bare = new_robot();
        assert_eq!(
            wlv_robot_init(&mut *bare, &wp, null(), null(), null_mut()),
            WLV_OK
        );
        let mut plain = Controller::new(p).unwrap();
        let mut rec = WlvRobotInput::from_words(encode_robot_input(&robot_input(1)));
        assert_eq!(wlv_robot_step(&mut *bare, &rec, &mut out), WLV_OK);
        let r = robot_input(1);
        assert_eq!(
            out.command,
            WlvCommand::from_command(&plain.step(&r.sensors, &r.setpoint))
        );
        assert_eq!(
            (out.has_pose, out.has_guidance, out.has_supervisor),
            (0, 0, 0)
        );
        // refusals: an unknown request or fix flag, an uninitialised robot, NULLs
        rec.request = 5;
        assert_eq!(
            wlv_robot_step(&mut *bare, &rec, &mut out),
            WLV_ERR_PARAM_WORDS
        );
        rec.request = 0;
        rec.has_pose_fix = 2;
        assert_eq!(
            wlv_robot_step(&mut *bare, &rec, &mut out),
            WLV_ERR_PARAM_WORDS
        );
        rec.has_pose_fix = 0;
        let mut fresh = new_robot();
        assert_eq!(
            wlv_robot_step(&mut *fresh, &rec, &mut out),
            WLV_ERR_NOT_INITIALISED
        );
        assert_eq!(wlv_robot_step(null_mut(), &rec, &mut out), WLV_ERR_NULL);
        let mut cmd = WlvCommand::default();
        assert_eq!(
            wlv_robot_step_command(&mut *fresh, &rec, &mut cmd),
            WLV_ERR_NOT_INITIALISED
        );
        assert_eq!(
            wlv_robot_step_command(&mut *bare, &rec, null_mut()),
            WLV_ERR_NULL
        );
        assert_eq!(wlv_robot_output(&*fresh, &mut out), WLV_ERR_NOT_INITIALISED);
        assert_eq!(wlv_robot_output(null(), &mut out), WLV_ERR_NULL);
        // a course out of range: refused, naming the field
        let mut err = WlvError { message: [0; 128] };
        let message = |e: &WlvError| String::from_utf8_lossy(&e.message).into_owned();
        for (change, field, code) in [
            (
                (|c: &mut WlvCourse| c.waypoint_count = 1) as fn(&mut WlvCourse),
                "waypoint_count",
                WLV_ERR_PARAMS,
            ),
            (|c| c.waypoint_count = 65, "waypoint_count", WLV_ERR_PARAMS),
            (
                |c| c.waypoints_m[1] = [0.0, 0.0005],
                "within 1 mm",
                WLV_ERR_PARAMS,
            ),
            (|c| c.guidance.speed_m_s = -1.0, "speed_m_s", WLV_ERR_PARAMS),
            (|c| c.guidance.law = 2, "law", WLV_ERR_PARAM_WORDS),
            (|c| c.odometry.inertial = 2, "inertial", WLV_ERR_PARAM_WORDS),
            (|c| c.closed = 2, "closed", WLV_ERR_PARAM_WORDS),
        ] {
            let mut c = course();
            change(&mut c);
            assert_eq!(
                wlv_robot_init(&mut *fresh, &wp, null(), &c, &mut err),
                code,
                "{field}"
            );
            assert!(message(&err).contains(field), "{field}: {}", message(&err));
            assert_eq!(fresh.initialised, 0);
        }
        // the supervisor's and the controller's parameters out of range
        let mut bad_sup = sup;
        bad_sup.stand_up_s = -1.0;
        assert_eq!(
            wlv_robot_init(&mut *fresh, &wp, &bad_sup, null(), &mut err),
            WLV_ERR_PARAMS
        );
        assert!(message(&err).contains("stand_up_s"), "{}", message(&err));
        let bad = Params {
            ik_margin_rad: -1.0,
            ..p
        };
        let b = trace_header(0, &bad, None, None);
        assert_eq!(
            wlv_robot_init_trace(&mut *fresh, b.as_ptr(), b.len(), &mut err),
            WLV_ERR_PARAMS
        );
        assert!(message(&err).contains("ik_margin_rad"), "{}", message(&err));
        assert_eq!(
            wlv_robot_init_trace(&mut *fresh, b.as_ptr(), 20, &mut err),
            WLV_ERR_NOT_A_TRACE
        );
    }
}

/// The supervisor through the C ABI: each step the same command as wlv-ctrl's supervisor around
/// the controller (a stand-up requested at step 2), and the documented refusals.
#[test]
fn the_supervisor_answers_as_the_rust_supervisor_and_refuses_as_documented() {
    use wlv_ctrl::Supervisor;
    let p = Params::<f32>::default();
    let (rest, sp) = (rest(), Setpoint::standing(0.335f32));
    let params = SupervisorParams {
        stand_up_s: 0.01,
        ..SupervisorParams::default()
    };
    let mut host = Supervisor::new(params);
    let mut inner = Controller::new(p).unwrap();
    let new_sup = || {
        Box::new(WlvSupervisor {
            storage: [0; WLV_SUPERVISOR_WORDS],
            initialised: 0,
        })
    };
    unsafe {
        let mut c = controller();
        let wp = WlvParams::from_params(&p);
        assert_eq!(wlv_controller_init(&mut *c, &wp, null_mut()), WLV_OK);
        let mut s = new_sup();
        let wsp = WlvSupervisorParams::from_params(&params);
        assert_eq!(wlv_supervisor_init(&mut *s, &wsp, null_mut()), WLV_OK);
        let (ws, wsetpoint) = from_input_words(encode_input(&rest, &sp));
        let mut differs_from_bare = false;
        let mut bare = Controller::new(p).unwrap();
        for i in 0..30 {
            let (req, request) = if i == 2 {
                (WLV_REQUEST_STAND_UP, Request::StandUp)
            } else {
                (WLV_REQUEST_NONE, Request::None)
            };
            let mut cmd = WlvCommand::default();
            let rc = wlv_supervisor_step(&mut *s, &mut *c, &ws, &wsetpoint, req, &mut cmd);
            assert_eq!(rc, WLV_OK, "step {i}");
            let want = host.step(&mut inner, &p.vehicle(), &rest, &sp, request).0;
            assert_eq!(cmd, WlvCommand::from_command(&want), "step {i}");
            differs_from_bare |= encode_output(&want) != encode_output(&bare.step(&rest, &sp));
        }
        assert!(differs_from_bare, "the supervisor changed nothing");
        // refusals: an unknown request, an uninitialised supervisor, NULLs
        let (ws, wsp) = (WlvSensors::default(), WlvSetpoint::default());
        let mut cmd = WlvCommand::default();
        assert_eq!(
            wlv_supervisor_step(&mut *s, &mut *c, &ws, &wsp, 5, &mut cmd),
            WLV_ERR_PARAM_WORDS
        );
        let mut fresh = new_sup();
        assert_eq!(
            wlv_supervisor_step(&mut *fresh, &mut *c, &ws, &wsp, 0, &mut cmd),
            WLV_ERR_NOT_INITIALISED
        );
        assert_eq!(
            wlv_supervisor_step(null_mut(), &mut *c, &ws, &wsp, 0, &mut cmd),
            WLV_ERR_NULL
        );
        assert_eq!(wlv_supervisor_init_default(&mut *fresh), WLV_OK);
        assert_eq!(wlv_supervisor_init_default(null_mut()), WLV_ERR_NULL);
    }
}

/// The supervisor's parameters from C: the struct's names sit on the Rust fields, the defaults
/// are the Rust defaults, `wlv_supervisor_init` takes them (a changed stand-up time changes the
/// commands) and refuses one out of range naming it.
#[test]
fn supervisor_parameters_from_c() {
    use wlv_ctrl::{Request, Supervisor, SupervisorParams};
    unsafe {
        let mut p = WlvSupervisorParams::default();
        assert_eq!(wlv_supervisor_params_default(&mut p), WLV_OK);
        assert_eq!(p.to_params(), SupervisorParams::default());
        assert_eq!(wlv_supervisor_params_default(null_mut()), WLV_ERR_NULL);
        p.stand_up_s = 0.05;
        p.rejected_steps = 7;
        p.blend_s = 0.125;
        let r = p.to_params();
        assert_eq!(
            (r.stand_up_s, r.rejected_steps, r.blend_s),
            (0.05, 7, 0.125)
        );
        assert_eq!(WlvSupervisorParams::from_params(&r), p);

        let params = Params::<f32>::default();
        let rest = wlv_ctrl::sensors_at_rest(
            &[wlv_ctrl::wlv_kin::JointAngles::new(2.6, -2.1); 4],
            wlv_ctrl::wlv_kin::Attitude::default(),
            0.001f32,
        );
        let sp = Setpoint::standing(0.335f32);
        let mut c = controller();
        let wp = WlvParams::from_params(&params);
        assert_eq!(wlv_controller_init(&mut *c, &wp, null_mut()), WLV_OK);
        let mut s = Box::new(WlvSupervisor {
            storage: [0; WLV_SUPERVISOR_WORDS],
            initialised: 0,
        });
        assert_eq!(wlv_supervisor_init(&mut *s, &p, null_mut()), WLV_OK);
        let mut host = Supervisor::new(r);
        let mut inner = Controller::new(params).unwrap();
        let (ws, wsp) = from_input_words(encode_input(&rest, &sp));
        for k in 0..40 {
            let req = if k == 1 {
                WLV_REQUEST_STAND_UP
            } else {
                WLV_REQUEST_NONE
            };
            let mut cmd = WlvCommand::default();
            assert_eq!(
                wlv_supervisor_step(&mut *s, &mut *c, &ws, &wsp, req, &mut cmd),
                WLV_OK
            );
            let request = if k == 1 {
                Request::StandUp
            } else {
                Request::None
            };
            let want = host
                .step(&mut inner, &params.vehicle(), &rest, &sp, request)
                .0;
            assert_eq!(cmd, WlvCommand::from_command(&want), "step {k}");
        }
        // out of range: refused, naming the field
        p.stand_up_s = -1.0;
        let mut err = WlvError { message: [0; 128] };
        assert_eq!(wlv_supervisor_init(&mut *s, &p, &mut err), WLV_ERR_PARAMS);
        assert_eq!(s.initialised, 0);
        let msg = String::from_utf8_lossy(&err.message);
        assert!(msg.contains("stand_up_s"), "{msg}");
        assert_eq!(
            wlv_supervisor_init(&mut *s, null(), null_mut()),
            WLV_ERR_NULL
        );
    }
}
