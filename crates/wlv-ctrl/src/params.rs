//! The controller's parameters: modes, gains and limits, with the thesis's defaults.

use crate::error::check;
use crate::{MotorLimits, ParamError, PidConfig, VerticalEstimator};
use wlv_kin::{Real, VehicleGeometry};

/// Which control law runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Mode {
    /// Joints follow the IK angles of the set posture through a stiff PD (thesis 5.2.3).
    Position,
    /// The thesis's "without control": VMC + IK compensation holding the set posture relative
    /// to the ground, no IMU feedback. The same laws as [`Mode::VmcIk`], named for the
    /// comparisons of Chapter 6.
    GroundRelative,
    /// Virtual model control only (4.3).
    Vmc,
    /// VMC plus inverse-kinematics compensation (6.3).
    VmcIk,
    /// The full scheme of Fig 6-1: PID attitude loop forming the virtual desired posture, then
    /// leg vectors, VMC and IK compensation.
    #[default]
    Attitude,
    /// Not in the thesis: each leg's vertical virtual spring and damper act between its hip and
    /// an inertial reference (the desired body pose in the world, from the IMU and the world
    /// height estimate), not between the hip and the wheel, plus the supported weight as
    /// feed-forward: the wheels follow the ground while the body is held in space
    /// ("skyhook"). Forward as VMC. No attitude PID, no IK compensation.
    Skyhook,
}

impl Mode {
    /// Every mode.
    pub const ALL: [Mode; 6] = [
        Mode::Position,
        Mode::GroundRelative,
        Mode::Vmc,
        Mode::VmcIk,
        Mode::Attitude,
        Mode::Skyhook,
    ];

    /// The name used in scenario files.
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Position => "position",
            Mode::GroundRelative => "ground-relative",
            Mode::Vmc => "vmc",
            Mode::VmcIk => "vmc-ik",
            Mode::Attitude => "attitude",
            Mode::Skyhook => "skyhook",
        }
    }
}

/// Virtual spring-dampers per leg in the hip frame (Eq 4-6, 4-7), Table 5-3.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct VmcGains<T> {
    /// Forward stiffness kPX, N/m. Default 3000.
    pub kpx: T,
    /// Forward damping kDX, N s/m. Default 400.
    pub kdx: T,
    /// Vertical stiffness kPZ, N/m. Default 5000.
    pub kpz: T,
    /// Vertical damping kDZ, N s/m. Default 1500.
    pub kdz: T,
}

/// The stiff joint servo of [`Mode::Position`]: a PID on each joint angle, its integral held
/// within the joint motor's peak torque (without it the legs sag by load / kp: 1 deg at 2000).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PositionGains<T> {
    /// Stiffness, N m/rad. Default 2000.
    pub kp_nm_per_rad: T,
    /// Damping, N m s/rad. Default 50.
    pub kd_nm_s_per_rad: T,
    /// Integral gain, N m per rad s. Default 20000 (the sag decays in kp / ki = 0.1 s).
    pub ki_nm_per_rad_s: T,
}

/// The wheel speed loop: a PI on the wheel speed error.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct WheelGains<T> {
    /// Proportional gain, N m per rad/s. Default 8.
    pub kp_nm_s_per_rad: T,
    /// Integral gain, N m per rad. Default 40.
    pub ki_nm_per_rad: T,
    /// Largest rate of change of the wheel speed set point, rad/s^2 (a step from the operator
    /// becomes a ramp); 0: no limit. Default 0.
    #[cfg_attr(feature = "serde", serde(default))]
    pub max_accel_rad_s2: T,
}

/// The attitude loop (6.1, 6.2): one PID each on pitch, roll (degrees, as in Table 6-1) and
/// height (metres; the thesis gives no gains), each can be switched off (the thesis's terrain 2
/// runs the pitch loop alone).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct AttitudeLoops<T> {
    /// Pitch PID, error and output in degrees. Default P 8, I 10, D 10 (Table 6-1).
    pub pitch: PidConfig<T>,
    /// Roll PID, error and output in degrees. Default as pitch.
    pub roll: PidConfig<T>,
    /// Height PID, error and output in metres.
    pub height: PidConfig<T>,
    /// Run the pitch loop. Default true.
    pub pitch_enabled: bool,
    /// Run the roll loop. Default true.
    pub roll_enabled: bool,
    /// Run the height loop. Default true.
    pub height_enabled: bool,
}

