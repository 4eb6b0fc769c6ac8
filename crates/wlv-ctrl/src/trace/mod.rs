//! The robot's inputs and outputs as 32-bit words, exactly (f32 as its bits): one layout
//! shared by the simulation's controller-I/O log, `wlv replay`, the C ABI and the firmware that
//! replays a recorded trace on the MCU, so that all of them compare bit for bit.
//!
//! A trace file is a header and records. The header carries everything the robot's software
//! was built from (the controller's parameters, the supervisor's, the course with its guidance
//! and dead reckoning), so that the MCU runs the same [`Robot`] as the recorded run; each record
//! is one control period's [`RobotInput`]: the sensors, the operator's set point and request,
//! and a pose fix if the run had one.

mod course;
pub mod lockstep;
mod params;
mod policy;
#[cfg(test)]
mod tests;

pub use course::{decode_course, encode_course};
pub use params::{
    decode_guidance_params, decode_odometry, decode_params, decode_supervisor_params,
    encode_guidance_params, encode_odometry, encode_params, encode_supervisor_params,
};
pub use policy::{PolicyHeader, POLICY_HEADER_WORDS, POLICY_MAGIC, POLICY_VERSION};

use crate::guidance::Pose2;
use crate::{
    Command, Controller, CoursePlan, HeightReference, ParamError, Params, Request, Robot,
    RobotInput, Sensors, Setpoint, SupervisorParams, Vehicle, VehicleController,
};

/// Words of the sensors.
pub const SENSOR_WORDS: usize = 36;
/// Words of a set point.
pub const SETPOINT_WORDS: usize = 8;
/// Words of the controller's input (`/controller/io`'s `input`): the sensors and the set point
/// it was given.
pub const INPUT_WORDS: usize = SENSOR_WORDS + SETPOINT_WORDS;
/// Words of what the operator gave the robot in a period (`/controller/io`'s `operator`): the
/// set point (8), the request (1), and the pose fix (a flag and x, y, yaw).
pub const OPERATOR_WORDS: usize = SETPOINT_WORDS + 1 + 4;
/// Words of one trace record, the robot's input: the sensors, then the operator's words.
pub const ROBOT_INPUT_WORDS: usize = SENSOR_WORDS + OPERATOR_WORDS;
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
/// Layout version of the records (the MCAP's `/controller/io` too): 3 added the operator's
/// words.
pub const TRACE_VERSION: u32 = 3;
/// Layout version of a trace file: 3 added the parameters, 4 the attitude source and the AHRS,
/// 5 the supervisor, 6 the course (the robot's whole software) and the operator's requests in
/// the records, 7 the AHRS's level calibration.
pub const TRACE_FILE_VERSION: u32 = 7;
/// Words of the parameters ([`encode_params`]).
pub const PARAM_WORDS: usize = 76;
/// Words of the supervisor's parameters.
pub const SUPERVISOR_PARAM_WORDS: usize = 22;
/// Words of a trace's supervisor section: 1 if the run was supervised (else 0 and the rest
/// zero), then its parameters.
pub const SUPERVISOR_WORDS: usize = 1 + SUPERVISOR_PARAM_WORDS;
/// Words of guidance's parameters.
pub const COURSE_PARAM_WORDS: usize = 12;
/// Words of the dead reckoning's tuning.
pub const ODOMETRY_WORDS: usize = 12;
/// Words of a trace's course section: 1 if the run drove a course (else 0 and the rest zero),
/// the waypoint count, closed (0 or 1), [`crate::guidance::MAX_WAYPOINTS`] (x, y) pairs,
/// guidance's parameters, the dead reckoning's tuning, the start pose (x, y, yaw) and the
/// start step.
pub const COURSE_WORDS: usize =
    3 + 2 * crate::guidance::MAX_WAYPOINTS + COURSE_PARAM_WORDS + ODOMETRY_WORDS + 3 + 1;
