//! The C structs: named views of the words `wlv_ctrl::trace` defines, and their conversions.

use core::mem::size_of;
use wlv_ctrl::trace::{decode_params, encode_params, INPUT_WORDS, OUTPUT_WORDS, PARAM_WORDS};
use wlv_ctrl::wlv_kin::Attitude;
use wlv_ctrl::{Command, HeightReference, LegSensors, Params, Sensors, Setpoint};

/// One IMU reading, in the body frame (x forward, y left, z up).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvImu {
    /// Roll, rad.
    pub roll_rad: f32,
    /// Pitch, rad.
    pub pitch_rad: f32,
    /// Yaw, rad.
    pub yaw_rad: f32,
    /// Angular velocity (gyro), rad/s.
    pub angular_velocity_rad_s: [f32; 3],
    /// Specific force (accelerometer), m/s^2.
    pub linear_acceleration_m_s2: [f32; 3],
    /// Velocity, m/s (used only if `has_velocity`).
    pub velocity_m_s: [f32; 3],
    /// 1 if `velocity_m_s` holds a measurement, else 0.
    pub has_velocity: u32,
    /// World height of the centre of mass, m (used only if `has_height`).
    pub height_m: f32,
    /// 1 if `height_m` holds a measurement, else 0.
    pub has_height: u32,
}

/// One leg's encoders.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvLegSensors {
    /// Hip angle, rad.
    pub hip_rad: f32,
    /// Hip speed, rad/s.
    pub hip_rad_s: f32,
    /// Knee angle, rad.
    pub knee_rad: f32,
    /// Knee speed, rad/s.
    pub knee_rad_s: f32,
    /// Wheel speed, rad/s.
    pub wheel_rad_s: f32,
}

/// Every sensor reading of one control period. Legs: front left, front right, rear left, rear
/// right.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvSensors {
    /// The IMU.
    pub imu: WlvImu,
    /// The legs' encoders.
    pub legs: [WlvLegSensors; 4],
    /// The control period, s (> 0).
    pub dt_s: f32,
}

/// What the vehicle is asked to do.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvSetpoint {
    /// Body roll, rad.
    pub roll_rad: f32,
    /// Body pitch, rad.
    pub pitch_rad: f32,
    /// Height of the centre of mass, m.
    pub height_m: f32,
    /// 0: `height_m` above the ground under the wheels; 1: in the world.
    pub height_reference: u32,
    /// Wheel speed, rad/s.
    pub wheel_speed_rad_s: f32,
    /// Forward speed over the ground, m/s (added to the wheel speed).
    pub speed_m_s: f32,
    /// Yaw rate, rad/s (with `yaw_control`).
    pub yaw_rate_rad_s: f32,
    /// 1: skid-steer to `yaw_rate_rad_s` on the gyro; 0: all wheels alike.
    pub yaw_control: u32,
}

/// One leg's motor torques, N m.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvLegTorques {
    /// Hip.
    pub hip_nm: f32,
    /// Knee.
    pub knee_nm: f32,
    /// Wheel.
    pub wheel_nm: f32,
}

/// The motors' torques and the controller's report on the step. Motor bit `3 * leg + joint`
/// (joint 0 hip, 1 knee, 2 wheel).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvCommand {
    /// Per leg.
    pub legs: [WlvLegTorques; 4],
    /// Motors whose torque was cut to their limit this step.
    pub torque_limited: u32,
    /// Of those, the ones the torque-speed line cut.
    pub speed_limited: u32,
    /// Legs (bit = leg) whose IK target was moved into reach.
    pub ik_clamped: u32,
    /// 1 if the asked posture was cut to the posture limits.
    pub posture_limited: u32,
    /// 1 if the input was rejected.
    pub input_rejected: u32,
    /// Consecutive rejected steps.
    pub rejected_steps: u32,
    /// Per motor, total time above its continuous torque, s.
    pub time_over_continuous_s: [f32; 12],
}

/// A PID's gains and limits.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvPid {
    /// Proportional gain.
    pub kp: f32,
    /// Integral gain.
    pub ki: f32,
    /// Derivative gain.
    pub kd: f32,
    /// The derivative's low-pass, Hz.
    pub d_filter_hz: f32,
    /// Largest |output| (the integral is held within it).
    pub output_limit: f32,
}

