//! The wire formats against their manufacturers' documented layouts and examples, and by
//! property: every encode/decode round trip within one step of its integers, every value
//! beyond a range saturated to it (and said), the joints' maps inverse to each other.

use proptest::prelude::*;
use wlv_ctrl::{Command, LegTorques, Sensors};
use wlv_drivers::joints::{JointMap, Motors};
use wlv_drivers::mit::{self, MitCommand, MitRanges, MitReply};
use wlv_drivers::{dji, odrive, CanFrame};

/// ODrive's own example (its CAN protocol page): node 0x01, command 0x0C is identifier
/// 0x2C. The others follow its table: Set Input Vel (0x0D) of node 1 is 0x2D, its data two
/// little-endian IEEE floats; the heartbeat's error word and state byte.
#[test]
fn odrive_frames_are_the_documented_ones() {
    assert_eq!(odrive::arbitration_id(0x01, 0x0C), Some(0x2C));
    let f = odrive::set_input_vel(1, -2.5, 0.25).unwrap();
    assert_eq!(f.id, 0x2D);
    assert_eq!(f.bytes(), [0x00, 0x00, 0x20, 0xC0, 0x00, 0x00, 0x80, 0x3E]);
    let f = odrive::set_input_torque(3, 1.0).unwrap();
    assert_eq!(
        (f.id, f.bytes()),
        (3 << 5 | 0x0E, &[0x00, 0x00, 0x80, 0x3F][..])
    );
    let f = odrive::set_axis_state(0, odrive::AXIS_STATE_CLOSED_LOOP).unwrap();
    assert_eq!((f.id, f.bytes()), (0x07, &[8, 0, 0, 0][..]));
    let hb = CanFrame::new(0x21, &[0x01, 0x00, 0x00, 0x80, 0x08, 0x00, 0x01, 0x00]);
    assert_eq!(
        odrive::Heartbeat::decode(&hb),
        Some(odrive::Heartbeat {
            node: 1,
            axis_error: 0x8000_0001,
            axis_state: 8
        })
    );
    // not a heartbeat, or too short: refused
    assert_eq!(
        odrive::Heartbeat::decode(&CanFrame::new(0x29, &[0; 8])),
        None
    );
    assert_eq!(
        odrive::Heartbeat::decode(&CanFrame::new(0x21, &[0; 4])),
        None
    );
    let rq = odrive::request(2, odrive::GET_ENCODER_ESTIMATES).unwrap();
    assert!(rq.remote && rq.id == 0x49 && rq.len == 8);
    assert_eq!(odrive::arbitration_id(0x40, 0x01), None);
    assert_eq!(odrive::arbitration_id(0x01, 0x20), None);
}

/// The MIT protocol's special frames, and the command at the middle of every range (the
/// firmware's `float_to_uint`, truncating): position 0 is 0x7FFF, velocity 0x7FF, both
/// gains 0, torque 0x7FF.
#[test]
fn mit_frames_are_the_documented_ones() {
    assert_eq!(mit::ENTER_MOTOR_MODE[7], 0xFC);
    assert_eq!(mit::EXIT_MOTOR_MODE[7], 0xFD);
    assert_eq!(mit::ZERO_POSITION[7], 0xFE);
    assert!(mit::ENTER_MOTOR_MODE[..7].iter().all(|&b| b == 0xFF));
    let (bytes, sat) = MitCommand::default().encode(&MitRanges::MINI_CHEETAH);
    assert_eq!(bytes, [0x7F, 0xFF, 0x7F, 0xF0, 0x00, 0x00, 0x07, 0xFF]);
    assert!(!sat);
    // every field at its top: all ones
    let r = MitRanges::MINI_CHEETAH;
    let top = MitCommand {
        position_rad: r.p_max,
        velocity_rad_s: r.v_max,
        kp: r.kp_max,
        kd: r.kd_max,
        torque_nm: r.t_max,
    };
    assert_eq!(top.encode(&r), ([0xFF; 8], false));
    // a reply: id 1, position 0x8000, velocity 0x800, torque 0x000 (the bottom)
    let reply = MitReply::decode(&[1, 0x80, 0x00, 0x80, 0x00, 0x00], &r).unwrap();
    assert_eq!(reply.id, 1);
    assert!((reply.torque_nm + r.t_max).abs() < 1e-6, "{reply:?}");
    assert!(reply.position_rad > 0.0 && reply.position_rad < mit::quantum(25.0, 16));
    assert_eq!(MitReply::decode(&[1, 2, 3], &r), None);
}