/// Bytes of a trace file's header: magic, file version, record layout version, words per
/// record, record count, words of parameters (u32 LE), then the parameters, the supervisor
/// section and the course section.
pub const TRACE_HEADER_BYTES: usize = 24 + 4 * (PARAM_WORDS + SUPERVISOR_WORDS + COURSE_WORDS);

/// Hands `words` to consecutive slots of `w`, from its start.
struct Words<'a, const N: usize> {
    slots: core::slice::IterMut<'a, u32>,
}

impl<'a, const N: usize> Words<'a, N> {
    fn new(w: &'a mut [u32; N]) -> Self {
        Self {
            slots: w.iter_mut(),
        }
    }

    fn put(&mut self, v: u32) {
        if let Some(slot) = self.slots.next() {
            *slot = v;
        }
    }

    fn f32s(&mut self, vs: &[f32]) {
        for v in vs {
            self.put(v.to_bits());
        }
    }
}

/// The sensors as words.
fn put_sensors<const N: usize>(w: &mut Words<'_, N>, s: &Sensors<f32>) {
    let i = &s.imu;
    w.f32s(&[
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
    ]);
    w.put(u32::from(i.has_velocity));
    w.put(i.height_m.to_bits());
    w.put(u32::from(i.has_height));
    for l in &s.legs {
        w.f32s(&[
            l.hip_rad,
            l.hip_rad_s,
            l.knee_rad,
            l.knee_rad_s,
            l.wheel_rad_s,
        ]);
    }
    w.put(s.dt_s.to_bits());
}

/// A set point as words.
fn put_setpoint<const N: usize>(w: &mut Words<'_, N>, sp: &Setpoint<f32>) {
    w.f32s(&[sp.roll_rad, sp.pitch_rad, sp.height_m]);
    w.put(match sp.height_reference {
        HeightReference::Ground => 0,
        HeightReference::World => 1,
    });
    w.f32s(&[sp.wheel_speed_rad_s, sp.speed_m_s, sp.yaw_rate_rad_s]);
    w.put(u32::from(sp.yaw_control));
}

/// Reads consecutive words.
struct Reader<I: Iterator<Item = u32>> {
    words: I,
}

impl<I: Iterator<Item = u32>> Reader<I> {
    fn word(&mut self) -> u32 {
        self.words.next().unwrap_or(0)
    }

    fn f(&mut self) -> f32 {
        f32::from_bits(self.word())
    }

    fn sensors(&mut self) -> Sensors<f32> {
        let mut s = Sensors::<f32>::default();
        let i = &mut s.imu;
        i.attitude.roll_rad = self.f();
        i.attitude.pitch_rad = self.f();
        i.attitude.yaw_rad = self.f();
        i.angular_velocity_rad_s.x = self.f();
        i.angular_velocity_rad_s.y = self.f();
        i.angular_velocity_rad_s.z = self.f();
        i.linear_acceleration_m_s2.x = self.f();
        i.linear_acceleration_m_s2.y = self.f();
        i.linear_acceleration_m_s2.z = self.f();
        i.velocity_m_s.x = self.f();
        i.velocity_m_s.y = self.f();
        i.velocity_m_s.z = self.f();
        i.has_velocity = self.word() != 0;
        i.height_m = self.f();
        i.has_height = self.word() != 0;
        for l in &mut s.legs {
            l.hip_rad = self.f();
            l.hip_rad_s = self.f();
            l.knee_rad = self.f();
            l.knee_rad_s = self.f();
            l.wheel_rad_s = self.f();
        }
        s.dt_s = self.f();
        s
    }

    fn setpoint(&mut self) -> Setpoint<f32> {
        Setpoint {
            roll_rad: self.f(),
            pitch_rad: self.f(),
            height_m: self.f(),
            height_reference: if self.word() == 1 {
                HeightReference::World
            } else {
                HeightReference::Ground
            },
            wheel_speed_rad_s: self.f(),
            speed_m_s: self.f(),
            yaw_rate_rad_s: self.f(),
            yaw_control: self.word() != 0,
        }
    }
}

