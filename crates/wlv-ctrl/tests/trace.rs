//! The word layout of the robot's inputs and outputs round-trips exactly.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use wlv_ctrl::trace::{
    decode_input, encode_input, encode_output, encode_robot_input, trace_header, trace_records,
    INPUT_WORDS, OUTPUT_WORDS, ROBOT_INPUT_WORDS,
};
use wlv_ctrl::{Controller, HeightReference, Params, RobotInput, Sensors, Setpoint};

fn sensors(v: &[f32], flags: (bool, bool)) -> Sensors<f32> {
    let mut s = Sensors::<f32>::default();
    let mut it = v.iter().copied();
    let mut f = || it.next().unwrap();
    let i = &mut s.imu;
    i.attitude.roll_rad = f();
    i.attitude.pitch_rad = f();
    i.attitude.yaw_rad = f();
    i.angular_velocity_rad_s.x = f();
    i.linear_acceleration_m_s2.z = f();
    i.velocity_m_s.y = f();
    i.height_m = f();
    (i.has_velocity, i.has_height) = flags;
    for l in &mut s.legs {
        l.hip_rad = f();
        l.knee_rad_s = f();
        l.wheel_rad_s = f();
    }
    s.dt_s = f();
    s
}

proptest! {
    #[test]
    fn inputs_round_trip_bit_for_bit(v in prop::collection::vec(any::<f32>(), 20), flags in any::<(bool, bool)>(), world in any::<bool>(), steer in any::<bool>(), sp in prop::collection::vec(any::<f32>(), 6)) {
        let s = sensors(&v, flags);
        let setpoint = Setpoint {
            roll_rad: sp[0], pitch_rad: sp[1], height_m: sp[2],
            height_reference: if world { HeightReference::World } else { HeightReference::Ground },
            wheel_speed_rad_s: sp[3], speed_m_s: sp[4], yaw_rate_rad_s: sp[5], yaw_control: steer,
        };
        let w = encode_input(&s, &setpoint);
        let (s2, sp2) = decode_input(&w);
        // compare as words: NaN payloads included
        prop_assert_eq!(encode_input(&s2, &sp2), w);
        prop_assert_eq!(s2.imu.has_velocity, flags.0);
        prop_assert_eq!(sp2.height_reference, setpoint.height_reference);
        prop_assert_eq!(sp2.yaw_control, steer);
    }
}

#[test]
fn a_trace_file_round_trips_and_foreign_bytes_are_refused() {
    let s = wlv_ctrl::sensors_at_rest(
        &[wlv_kin::JointAngles::new(2.6, -2.1); 4],
        wlv_kin::Attitude::default(),
        0.001f32,
    );
    let sp = Setpoint::standing(0.335f32);
    let input = RobotInput {
        sensors: s,
        setpoint: sp,
        ..RobotInput::default()
    };
    let rec = encode_robot_input(&input);
    let mut bytes = trace_header(3, &Params::default(), None, None).to_vec();
    for _ in 0..3 {
        bytes.extend(rec.iter().flat_map(|w| w.to_le_bytes()));
    }
    let back: Vec<[u32; ROBOT_INPUT_WORDS]> = trace_records(&bytes).unwrap().collect();
    assert_eq!(back, vec![rec; 3]);
    // the layout as documented, written word by word (not by `trace_header`): the six header
    // words (magic, file version, record version, words per record, count, parameter words),
    // the parameters, the supervisor and course sections (all zero: neither), then the records:
    // the controller's input words (sensors, set point), then the request (0: none) and the
    // pose fix (0: none, and three zeros)
    let params = wlv_ctrl::trace::encode_params(&Params::default());
    let mut by_hand: Vec<u32> = vec![
        u32::from_le_bytes(*b"WLVT"),
        wlv_ctrl::trace::TRACE_FILE_VERSION,
        wlv_ctrl::trace::TRACE_VERSION,
        ROBOT_INPUT_WORDS as u32,
        3,
        params.len() as u32,
    ];
    by_hand.extend(params);
    by_hand.extend([0u32; wlv_ctrl::trace::SUPERVISOR_WORDS]);
    by_hand.extend([0u32; wlv_ctrl::trace::COURSE_WORDS]);
    let controller_input = encode_input(&s, &sp);
    assert_eq!(rec[..INPUT_WORDS], controller_input[..]);
    assert_eq!(rec[INPUT_WORDS..], [0u32; 5]);
    for _ in 0..3 {
        by_hand.extend(rec);
    }
    let by_hand: Vec<u8> = by_hand.iter().flat_map(|w| w.to_le_bytes()).collect();
    assert_eq!(by_hand, bytes, "the documented layout");
    assert!(
        trace_records(&bytes[..bytes.len() - 1]).is_none(),
        "truncated"
    );
    let mut foreign = bytes.clone();
    foreign[0] = b'X';
    assert!(trace_records(&foreign).is_none(), "bad magic");
    // outputs: torques first, as f32 bits
    let mut c = Controller::new(Params::<f32>::default()).unwrap();
    let cmd = c.step(&s, &sp);
    let out = encode_output(&cmd);
    assert_eq!(out.len(), OUTPUT_WORDS);
    assert_eq!(f32::from_bits(out[1]), cmd.legs[0].knee_nm);
    assert_eq!(out[12], u32::from(cmd.status.torque_limited));
}

