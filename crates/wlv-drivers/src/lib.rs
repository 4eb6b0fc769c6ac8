//! Real motors' wire formats for the robot's software: what goes on the CAN bus for
//! [`wlv_ctrl::Command`]'s twelve torques, and how the motors' feedback becomes
//! [`wlv_ctrl::Sensors`]' encoder readings.
//!
//! - [`mit`]: the MIT mini-cheetah motor controller's 8-byte command and 6-byte reply (Ben
//!   Katz's firmware; CubeMars AK-series "MIT mode"), ranges configurable per motor.
//! - [`odrive`]: ODrive's CANSimple (`node_id << 5 | command`): set torque, set velocity, the
//!   encoder estimates, the heartbeat.
//! - [`dji`]: DJI's C620 speed controller for the M3508: the group current frame (0x200,
//!   0x1FF) and the feedback frames (0x201 ...).
//! - [`joints`]: each joint's gear ratio, direction and zero offset between the motor's shaft
//!   and wlv-ctrl's joint angle, and the whole command or feedback of the twelve motors at once.
//! - [`imu`]: the readings the stack needs of an IMU (a trait on embedded-hal 1.0), the chip's
//!   axes mapped onto the body's, and Bosch's BMI088 behind it.
//!
//! `no_std`, no allocation, no panic path: a value out of a format's range is saturated to
//! it (and reported), a frame of another length or identifier is refused (`None`).

#![no_std]

pub mod dji;
pub mod imu;
pub mod joints;
pub mod mit;
pub mod odrive;

/// A classic CAN data frame: an 11-bit identifier, up to 8 bytes.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct CanFrame {
    /// The standard (11-bit) identifier.
    pub id: u16,
    /// The data length, 0 to 8.
    pub len: u8,
    /// The data (the first `len` bytes).
    pub data: [u8; 8],
    /// A remote (RTR) frame: a request, no data.
    pub remote: bool,
}

impl CanFrame {
    /// A data frame of these bytes (at most 8 are taken).
    pub fn new(id: u16, bytes: &[u8]) -> Self {
        let mut data = [0u8; 8];
        let len = bytes.len().min(8);
        for (slot, b) in data.iter_mut().zip(bytes) {
            *slot = *b;
        }
        Self {
            id: id & 0x7FF,
            len: len as u8,
            data,
            remote: false,
        }
    }

    /// The frame's data bytes.
    pub fn bytes(&self) -> &[u8] {
        self.data.get(..usize::from(self.len.min(8))).unwrap_or(&[])
    }
}

/// `x` clamped into `[lo, hi]`, and whether it had to be (NaN becomes `lo`, clamped).
pub(crate) fn saturate(x: f32, lo: f32, hi: f32) -> (f32, bool) {
    if x >= lo && x <= hi {
        (x, false)
    } else if x > hi {
        (hi, true)
    } else {
        (lo, true)
    }
}
