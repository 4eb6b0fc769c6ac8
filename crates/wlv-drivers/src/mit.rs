//! The MIT mini-cheetah motor controller's CAN protocol (Ben Katz's firmware; CubeMars'
//! AK-series in "MIT mode"): an 8-byte command of position (16 bits), velocity, position
//! gain, velocity gain and feed-forward torque (12 bits each), each mapped linearly from its
//! range onto its integers, and a 6-byte reply of the motor's id, position (16 bits),
//! velocity and torque (12 bits).
//!
//! The motor's law is `torque = kp (p_set - p) + kd (v_set - v) + t_ff`. wlv-ctrl computes the
//! torque itself, so [`MitCommand::torque`] sends `kp = kd = 0` and the torque alone.
//!
//! Byte layout (big-endian fields packed across bytes), command: `p[15:8] p[7:0] v[11:4]
//! v[3:0]|kp[11:8] kp[7:0] kd[11:4] kd[3:0]|t[11:8] t[7:0]`; reply: `id p[15:8] p[7:0]
//! v[11:4] v[3:0]|t[11:8] t[7:0]`. The special frames ([`ENTER_MOTOR_MODE`] ...) are the
//! documented `FF FF FF FF FF FF FF FC/FD/FE`.

use crate::saturate;

/// Enter motor mode (the motor starts obeying commands).
pub const ENTER_MOTOR_MODE: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFC];
/// Exit motor mode (the motor goes limp).
pub const EXIT_MOTOR_MODE: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFD];
/// Make the present position zero.
pub const ZERO_POSITION: [u8; 8] = [0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF, 0xFE];

/// Each field's range, as the motor's firmware is configured (they differ between motor
/// models and firmware versions: read them from the motor's manual).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MitRanges {
    /// Position, rad: `[-p_max, p_max]`.
    pub p_max: f32,
    /// Velocity, rad/s: `[-v_max, v_max]`.
    pub v_max: f32,
    /// Position gain, N m/rad: `[0, kp_max]`.
    pub kp_max: f32,
    /// Velocity gain, N m s/rad: `[0, kd_max]`.
    pub kd_max: f32,
    /// Torque, N m: `[-t_max, t_max]`.
    pub t_max: f32,
}

impl MitRanges {
    /// The mini-cheetah's own firmware: 12.5 rad, 65 rad/s, 500 and 5, 18 N m.
    pub const MINI_CHEETAH: Self = Self {
        p_max: 12.5,
        v_max: 65.0,
        kp_max: 500.0,
        kd_max: 5.0,
        t_max: 18.0,
    };
    /// CubeMars AK80-6 in MIT mode: 12.5 rad, 76 rad/s, 500 and 5, 12 N m.
    pub const AK80_6: Self = Self {
        p_max: 12.5,
        v_max: 76.0,
        kp_max: 500.0,
        kd_max: 5.0,
        t_max: 12.0,
    };

    /// Whether every range is finite and positive.
    pub fn is_valid(&self) -> bool {
        [self.p_max, self.v_max, self.kp_max, self.kd_max, self.t_max]
            .iter()
            .all(|r| r.is_finite() && *r > 0.0)
    }
}

/// `x` in `[lo, hi]` onto `0 ..= 2^bits - 1` (truncated, as the firmware's `float_to_uint`).
fn to_uint(x: f32, lo: f32, hi: f32, bits: u32) -> u32 {
    let top = ((1u32 << bits) - 1) as f32;
    let u = (x - lo) * top / (hi - lo);
    // (NaN and anything below 0 become 0, anything above the top the top)
    if u >= top {
        top as u32
    } else if u >= 0.0 {
        u as u32
    } else {
        0
    }
}

/// The inverse: `u` onto `[lo, hi]`.
fn to_float(u: u32, lo: f32, hi: f32, bits: u32) -> f32 {
    let top = ((1u32 << bits) - 1) as f32;
    u as f32 * (hi - lo) / top + lo
}

/// One command to one motor.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MitCommand {
    /// Position set point, rad.
    pub position_rad: f32,
    /// Velocity set point, rad/s.
    pub velocity_rad_s: f32,
    /// Position gain, N m/rad.
    pub kp: f32,
    /// Velocity gain, N m s/rad.
    pub kd: f32,
    /// Feed-forward torque, N m.
    pub torque_nm: f32,
}

