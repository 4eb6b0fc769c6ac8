//! The controller's boundary: what it reads ([`Sensors`]), what it is asked ([`Setpoint`]) and
//! what it answers ([`Command`]). The same plain-data types on the robot and in the simulation.

use wlv_kin::{Attitude, JointAngles, LegId, LegLinks, Mat2, Real, Vec2, Vec3};

/// The inertial measurement unit, mounted on the body at its centre of mass.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Imu<T: Real> {
    /// Roll, pitch, yaw of the body (`world_from_body = Rz Ry Rx`), rad.
    pub attitude: Attitude<T>,
    /// Angular velocity in the body frame, rad/s.
    pub angular_velocity_rad_s: Vec3<T>,
    /// Specific force (acceleration minus gravity) in the body frame, m/s^2: what an
    /// accelerometer reads (about +9.81 on z when level and still).
    pub linear_acceleration_m_s2: Vec3<T>,
    /// Velocity of the centre of mass in the world frame, m/s, when `has_velocity`
    /// (an estimator's output on a robot).
    pub velocity_m_s: Vec3<T>,
    /// Whether `velocity_m_s` holds an estimate.
    pub has_velocity: bool,
    /// Height of the centre of mass in the world frame, m, when `has_height`.
    pub height_m: T,
    /// Whether `height_m` holds an estimate.
    pub has_height: bool,
}

/// The encoders of one leg: hip and knee angle and speed (in the hip frame's convention, see
/// `wlv_kin::JointAngles`), and the wheel's speed relative to the calf.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegSensors<T: Real> {
    /// Hip angle t1, rad.
    pub hip_rad: T,
    /// Hip speed, rad/s.
    pub hip_rad_s: T,
    /// Knee angle t2, rad.
    pub knee_rad: T,
    /// Knee speed, rad/s.
    pub knee_rad_s: T,
    /// Wheel speed relative to the calf, rad/s, positive rolling forward.
    pub wheel_rad_s: T,
}

/// Everything the controller reads in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Sensors<T: Real> {
    /// The IMU.
    pub imu: Imu<T>,
    /// The encoders, FL, FR, RL, RR.
    pub legs: [LegSensors<T>; 4],
    /// Time since the previous step, s (> 0).
    pub dt_s: T,
}

/// Which height the height loop holds.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum HeightReference {
    /// Stand height: the centre of mass above the plane through the wheel centres.
    #[default]
    Ground,
    /// Absolute height of the centre of mass in the world (thesis 6.6, terrain 3): from the
    /// IMU's height estimate if it has one, else from its vertical velocity integrated.
    World,
}

/// What the operator asks for (the default is all zero: use [`Setpoint::standing`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Setpoint<T> {
    /// Desired roll, rad (relative to the horizontal in `attitude` mode, to the ground in the
    /// others).
    pub roll_rad: T,
    /// Desired pitch, rad, positive nose down (same reference as roll).
    pub pitch_rad: T,
    /// Desired height, m: the stand height for [`HeightReference::Ground`], the world height of
    /// the centre of mass for [`HeightReference::World`].
    pub height_m: T,
    /// Which height `height_m` is.
    pub height_reference: HeightReference,
    /// Wheel speed relative to the calf, rad/s, the same for all four wheels (the thesis's
    /// set point; added to `speed_m_s`).
    pub wheel_speed_rad_s: T,
    /// Forward speed over the ground, m/s: becomes a wheel speed of `speed_m_s / wheel radius`
    /// on top of `wheel_speed_rad_s`.
    pub speed_m_s: T,
    /// Yaw rate, rad/s, positive turning left (about the world's z, up), held by skid steering
    /// when `yaw_control` is set.
    pub yaw_rate_rad_s: T,
    /// Steer: the left and right wheels differ so that the body turns at `yaw_rate_rad_s`
    /// (which may be zero: then the yaw loop holds the heading's rate at zero). Off, all four
    /// wheels aim at one speed, as in the thesis.
    pub yaw_control: bool,
}

