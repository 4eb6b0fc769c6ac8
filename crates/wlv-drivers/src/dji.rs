//! DJI's C620 speed controller (RoboMaster M3508 motor), as its user guide gives the CAN
//! protocol (1 Mbit/s, standard frames):
//!
//! - Command: identifier `0x200` carries the currents of controllers 1 to 4, `0x1FF` of 5 to
//!   8, two bytes each, big-endian signed, -16384 to 16384 for -20 A to 20 A.
//! - Feedback, from controller `n` at 1 kHz: identifier `0x200 + n`; the rotor's angle
//!   (0 to 8191 for one turn), its speed (rpm), its torque current (the command's scale), all
//!   big-endian, then the motor's temperature (deg C).
//!
//! The M3508's gearbox is 3591/187 (about 19.2:1) and its torque constant 0.3 N m/A at the
//! gearbox's output ([`M3508_TORQUE_CONSTANT_NM_A`]): a joint's torque becomes a current with
//! [`crate::joints`].

use crate::{saturate, CanFrame};

/// The command frame of controllers 1 to 4.
pub const GROUP_1_4: u16 = 0x200;
/// The command frame of controllers 5 to 8.
pub const GROUP_5_8: u16 = 0x1FF;
/// The feedback identifier of controller 1 (then 2 ... 8 up to 0x208).
pub const FEEDBACK_BASE: u16 = 0x200;
/// The C620's largest current, A.
pub const MAX_CURRENT_A: f32 = 20.0;
/// [`MAX_CURRENT_A`]'s integer.
pub const MAX_CURRENT_RAW: i16 = 16384;
/// Rotor angle counts a turn.
pub const ANGLE_COUNTS: u16 = 8192;
/// The M3508's gear ratio, motor turns per output turn.
pub const M3508_GEAR_RATIO: f32 = 3591.0 / 187.0;
/// The M3508's torque constant at the gearbox's output, N m/A.
pub const M3508_TORQUE_CONSTANT_NM_A: f32 = 0.3;

/// A current, A, as the command's integer (saturated to +-20 A; the flag says whether it was).
pub fn current_to_raw(current_a: f32) -> (i16, bool) {
    let (c, limited) = saturate(current_a, -MAX_CURRENT_A, MAX_CURRENT_A);
    let raw = c * f32::from(MAX_CURRENT_RAW) / MAX_CURRENT_A;
    // (within +-16384 after the saturation: the cast cannot wrap; rounded to the nearest)
    let raw = if raw >= 0.0 { raw + 0.5 } else { raw - 0.5 } as i16;
    (raw, limited)
}

/// The command's integer as a current, A.
pub fn raw_to_current(raw: i16) -> f32 {
    f32::from(raw) * MAX_CURRENT_A / f32::from(MAX_CURRENT_RAW)
}

/// The command frame of a group (`GROUP_1_4` or `GROUP_5_8`): four controllers' currents,
/// A; the flag says whether any was saturated. `None` for another identifier.
pub fn group_command(group: u16, currents_a: [f32; 4]) -> Option<(CanFrame, bool)> {
    if group != GROUP_1_4 && group != GROUP_5_8 {
        return None;
    }
    let mut data = [0u8; 8];
    let mut any = false;
    for (pair, c) in data.chunks_exact_mut(2).zip(currents_a) {
        let (raw, limited) = current_to_raw(c);
        pair.copy_from_slice(&raw.to_be_bytes());
        any |= limited;
    }
    Some((CanFrame::new(group, &data), any))
}

/// The four currents of a command frame, A (for tests and emulators).
pub fn decode_group_command(f: &CanFrame) -> Option<[f32; 4]> {
    let b: [u8; 8] = f.bytes().try_into().ok()?;
    if f.id != GROUP_1_4 && f.id != GROUP_5_8 {
        return None;
    }
    let mut out = [0.0f32; 4];
    for (c, pair) in out.iter_mut().zip(b.chunks_exact(2)) {
        *c = raw_to_current(i16::from_be_bytes([pair[0], pair[1]]));
    }
    Some(out)
}

/// One controller's feedback.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Feedback {
    /// The controller's id, 1 to 8.
    pub esc_id: u8,
    /// The rotor's angle within its turn, rad, `[0, 2 pi)`.
    pub rotor_angle_rad: f32,
    /// The rotor's speed, rad/s.
    pub rotor_speed_rad_s: f32,
    /// The torque current, A.
    pub current_a: f32,
    /// The motor's temperature, deg C.
    pub temperature_c: u8,
}

impl Feedback {
    /// The feedback of a frame; `None` for an identifier outside 0x201 to 0x208 or fewer than
    /// 7 bytes.
    pub fn decode(f: &CanFrame) -> Option<Self> {
        let esc_id = f.id.checked_sub(FEEDBACK_BASE)?;
        if !(1..=8).contains(&esc_id) || f.remote {
            return None;
        }
        let b = f.bytes();
        let angle = u16::from_be_bytes([*b.first()?, *b.get(1)?]) % ANGLE_COUNTS;
        let rpm = i16::from_be_bytes([*b.get(2)?, *b.get(3)?]);
        let current = i16::from_be_bytes([*b.get(4)?, *b.get(5)?]);
        Some(Self {
            esc_id: esc_id as u8,
            rotor_angle_rad: f32::from(angle) * core::f32::consts::TAU / f32::from(ANGLE_COUNTS),
            rotor_speed_rad_s: f32::from(rpm) * core::f32::consts::TAU / 60.0,
            current_a: raw_to_current(current),
            temperature_c: *b.get(6)?,
        })
    }

    /// Its frame (what a controller sends: for tests and emulators): the angle wrapped into a
    /// turn, the speed rounded to whole rpm and the current to the command's integer, both
    /// saturated.
    pub fn encode(&self) -> CanFrame {
        let turn = self.rotor_angle_rad / core::f32::consts::TAU;
        let frac = turn - (turn as i64) as f32;
        let frac = if frac < 0.0 { frac + 1.0 } else { frac };
        let counts = ((frac * f32::from(ANGLE_COUNTS)) as u16) % ANGLE_COUNTS;
        let rpm = self.rotor_speed_rad_s * 60.0 / core::f32::consts::TAU;
        let (rpm, _) = saturate(rpm, f32::from(i16::MIN), f32::from(i16::MAX));
        let rpm = if rpm >= 0.0 { rpm + 0.5 } else { rpm - 0.5 } as i16;
        let (current, _) = current_to_raw(self.current_a);
        let [a0, a1] = counts.to_be_bytes();
        let [s0, s1] = rpm.to_be_bytes();
        let [c0, c1] = current.to_be_bytes();
        CanFrame::new(
            FEEDBACK_BASE + u16::from(self.esc_id),
            &[a0, a1, s0, s1, c0, c1, self.temperature_c, 0],
        )
    }
}
