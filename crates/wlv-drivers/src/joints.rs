//! Between wlv-ctrl's joints and the motors' shafts: each joint's gear ratio, direction and
//! zero offset, and the twelve motors' command or feedback at once.
//!
//! wlv-ctrl's joint angles and torques are at the joint (the thesis's conventions: the hip's
//! t1, the knee's t2, the wheel rolling forward positive). A motor turns `gear_ratio` times
//! for one joint turn, possibly the other way (`reversed`), and reads zero at some joint
//! angle (`zero_offset_rad`, the joint's angle when the motor reads 0):
//!
//! - `joint angle = zero_offset + sign x motor angle / gear_ratio`
//! - `joint speed = sign x motor speed / gear_ratio`
//! - `motor torque = sign x joint torque / gear_ratio` (a lossless gearbox)
//!
//! The motors' own units (turns for ODrive, counts for DJI) are their modules'.

use crate::{dji, mit, odrive, CanFrame};
use wlv_ctrl::{Command, LegSensors, Sensors};

/// One joint's mechanics, between its motor and wlv-ctrl.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JointMap {
    /// Motor turns per joint turn (1: direct drive); positive.
    pub gear_ratio: f32,
    /// The motor turns the other way from the joint.
    pub reversed: bool,
    /// The joint's angle when the motor reads zero, rad.
    pub zero_offset_rad: f32,
}

impl Default for JointMap {
    fn default() -> Self {
        Self {
            gear_ratio: 1.0,
            reversed: false,
            zero_offset_rad: 0.0,
        }
    }
}

impl JointMap {
    fn sign(&self) -> f32 {
        if self.reversed {
            -1.0
        } else {
            1.0
        }
    }

    /// Whether the ratio is finite and positive and the offset finite.
    pub fn is_valid(&self) -> bool {
        self.gear_ratio.is_finite() && self.gear_ratio > 0.0 && self.zero_offset_rad.is_finite()
    }

    /// The motor's torque for a joint torque, N m.
    pub fn motor_torque(&self, joint_nm: f32) -> f32 {
        self.sign() * joint_nm / self.gear_ratio
    }

    /// The joint's torque of a motor torque, N m.
    pub fn joint_torque(&self, motor_nm: f32) -> f32 {
        self.sign() * motor_nm * self.gear_ratio
    }

    /// The joint's angle of the motor's, rad.
    pub fn joint_angle(&self, motor_rad: f32) -> f32 {
        self.zero_offset_rad + self.sign() * motor_rad / self.gear_ratio
    }

    /// The motor's angle for a joint angle, rad.
    pub fn motor_angle(&self, joint_rad: f32) -> f32 {
        self.sign() * (joint_rad - self.zero_offset_rad) * self.gear_ratio
    }

    /// The joint's speed of the motor's, rad/s.
    pub fn joint_speed(&self, motor_rad_s: f32) -> f32 {
        self.sign() * motor_rad_s / self.gear_ratio
    }
}

/// The twelve motors in wlv-ctrl's `motor_index` order (`3 x leg + joint`: FL, FR, RL, RR;
/// hip, knee, wheel): their mechanics and their CAN ids.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Motors {
    /// Each joint's mechanics.
    pub joints: [JointMap; 12],
    /// Each motor's id on the bus (MIT: the frame's identifier; ODrive: the node id; DJI: the
    /// controller's id, 1 to 8, per bus).
    pub ids: [u8; 12],
}

impl Motors {
    /// The motors' torques for a command, N m, each at its shaft.
    pub fn motor_torques(&self, command: &Command<f32>) -> [f32; 12] {
        let mut out = [0.0f32; 12];
        for ((slot, t), j) in out.iter_mut().zip(command.torques()).zip(&self.joints) {
            *slot = j.motor_torque(t);
        }
        out
    }