impl MitCommand {
    /// A torque alone (the gains zero): what wlv-ctrl's command is to this motor.
    pub fn torque(torque_nm: f32) -> Self {
        Self {
            torque_nm,
            ..Self::default()
        }
    }

    /// The 8 bytes, each field saturated to its range; the flag says whether any was.
    pub fn encode(&self, r: &MitRanges) -> ([u8; 8], bool) {
        let (p, sp) = saturate(self.position_rad, -r.p_max, r.p_max);
        let (v, sv) = saturate(self.velocity_rad_s, -r.v_max, r.v_max);
        let (kp, skp) = saturate(self.kp, 0.0, r.kp_max);
        let (kd, skd) = saturate(self.kd, 0.0, r.kd_max);
        let (t, st) = saturate(self.torque_nm, -r.t_max, r.t_max);
        let p = to_uint(p, -r.p_max, r.p_max, 16);
        let v = to_uint(v, -r.v_max, r.v_max, 12);
        let kp = to_uint(kp, 0.0, r.kp_max, 12);
        let kd = to_uint(kd, 0.0, r.kd_max, 12);
        let t = to_uint(t, -r.t_max, r.t_max, 12);
        let bytes = [
            (p >> 8) as u8,
            p as u8,
            (v >> 4) as u8,
            (((v & 0xF) << 4) | (kp >> 8)) as u8,
            kp as u8,
            (kd >> 4) as u8,
            (((kd & 0xF) << 4) | (t >> 8)) as u8,
            t as u8,
        ];
        (bytes, sp || sv || skp || skd || st)
    }

    /// The command of 8 bytes (what a motor reads: for tests and emulators).
    pub fn decode(b: &[u8; 8], r: &MitRanges) -> Self {
        let b = b.map(u32::from);
        let p = (b[0] << 8) | b[1];
        let v = (b[2] << 4) | (b[3] >> 4);
        let kp = ((b[3] & 0xF) << 8) | b[4];
        let kd = (b[5] << 4) | (b[6] >> 4);
        let t = ((b[6] & 0xF) << 8) | b[7];
        Self {
            position_rad: to_float(p, -r.p_max, r.p_max, 16),
            velocity_rad_s: to_float(v, -r.v_max, r.v_max, 12),
            kp: to_float(kp, 0.0, r.kp_max, 12),
            kd: to_float(kd, 0.0, r.kd_max, 12),
            torque_nm: to_float(t, -r.t_max, r.t_max, 12),
        }
    }
}

/// A motor's reply: where it is, how fast, what torque.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MitReply {
    /// The motor's CAN id.
    pub id: u8,
    /// Position, rad.
    pub position_rad: f32,
    /// Velocity, rad/s.
    pub velocity_rad_s: f32,
    /// Torque (from its current), N m.
    pub torque_nm: f32,
}

impl MitReply {
    /// The reply of its bytes; `None` unless there are 6 (or more: the first 6 are read).
    pub fn decode(bytes: &[u8], r: &MitRanges) -> Option<Self> {
        let b: [u8; 6] = bytes.get(..6)?.try_into().ok()?;
        let b = b.map(u32::from);
        let p = (b[1] << 8) | b[2];
        let v = (b[3] << 4) | (b[4] >> 4);
        let t = ((b[4] & 0xF) << 8) | b[5];
        Some(Self {
            id: b[0] as u8,
            position_rad: to_float(p, -r.p_max, r.p_max, 16),
            velocity_rad_s: to_float(v, -r.v_max, r.v_max, 12),
            torque_nm: to_float(t, -r.t_max, r.t_max, 12),
        })
    }

    /// Its 6 bytes (what a motor sends: for tests and emulators), saturated to the ranges.
    pub fn encode(&self, r: &MitRanges) -> [u8; 6] {
        let p = to_uint(self.position_rad, -r.p_max, r.p_max, 16);
        let v = to_uint(self.velocity_rad_s, -r.v_max, r.v_max, 12);
        let t = to_uint(self.torque_nm, -r.t_max, r.t_max, 12);
        [
            self.id,
            (p >> 8) as u8,
            p as u8,
            (v >> 4) as u8,
            (((v & 0xF) << 4) | (t >> 8)) as u8,
            t as u8,
        ]
    }
}

/// One step of a field's integers in its range (`bits` 1 to 31): the most a round trip can
/// lose.
pub fn quantum(range_width: f32, bits: u32) -> f32 {
    let steps = 1u32.checked_shl(bits).unwrap_or(0).wrapping_sub(1);
    range_width / steps as f32
}
