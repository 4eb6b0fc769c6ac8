//! The robot's whole software: `WlvRobot` (dead reckoning, guidance along a course, the
//! supervisor, the attitude controller), wlv-ctrl's `Robot` as the simulation runs it.

use crate::{
    describe, report, WlvCommand, WlvError, WlvParams, WlvSensors, WlvSetpoint, WlvSupervisorParams,
};
use crate::{
    INITIALISED, WLV_ERR_NOT_INITIALISED, WLV_ERR_NULL, WLV_ERR_PARAMS, WLV_ERR_PARAM_WORDS,
    WLV_INPUT_REJECTED, WLV_OK, WLV_ROBOT_WORDS,
};
use core::mem::{align_of, size_of};
use wlv_ctrl::guidance::{
    Guidance, GuidanceError, GuidanceOutput, OdometryTuning, Path, Pose2, MAX_WAYPOINTS,
};
use wlv_ctrl::trace::{
    decode_guidance_params, decode_odometry, encode_guidance_params, encode_odometry,
    request_from_word, COURSE_PARAM_WORDS, COURSE_WORDS, ODOMETRY_WORDS, ROBOT_INPUT_WORDS,
};
use wlv_ctrl::{
    CoursePlan, FaultReason, Robot, RobotInput, RobotOutput, SupervisorReport, SupervisorState,
};

/// The most waypoints a course holds.
pub const WLV_MAX_WAYPOINTS: usize = 64;
// a literal for the C header; wlv-ctrl's own figure here
const _: () = assert!(WLV_MAX_WAYPOINTS == MAX_WAYPOINTS);
/// `WlvGuidanceParams::law`: pure pursuit of a point a lookahead ahead on the path.
pub const WLV_LAW_PURE_PURSUIT: u32 = 0;
/// `WlvGuidanceParams::law`: Stanley's law (heading and cross-track error).
pub const WLV_LAW_STANLEY: u32 = 1;

/// `WlvSupervisorReport::state`: no torque.
pub const WLV_STATE_PASSIVE: u32 = 0;
/// Standing up: the height ramped up from where the body is.
pub const WLV_STATE_STAND_UP: u32 = 1;
/// The controller as configured.
pub const WLV_STATE_DRIVE: u32 = 2;
/// Sitting down: the height ramped down to the folded legs, then passive.
pub const WLV_STATE_SIT_DOWN: u32 = 3;
/// The e-stop: joints damped, wheels braked.
pub const WLV_STATE_DAMPING: u32 = 4;
/// Damping, latched, with the reason in `fault`.
pub const WLV_STATE_FAULT: u32 = 5;

/// `WlvSupervisorReport::fault`: none.
pub const WLV_FAULT_NONE: u32 = 0;
/// |roll| or |pitch| past the limit.
pub const WLV_FAULT_TIP_OVER: u32 = 1;
/// The IMU's readings did not change.
pub const WLV_FAULT_STALE_IMU: u32 = 2;
/// The controller rejected its input for too long.
pub const WLV_FAULT_REJECTED_INPUT: u32 = 3;
/// A hip or knee outside its range (`fault_index`: the motor).
pub const WLV_FAULT_JOINT_RANGE: u32 = 4;
/// A motor over its thermal budget (`fault_index`: the motor).
pub const WLV_FAULT_OVERLOAD: u32 = 5;
/// A wheel spinning free (`fault_index`: the leg).
pub const WLV_FAULT_WHEEL_SPIN: u32 = 6;
/// A leg folded short of its target (`fault_index`: the leg).
pub const WLV_FAULT_LEG_COLLAPSE: u32 = 7;
/// A hip or knee held at its peak torque (`fault_index`: the motor).
pub const WLV_FAULT_SATURATED: u32 = 8;
/// A leg's wheel far from its target (`fault_index`: the leg).
pub const WLV_FAULT_LEG_ASTRAY: u32 = 9;

/// A position and heading in the ground plane.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvPose {
    /// x, m.
    pub x_m: f32,
    /// y, m.
    pub y_m: f32,
    /// Heading, rad from +x, left positive.
    pub yaw_rad: f32,
}

