//! The controller's inputs and outputs as 32-bit words, exactly (f32 as its bits): one layout
//! shared by the simulation's controller-I/O log, `wlv replay`, and the firmware that replays a
//! recorded trace on the MCU, so that all three compare bit for bit.

use crate::{Command, HeightReference, Sensors, Setpoint};

/// Words of one input record: the sensors (36) and the set point (8).
pub const INPUT_WORDS: usize = 44;
/// Words of one output record: 12 torques, the status flags (6) and the 12 time totals.
pub const OUTPUT_WORDS: usize = 30;
/// Names of the output words, for reports.
pub const OUTPUT_NAMES: [&str; OUTPUT_WORDS] = [
    "fl_hip_nm",
    "fl_knee_nm",
    "fl_wheel_nm",
    "fr_hip_nm",
    "fr_knee_nm",
    "fr_wheel_nm",
    "rl_hip_nm",
    "rl_knee_nm",
    "rl_wheel_nm",
    "rr_hip_nm",
    "rr_knee_nm",
    "rr_wheel_nm",
    "torque_limited",
    "speed_limited",
    "ik_clamped",
    "posture_limited",
    "input_rejected",
    "rejected_steps",
    "fl_hip_over_s",
    "fl_knee_over_s",
    "fl_wheel_over_s",
    "fr_hip_over_s",
    "fr_knee_over_s",
    "fr_wheel_over_s",
    "rl_hip_over_s",
    "rl_knee_over_s",
    "rl_wheel_over_s",
    "rr_hip_over_s",
    "rr_knee_over_s",
    "rr_wheel_over_s",
];

/// Whether output word `i` holds an f32 (else an integer or a flag).
pub const fn output_is_f32(i: usize) -> bool {
    i < 12 || i >= 18
}

/// The 4-byte magic at the start of a trace file.
pub const TRACE_MAGIC: [u8; 4] = *b"WLVT";
/// Trace file layout version.
pub const TRACE_VERSION: u32 = 2;
/// Bytes of a trace file's header: magic, version, words per record, record count (u32 LE).
pub const TRACE_HEADER_BYTES: usize = 16;

/// Whether input word `i` holds an f32 (the others: `has_velocity` 12, `has_height` 14, the
/// height reference 39 and `yaw_control` 43, as 0 or 1).
pub const fn input_is_f32(i: usize) -> bool {
    i < INPUT_WORDS && i != 12 && i != 14 && i != 39 && i != 43
}

/// One control step's input as words.
pub fn encode_input(s: &Sensors<f32>, sp: &Setpoint<f32>) -> [u32; INPUT_WORDS] {
    let i = &s.imu;
    let mut w = [0u32; INPUT_WORDS];
    let mut slots = w.iter_mut();
    let mut put = |v: u32| {
        if let Some(slot) = slots.next() {
            *slot = v;
        }
    };
    for v in [
        i.attitude.roll_rad,
        i.attitude.pitch_rad,
        i.attitude.yaw_rad,
        i.angular_velocity_rad_s.x,
        i.angular_velocity_rad_s.y,
        i.angular_velocity_rad_s.z,
        i.linear_acceleration_m_s2.x,
        i.linear_acceleration_m_s2.y,
        i.linear_acceleration_m_s2.z,
        i.velocity_m_s.x,
        i.velocity_m_s.y,
        i.velocity_m_s.z,
    ] {
        put(v.to_bits());
    }
    put(u32::from(i.has_velocity));
    put(i.height_m.to_bits());
    put(u32::from(i.has_height));
    for l in &s.legs {
        for v in [
            l.hip_rad,
            l.hip_rad_s,
            l.knee_rad,
            l.knee_rad_s,
            l.wheel_rad_s,
        ] {
            put(v.to_bits());
        }
    }
    put(s.dt_s.to_bits());
    put(sp.roll_rad.to_bits());
    put(sp.pitch_rad.to_bits());
    put(sp.height_m.to_bits());
    put(match sp.height_reference {
        HeightReference::Ground => 0,
        HeightReference::World => 1,
    });
    put(sp.wheel_speed_rad_s.to_bits());
    put(sp.speed_m_s.to_bits());
    put(sp.yaw_rate_rad_s.to_bits());
    put(u32::from(sp.yaw_control));
    w
}