/// The legs of [`Mode::Skyhook`]: vertical spring and damper to the inertial reference, a
/// little damping of the leg itself, and the weight each leg carries.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct SkyhookGains<T> {
    /// Stiffness on the hip's world height error, N/m. Default 5000.
    pub kpz: T,
    /// Damping on the hip's world vertical velocity, N s/m. Default 1500.
    pub kdz: T,
    /// Damping on the leg's own extension rate, N s/m. Default 100.
    pub leg_kdz: T,
    /// Mass the four legs carry (body and links), kg: its weight is shared as feed-forward,
    /// front and rear by the static moment balance about the body origin. Default 62.4.
    pub supported_mass_kg: T,
    /// Integral gain on the tilt part of each hip's height error (the desired attitude's
    /// against the measured one), N per (m s): removes the static pitch and roll an unknown load
    /// leaves; each integral is held within the leg's share of the weight. Default 0 (off).
    #[cfg_attr(feature = "serde", serde(default))]
    pub ki: T,
}

/// Skid steering (not in the thesis): the left and right wheels' ground-speed difference that
/// turns the body at the set yaw rate. The difference is `feedforward * half track * yaw rate`
/// plus a PI on the gyro's yaw-rate error, in m/s at the contact.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SteeringGains<T> {
    /// Proportional gain, m/s of difference per rad/s of yaw-rate error. Default 1.5.
    pub kp_m_s_per_rad_s: T,
    /// Integral gain, m/s per rad (at full wheelbase: see `SteeringGains::differential`).
    /// Default 50.
    pub ki_m_s_per_rad: T,
    /// The feed-forward difference per yaw rate, in half tracks: 1 is the rolling
    /// difference of wheels that do not slip; turning on the spot the wheels must slip, and the
    /// steady state needs `(a^2 + b^2) / b^2` (hips at `x = +-a`, wheels at `y = +-b`: 3.6 on
    /// this vehicle; see docs/steering.md). Default 3.6.
    pub feedforward: T,
    /// Largest |difference|, m/s (the integral is held within it too). Default 1.5.
    pub max_differential_m_s: T,
    /// How far the legs pull the wheels in towards the body's middle (front wheels back, rear
    /// wheels forward) in a turn, m: a shorter wheelbase lowers the skid-steer resistance
    /// (`tan(phi) = b / a`) and the body's twist. 0: off. Default 0.15 (see docs/steering.md).
    pub turn_inset_m: T,
    /// The |yaw rate| asked at which the whole inset applies (less in proportion below), rad/s.
    /// Default 0.5.
    pub inset_full_rate_rad_s: T,
    /// How fast the inset may change, m/s. Default 0.3.
    pub inset_rate_m_s: T,
}

impl<T: Real> Default for SteeringGains<T> {
    fn default() -> Self {
        let f = T::from_f64;
        Self {
            kp_m_s_per_rad_s: f(1.5),
            ki_m_s_per_rad: f(50.0),
            feedforward: f(3.6),
            max_differential_m_s: f(1.5),
            turn_inset_m: f(0.15),
            inset_full_rate_rad_s: f(0.5),
            inset_rate_m_s: f(0.3),
        }
    }
}

/// Limits on the posture the controller asks the legs for.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct PostureLimits<T> {
    /// Largest |roll| and |pitch| of the virtual desired posture, rad. Default 25 deg.
    pub max_tilt_rad: T,
    /// Lowest stand height asked for, m. Default 0.12.
    pub min_stand_height_m: T,
    /// Highest stand height asked for, m. Default 0.55.
    pub max_stand_height_m: T,
}