/// What the robot measures and what its operator asks, one control period (a trace record,
/// word for word).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvRobotInput {
    /// The IMU and the encoders.
    pub sensors: WlvSensors,
    /// The operator's set point (guidance adds its speed and sets the yaw rate on a course).
    pub setpoint: WlvSetpoint,
    /// The operator's request to the supervisor (`WLV_REQUEST_*`).
    pub request: u32,
    /// 1 if `pose_fix` holds a pose from outside the robot's sensors (motion capture, RTK):
    /// guidance follows it instead of dead reckoning; else 0.
    pub has_pose_fix: u32,
    /// The fix.
    pub pose_fix: WlvPose,
}

/// Guidance's parameters (the Rust docs of `wlv_ctrl::guidance::GuidanceParams` give each
/// field's meaning, default and range).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvGuidanceParams {
    /// Cruising speed, m/s.
    pub speed_m_s: f32,
    /// Largest lateral acceleration in curves, m/s^2.
    pub max_lateral_accel_m_s2: f32,
    /// Largest change of the speed set point, m/s^2.
    pub max_accel_m_s2: f32,
    /// Shortest lookahead, m.
    pub lookahead_min_m: f32,
    /// Lookahead per speed, s.
    pub lookahead_s: f32,
    /// Largest |yaw rate| asked, rad/s.
    pub max_yaw_rate_rad_s: f32,
    /// Passes of a closed path.
    pub laps: u32,
    /// `WLV_LAW_PURE_PURSUIT` or `WLV_LAW_STANLEY`.
    pub law: u32,
    /// Stanley's cross-track gain, 1/s.
    pub stanley_gain_per_s: f32,
    /// Stanley's softening speed, m/s.
    pub stanley_softening_m_s: f32,
    /// Stanley's heading time constant, s.
    pub stanley_heading_time_s: f32,
    /// Stanley's reference point ahead of the body's centre, m.
    pub stanley_offset_m: f32,
}

/// The dead reckoning's noise figures (the Rust docs of `wlv_ctrl::guidance::OdometryTuning`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvOdometryTuning {
    /// 1: use the accelerometer (a Kalman filter); 0: the wheels and the gyro alone.
    pub inertial: u32,
    /// The accelerometer's white noise, (m/s^2)/sqrt(Hz).
    pub accel_noise: f32,
    /// How fast its bias wanders, (m/s^2)/sqrt(s).
    pub bias_walk: f32,
    /// The bias expected at start, m/s^2.
    pub initial_bias_m_s2: f32,
    /// The wheels' speed error driving straight, m/s.
    pub wheel_error_m_s: f32,
    /// Its growth with the lateral acceleration, s.
    pub wheel_error_per_lateral_s: f32,
    /// The sideways speed's error driving straight, m/s.
    pub lateral_error_m_s: f32,
    /// Its growth with the lateral acceleration, s.
    pub lateral_error_per_lateral_s: f32,
    /// How long those errors stay alike, s.
    pub error_time_s: f32,
    /// The lateral acceleration at which the bias learns at half its rate, m/s^2.
    pub bias_learning_lateral_m_s2: f32,
    /// The wheels' disagreement at which they are left out, m/s.
    pub slip_gate_m_s: f32,
    /// Standing still, the speed's error, m/s.
    pub standstill_error_m_s: f32,
}

/// A course to drive: the path (`waypoint_count` of `waypoints_m`, x and y in m; the robot
/// starts at the first, facing the second), guidance, dead reckoning, where the robot starts
/// and how many control periods it stands first. Fill it with `wlv_course_default`, then set
/// the waypoints (a trace's course section, after its flag, word for word).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WlvCourse {
    /// Waypoints used (2 to `WLV_MAX_WAYPOINTS`; 3 or more when closed).
    pub waypoint_count: u32,
    /// 1: the last waypoint joins the first.
    pub closed: u32,
    /// The waypoints, m.
    pub waypoints_m: [[f32; 2]; WLV_MAX_WAYPOINTS],
    /// Guidance.
    pub guidance: WlvGuidanceParams,
    /// Dead reckoning.
    pub odometry: WlvOdometryTuning,
    /// The pose at the first step (dead reckoning starts from it).
    pub start_pose: WlvPose,
    /// Control periods the robot stands before guidance drives it.
    pub start_step: u32,
}

/// What guidance asked in its last step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvGuidanceOutput {
    /// Forward speed, m/s.
    pub speed_m_s: f32,
    /// Yaw rate, rad/s.
    pub yaw_rate_rad_s: f32,
    /// The point pursued, m.
    pub target_m: [f32; 2],
    /// Distance from the path, m, positive left of it.
    pub cross_track_m: f32,
    /// The segment tracked.
    pub segment: u32,
    /// Passes completed.
    pub lap: u32,
    /// 1 once the course is finished.
    pub done: u32,
}