/// Whether input word `i` holds an f32 (the others: `has_velocity` 12, `has_height` 14, the
/// height reference 39 and `yaw_control` 43, as 0 or 1).
pub const fn input_is_f32(i: usize) -> bool {
    i < INPUT_WORDS && i != 12 && i != 14 && i != 39 && i != 43
}

/// The controller's input in one step as words: the sensors and the set point it was given.
pub fn encode_input(s: &Sensors<f32>, sp: &Setpoint<f32>) -> [u32; INPUT_WORDS] {
    let mut w = [0u32; INPUT_WORDS];
    let mut words = Words::new(&mut w);
    put_sensors(&mut words, s);
    put_setpoint(&mut words, sp);
    w
}

/// The controller's input back from its words.
pub fn decode_input(w: &[u32; INPUT_WORDS]) -> (Sensors<f32>, Setpoint<f32>) {
    let mut r = Reader {
        words: w.iter().copied(),
    };
    let s = r.sensors();
    (s, r.setpoint())
}

/// What the operator gave the robot in a period as words: the set point, the request, the pose
/// fix (0 or 1, then x, y, yaw; zeros without one).
pub fn encode_operator(input: &RobotInput<f32>) -> [u32; OPERATOR_WORDS] {
    let mut w = [0u32; OPERATOR_WORDS];
    let mut words = Words::new(&mut w);
    put_setpoint(&mut words, &input.setpoint);
    words.put(request_word(input.request));
    let fix = input.pose_fix.unwrap_or_default();
    words.put(u32::from(input.pose_fix.is_some()));
    words.f32s(&[fix.x_m, fix.y_m, fix.yaw_rad]);
    w
}

/// The robot's input in one period as words: the sensors, then the operator's words.
pub fn encode_robot_input(input: &RobotInput<f32>) -> [u32; ROBOT_INPUT_WORDS] {
    let mut w = [0u32; ROBOT_INPUT_WORDS];
    let mut words = Words::new(&mut w);
    put_sensors(&mut words, &input.sensors);
    for v in encode_operator(input) {
        words.put(v);
    }
    w
}