/// The C620's layout: 20 A is 16384 (0x4000) big-endian in controller 1's slot of 0x200, -20 A
/// in controller 6's (the second of 0x1FF) 0xC000; a feedback frame of 0x201: angle 4096 of
/// 8192 (half a turn), 1000 rpm, no current, 40 deg C.
#[test]
fn dji_frames_are_the_documented_ones() {
    let (f, sat) = dji::group_command(dji::GROUP_1_4, [20.0, 0.0, 0.0, 0.0]).unwrap();
    assert_eq!(
        (f.id, f.bytes(), sat),
        (0x200, &[0x40, 0, 0, 0, 0, 0, 0, 0][..], false)
    );
    let (f, _) = dji::group_command(dji::GROUP_5_8, [0.0, -20.0, 0.0, 0.0]).unwrap();
    assert_eq!(
        (f.id, f.bytes()),
        (0x1FF, &[0, 0, 0xC0, 0x00, 0, 0, 0, 0][..])
    );
    let (_, sat) = dji::group_command(dji::GROUP_1_4, [25.0, 0.0, 0.0, 0.0]).unwrap();
    assert!(sat, "25 A is beyond the C620's 20 A");
    assert!(dji::group_command(0x210, [0.0; 4]).is_none());
    let fb = dji::Feedback::decode(&CanFrame::new(
        0x201,
        &[0x10, 0x00, 0x03, 0xE8, 0, 0, 40, 0],
    ))
    .unwrap();
    assert_eq!((fb.esc_id, fb.temperature_c), (1, 40));
    assert!(
        (fb.rotor_angle_rad - core::f32::consts::PI).abs() < 1e-6,
        "{fb:?}"
    );
    assert!((fb.rotor_speed_rad_s - 1000.0 * core::f32::consts::TAU / 60.0).abs() < 1e-3);
    assert_eq!(fb.current_a, 0.0);
    assert!(dji::Feedback::decode(&CanFrame::new(0x209, &[0; 8])).is_none());
    assert!(dji::Feedback::decode(&CanFrame::new(0x200, &[0; 8])).is_none());
    assert!(dji::Feedback::decode(&CanFrame::new(0x202, &[0; 5])).is_none());
}

fn ranges() -> impl Strategy<Value = MitRanges> {
    (
        1.0f32..100.0,
        1.0f32..200.0,
        1.0f32..1000.0,
        0.1f32..10.0,
        1.0f32..100.0,
    )
        .prop_map(|(p_max, v_max, kp_max, kd_max, t_max)| MitRanges {
            p_max,
            v_max,
            kp_max,
            kd_max,
            t_max,
        })
}