/// A motor's ratings.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvMotor {
    /// Peak torque, N m.
    pub peak_torque_nm: f32,
    /// Continuous torque, N m.
    pub continuous_torque_nm: f32,
    /// No-load speed, rad/s.
    pub no_load_speed_rad_s: f32,
}

/// Every controller parameter, SI units unless named otherwise (the Rust docs of
/// `wlv_ctrl::Params` give each field's meaning, default and range). Fill it with
/// `wlv_params_default`, change what differs, hand it to `wlv_controller_init`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvParams {
    /// Thigh length, m.
    pub thigh_length_m: f32,
    /// Calf length, m.
    pub calf_length_m: f32,
    /// Wheel radius, m.
    pub wheel_radius_m: f32,
    /// Wheel width, m.
    pub wheel_width_m: f32,
    /// Front hips' x from the centre of mass, m.
    pub hip_front_x_m: f32,
    /// Rear hips' x, m (negative).
    pub hip_rear_x_m: f32,
    /// Hips' |y|, m.
    pub hip_y_m: f32,
    /// Hips' z, m.
    pub hip_z_m: f32,
    /// Wheel centre outboard of the hip, m.
    pub wheel_outboard_m: f32,
    /// Front legs' default hip angle, rad.
    pub front_default_hip_rad: f32,
    /// Front legs' default knee angle, rad.
    pub front_default_knee_rad: f32,
    /// Rear legs' default hip angle, rad.
    pub rear_default_hip_rad: f32,
    /// Rear legs' default knee angle, rad.
    pub rear_default_knee_rad: f32,
    /// Default stand height, m.
    pub stand_height_m: f32,
    /// The control law: a `WLV_MODE_*`.
    pub mode: u32,
    /// VMC forward stiffness, N/m.
    pub vmc_kpx: f32,
    /// VMC forward damping, N s/m.
    pub vmc_kdx: f32,
    /// VMC vertical stiffness, N/m.
    pub vmc_kpz: f32,
    /// VMC vertical damping, N s/m.
    pub vmc_kdz: f32,
    /// IK compensation gain, N m/deg.
    pub ik_comp_kp_nm_per_deg: f32,
    /// Position mode's joint stiffness, N m/rad.
    pub position_kp_nm_per_rad: f32,
    /// Position mode's joint damping, N m s/rad.
    pub position_kd_nm_s_per_rad: f32,
    /// Position mode's integral gain, N m per rad s.
    pub position_ki_nm_per_rad_s: f32,
    /// Pitch loop (degrees).
    pub pitch: WlvPid,
    /// Roll loop (degrees).
    pub roll: WlvPid,
    /// Height loop (metres).
    pub height: WlvPid,
    /// 1: run the pitch loop.
    pub pitch_enabled: u32,
    /// 1: run the roll loop.
    pub roll_enabled: u32,
    /// 1: run the height loop.
    pub height_enabled: u32,
    /// Wheel speed loop's proportional gain, N m per rad/s.
    pub wheel_kp_nm_s_per_rad: f32,
    /// Wheel speed loop's integral gain, N m per rad.
    pub wheel_ki_nm_per_rad: f32,
    /// Largest wheel speed set point rate, rad/s^2 (0: none).
    pub wheel_max_accel_rad_s2: f32,
    /// Steering's proportional gain, m/s per rad/s.
    pub steering_kp_m_s_per_rad_s: f32,
    /// Steering's integral gain, m/s per rad.
    pub steering_ki_m_s_per_rad: f32,
    /// Steering's feed-forward, half tracks per yaw rate.
    pub steering_feedforward: f32,
    /// Largest wheel speed difference, m/s.
    pub steering_max_differential_m_s: f32,
    /// Wheels' inset in a turn, m.
    pub steering_turn_inset_m: f32,
    /// Yaw rate of the whole inset, rad/s.
    pub steering_inset_full_rate_rad_s: f32,
    /// Inset rate limit, m/s.
    pub steering_inset_rate_m_s: f32,
    /// Hip and knee motors.
    pub joint_motor: WlvMotor,
    /// Wheel motors.
    pub wheel_motor: WlvMotor,
    /// Largest asked |roll| and |pitch|, rad.
    pub max_tilt_rad: f32,
    /// Lowest asked stand height, m.
    pub min_stand_height_m: f32,
    /// Highest asked stand height, m.
    pub max_stand_height_m: f32,
    /// Skyhook stiffness, N/m.
    pub skyhook_kpz: f32,
    /// Skyhook damping, N s/m.
    pub skyhook_kdz: f32,
    /// Skyhook leg damping, N s/m.
    pub skyhook_leg_kdz: f32,
    /// Mass the legs carry, kg.
    pub skyhook_supported_mass_kg: f32,
    /// Skyhook tilt integral gain, N per m s.
    pub skyhook_ki: f32,
    /// Vertical estimator's source: 0 the IMU's height and velocity, 1 inertial (on board).
    pub estimator_source: u32,
    /// Estimator's crossover, Hz.
    pub estimator_crossover_hz: f32,
    /// Estimator's damping ratio.
    pub estimator_damping: f32,
    /// Estimator's accelerometer-bias crossover, Hz.
    pub estimator_bias_crossover_hz: f32,
    /// The clamping IK's margin, rad.
    pub ik_margin_rad: f32,
    /// Steps of rejected input during which the last joint torques are held.
    pub max_hold_steps: u32,
    /// Where roll and pitch come from: 0 the IMU's attitude reading, 1 wlv-ctrl's AHRS.
    pub attitude_source: u32,
    /// AHRS: proportional gain, rad/s per rad.
    pub ahrs_kp: f32,
    /// AHRS: integral gain.
    pub ahrs_ki: f32,
    /// AHRS: the accelerometer's gate, a fraction of 1 g.
    pub ahrs_gate: f32,
    /// AHRS: the level calibration's time standing at the start, s (0: none).
    pub ahrs_level_calibration_s: f32,
}