/// Everything the controller needs, in SI units unless a name says otherwise. The controller
/// keeps its own copy: a simulation may give it a geometry that differs from the plant's.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: Real + serde::Deserialize<'de>"
    ))
)]
pub struct Params<T> {
    /// The controller's model of the vehicle.
    pub geometry: VehicleGeometry<T>,
    /// The control law.
    pub mode: Mode,
    /// VMC gains, Table 5-3.
    pub vmc: VmcGains<T>,
    /// IK compensation gain (6.3), N m per degree of joint angle error. Default 2 (Table 6-1;
    /// the thesis gives no unit, N m/deg is the reading that fits its torques).
    pub ik_comp_kp_nm_per_deg: T,
    /// Joint PD of [`Mode::Position`].
    pub position: PositionGains<T>,
    /// Attitude PIDs.
    pub attitude: AttitudeLoops<T>,
    /// Wheel speed loop.
    pub wheel: WheelGains<T>,
    /// Skid steering (used when the set point asks for `yaw_control`).
    pub steering: SteeringGains<T>,
    /// Hip and knee motors.
    pub joint_motor: MotorLimits<T>,
    /// Wheel motors.
    pub wheel_motor: MotorLimits<T>,
    /// Posture limits.
    pub posture_limits: PostureLimits<T>,
    /// The legs of [`Mode::Skyhook`].
    pub skyhook: SkyhookGains<T>,
    /// Where the body's world height and vertical speed come from (the skyhook legs and the
    /// world-height loop use them).
    pub estimator: VerticalEstimator<T>,
    /// Margin the clamping IK keeps from the joint domain's edges, rad. Default 0.02.
    pub ik_margin_rad: T,
    /// Steps of rejected input during which the last valid joint torques are held; after
    /// that every torque is zero. Default 100 (0.1 s at 1 kHz).
    pub max_hold_steps: u32,
    /// Where roll and pitch come from: the IMU's attitude reading (default) or wlv-ctrl's
    /// AHRS from the gyro and the accelerometer.
    pub attitude_source: crate::AttitudeSource,
    /// The AHRS's gains (with `attitude_source = "ahrs"`).
    pub ahrs: crate::AhrsGains<T>,
}

impl<T: Real> Default for Params<T> {
    fn default() -> Self {
        let f = T::from_f64;
        let attitude_pid = PidConfig {
            kp: f(8.0),
            ki: f(10.0),
            kd: f(10.0),
            d_filter_hz: f(4.0),
            output_limit: f(20.0),
        };
        Self {
            geometry: VehicleGeometry::default(),
            mode: Mode::Attitude,
            vmc: VmcGains {
                kpx: f(3000.0),
                kdx: f(400.0),
                kpz: f(5000.0),
                kdz: f(1500.0),
            },
            ik_comp_kp_nm_per_deg: f(2.0),
            position: PositionGains {
                kp_nm_per_rad: f(2000.0),
                kd_nm_s_per_rad: f(50.0),
                ki_nm_per_rad_s: f(20000.0),
            },
            attitude: AttitudeLoops {
                pitch: attitude_pid,
                roll: attitude_pid,
                height: PidConfig {
                    kp: f(4.0),
                    ki: f(10.0),
                    kd: f(0.0),
                    d_filter_hz: f(4.0),
                    output_limit: f(0.15),
                },
                pitch_enabled: true,
                roll_enabled: true,
                height_enabled: true,
            },
            wheel: WheelGains {
                kp_nm_s_per_rad: f(8.0),
                ki_nm_per_rad: f(40.0),
                max_accel_rad_s2: f(0.0),
            },
            steering: SteeringGains::default(),
            joint_motor: MotorLimits::thesis_joint(),
            wheel_motor: MotorLimits::thesis_wheel(),
            posture_limits: PostureLimits {
                max_tilt_rad: f(25.0).deg_to_rad(),
                min_stand_height_m: f(0.12),
                max_stand_height_m: f(0.55),
            },
            ik_margin_rad: f(0.02),
            max_hold_steps: 100,
            skyhook: SkyhookGains {
                kpz: f(5000.0),
                kdz: f(1500.0),
                leg_kdz: f(100.0),
                supported_mass_kg: f(62.4),
                ki: f(0.0),
            },
            estimator: VerticalEstimator::default(),
            attitude_source: crate::AttitudeSource::Imu,
            ahrs: crate::AhrsGains::default(),
        }
    }
}