proptest! {
    /// Inside its ranges a command comes back within one step of each field's integers
    /// (plus f32 rounding), unsaturated; beyond them it comes back at the range's end,
    /// saturated.
    #[test]
    fn mit_commands_round_trip_and_saturate(
        r in ranges(),
        f in proptest::array::uniform5(-1.5f32..1.5),
    ) {
        let c = MitCommand {
            position_rad: f[0] * r.p_max,
            velocity_rad_s: f[1] * r.v_max,
            kp: (f[2] + 1.5) / 3.0 * 1.5 * r.kp_max,
            kd: (f[3] + 1.5) / 3.0 * 1.5 * r.kd_max,
            torque_nm: f[4] * r.t_max,
        };
        let (bytes, sat) = c.encode(&r);
        let back = MitCommand::decode(&bytes, &r);
        let fields = [
            (c.position_rad, back.position_rad, -r.p_max, r.p_max, 16),
            (c.velocity_rad_s, back.velocity_rad_s, -r.v_max, r.v_max, 12),
            (c.kp, back.kp, 0.0, r.kp_max, 12),
            (c.kd, back.kd, 0.0, r.kd_max, 12),
            (c.torque_nm, back.torque_nm, -r.t_max, r.t_max, 12),
        ];
        let mut outside = false;
        for (want, got, lo, hi, bits) in fields {
            let q = mit::quantum(hi - lo, bits);
            let clamped = want.clamp(lo, hi);
            outside |= want != clamped;
            prop_assert!(
                got <= clamped + 1e-4 * (hi - lo) && got >= clamped - q - 1e-4 * (hi - lo),
                "{want} came back {got} ({lo}..{hi}, step {q})"
            );
        }
        prop_assert_eq!(sat, outside);
    }

    /// A reply comes back within one step too, its id exactly.
    #[test]
    fn mit_replies_round_trip(r in ranges(), id: u8, f in proptest::array::uniform3(-1.0f32..1.0)) {
        let reply = MitReply {
            id,
            position_rad: f[0] * r.p_max,
            velocity_rad_s: f[1] * r.v_max,
            torque_nm: f[2] * r.t_max,
        };
        let back = MitReply::decode(&reply.encode(&r), &r).unwrap();
        prop_assert_eq!(back.id, id);
        for (want, got, span, bits) in [
            (reply.position_rad, back.position_rad, 2.0 * r.p_max, 16),
            (reply.velocity_rad_s, back.velocity_rad_s, 2.0 * r.v_max, 12),
            (reply.torque_nm, back.torque_nm, 2.0 * r.t_max, 12),
        ] {
            let q = mit::quantum(span, bits);
            prop_assert!(got <= want + 1e-4 * span && got >= want - q - 1e-4 * span, "{want} -> {got}");
        }
    }

    /// ODrive: every node and command is its identifier and back; the estimates exactly.
    #[test]
    fn odrive_ids_and_estimates_round_trip(node in 0u8..=0x3F, cmd in 0u8..=0x1F, p: f32, v: f32) {
        let id = odrive::arbitration_id(node, cmd).unwrap();
        prop_assert!(id <= 0x7FF);
        prop_assert_eq!(odrive::split_id(id), (node, cmd));
        let e = odrive::EncoderEstimates { node, position_turns: p, velocity_turns_s: v };
        let back = odrive::EncoderEstimates::decode(&e.encode().unwrap()).unwrap();
        prop_assert_eq!(back.node, node);
        prop_assert_eq!(back.position_turns.to_bits(), p.to_bits());
        prop_assert_eq!(back.velocity_turns_s.to_bits(), v.to_bits());
    }

    /// DJI: a current within +-20 A comes back within half a step (rounded); beyond, at the
    /// limit, saturated. Feedback: the angle within a count (wrapped into the turn), the speed
    /// within half an rpm, the temperature exactly.
    #[test]
    fn dji_round_trips(i in -30.0f32..30.0, id in 1u8..=8, angle in -20.0f32..20.0,
                       rpm in -9000.0f32..9000.0, temp: u8) {
        let (raw, sat) = dji::current_to_raw(i);
        let back = dji::raw_to_current(raw);
        let step = dji::MAX_CURRENT_A / f32::from(dji::MAX_CURRENT_RAW);
        prop_assert_eq!(sat, i.abs() > dji::MAX_CURRENT_A);
        prop_assert!((back - i.clamp(-20.0, 20.0)).abs() <= 0.5 * step + 1e-5);
        let fb = dji::Feedback {
            esc_id: id,
            rotor_angle_rad: angle,
            rotor_speed_rad_s: rpm * core::f32::consts::TAU / 60.0,
            current_a: i.clamp(-20.0, 20.0),
            temperature_c: temp,
        };
        let f = fb.encode();
        prop_assert_eq!(f.id, 0x200 + u16::from(id));
        let back = dji::Feedback::decode(&f).unwrap();
        let tau = core::f32::consts::TAU;
        let wrapped = angle.rem_euclid(tau);
        let d = (back.rotor_angle_rad - wrapped).rem_euclid(tau);
        let count = tau / 8192.0;
        // (a count's truncation, either side of the turn's wrap)
        prop_assert!(d.min(tau - d) <= count + 1e-4, "{angle} -> {}", back.rotor_angle_rad);
        let back_rpm = back.rotor_speed_rad_s * 60.0 / tau;
        prop_assert!((back_rpm - rpm).abs() <= 0.5 + 1e-3 * rpm.abs(), "{rpm} -> {back_rpm}");
        prop_assert_eq!(back.temperature_c, temp);
    }

    /// A joint's map and its inverse: angles and torques both ways; the power at the motor is
    /// the power at the joint (a lossless gearbox).
    #[test]
    fn joint_maps_invert(ratio in 0.1f32..50.0, reversed: bool, zero in -3.0f32..3.0,
                         angle in -3.0f32..3.0, torque in -100.0f32..100.0, speed in -50.0f32..50.0) {
        let j = JointMap { gear_ratio: ratio, reversed, zero_offset_rad: zero };
        prop_assert!(j.is_valid());
        let back = j.joint_angle(j.motor_angle(angle));
        prop_assert!((back - angle).abs() <= 1e-4 * (1.0 + angle.abs() + zero.abs()));
        let t = j.joint_torque(j.motor_torque(torque));
        prop_assert!((t - torque).abs() <= 1e-5 * torque.abs().max(1.0));
        let motor_speed = speed * ratio * if reversed { -1.0 } else { 1.0 };
        let p_joint = torque * j.joint_speed(motor_speed);
        let p_motor = j.motor_torque(torque) * motor_speed;
        prop_assert!((p_joint - p_motor).abs() <= 1e-3 * p_joint.abs().max(1.0));
    }
}