/// What the supervisor did in the step.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvSupervisorReport {
    /// `WLV_STATE_*` after the step.
    pub state: u32,
    /// 1 if the state changed in this step.
    pub changed: u32,
    /// `WLV_FAULT_*` (in the fault state).
    pub fault: u32,
    /// The motor or leg of the fault, where it has one.
    pub fault_index: u32,
    /// Motors derated for overload (bit = motor).
    pub derated: u32,
    /// Time in the state, s.
    pub in_state_s: f32,
}

/// The robot's answer: the motors' command and what the software did.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvRobotOutput {
    /// The torques and the controller's status.
    pub command: WlvCommand,
    /// The set point the attitude controller was given (guidance's on a course).
    pub setpoint: WlvSetpoint,
    /// 1 on a course: `pose` holds the pose guidance was given.
    pub has_pose: u32,
    /// Dead reckoning's pose, or the input's fix.
    pub pose: WlvPose,
    /// 1 once guidance has run: `guidance` holds its last output.
    pub has_guidance: u32,
    /// Guidance's last output.
    pub guidance: WlvGuidanceOutput,
    /// 1 with a supervisor: `supervisor` holds its report.
    pub has_supervisor: u32,
    /// The supervisor's report.
    pub supervisor: WlvSupervisorReport,
}

/// A robot's storage, for the caller to place (a `static`, typically); opaque like
/// `WlvController`.
#[repr(C)]
pub struct WlvRobot {
    /// The software (parameters, state), opaque.
    pub storage: [u64; WLV_ROBOT_WORDS],
    /// Set by the init functions.
    pub initialised: u32,
}

// The storage holds a robot; the input is a trace record and the course its section, field for
// field.
const _: () =
    assert!(size_of::<Robot<f32>>() <= 8 * WLV_ROBOT_WORDS && align_of::<Robot<f32>>() <= 8);
const _: () = assert!(size_of::<WlvRobotInput>() == 4 * ROBOT_INPUT_WORDS);
const _: () = assert!(size_of::<WlvCourse>() == 4 * (COURSE_WORDS - 1));
const _: () = assert!(size_of::<WlvGuidanceParams>() == 4 * COURSE_PARAM_WORDS);
const _: () = assert!(size_of::<WlvOdometryTuning>() == 4 * ODOMETRY_WORDS);

impl WlvPose {
    fn of(p: Pose2<f32>) -> Self {
        Self {
            x_m: p.x_m,
            y_m: p.y_m,
            yaw_rad: p.yaw_rad,
        }
    }

    fn pose(self) -> Pose2<f32> {
        Pose2 {
            x_m: self.x_m,
            y_m: self.y_m,
            yaw_rad: self.yaw_rad,
        }
    }
}

impl WlvRobotInput {
    /// The input's words (a trace record).
    pub fn to_words(self) -> [u32; ROBOT_INPUT_WORDS] {
        // SAFETY: repr(C) structs of 4-byte f32/u32 fields only, 49 in all (asserted above),
        // so no padding and any pattern valid.
        unsafe { core::mem::transmute::<Self, [u32; ROBOT_INPUT_WORDS]>(self) }
    }

    /// The input from its words.
    pub fn from_words(w: [u32; ROBOT_INPUT_WORDS]) -> Self {
        // SAFETY: as in `to_words`.
        unsafe { core::mem::transmute::<[u32; ROBOT_INPUT_WORDS], Self>(w) }
    }

    /// wlv-ctrl's input, or `None` if the request or the fix's flag is not one of its values
    /// (the same values `decode_robot_input` gives of the words; field by field, since a step
    /// through the words copies the input twice more).
    #[inline(always)]
    pub fn to_input(&self) -> Option<RobotInput<f32>> {
        let request = request_from_word(self.request)?;
        let pose_fix = match self.has_pose_fix {
            0 => None,
            1 => Some(self.pose_fix.pose()),
            _ => return None,
        };
        Some(RobotInput {
            sensors: self.sensors.to_sensors(),
            setpoint: self.setpoint.to_setpoint(),
            request,
            pose_fix,
        })
    }
}

impl WlvGuidanceParams {
    fn to_words(self) -> [u32; COURSE_PARAM_WORDS] {
        // SAFETY: 12 four-byte fields (asserted above), no padding, any pattern valid.
        unsafe { core::mem::transmute::<Self, [u32; COURSE_PARAM_WORDS]>(self) }
    }