/// The input back from its words.
pub fn decode_input(w: &[u32; INPUT_WORDS]) -> (Sensors<f32>, Setpoint<f32>) {
    let mut it = w.iter().copied();
    let mut next = || it.next().unwrap_or(0);
    let mut f = || f32::from_bits(next());
    let mut s = Sensors::<f32>::default();
    let i = &mut s.imu;
    i.attitude.roll_rad = f();
    i.attitude.pitch_rad = f();
    i.attitude.yaw_rad = f();
    i.angular_velocity_rad_s.x = f();
    i.angular_velocity_rad_s.y = f();
    i.angular_velocity_rad_s.z = f();
    i.linear_acceleration_m_s2.x = f();
    i.linear_acceleration_m_s2.y = f();
    i.linear_acceleration_m_s2.z = f();
    i.velocity_m_s.x = f();
    i.velocity_m_s.y = f();
    i.velocity_m_s.z = f();
    i.has_velocity = f().to_bits() != 0;
    i.height_m = f();
    i.has_height = f().to_bits() != 0;
    for l in &mut s.legs {
        l.hip_rad = f();
        l.hip_rad_s = f();
        l.knee_rad = f();
        l.knee_rad_s = f();
        l.wheel_rad_s = f();
    }
    s.dt_s = f();
    let sp = Setpoint {
        roll_rad: f(),
        pitch_rad: f(),
        height_m: f(),
        height_reference: if f().to_bits() == 1 {
            HeightReference::World
        } else {
            HeightReference::Ground
        },
        wheel_speed_rad_s: f(),
        speed_m_s: f(),
        yaw_rate_rad_s: f(),
        yaw_control: f().to_bits() != 0,
    };
    (s, sp)
}

/// One control step's output as words.
pub fn encode_output(c: &Command<f32>) -> [u32; OUTPUT_WORDS] {
    let mut w = [0u32; OUTPUT_WORDS];
    let st = &c.status;
    let words = c
        .torques()
        .into_iter()
        .map(f32::to_bits)
        .chain([
            u32::from(st.torque_limited),
            u32::from(st.speed_limited),
            u32::from(st.ik_clamped),
            u32::from(st.posture_limited),
            u32::from(st.input_rejected),
            st.rejected_steps,
        ])
        .chain(st.time_over_continuous_s.into_iter().map(f32::to_bits));
    for (slot, v) in w.iter_mut().zip(words) {
        *slot = v;
    }
    w
}

/// The header of a trace file of `count` input records.
pub fn trace_header(count: u32) -> [u8; TRACE_HEADER_BYTES] {
    let mut h = [0u8; TRACE_HEADER_BYTES];
    let fields = [
        u32::from_le_bytes(TRACE_MAGIC),
        TRACE_VERSION,
        INPUT_WORDS as u32,
        count,
    ];
    for (chunk, v) in h.chunks_exact_mut(4).zip(fields) {
        chunk.copy_from_slice(&v.to_le_bytes());
    }
    h
}

/// A trace file's records, or `None` if the bytes are not a trace of this layout.
pub fn trace_records(bytes: &[u8]) -> Option<impl Iterator<Item = [u32; INPUT_WORDS]> + '_> {
    let word = |i: usize| -> Option<u32> {
        let b: [u8; 4] = bytes.get(4 * i..4 * i + 4)?.try_into().ok()?;
        Some(u32::from_le_bytes(b))
    };
    if bytes.get(0..4)? != TRACE_MAGIC
        || word(1)? != TRACE_VERSION
        || word(2)? != INPUT_WORDS as u32
    {
        return None;
    }
    let count = word(3)? as usize;
    let body = bytes.get(TRACE_HEADER_BYTES..)?;
    if body.len() != count * INPUT_WORDS * 4 {
        return None;
    }
    Some(body.chunks_exact(INPUT_WORDS * 4).map(|rec| {
        let mut w = [0u32; INPUT_WORDS];
        for (slot, b) in w.iter_mut().zip(rec.chunks_exact(4)) {
            *slot = u32::from_le_bytes(b.try_into().unwrap_or([0; 4]));
        }
        w
    }))
}