fn command() -> Command<f32> {
    let mut c = Command::default();
    for (k, leg) in c.legs.iter_mut().enumerate() {
        let k = k as f32;
        *leg = LegTorques {
            hip_nm: 10.0 + k,
            knee_nm: -20.0 - k,
            wheel_nm: 0.5 * (k - 1.5),
        };
    }
    c
}

/// The twelve motors at once: a command's torques reach each motor through its map (a 6:1
/// knee, a reversed hip) in MIT frames and ODrive frames, and come back as the joint's; the
/// C620 frames put each current in its controller's slot; a motor's reading lands in its
/// joint's field of the sensors.
#[test]
fn a_whole_command_and_its_feedback_go_through_the_maps() {
    let mut joints = [JointMap::default(); 12];
    for leg in 0..4 {
        joints[3 * leg] = JointMap {
            reversed: true,
            ..JointMap::default()
        };
        joints[3 * leg + 1] = JointMap {
            gear_ratio: 6.0,
            ..JointMap::default()
        };
    }
    let ids: [u8; 12] = core::array::from_fn(|k| k as u8 + 1);
    let motors = Motors { joints, ids };
    let c = command();
    let r = [MitRanges::MINI_CHEETAH; 12];
    let (frames, limited) = motors.mit_frames(&c, &r);
    assert_eq!(limited, 0);
    for (k, (f, want)) in frames.iter().zip(c.torques()).enumerate() {
        assert_eq!(f.id, k as u16 + 1);
        let bytes: [u8; 8] = f.bytes().try_into().unwrap();
        let motor = MitCommand::decode(&bytes, &r[k]).torque_nm;
        let joint = motors.joints[k].joint_torque(motor);
        let q = mit::quantum(36.0, 12) * motors.joints[k].gear_ratio;
        assert!((joint - want).abs() <= q, "motor {k}: {joint} for {want}");
        if k % 3 == 0 {
            assert!(
                motor * want < 0.0,
                "motor {k}: a reversed hip turns the other way"
            );
        }
    }
    // 150 N m at a 1:1 hip is beyond the mini-cheetah's 18 N m: saturated and said
    let mut big = c;
    big.legs[2].hip_nm = 150.0;
    assert_eq!(motors.mit_frames(&big, &r).1, 1 << 6);
    let od = motors.odrive_frames(&c).unwrap();
    for (k, f) in od.iter().enumerate() {
        let (node, cmd) = odrive::split_id(f.id);
        assert_eq!((node, cmd), (k as u8 + 1, odrive::SET_INPUT_TORQUE));
        let t = f32::from_le_bytes(f.bytes().try_into().unwrap());
        assert_eq!(t, motors.joints[k].motor_torque(c.torques()[k]));
    }
    // the wheels on one bus, controllers 1-4 (FL, FR, RL, RR), through the M3508's 0.3 N m/A
    let mut wheels = motors;
    for leg in 0..4 {
        wheels.ids[3 * leg + 2] = leg as u8 + 1;
    }
    let bus = (0..4).fold(0u16, |b, leg| b | 1 << (3 * leg + 2));
    let (dji_frames, _) = wheels.dji_frames(&c, bus);
    let currents = dji::decode_group_command(&dji_frames[0]).unwrap();
    for leg in 0..4 {
        let want = c.legs[leg].wheel_nm / dji::M3508_TORQUE_CONSTANT_NM_A;
        assert!((currents[leg] - want).abs() < 2e-3, "{currents:?}");
    }
    assert_eq!(dji::decode_group_command(&dji_frames[1]).unwrap(), [0.0; 4]);
    // feedback: the RL knee (motor 7) reads 1.2 rad and 6 rad/s at its motor, 6:1
    let mut s = Sensors::<f32>::default();
    assert!(motors.apply(&mut s, 7, 1.2, 6.0));
    assert!((s.legs[2].knee_rad - 0.2).abs() < 1e-6 && (s.legs[2].knee_rad_s - 1.0).abs() < 1e-6);
    assert!(motors.apply(&mut s, 11, 0.0, -3.0));
    assert_eq!(s.legs[3].wheel_rad_s, -3.0);
    assert!(!motors.apply(&mut s, 12, 0.0, 0.0));
    assert_eq!(motors.motor_of(8), Some(7));
}