    fn from_words(w: [u32; COURSE_PARAM_WORDS]) -> Self {
        // SAFETY: as in `to_words`.
        unsafe { core::mem::transmute::<[u32; COURSE_PARAM_WORDS], Self>(w) }
    }
}

impl WlvOdometryTuning {
    fn to_words(self) -> [u32; ODOMETRY_WORDS] {
        // SAFETY: 12 four-byte fields (asserted above), no padding, any pattern valid.
        unsafe { core::mem::transmute::<Self, [u32; ODOMETRY_WORDS]>(self) }
    }

    fn from_words(w: [u32; ODOMETRY_WORDS]) -> Self {
        // SAFETY: as in `to_words`.
        unsafe { core::mem::transmute::<[u32; ODOMETRY_WORDS], Self>(w) }
    }
}

impl Default for WlvCourse {
    /// No waypoints; guidance's and dead reckoning's defaults; starting at the origin at once.
    fn default() -> Self {
        Self {
            waypoint_count: 0,
            closed: 0,
            waypoints_m: [[0.0; 2]; WLV_MAX_WAYPOINTS],
            guidance: WlvGuidanceParams::from_words(encode_guidance_params(&Default::default())),
            odometry: WlvOdometryTuning::from_words(encode_odometry(&OdometryTuning::default())),
            start_pose: WlvPose::default(),
            start_step: 0,
        }
    }
}

/// Why a course is refused, as the error message's pieces.
fn course_error(e: GuidanceError) -> [&'static str; 4] {
    match e {
        GuidanceError::WaypointCount(_) => [
            "course.waypoint_count: allowed 2 to 64 (3 or more when closed)",
            "",
            "",
            "",
        ],
        GuidanceError::NotFinite(_) => ["course.waypoints_m: a waypoint is not finite", "", "", ""],
        GuidanceError::Repeated(_) => [
            "course.waypoints_m: a waypoint within 1 mm of the one before it",
            "",
            "",
            "",
        ],
        GuidanceError::Invalid(field, allowed) => {
            ["course.guidance.", field, ": allowed ", allowed]
        }
    }
}

impl WlvCourse {
    /// wlv-ctrl's course, or why not (the message's pieces, and the code).
    pub fn to_plan(&self) -> Result<CoursePlan<f32>, ([&'static str; 4], i32)> {
        let count = self.waypoint_count as usize;
        let points = self.waypoints_m.get(..count).ok_or((
            course_error(GuidanceError::WaypointCount(count)),
            WLV_ERR_PARAMS,
        ))?;
        let closed = match self.closed {
            0 => false,
            1 => true,
            _ => {
                return Err((
                    ["course.closed: allowed 0 or 1", "", "", ""],
                    WLV_ERR_PARAM_WORDS,
                ))
            }
        };
        let params = decode_guidance_params(&self.guidance.to_words()).ok_or((
            ["course.guidance.law: allowed 0 or 1", "", "", ""],
            WLV_ERR_PARAM_WORDS,
        ))?;
        let odometry = decode_odometry(&self.odometry.to_words()).ok_or((
            ["course.odometry.inertial: allowed 0 or 1", "", "", ""],
            WLV_ERR_PARAM_WORDS,
        ))?;
        let path = Path::new(points, closed).map_err(|e| (course_error(e), WLV_ERR_PARAMS))?;
        let guidance =
            Guidance::new(path, params).map_err(|e| (course_error(e), WLV_ERR_PARAMS))?;
        Ok(CoursePlan {
            guidance,
            odometry,
            start_pose: self.start_pose.pose(),
            start_step: self.start_step,
        })
    }
}

fn guidance_out(g: &GuidanceOutput<f32>) -> WlvGuidanceOutput {
    WlvGuidanceOutput {
        speed_m_s: g.speed_m_s,
        yaw_rate_rad_s: g.yaw_rate_rad_s,
        target_m: [g.target_m.x, g.target_m.y],
        cross_track_m: g.cross_track_m,
        segment: u32::try_from(g.segment).unwrap_or(u32::MAX),
        lap: g.lap,
        done: u32::from(g.done),
    }
}

fn supervisor_report(r: &SupervisorReport<f32>) -> WlvSupervisorReport {
    let state = match r.state {
        SupervisorState::Passive => WLV_STATE_PASSIVE,
        SupervisorState::StandUp => WLV_STATE_STAND_UP,
        SupervisorState::Drive => WLV_STATE_DRIVE,
        SupervisorState::SitDown => WLV_STATE_SIT_DOWN,
        SupervisorState::Damping => WLV_STATE_DAMPING,
        SupervisorState::Fault => WLV_STATE_FAULT,
    };
    let (fault, fault_index) = match r.fault {
        None => (WLV_FAULT_NONE, 0),
        Some(FaultReason::TipOver) => (WLV_FAULT_TIP_OVER, 0),
        Some(FaultReason::StaleImu) => (WLV_FAULT_STALE_IMU, 0),
        Some(FaultReason::RejectedInput) => (WLV_FAULT_REJECTED_INPUT, 0),
        Some(FaultReason::JointRange(i)) => (WLV_FAULT_JOINT_RANGE, i),
        Some(FaultReason::Overload(i)) => (WLV_FAULT_OVERLOAD, i),
        Some(FaultReason::WheelSpin(i)) => (WLV_FAULT_WHEEL_SPIN, i),
        Some(FaultReason::LegCollapse(i)) => (WLV_FAULT_LEG_COLLAPSE, i),
        Some(FaultReason::Saturated(i)) => (WLV_FAULT_SATURATED, i),
        Some(FaultReason::LegAstray(i)) => (WLV_FAULT_LEG_ASTRAY, i),
    };
    WlvSupervisorReport {
        state,
        changed: u32::from(r.changed),
        fault,
        fault_index: u32::from(fault_index),
        derated: u32::from(r.derated),
        in_state_s: r.in_state_s,
    }
}

impl WlvRobotOutput {
    /// The C view of the robot's answer.
    pub fn from_output(o: &RobotOutput<f32>) -> Self {
        let mut out = Self::default();
        out.set(o);
        out
    }