/// The robot's input back from its words, or `None` if the request or the pose fix's flag is
/// not one of its values.
pub fn decode_robot_input(w: &[u32; ROBOT_INPUT_WORDS]) -> Option<RobotInput<f32>> {
    let mut r = Reader {
        words: w.iter().copied(),
    };
    let sensors = r.sensors();
    let setpoint = r.setpoint();
    let request = request_from_word(r.word())?;
    let has_fix = r.word();
    let fix = Pose2 {
        x_m: r.f(),
        y_m: r.f(),
        yaw_rad: r.f(),
    };
    let pose_fix = match has_fix {
        0 => None,
        1 => Some(fix),
        _ => return None,
    };
    Some(RobotInput {
        sensors,
        setpoint,
        request,
        pose_fix,
    })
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

/// A request as its word (the trace's and the C ABI's `WLV_REQUEST_*`).
pub const fn request_word(r: Request) -> u32 {
    match r {
        Request::None => 0,
        Request::StandUp => 1,
        Request::SitDown => 2,
        Request::Stop => 3,
        Request::Reset => 4,
    }
}

/// The request of a word, or `None` if it is not one.
pub const fn request_from_word(w: u32) -> Option<Request> {
    Some(match w {
        0 => Request::None,
        1 => Request::StandUp,
        2 => Request::SitDown,
        3 => Request::Stop,
        4 => Request::Reset,
        _ => return None,
    })
}

/// The supervisor section's words (all zero for an unsupervised run).
pub fn encode_supervisor(params: Option<&SupervisorParams<f32>>) -> [u32; SUPERVISOR_WORDS] {
    let mut w = [0u32; SUPERVISOR_WORDS];
    if let Some(p) = params {
        let mut words = Words::new(&mut w);
        words.put(1);
        for v in encode_supervisor_params(p) {
            words.put(v);
        }
    }
    w
}

/// The supervisor section back from its words: `Some(None)` for an unsupervised run, `None` if
/// the flag is not 0 or 1.
pub fn decode_supervisor(w: &[u32; SUPERVISOR_WORDS]) -> Option<Option<SupervisorParams<f32>>> {
    let mut pw = [0u32; SUPERVISOR_PARAM_WORDS];
    for (slot, v) in pw.iter_mut().zip(w.iter().skip(1)) {
        *slot = *v;
    }
    match w.first() {
        Some(0) => Some(None),
        Some(1) => Some(Some(decode_supervisor_params(&pw))),
        _ => None,
    }
}

/// The header of a trace file of `count` records of the software built from `params`, under
/// the supervisor of `supervisor` and driving `course` if the run had them.
pub fn trace_header(
    count: u32,
    params: &Params<f32>,
    supervisor: Option<&SupervisorParams<f32>>,
    course: Option<&CoursePlan<f32>>,
) -> [u8; TRACE_HEADER_BYTES] {
    let mut h = [0u8; TRACE_HEADER_BYTES];
    let fields = [
        u32::from_le_bytes(TRACE_MAGIC),
        TRACE_FILE_VERSION,
        TRACE_VERSION,
        ROBOT_INPUT_WORDS as u32,
        count,
        PARAM_WORDS as u32,
    ]
    .into_iter()
    .chain(encode_params(params))
    .chain(encode_supervisor(supervisor))
    .chain(encode_course(course));
    for (chunk, v) in h.chunks_exact_mut(4).zip(fields) {
        chunk.copy_from_slice(&v.to_le_bytes());
    }
    h
}

/// The little-endian word `i` of `bytes`.
fn word_at(bytes: &[u8], i: usize) -> Option<u32> {
    let b: [u8; 4] = bytes.get(4 * i..4 * i + 4)?.try_into().ok()?;
    Some(u32::from_le_bytes(b))
}

/// `N` words of `bytes` from word `at`.
fn words_at<const N: usize>(bytes: &[u8], at: usize) -> Option<[u32; N]> {
    let mut w = [0u32; N];
    for (i, slot) in w.iter_mut().enumerate() {
        *slot = word_at(bytes, at + i)?;
    }
    Some(w)
}

/// Whether `bytes` starts with a trace header of this layout (the header's first words alone
/// suffice: the firmware reads a trace record by record), and its record count.
pub fn trace_count(bytes: &[u8]) -> Option<usize> {
    let layout = [
        u32::from_le_bytes(TRACE_MAGIC),
        TRACE_FILE_VERSION,
        TRACE_VERSION,
        ROBOT_INPUT_WORDS as u32,
    ];
    for (i, want) in layout.into_iter().enumerate() {
        if word_at(bytes, i)? != want {
            return None;
        }
    }
    if word_at(bytes, 5)? != PARAM_WORDS as u32 {
        return None;
    }
    Some(word_at(bytes, 4)? as usize)
}

/// A trace file's parameters, or `None` if the bytes do not start with a trace header of this
/// layout or the parameters' words are not valid ([`decode_params`]).
pub fn trace_params(bytes: &[u8]) -> Option<Params<f32>> {
    trace_count(bytes)?;
    decode_params(&words_at(bytes, 6)?)
}

/// A trace file's supervisor: `Some(None)` for an unsupervised run, `None` if the bytes do not
/// start with a trace header of this layout or the section's flag is not valid.
pub fn trace_supervisor(bytes: &[u8]) -> Option<Option<SupervisorParams<f32>>> {
    trace_count(bytes)?;
    decode_supervisor(&words_at(bytes, 6 + PARAM_WORDS)?)
}

/// A trace file's course: `Some(None)` for a run without one, `None` if the bytes do not start
/// with a trace header of this layout or the section is not a valid course.
pub fn trace_course(bytes: &[u8]) -> Option<Option<CoursePlan<f32>>> {
    trace_count(bytes)?;
    decode_course(&words_at(bytes, 6 + PARAM_WORDS + SUPERVISOR_WORDS)?)
}

/// Why a trace's software could not be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TraceError {
    /// The bytes do not start with a trace header of this layout.
    NotATrace,
    /// A section's words hold a value that is none of its field's (a mode, a flag, a law), or
    /// the course is not a valid path.
    BadWords,
    /// The parameters are out of range (the field and its range).
    Refused(ParamError<f32>),
}