    /// MIT-mode frames, one a motor, torque alone (`kp = kd = 0`), each motor's ranges given;
    /// the bits of the motors whose torque was saturated to their range (`motor_index`).
    pub fn mit_frames(
        &self,
        command: &Command<f32>,
        ranges: &[mit::MitRanges; 12],
    ) -> ([CanFrame; 12], u16) {
        let mut frames = [CanFrame::default(); 12];
        let mut limited = 0u16;
        let torques = self.motor_torques(command);
        let each = frames.iter_mut().zip(torques).zip(ranges).zip(self.ids);
        for (k, (((f, t), r), id)) in each.enumerate() {
            let (bytes, sat) = mit::MitCommand::torque(t).encode(r);
            *f = CanFrame::new(u16::from(id), &bytes);
            if sat {
                limited |= 1 << k;
            }
        }
        (frames, limited)
    }

    /// ODrive Set Input Torque frames, one a motor; `None` if an id is past ODrive's 0x3F.
    pub fn odrive_frames(&self, command: &Command<f32>) -> Option<[CanFrame; 12]> {
        let mut frames = [CanFrame::default(); 12];
        for ((f, t), id) in frames
            .iter_mut()
            .zip(self.motor_torques(command))
            .zip(self.ids)
        {
            *f = odrive::set_input_torque(id, t)?;
        }
        Some(frames)
    }

    /// The currents of C620-driven motors, A, at the M3508's torque constant (at the
    /// gearbox's output, so the joint map's ratio is the gearing after it), by controller id
    /// 1 to 8 in the two group frames of one bus; the motors of `on_bus` only (a bus has eight
    /// controllers at most: twelve motors need two buses). The bits of the motors saturated.
    pub fn dji_frames(&self, command: &Command<f32>, on_bus: u16) -> ([CanFrame; 2], u16) {
        let mut currents = [[0.0f32; 4]; 2];
        let torques = self.motor_torques(command);
        for (k, (t, id)) in torques.iter().zip(self.ids).enumerate() {
            if on_bus & (1 << k) == 0 || !(1..=8).contains(&id) {
                continue;
            }
            let slot = usize::from(id - 1);
            if let Some(c) = currents.get_mut(slot / 4).and_then(|g| g.get_mut(slot % 4)) {
                *c = t / dji::M3508_TORQUE_CONSTANT_NM_A;
            }
        }
        let mut limited = 0u16;
        for (k, t) in torques.iter().enumerate() {
            let (_, sat) = dji::current_to_raw(t / dji::M3508_TORQUE_CONSTANT_NM_A);
            if sat && on_bus & (1 << k) != 0 {
                limited |= 1 << k;
            }
        }
        let group = |g: u16, c: [f32; 4]| dji::group_command(g, c).map(|(f, _)| f);
        let frames = [
            group(dji::GROUP_1_4, currents[0]).unwrap_or_default(),
            group(dji::GROUP_5_8, currents[1]).unwrap_or_default(),
        ];
        (frames, limited)
    }

    /// A motor's reading into the sensors: its shaft's angle and speed, rad and rad/s, as the
    /// joint's (a wheel's angle is not read: wlv-ctrl needs its speed only). `false` for a
    /// `motor_index` past 11.
    pub fn apply(
        &self,
        sensors: &mut Sensors<f32>,
        motor: usize,
        angle_rad: f32,
        speed_rad_s: f32,
    ) -> bool {
        let (Some(leg), Some(j)) = (sensors.legs.get_mut(motor / 3), self.joints.get(motor)) else {
            return false;
        };
        let (angle, speed) = (j.joint_angle(angle_rad), j.joint_speed(speed_rad_s));
        let LegSensors {
            hip_rad,
            hip_rad_s,
            knee_rad,
            knee_rad_s,
            wheel_rad_s,
        } = leg;
        match motor % 3 {
            0 => (*hip_rad, *hip_rad_s) = (angle, speed),
            1 => (*knee_rad, *knee_rad_s) = (angle, speed),
            _ => *wheel_rad_s = speed,
        }
        true
    }

    /// The motor of a reply: the index whose id it is, in `motor_index` order.
    pub fn motor_of(&self, id: u8) -> Option<usize> {
        self.ids.iter().position(|&i| i == id)
    }
}
