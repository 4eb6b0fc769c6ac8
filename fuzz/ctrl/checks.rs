//! What the controller's fuzz targets check, shared with `tests/fuzz_corpus.rs`, which runs
//! every file of their corpora through the same checks in `cargo test`.

use wlv_ctrl::trace::{
    decode_input, decode_robot_input, input_is_f32, trace_params, trace_records, trace_robot,
    INPUT_WORDS,
};
use wlv_ctrl::{AttitudeSource, Controller, Mode, Params};

/// The controller on any input words: the first byte picks the mode and the attitude source,
/// the rest are the input words of up to 16 steps. The torques are finite and within the
/// motor limits, and the input is rejected exactly when a word the controller reads is not
/// finite (or dt <= 0).
pub fn controller(data: &[u8]) {
    let Some((&pick, rest)) = data.split_first() else {
        return;
    };
    let params = Params::<f32> {
        mode: Mode::ALL[usize::from(pick & 0x7f) % Mode::ALL.len()],
        attitude_source: if pick & 0x80 != 0 {
            AttitudeSource::Ahrs
        } else {
            AttitudeSource::Imu
        },
        ..Params::default()
    };
    let peaks = (
        params.joint_motor.peak_torque_nm,
        params.wheel_motor.peak_torque_nm,
    );
    let mut c = Controller::new(params).expect("the defaults are valid");
    for step in rest.chunks_exact(4 * INPUT_WORDS).take(16) {
        let mut w = [0u32; INPUT_WORDS];
        for (word, b) in w.iter_mut().zip(step.chunks_exact(4)) {
            *word = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
        }
        let (s, sp) = decode_input(&w);
        let used = |i: usize| {
            input_is_f32(i)
                && (!(9..12).contains(&i) || s.imu.has_velocity)
                && (i != 13 || s.imu.has_height)
        };
        let bad =
            (0..INPUT_WORDS).any(|i| used(i) && !f32::from_bits(w[i]).is_finite()) || s.dt_s <= 0.0;
        let cmd = c.step(&s, &sp);
        assert_eq!(cmd.status.input_rejected, bad, "{w:?}");
        within_limits(&cmd.torques(), peaks);
    }
}

/// Any bytes as a controller-I/O trace file: its header and records are read or refused, never
/// a panic; a header it accepts builds the robot's software (controller, supervisor if the
/// trace has one, course if it has one) or is refused by its checks, and that software's
/// torques over the trace's valid records (up to 64) are finite and within the motor limits
/// its parameters state.
pub fn trace(data: &[u8]) {
    let records = trace_records(data).map(|r| r.take(64).collect::<Vec<_>>());
    let Some(params) = trace_params(data) else {
        return;
    };
    let peaks = (
        params.joint_motor.peak_torque_nm,
        params.wheel_motor.peak_torque_nm,
    );
    let Ok(mut robot) = trace_robot(data) else {
        return;
    };
    for w in records.unwrap_or_default() {
        if let Some(input) = decode_robot_input(&w) {
            within_limits(&robot.step(&input).command.torques(), peaks);
        }
    }
}

/// Each of the twelve torques finite and within its motor's peak (every third is a wheel's).
fn within_limits(torques: &[f32; 12], (joint_peak, wheel_peak): (f32, f32)) {
    for (i, t) in torques.iter().enumerate() {
        let peak = if i % 3 == 2 { wheel_peak } else { joint_peak };
        assert!(t.is_finite() && t.abs() <= peak, "motor {i}: {t}");
    }
}