impl core::fmt::Display for TraceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            TraceError::NotATrace => write!(
                f,
                "not a wlv trace of file version {TRACE_FILE_VERSION} (magic, version or length wrong)"
            ),
            TraceError::BadWords => write!(
                f,
                "the header's words hold an unknown mode, source, flag or law, or a course that is \
                 not a path"
            ),
            TraceError::Refused(e) => write!(f, "parameters: {e}"),
        }
    }
}

/// The robot's software a trace was recorded with, at its start: the controller of its
/// parameters (validated), under its supervisor and driving its course if it has them.
pub fn trace_robot(bytes: &[u8]) -> Result<Robot<f32>, TraceError> {
    trace_robot_with(bytes, |controller, _| controller)
}

/// [`trace_robot`] with `wrap`'s controller around the trace's (a learned policy on top of
/// it, say), given the vehicle.
pub fn trace_robot_with<C: VehicleController<f32>>(
    bytes: &[u8],
    wrap: impl FnOnce(Controller<f32>, Vehicle<f32>) -> C,
) -> Result<Robot<f32, C>, TraceError> {
    trace_count(bytes).ok_or(TraceError::NotATrace)?;
    let params = trace_params(bytes).ok_or(TraceError::BadWords)?;
    let supervisor = trace_supervisor(bytes).ok_or(TraceError::BadWords)?;
    let course = trace_course(bytes).ok_or(TraceError::BadWords)?;
    let vehicle = params.vehicle();
    let controller = Controller::new(params).map_err(TraceError::Refused)?;
    let mut robot = Robot::with_controller(wrap(controller, vehicle), vehicle);
    if let Some(s) = supervisor {
        robot = robot.supervised(s).map_err(TraceError::Refused)?;
    }
    if let Some(plan) = course {
        robot = robot.driving(plan);
    }
    Ok(robot)
}

/// Record `i` of a trace file's bytes (the header, then whole records), or `None` if there is
/// no such record or its words are not a valid input ([`decode_robot_input`]).
pub fn trace_record(bytes: &[u8], i: usize) -> Option<RobotInput<f32>> {
    let at = TRACE_HEADER_BYTES / 4 + i.checked_mul(ROBOT_INPUT_WORDS)?;
    decode_robot_input(&words_at(bytes, at)?)
}

/// A trace file's records as words, or `None` if the bytes are not a whole trace of this
/// layout.
pub fn trace_records(bytes: &[u8]) -> Option<impl Iterator<Item = [u32; ROBOT_INPUT_WORDS]> + '_> {
    let count = trace_count(bytes)?;
    let body = bytes.get(TRACE_HEADER_BYTES..)?;
    if body.len() != count * ROBOT_INPUT_WORDS * 4 {
        return None;
    }
    Some(body.chunks_exact(ROBOT_INPUT_WORDS * 4).map(|rec| {
        let mut w = [0u32; ROBOT_INPUT_WORDS];
        for (slot, b) in w.iter_mut().zip(rec.chunks_exact(4)) {
            *slot = u32::from_le_bytes(b.try_into().unwrap_or([0; 4]));
        }
        w
    }))
}