/// What `wlv_controller_init` says of parameters it refused: a NUL-terminated message naming
/// the field and its allowed range.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct WlvError {
    /// The message, UTF-8, NUL-terminated (cut to fit).
    pub message: [u8; 128],
}

// The structs are the trace's words, field for field.
const _: () = assert!(size_of::<WlvSensors>() + size_of::<WlvSetpoint>() == 4 * INPUT_WORDS);
const _: () = assert!(size_of::<WlvCommand>() == 4 * OUTPUT_WORDS);
const _: () = assert!(size_of::<WlvParams>() == 4 * PARAM_WORDS);

impl WlvParams {
    /// The parameters' words.
    pub fn to_words(self) -> [u32; PARAM_WORDS] {
        // SAFETY: `WlvParams` is repr(C) of 4-byte fields (f32 or u32, no padding: the
        // size is asserted above): exactly PARAM_WORDS u32s, any pattern valid.
        unsafe { core::mem::transmute::<Self, [u32; PARAM_WORDS]>(self) }
    }

    /// The parameters from their words.
    pub fn from_words(w: [u32; PARAM_WORDS]) -> Self {
        // SAFETY: as in `to_words`; every bit pattern is a valid f32 or u32.
        unsafe { core::mem::transmute::<[u32; PARAM_WORDS], Self>(w) }
    }

    /// wlv-ctrl's parameters, or `None` if a mode, source or flag word is not one of its
    /// values.
    pub fn to_params(self) -> Option<Params<f32>> {
        decode_params(&self.to_words())
    }

    /// The C view of wlv-ctrl's parameters.
    pub fn from_params(p: &Params<f32>) -> Self {
        Self::from_words(encode_params(p))
    }
}

/// The input words of a sensor reading and a set point.
pub fn input_words(s: &WlvSensors, sp: &WlvSetpoint) -> [u32; INPUT_WORDS] {
    /// The two structs side by side, as one record.
    #[repr(C)]
    struct Record(WlvSensors, WlvSetpoint);
    // SAFETY: repr(C) structs of 4-byte f32/u32 fields only, 44 in all (asserted above), so
    // no padding and any pattern valid.
    unsafe { core::mem::transmute::<Record, [u32; INPUT_WORDS]>(Record(*s, *sp)) }
}

/// A sensor reading and a set point from input words.
pub fn from_input_words(w: [u32; INPUT_WORDS]) -> (WlvSensors, WlvSetpoint) {
    #[repr(C)]
    struct Record(WlvSensors, WlvSetpoint);
    // SAFETY: as in `input_words`.
    let r = unsafe { core::mem::transmute::<[u32; INPUT_WORDS], Record>(w) };
    (r.0, r.1)
}