fn check_pid<T: Real>(names: [&'static str; 5], pid: &PidConfig<T>) -> Result<(), ParamError<T>> {
    let z = T::ZERO;
    let [kp, ki, kd, hz, lim] = names;
    check(kp, pid.kp, pid.kp >= z, ">= 0")?;
    check(ki, pid.ki, pid.ki >= z, ">= 0")?;
    check(kd, pid.kd, pid.kd >= z, ">= 0")?;
    check(hz, pid.d_filter_hz, pid.d_filter_hz > z, "> 0 Hz")?;
    check(lim, pid.output_limit, pid.output_limit > z, "> 0")
}

fn check_motor<T: Real>(names: [&'static str; 3], m: &MotorLimits<T>) -> Result<(), ParamError<T>> {
    let z = T::ZERO;
    let [peak, cont, speed] = names;
    check(peak, m.peak_torque_nm, m.peak_torque_nm > z, "> 0 N m")?;
    check(
        cont,
        m.continuous_torque_nm,
        m.continuous_torque_nm > z && m.continuous_torque_nm <= m.peak_torque_nm,
        "0 < continuous <= peak torque",
    )?;
    check(
        speed,
        m.no_load_speed_rad_s,
        m.no_load_speed_rad_s > z,
        "> 0 rad/s",
    )
}

impl<T: Real> Params<T> {
    /// The IK compensation gain in N m/rad.
    pub fn ik_comp_kp_nm_per_rad(&self) -> T {
        self.ik_comp_kp_nm_per_deg * T::from_f64(180.0) / T::PI
    }

    /// Checks every field; the error names the field (as its path in `Params`) and the
    /// allowed range.
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        self.geometry.validate().map_err(ParamError::Geometry)?;
        self.vmc.validate()?;
        check(
            "ik_comp_kp_nm_per_deg",
            self.ik_comp_kp_nm_per_deg,
            self.ik_comp_kp_nm_per_deg >= T::ZERO,
            ">= 0 N m/deg",
        )?;
        self.position.validate()?;
        self.skyhook.validate()?;
        self.estimator.validate()?;
        self.ahrs.validate()?;
        self.attitude.validate()?;
        self.wheel.validate()?;
        self.steering.validate()?;
        check_motor(
            [
                "joint_motor.peak_torque_nm",
                "joint_motor.continuous_torque_nm",
                "joint_motor.no_load_speed_rad_s",
            ],
            &self.joint_motor,
        )?;
        check_motor(
            [
                "wheel_motor.peak_torque_nm",
                "wheel_motor.continuous_torque_nm",
                "wheel_motor.no_load_speed_rad_s",
            ],
            &self.wheel_motor,
        )?;
        self.posture_limits.validate()?;
        check(
            "ik_margin_rad",
            self.ik_margin_rad,
            self.ik_margin_rad >= T::ZERO && self.ik_margin_rad < T::from_f64(0.5),
            "0 <= margin < 0.5 rad",
        )
    }
}

impl<T: Real> VmcGains<T> {
    /// Checks every gain (field names under `vmc.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        check("vmc.kpx", self.kpx, self.kpx >= z, ">= 0 N/m")?;
        check("vmc.kdx", self.kdx, self.kdx >= z, ">= 0 N s/m")?;
        check(
            "vmc.kpz",
            self.kpz,
            self.kpz > z,
            "> 0 N/m (the legs must carry the body)",
        )?;
        check("vmc.kdz", self.kdz, self.kdz >= z, ">= 0 N s/m")
    }
}

impl<T: Real> PositionGains<T> {
    /// Checks every gain (field names under `position.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        check(
            "position.kp_nm_per_rad",
            self.kp_nm_per_rad,
            self.kp_nm_per_rad > z,
            "> 0",
        )?;
        check(
            "position.kd_nm_s_per_rad",
            self.kd_nm_s_per_rad,
            self.kd_nm_s_per_rad >= z,
            ">= 0",
        )?;
        check(
            "position.ki_nm_per_rad_s",
            self.ki_nm_per_rad_s,
            self.ki_nm_per_rad_s >= z,
            ">= 0",
        )
    }
}

impl<T: Real> SkyhookGains<T> {
    /// Checks every gain (field names under `skyhook.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        for (field, v) in [
            ("skyhook.kpz", self.kpz),
            ("skyhook.kdz", self.kdz),
            ("skyhook.leg_kdz", self.leg_kdz),
            ("skyhook.supported_mass_kg", self.supported_mass_kg),
            ("skyhook.ki", self.ki),
        ] {
            check(field, v, v >= z, ">= 0")?;
        }
        Ok(())
    }
}

