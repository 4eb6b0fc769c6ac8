use super::*;
use crate::guidance::{Guidance, GuidanceParams, OdometryTuning, Path};
use crate::{sensors_at_rest, SupervisorState};

fn plan() -> CoursePlan<f32> {
    let path = Path::new(&[[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]], true).unwrap();
    let params = GuidanceParams {
        laps: 2,
        speed_m_s: 0.8,
        ..GuidanceParams::default()
    };
    CoursePlan {
        guidance: Guidance::new(path, params).unwrap(),
        odometry: OdometryTuning {
            bias_walk: 0.002,
            ..OdometryTuning::default()
        },
        start_pose: Pose2 {
            x_m: 0.0,
            y_m: 0.0,
            yaw_rad: 0.0,
        },
        start_step: 7,
    }
}

fn supervisor() -> SupervisorParams<f32> {
    SupervisorParams {
        stand_up_s: 0.01,
        rejected_steps: 7,
        blend_s: 0.005,
        ..SupervisorParams::default()
    }
}

/// Standing at rest, level, with the wheels turning slowly (so dead reckoning moves).
fn input(k: u32) -> RobotInput<f32> {
    let g = Params::<f32>::default().geometry;
    let mut sensors = sensors_at_rest(
        &[
            g.front_default,
            g.front_default,
            g.rear_default,
            g.rear_default,
        ],
        wlv_kin::Attitude::default(),
        0.001,
    );
    for l in &mut sensors.legs {
        l.wheel_rad_s = 2.0;
    }
    sensors.imu.angular_velocity_rad_s.z = 1e-3 * (k % 5) as f32;
    RobotInput {
        sensors,
        setpoint: Setpoint::standing(0.335),
        request: if k == 2 {
            Request::StandUp
        } else {
            Request::None
        },
        pose_fix: (k % 3 == 0).then_some(Pose2 {
            x_m: 0.01 * k as f32,
            y_m: -0.5,
            yaw_rad: 0.25,
        }),
    }
}

#[test]
fn the_sections_sit_after_the_parameters_in_the_documented_sizes() {
    assert_eq!(SUPERVISOR_WORDS, 23);
    assert_eq!(COURSE_WORDS, 159);
    assert_eq!(ROBOT_INPUT_WORDS, 49);
    assert_eq!(TRACE_HEADER_BYTES, 24 + 4 * (76 + 23 + 159));
    let params = Params::<f32> {
        ik_margin_rad: 0.03,
        ..Params::default()
    };
    let mut bytes = trace_header(2, &params, Some(&supervisor()), Some(&plan())).to_vec();
    for k in 0..2 {
        bytes.extend(
            encode_robot_input(&input(k))
                .iter()
                .flat_map(|w| w.to_le_bytes()),
        );
    }
    assert_eq!(trace_params(&bytes), Some(params));
    assert_eq!(trace_supervisor(&bytes), Some(Some(supervisor())));
    let course = trace_course(&bytes).flatten().unwrap();
    assert_eq!(encode_course(Some(&course)), encode_course(Some(&plan())));
    assert_eq!(trace_records(&bytes).map(Iterator::count), Some(2));
    assert_eq!(trace_record(&bytes, 1), Some(input(1)));
    assert_eq!(trace_record(&bytes, 2), None);
    // a header alone is enough to build the software (the firmware reads records one by one)
    assert!(trace_robot(&bytes[..TRACE_HEADER_BYTES]).is_ok());
    let bare = trace_header(1, &params, None, None);
    assert_eq!(trace_supervisor(&bare), Some(None));
    assert_eq!(trace_course(&bare).map(|c| c.is_none()), Some(true));
}

#[test]
fn a_robot_input_round_trips_and_bad_words_are_refused() {
    for k in 0..6 {
        let i = input(k);
        assert_eq!(decode_robot_input(&encode_robot_input(&i)), Some(i), "{k}");
    }
    let w = encode_robot_input(&input(0));
    let request_at = SENSOR_WORDS + SETPOINT_WORDS;
    for (at, bad) in [(request_at, 5), (request_at + 1, 2)] {
        let mut b = w;
        b[at] = bad;
        assert_eq!(decode_robot_input(&b), None, "word {at} = {bad} accepted");
    }
    // the controller's input is the sensors' words then the set point's, as before
    let i = input(4);
    let c = encode_input(&i.sensors, &i.setpoint);
    assert_eq!(c[..SENSOR_WORDS], encode_robot_input(&i)[..SENSOR_WORDS]);
    assert_eq!(decode_input(&c), (i.sensors, i.setpoint));
}

#[test]
fn the_supervisor_and_course_sections_refuse_bad_words() {
    let s = encode_supervisor(Some(&supervisor()));
    assert_eq!(decode_supervisor(&s), Some(Some(supervisor())));
    assert_eq!(decode_supervisor(&encode_supervisor(None)), Some(None));
    let mut bad = s;
    bad[0] = 2;
    assert_eq!(decode_supervisor(&bad), None);

    let c = encode_course(Some(&plan()));
    assert_eq!(
        decode_course(&encode_course(None)).map(|c| c.is_none()),
        Some(true)
    );
    // the flag, the count (65 waypoints), closed, a repeated waypoint (the second as the
    // first), a law, a refused speed (guidance's first parameter)
    let params_at = 3 + 2 * crate::guidance::MAX_WAYPOINTS;
    for (at, bad) in [
        (0, 2),
        (1, 65),
        (2, 2),
        (5, 0),
        (params_at + 7, 2),
        (params_at, (-1.0f32).to_bits()),
    ] {
        let mut b = c;
        b[at] = bad;
        if at == 5 {
            b[6] = 0;
        }
        assert!(decode_course(&b).is_none(), "word {at} = {bad} accepted");
    }
}

/// The trace's software is the software built by hand: the same commands and reports, step
/// for step, with the supervisor standing up and guidance driving from its start step.
#[test]
fn the_trace_robot_is_the_robot_of_its_header() {
    let params = Params::<f32>::default();
    let bytes = trace_header(0, &params, Some(&supervisor()), Some(&plan()));
    let mut traced = trace_robot(&bytes).unwrap();
    let mut by_hand = Robot::new(params)
        .unwrap()
        .supervised(supervisor())
        .unwrap()
        .driving(plan());
    let mut drove = false;
    for k in 0..40 {
        let want = *by_hand.step(&input(k));
        assert_eq!(*traced.step(&input(k)), want, "step {k}");
        drove |= want.report.guidance.is_some_and(|g| g.speed_m_s > 0.0);
        assert_eq!(want.report.guidance.is_some(), k >= 7, "step {k}");
    }
    assert!(drove, "guidance never asked for speed");
    let state = traced.output().report.supervisor.map(|r| r.state);
    assert_eq!(state, Some(SupervisorState::Drive));
    // invalid parameters are refused with the field
    let bad = Params::<f32> {
        ik_margin_rad: -1.0,
        ..params
    };
    let header = trace_header(0, &bad, None, None);
    assert!(matches!(trace_robot(&header), Err(TraceError::Refused(_))));
    assert_eq!(
        trace_robot(&header[..20]).err(),
        Some(TraceError::NotATrace)
    );
}

#[test]
fn requests_have_words_and_unknown_words_are_refused() {
    for r in [
        Request::None,
        Request::StandUp,
        Request::SitDown,
        Request::Stop,
        Request::Reset,
    ] {
        assert_eq!(request_from_word(request_word(r)), Some(r));
    }
    assert_eq!(request_from_word(5), None);
}