/// The C view of a command's words.
pub fn command_from_words(w: [u32; OUTPUT_WORDS]) -> WlvCommand {
    // SAFETY: `WlvCommand` is 30 4-byte f32/u32 fields (asserted above).
    unsafe { core::mem::transmute::<[u32; OUTPUT_WORDS], WlvCommand>(w) }
}

/// A command's words.
pub fn command_words(c: &WlvCommand) -> [u32; OUTPUT_WORDS] {
    // SAFETY: as in `command_from_words`.
    unsafe { core::mem::transmute::<WlvCommand, [u32; OUTPUT_WORDS]>(*c) }
}

fn vec3(v: [f32; 3]) -> wlv_ctrl::wlv_kin::Vec3<f32> {
    wlv_ctrl::wlv_kin::Vec3::new(v[0], v[1], v[2])
}

impl WlvSensors {
    /// wlv-ctrl's sensor readings (the same values `decode_input` gives of the words).
    pub fn to_sensors(&self) -> Sensors<f32> {
        let i = &self.imu;
        let mut s = Sensors {
            dt_s: self.dt_s,
            ..Sensors::default()
        };
        s.imu.attitude = Attitude::new(i.roll_rad, i.pitch_rad, i.yaw_rad);
        s.imu.angular_velocity_rad_s = vec3(i.angular_velocity_rad_s);
        s.imu.linear_acceleration_m_s2 = vec3(i.linear_acceleration_m_s2);
        s.imu.velocity_m_s = vec3(i.velocity_m_s);
        s.imu.has_velocity = i.has_velocity != 0;
        s.imu.height_m = i.height_m;
        s.imu.has_height = i.has_height != 0;
        for (out, l) in s.legs.iter_mut().zip(self.legs.iter()) {
            *out = LegSensors {
                hip_rad: l.hip_rad,
                hip_rad_s: l.hip_rad_s,
                knee_rad: l.knee_rad,
                knee_rad_s: l.knee_rad_s,
                wheel_rad_s: l.wheel_rad_s,
            };
        }
        s
    }
}

impl WlvSetpoint {
    /// wlv-ctrl's set point (the same values `decode_input` gives of the words).
    pub fn to_setpoint(&self) -> Setpoint<f32> {
        Setpoint {
            roll_rad: self.roll_rad,
            pitch_rad: self.pitch_rad,
            height_m: self.height_m,
            height_reference: if self.height_reference == 1 {
                HeightReference::World
            } else {
                HeightReference::Ground
            },
            wheel_speed_rad_s: self.wheel_speed_rad_s,
            speed_m_s: self.speed_m_s,
            yaw_rate_rad_s: self.yaw_rate_rad_s,
            yaw_control: self.yaw_control != 0,
        }
    }
}

impl WlvSetpoint {
    /// The C view of a set point (the same words `encode_input` makes of it).
    pub fn from_setpoint(sp: &Setpoint<f32>) -> Self {
        Self {
            roll_rad: sp.roll_rad,
            pitch_rad: sp.pitch_rad,
            height_m: sp.height_m,
            height_reference: match sp.height_reference {
                HeightReference::Ground => 0,
                HeightReference::World => 1,
            },
            wheel_speed_rad_s: sp.wheel_speed_rad_s,
            speed_m_s: sp.speed_m_s,
            yaw_rate_rad_s: sp.yaw_rate_rad_s,
            yaw_control: u32::from(sp.yaw_control),
        }
    }
}

impl WlvCommand {
    /// The C view of a command (the same words `encode_output` makes of it).
    pub fn from_command(c: &Command<f32>) -> Self {
        let st = &c.status;
        let mut out = Self {
            torque_limited: u32::from(st.torque_limited),
            speed_limited: u32::from(st.speed_limited),
            ik_clamped: u32::from(st.ik_clamped),
            posture_limited: u32::from(st.posture_limited),
            input_rejected: u32::from(st.input_rejected),
            rejected_steps: st.rejected_steps,
            time_over_continuous_s: st.time_over_continuous_s,
            ..Self::default()
        };
        for (o, l) in out.legs.iter_mut().zip(c.legs.iter()) {
            *o = WlvLegTorques {
                hip_nm: l.hip_nm,
                knee_nm: l.knee_nm,
                wheel_nm: l.wheel_nm,
            };
        }
        out
    }
}