    /// Writes the robot's answer in place (field by field: a step copies no whole output).
    fn set(&mut self, o: &RobotOutput<f32>) {
        let r = &o.report;
        self.command = WlvCommand::from_command(&o.command);
        self.setpoint = WlvSetpoint::from_setpoint(&r.setpoint);
        self.has_pose = u32::from(r.pose.is_some());
        self.pose = r.pose.map(WlvPose::of).unwrap_or_default();
        self.has_guidance = u32::from(r.guidance.is_some());
        self.guidance = r.guidance.as_ref().map(guidance_out).unwrap_or_default();
        self.has_supervisor = u32::from(r.supervisor.is_some());
        self.supervisor = r
            .supervisor
            .as_ref()
            .map(supervisor_report)
            .unwrap_or_default();
    }
}

/// Puts `robot` (initialised) into `storage`.
pub(crate) fn store(storage: &mut WlvRobot, robot: Robot<f32>) {
    // SAFETY: the storage is large and aligned enough (asserted above) and owned by
    // `storage`; a robot is plain data (no Drop), so overwriting one is fine.
    unsafe { core::ptr::write(storage.storage.as_mut_ptr().cast::<Robot<f32>>(), robot) };
    storage.initialised = INITIALISED;
}

/// Fills `out` with a course of no waypoints and guidance's and dead reckoning's defaults.
///
/// # Safety
/// `out` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_course_default(out: *mut WlvCourse) -> i32 {
    // SAFETY: the caller's promise
    match unsafe { out.as_mut() } {
        Some(out) => {
            *out = WlvCourse::default();
            WLV_OK
        }
        None => WLV_ERR_NULL,
    }
}