/// A NaN or an infinity in any one input word (every f32 of the layout, one at a time, with the
/// optional velocity and height fields switched on so that they count) is rejected: the status
/// says so, every torque is finite and within its motor, the wheels coast and the joints hold
/// the last valid torques.
#[test]
fn a_non_finite_value_in_any_input_word_is_rejected() {
    use wlv_ctrl::trace::input_is_f32;
    use wlv_kin::{Attitude, LegId, VehicleGeometry};
    let g = VehicleGeometry::<f32>::default();
    let mut s = wlv_ctrl::sensors_at_rest(
        &LegId::ALL.map(|l| g.default_angles(l)),
        Attitude::default(),
        0.001,
    );
    s.imu.has_velocity = true;
    s.imu.has_height = true;
    s.imu.height_m = 0.435;
    let sp = Setpoint::standing(0.335);
    let good = encode_input(&s, &sp);
    let mut checked = 0;
    for i in (0..INPUT_WORDS).filter(|&i| input_is_f32(i)) {
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            let mut c = Controller::new(Params::<f32>::default()).unwrap();
            let (s0, sp0) = decode_input(&good);
            let valid = c.step(&s0, &sp0);
            assert!(!valid.status.input_rejected, "the base record is valid");
            let mut words = good;
            words[i] = bad.to_bits();
            let (s1, sp1) = decode_input(&words);
            let cmd = c.step(&s1, &sp1);
            assert!(cmd.status.input_rejected, "word {i} = {bad} accepted");
            for (l, held) in cmd.legs.iter().zip(valid.legs.iter()) {
                assert!(l.hip_nm.is_finite() && l.knee_nm.is_finite() && l.wheel_nm.is_finite());
                assert!(l.hip_nm.abs() <= 150.0 && l.knee_nm.abs() <= 150.0);
                assert_eq!(l.wheel_nm, 0.0, "word {i}: the wheels coast");
                assert_eq!(
                    (l.hip_nm, l.knee_nm),
                    (held.hip_nm, held.knee_nm),
                    "word {i}"
                );
            }
            checked += 1;
        }
    }
    // 44 words less the four flags, three values each
    assert_eq!(checked, 40 * 3);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// What a fuzzer would try: any bit pattern in every input word (NaN, infinities, denormals,
    /// huge values, flags that are not 0 or 1), in every mode, with the AHRS and the steering on
    /// or off, for several steps: the torques are always finite and within the motor limits,
    /// and the input is rejected exactly when a word the controller reads is not finite (or
    /// dt <= 0).
    #[test]
    fn any_input_words_give_finite_limited_torques(
        words in prop::collection::vec(
            prop_oneof![any::<u32>(), (-1e3f32..1e3).prop_map(f32::to_bits), Just(0u32)],
            INPUT_WORDS,
        ),
        mode in 0usize..6,
        ahrs in any::<bool>(),
        steps in 1usize..5,
    ) {
        use wlv_ctrl::{AttitudeSource, Mode};
        let params = Params::<f32> {
            mode: Mode::ALL[mode],
            attitude_source: if ahrs { AttitudeSource::Ahrs } else { AttitudeSource::Imu },
            ..Params::default()
        };
        let mut c = Controller::new(params).unwrap();
        let mut w = [0u32; INPUT_WORDS];
        w.copy_from_slice(&words);
        let (s, sp) = decode_input(&w);
        // the fields the controller reads: every float but the unused velocity / height
        let used = |i: usize| wlv_ctrl::trace::input_is_f32(i)
            && (!(9..12).contains(&i) || s.imu.has_velocity)
            && (i != 13 || s.imu.has_height);
        let bad = (0..INPUT_WORDS).any(|i| used(i) && !f32::from_bits(w[i]).is_finite())
            || s.dt_s <= 0.0;
        for _ in 0..steps {
            let cmd = c.step(&s, &sp);
            prop_assert_eq!(cmd.status.input_rejected, bad);
            for (i, t) in cmd.torques().iter().enumerate() {
                let peak = if i % 3 == 2 { 27.0 } else { 150.0 };
                prop_assert!(t.is_finite() && t.abs() <= peak, "motor {}: {}", i, t);
            }
        }
    }

    /// Any bytes are a trace or refused, never a panic; a truncated or extended trace is
    /// refused.
    #[test]
    fn any_bytes_are_a_trace_or_refused(bytes in prop::collection::vec(any::<u8>(), 0..600), cut in 0usize..400) {
        let _ = wlv_ctrl::trace::trace_params(&bytes);
        if let Some(r) = trace_records(&bytes) { let _ = r.count(); }
        let mut good = trace_header(1, &Params::default(), None, None).to_vec();
        good.extend(std::iter::repeat_n(0u8, ROBOT_INPUT_WORDS * 4));
        let cut = cut.min(good.len() - 1);
        prop_assert!(trace_records(&good[..cut]).is_none());
        let mut longer = good.clone();
        longer.push(0);
        prop_assert!(trace_records(&longer).is_none());
    }
}