impl<T: Real> Setpoint<T> {
    /// Standing still, level, at a stand height.
    pub fn standing(stand_height_m: T) -> Self {
        Self {
            roll_rad: T::ZERO,
            pitch_rad: T::ZERO,
            height_m: stand_height_m,
            height_reference: HeightReference::Ground,
            wheel_speed_rad_s: T::ZERO,
            speed_m_s: T::ZERO,
            yaw_rate_rad_s: T::ZERO,
            yaw_control: false,
        }
    }
}

/// Torques for the three motors of one leg, N m.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegTorques<T> {
    /// Hip motor, N m (acting on the thigh, positive increasing the hip angle).
    pub hip_nm: T,
    /// Knee motor, N m (acting on the calf, positive increasing the knee angle).
    pub knee_nm: T,
    /// Wheel motor, N m (acting on the wheel, positive driving forward).
    pub wheel_nm: T,
}

impl<T: Real> LegTorques<T> {
    /// The three torques as an array (hip, knee, wheel).
    pub fn as_array(&self) -> [T; 3] {
        [self.hip_nm, self.knee_nm, self.wheel_nm]
    }
}

/// Motor index within the twelve: `3 * leg + joint` with joint 0 hip, 1 knee, 2 wheel.
pub const fn motor_index(leg: LegId, joint: usize) -> usize {
    3 * leg.index() + joint
}

/// The controller's report on one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Status<T> {
    /// Bit `motor_index` set: that motor's torque was cut to its limit this step.
    pub torque_limited: u16,
    /// Bit `motor_index` set: the cut came from the torque-speed line, not the peak torque.
    pub speed_limited: u16,
    /// Bit `leg` set: the desired posture was out of that leg's reach and was clamped.
    pub ik_clamped: u8,
    /// The virtual desired posture hit its tilt or height limit.
    pub posture_limited: bool,
    /// The sensor input was rejected (a NaN or infinite value, or `dt_s <= 0`): the command is
    /// the safe output (see `Controller::step`).
    pub input_rejected: bool,
    /// How many steps in a row the input has been rejected.
    pub rejected_steps: u32,
    /// Per motor, total time its torque has been above its continuous rating, s.
    pub time_over_continuous_s: [T; 12],
}

/// The controller's answer: twelve torques and a status.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Command<T> {
    /// Torques per leg, FL, FR, RL, RR, after the motor limits.
    pub legs: [LegTorques<T>; 4],
    /// What happened.
    pub status: Status<T>,
}

impl<T: Real> Command<T> {
    /// All twelve torques, in `motor_index` order.
    pub fn torques(&self) -> [T; 12] {
        let mut out = [T::ZERO; 12];
        let mut slots = out.iter_mut();
        for torque in self.legs.iter().flat_map(|l| l.as_array()) {
            if let Some(slot) = slots.next() {
                *slot = torque;
            }
        }
        out
    }
}

/// The legs' forward kinematics at the encoders' angles of one reading: each wheel centre in
/// its hip frame (Eq 3-13) and the leg's Jacobian (Eq 4-9), from one set of sines and cosines.
/// On a course the robot computes it once a period for its dead reckoning and its controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegKinematics<T> {
    /// The links they were computed with.
    pub links: LegLinks<T>,
    /// Each wheel centre in its hip frame, m.
    pub wheel_m: [Vec2<T>; 4],
    /// Each leg's Jacobian.
    pub jacobian: [Mat2<T>; 4],
}

impl<T: Real> LegKinematics<T> {
    /// The kinematics of the legs of `links` at the angles `s` reads.
    #[inline]
    pub fn of(links: LegLinks<T>, s: &Sensors<T>) -> Self {
        let solved = s
            .legs
            .map(|l| links.wheel_and_jacobian(JointAngles::new(l.hip_rad, l.knee_rad)));
        Self {
            links,
            wheel_m: solved.map(|(w, _)| w),
            jacobian: solved.map(|(_, j)| j),
        }
    }
}