/// Checks everything and puts the robot's software in its initial state into `robot`: the
/// controller of `params`, under the supervisor of `supervisor` (NULL: none; the robot then
/// drives from its first step), driving `course` (NULL: none; the operator's set point
/// drives). On `WLV_ERR_PARAMS` or `WLV_ERR_PARAM_WORDS`, `err` (may be NULL) names the field
/// and its range, and `robot` is left uninitialised.
///
/// # Safety
/// `robot` NULL or valid for writes; `params` NULL or valid for reads; `supervisor` and
/// `course` NULL or valid for reads; `err` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_robot_init(
    robot: *mut WlvRobot,
    params: *const WlvParams,
    supervisor: *const WlvSupervisorParams,
    course: *const WlvCourse,
    err: *mut WlvError,
) -> i32 {
    // SAFETY: the caller's promise
    let (Some(storage), Some(params)) = (unsafe { robot.as_mut() }, unsafe { params.as_ref() })
    else {
        return WLV_ERR_NULL;
    };
    storage.initialised = 0;
    let Some(p) = params.to_params() else {
        report(
            err,
            &["mode, estimator_source, attitude_source or a *_enabled flag is not one of its values"],
        );
        return WLV_ERR_PARAM_WORDS;
    };
    let mut r = match Robot::new(p) {
        Ok(r) => r,
        Err(e) => {
            report(err, &describe(&e));
            return WLV_ERR_PARAMS;
        }
    };
    // SAFETY: the caller's promise: NULL or valid
    if let Some(s) = unsafe { supervisor.as_ref() } {
        r = match r.supervised(s.to_params()) {
            Ok(r) => r,
            Err(e) => {
                report(err, &describe(&e));
                return WLV_ERR_PARAMS;
            }
        };
    }
    // SAFETY: the caller's promise: NULL or valid
    if let Some(c) = unsafe { course.as_ref() } {
        match c.to_plan() {
            Ok(plan) => r = r.driving(plan),
            Err((why, code)) => {
                report(err, &why);
                return code;
            }
        }
    }
    store(storage, r);
    WLV_OK
}

/// One control period of the whole software: what the robot measures and its operator asks
/// in, the motors' command and the report out. Returns `WLV_OK`, `WLV_INPUT_REJECTED` (the
/// controller refused the sensors: the command is its safe output), or an error (then `out` is
/// untouched; an unknown request or pose-fix flag is `WLV_ERR_PARAM_WORDS`).
///
/// # Safety
/// Each pointer NULL or valid (`out` for writes); `robot` not used by another call at the same
/// time.
#[no_mangle]
pub unsafe extern "C" fn wlv_robot_step(
    robot: *mut WlvRobot,
    input: *const WlvRobotInput,
    out: *mut WlvRobotOutput,
) -> i32 {
    // SAFETY: the caller's promise
    let Some(out) = (unsafe { out.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    // SAFETY: the caller's promise
    unsafe { step(robot, input, |o| out.set(o)) }
}

/// [`wlv_robot_step`] writing only the motors' command: a motor loop's step (the report stays
/// in the robot: `wlv_robot_output` reads it when wanted). The same codes.
///
/// # Safety
/// As [`wlv_robot_step`].
#[no_mangle]
pub unsafe extern "C" fn wlv_robot_step_command(
    robot: *mut WlvRobot,
    input: *const WlvRobotInput,
    out: *mut WlvCommand,
) -> i32 {
    // SAFETY: the caller's promise
    let Some(out) = (unsafe { out.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    // SAFETY: the caller's promise
    unsafe {
        step(robot, input, |o| {
            *out = WlvCommand::from_command(&o.command)
        })
    }
}

/// The last step's whole answer (before the first: no torques, and the report's parts the
/// software has, at their start).
///
/// # Safety
/// `robot` NULL or valid; `out` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_robot_output(robot: *const WlvRobot, out: *mut WlvRobotOutput) -> i32 {
    // SAFETY: the caller's promise
    let (Some(storage), Some(out)) = (unsafe { robot.as_ref() }, unsafe { out.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    if storage.initialised != INITIALISED {
        return WLV_ERR_NOT_INITIALISED;
    }
    // SAFETY: written by an init function (the marker says so)
    let r = unsafe { &*storage.storage.as_ptr().cast::<Robot<f32>>() };
    out.set(r.output());
    WLV_OK
}

/// One step of the robot in `robot` on `input`, its answer handed to `write`.
///
/// # Safety
/// `robot` and `input` NULL or valid; `robot` not used by another call at the same time.
#[inline(always)]
unsafe fn step(
    robot: *mut WlvRobot,
    input: *const WlvRobotInput,
    write: impl FnOnce(&RobotOutput<f32>),
) -> i32 {
    // SAFETY: the caller's promise
    let (Some(storage), Some(input)) = (unsafe { robot.as_mut() }, unsafe { input.as_ref() })
    else {
        return WLV_ERR_NULL;
    };
    if storage.initialised != INITIALISED {
        return WLV_ERR_NOT_INITIALISED;
    }
    // SAFETY: written by an init function (the marker says so)
    let r = unsafe { &mut *storage.storage.as_mut_ptr().cast::<Robot<f32>>() };
    let Some(input) = input.to_input() else {
        return WLV_ERR_PARAM_WORDS;
    };
    let o = r.step(&input);
    write(o);
    if o.command.status.input_rejected {
        WLV_INPUT_REJECTED
    } else {
        WLV_OK
    }
}