impl<T: Real> VerticalEstimator<T> {
    /// Checks the filter's frequencies and damping (field names under `estimator.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        check(
            "estimator.crossover_hz",
            self.crossover_hz,
            self.crossover_hz > z && self.crossover_hz <= T::from_f64(50.0),
            "> 0 and <= 50 (well below the control rate)",
        )?;
        check(
            "estimator.damping",
            self.damping,
            self.damping > z && self.damping <= T::from_f64(10.0),
            "> 0 and <= 10",
        )?;
        check(
            "estimator.bias_crossover_hz",
            self.bias_crossover_hz,
            self.bias_crossover_hz >= z && self.bias_crossover_hz < self.crossover_hz,
            ">= 0 and below estimator.crossover_hz",
        )
    }
}

impl<T: Real> AttitudeLoops<T> {
    /// Checks the three loops' PIDs (field names under `attitude.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        check_pid(
            [
                "attitude.pitch.kp",
                "attitude.pitch.ki",
                "attitude.pitch.kd",
                "attitude.pitch.d_filter_hz",
                "attitude.pitch.output_limit",
            ],
            &self.pitch,
        )?;
        check_pid(
            [
                "attitude.roll.kp",
                "attitude.roll.ki",
                "attitude.roll.kd",
                "attitude.roll.d_filter_hz",
                "attitude.roll.output_limit",
            ],
            &self.roll,
        )?;
        check_pid(
            [
                "attitude.height.kp",
                "attitude.height.ki",
                "attitude.height.kd",
                "attitude.height.d_filter_hz",
                "attitude.height.output_limit",
            ],
            &self.height,
        )
    }
}

impl<T: Real> WheelGains<T> {
    /// Checks the wheel loop (field names under `wheel.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        check(
            "wheel.kp_nm_s_per_rad",
            self.kp_nm_s_per_rad,
            self.kp_nm_s_per_rad >= z,
            ">= 0",
        )?;
        check(
            "wheel.ki_nm_per_rad",
            self.ki_nm_per_rad,
            self.ki_nm_per_rad >= z,
            ">= 0",
        )?;
        check(
            "wheel.max_accel_rad_s2",
            self.max_accel_rad_s2,
            self.max_accel_rad_s2 >= z,
            ">= 0 (0: no limit)",
        )
    }
}

impl<T: Real> SteeringGains<T> {
    /// Checks the steering gains (field names under `steering.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        for (field, v) in [
            ("steering.kp_m_s_per_rad_s", self.kp_m_s_per_rad_s),
            ("steering.ki_m_s_per_rad", self.ki_m_s_per_rad),
        ] {
            check(field, v, v >= z, ">= 0")?;
        }
        check(
            "steering.feedforward",
            self.feedforward,
            self.feedforward >= z && self.feedforward <= T::from_f64(10.0),
            "0..10 half tracks per rad/s",
        )?;
        check(
            "steering.max_differential_m_s",
            self.max_differential_m_s,
            self.max_differential_m_s > z && self.max_differential_m_s <= T::from_f64(20.0),
            "0 < limit <= 20 m/s",
        )?;
        check(
            "steering.turn_inset_m",
            self.turn_inset_m,
            self.turn_inset_m >= z && self.turn_inset_m <= T::from_f64(0.3),
            "0..0.3 m",
        )?;
        check(
            "steering.inset_full_rate_rad_s",
            self.inset_full_rate_rad_s,
            self.inset_full_rate_rad_s > z && self.inset_full_rate_rad_s <= T::from_f64(10.0),
            "0 < rate <= 10 rad/s",
        )?;
        check(
            "steering.inset_rate_m_s",
            self.inset_rate_m_s,
            self.inset_rate_m_s > z && self.inset_rate_m_s <= T::from_f64(5.0),
            "0 < rate <= 5 m/s",
        )
    }
}

impl<T: Real> PostureLimits<T> {
    /// Checks the limits (field names under `posture_limits.`).
    pub fn validate(&self) -> Result<(), ParamError<T>> {
        let z = T::ZERO;
        check(
            "posture_limits.max_tilt_rad",
            self.max_tilt_rad,
            self.max_tilt_rad > z && self.max_tilt_rad < T::FRAC_PI_2,
            "0 < max tilt < pi/2 rad",
        )?;
        check(
            "posture_limits.min_stand_height_m",
            self.min_stand_height_m,
            self.min_stand_height_m > z,
            "> 0 m",
        )?;
        check(
            "posture_limits.max_stand_height_m",
            self.max_stand_height_m,
            self.max_stand_height_m > self.min_stand_height_m,
            "> posture_limits.min_stand_height_m",
        )
    }
}
