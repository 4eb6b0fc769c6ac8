//! The controller's inputs and outputs as 32-bit words, exactly (f32 as its bits): one layout
//! shared by the simulation's controller-I/O log, `wlv replay`, and the firmware that replays a
//! recorded trace on the MCU, so that all three compare bit for bit. A trace file also carries
//! the controller's parameters, so that the MCU runs the same controller as the recorded run.

use crate::{
    Command, Controller, HeightReference, Mode, ParamError, Params, PidConfig, Request, Sensors,
    Setpoint, Supervisor, SupervisorParams, VerticalSource,
};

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
/// Layout version of the input and output records (the MCAP's `/controller/io` too).
pub const TRACE_VERSION: u32 = 2;
/// Layout version of a trace file: 3 added the parameters, 4 the attitude source and the AHRS,
/// 5 the supervisor.
pub const TRACE_FILE_VERSION: u32 = 5;
/// Words of the parameters ([`encode_params`]).
pub const PARAM_WORDS: usize = 75;
/// Words of the supervisor's parameters.
pub const SUPERVISOR_PARAM_WORDS: usize = 22;
/// Most operator requests a trace carries.
pub const MAX_TRACE_REQUESTS: usize = 16;
/// Words of a trace's supervisor section: 1 if the run was supervised (else 0 and the rest
/// zero), its parameters, the request count, then (step, request) pairs.
pub const SUPERVISOR_WORDS: usize = 2 + SUPERVISOR_PARAM_WORDS + 2 * MAX_TRACE_REQUESTS;
/// Bytes of a trace file's header: magic, file version, record layout version, words per
/// record, record count, words of parameters (u32 LE), then the parameters and the supervisor
/// section.
pub const TRACE_HEADER_BYTES: usize = 24 + 4 * (PARAM_WORDS + SUPERVISOR_WORDS);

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

/// One parameter field, as [`visit_params`] hands it over.
enum Field<'a> {
    F32(&'a mut f32),
    Bool(&'a mut bool),
    U32(&'a mut u32),
    Mode(&'a mut Mode),
    Source(&'a mut VerticalSource),
    Attitude(&'a mut crate::AttitudeSource),
}

/// A PID's five gains and limits.
fn visit_pid(c: &mut PidConfig<f32>, v: &mut impl FnMut(Field<'_>)) {
    for x in [
        &mut c.kp,
        &mut c.ki,
        &mut c.kd,
        &mut c.d_filter_hz,
        &mut c.output_limit,
    ] {
        v(Field::F32(x));
    }
}

/// Every field of `p`, once each, in the order of the words.
fn visit_params(p: &mut Params<f32>, v: &mut impl FnMut(Field<'_>)) {
    use Field::{Bool, F32, U32};
    let g = &mut p.geometry;
    for x in [
        &mut g.thigh_length_m,
        &mut g.calf_length_m,
        &mut g.wheel_radius_m,
        &mut g.wheel_width_m,
        &mut g.hip_front_x_m,
        &mut g.hip_rear_x_m,
        &mut g.hip_y_m,
        &mut g.hip_z_m,
        &mut g.wheel_outboard_m,
        &mut g.front_default.hip_rad,
        &mut g.front_default.knee_rad,
        &mut g.rear_default.hip_rad,
        &mut g.rear_default.knee_rad,
        &mut g.stand_height_m,
    ] {
        v(F32(x));
    }
    v(Field::Mode(&mut p.mode));
    for x in [
        &mut p.vmc.kpx,
        &mut p.vmc.kdx,
        &mut p.vmc.kpz,
        &mut p.vmc.kdz,
        &mut p.ik_comp_kp_nm_per_deg,
        &mut p.position.kp_nm_per_rad,
        &mut p.position.kd_nm_s_per_rad,
        &mut p.position.ki_nm_per_rad_s,
    ] {
        v(F32(x));
    }
    let a = &mut p.attitude;
    visit_pid(&mut a.pitch, v);
    visit_pid(&mut a.roll, v);
    visit_pid(&mut a.height, v);
    for x in [
        &mut a.pitch_enabled,
        &mut a.roll_enabled,
        &mut a.height_enabled,
    ] {
        v(Bool(x));
    }
    let (w, st) = (&mut p.wheel, &mut p.steering);
    let (jm, wm, pl) = (
        &mut p.joint_motor,
        &mut p.wheel_motor,
        &mut p.posture_limits,
    );
    for x in [
        &mut w.kp_nm_s_per_rad,
        &mut w.ki_nm_per_rad,
        &mut w.max_accel_rad_s2,
        &mut st.kp_m_s_per_rad_s,
        &mut st.ki_m_s_per_rad,
        &mut st.feedforward,
        &mut st.max_differential_m_s,
        &mut st.turn_inset_m,
        &mut st.inset_full_rate_rad_s,
        &mut st.inset_rate_m_s,
        &mut jm.peak_torque_nm,
        &mut jm.continuous_torque_nm,
        &mut jm.no_load_speed_rad_s,
        &mut wm.peak_torque_nm,
        &mut wm.continuous_torque_nm,
        &mut wm.no_load_speed_rad_s,
        &mut pl.max_tilt_rad,
        &mut pl.min_stand_height_m,
        &mut pl.max_stand_height_m,
        &mut p.skyhook.kpz,
        &mut p.skyhook.kdz,
        &mut p.skyhook.leg_kdz,
        &mut p.skyhook.supported_mass_kg,
        &mut p.skyhook.ki,
    ] {
        v(F32(x));
    }
    v(Field::Source(&mut p.estimator.source));
    for x in [
        &mut p.estimator.crossover_hz,
        &mut p.estimator.damping,
        &mut p.estimator.bias_crossover_hz,
        &mut p.ik_margin_rad,
    ] {
        v(F32(x));
    }
    v(U32(&mut p.max_hold_steps));
    v(Field::Attitude(&mut p.attitude_source));
    for x in [&mut p.ahrs.kp, &mut p.ahrs.ki, &mut p.ahrs.gate] {
        v(F32(x));
    }
}

/// A mode's word.
const fn mode_word(m: Mode) -> u32 {
    match m {
        Mode::Position => 0,
        Mode::GroundRelative => 1,
        Mode::Vmc => 2,
        Mode::VmcIk => 3,
        Mode::Attitude => 4,
        Mode::Skyhook => 5,
    }
}

/// The parameters as words (f32 as their bits; flags, the mode and the estimator's source as
/// small integers).
pub fn encode_params(p: &Params<f32>) -> [u32; PARAM_WORDS] {
    let mut w = [0u32; PARAM_WORDS];
    let mut slots = w.iter_mut();
    let mut copy = *p;
    visit_params(&mut copy, &mut |f| {
        let word = match f {
            Field::F32(x) => x.to_bits(),
            Field::Bool(b) => u32::from(*b),
            Field::U32(u) => *u,
            Field::Mode(m) => mode_word(*m),
            Field::Source(s) => match s {
                VerticalSource::Truth => 0,
                VerticalSource::Inertial => 1,
            },
            Field::Attitude(a) => match a {
                crate::AttitudeSource::Imu => 0,
                crate::AttitudeSource::Ahrs => 1,
            },
        };
        if let Some(slot) = slots.next() {
            *slot = word;
        }
    });
    w
}

/// The parameters back from their words, or `None` if a flag, the mode or the source is not
/// one of its values (they are not validated: [`crate::Controller::new`] does that).
pub fn decode_params(w: &[u32; PARAM_WORDS]) -> Option<Params<f32>> {
    let mut p = Params::<f32>::default();
    let mut words = w.iter().copied();
    let mut ok = true;
    visit_params(&mut p, &mut |f| {
        let word = words.next().unwrap_or(u32::MAX);
        match f {
            Field::F32(x) => *x = f32::from_bits(word),
            Field::Bool(b) => {
                ok &= word <= 1;
                *b = word == 1;
            }
            Field::U32(u) => *u = word,
            Field::Mode(m) => match Mode::ALL.iter().find(|c| mode_word(**c) == word) {
                Some(c) => *m = *c,
                None => ok = false,
            },
            Field::Source(s) => {
                ok &= word <= 1;
                *s = if word == 1 {
                    VerticalSource::Inertial
                } else {
                    VerticalSource::Truth
                };
            }
            Field::Attitude(a) => {
                ok &= word <= 1;
                *a = if word == 1 {
                    crate::AttitudeSource::Ahrs
                } else {
                    crate::AttitudeSource::Imu
                };
            }
        }
    });
    ok.then_some(p)
}

/// A supervised run's supervisor in a trace: its parameters and the operator's requests, each
/// at the index of the record (from the trace's first) whose step received it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TraceSupervisor {
    /// The supervisor's parameters.
    pub params: SupervisorParams<f32>,
    /// (record index, request), in index order; the first `count` are used.
    pub requests: [(u32, Request); MAX_TRACE_REQUESTS],
    /// Requests used.
    pub count: usize,
}

impl TraceSupervisor {
    /// The supervisor's parameters and no request yet.
    pub fn new(params: SupervisorParams<f32>) -> Self {
        Self {
            params,
            requests: [(0, Request::None); MAX_TRACE_REQUESTS],
            count: 0,
        }
    }

    /// Adds a request at record `step` (at or after the last one's); false if full or out of
    /// order.
    pub fn push(&mut self, step: u32, request: Request) -> bool {
        let in_order = match self.count.checked_sub(1).and_then(|i| self.requests.get(i)) {
            Some((last, _)) => step >= *last,
            None => true,
        };
        match self.requests.get_mut(self.count) {
            Some(slot) if in_order => {
                *slot = (step, request);
                self.count += 1;
                true
            }
            _ => false,
        }
    }

    /// The request record `step` receives: the last of those at that index (as the
    /// simulation's supervised controller takes the last of the requests due at one step), or
    /// none.
    pub fn request_at(&self, step: u32) -> Request {
        let mut out = Request::None;
        for (at, r) in self.requests.iter().take(self.count) {
            if *at == step {
                out = *r;
            }
        }
        out
    }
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

/// Every supervisor parameter, in the order of the words.
fn supervisor_fields(p: &mut SupervisorParams<f32>, v: &mut impl FnMut(Field<'_>)) {
    use Field::{F32, U32};
    for x in [
        &mut p.stand_up_s,
        &mut p.sit_down_s,
        &mut p.sit_stand_height_m,
        &mut p.max_tilt_rad,
    ] {
        v(F32(x));
    }
    v(U32(&mut p.stale_imu_steps));
    v(U32(&mut p.rejected_steps));
    for x in [
        &mut p.joint_margin_rad,
        &mut p.overload_derate_s,
        &mut p.overload_stop_s,
        &mut p.derate_factor,
        &mut p.wheel_spin_rad_s,
        &mut p.wheel_spin_s,
        &mut p.collapse_m,
        &mut p.collapse_s,
        &mut p.saturated_s,
        &mut p.astray_m,
        &mut p.astray_s,
        &mut p.joint_damping_nm_s_per_rad,
        &mut p.wheel_damping_nm_s_per_rad,
        &mut p.max_joint_step_nm,
        &mut p.max_wheel_step_nm,
        &mut p.blend_s,
    ] {
        v(F32(x));
    }
}

/// The supervisor's parameters as words (f32 as their bits, the step counts as integers).
pub fn encode_supervisor_params(p: &SupervisorParams<f32>) -> [u32; SUPERVISOR_PARAM_WORDS] {
    let mut w = [0u32; SUPERVISOR_PARAM_WORDS];
    let mut slots = w.iter_mut();
    let mut copy = *p;
    supervisor_fields(&mut copy, &mut |f| {
        let word = match f {
            Field::F32(x) => x.to_bits(),
            Field::U32(u) => *u,
            _ => 0,
        };
        if let Some(slot) = slots.next() {
            *slot = word;
        }
    });
    w
}

/// The supervisor's parameters back from their words (any words are some parameters; they
/// are not validated: [`SupervisorParams::validate`] does that).
pub fn decode_supervisor_params(w: &[u32; SUPERVISOR_PARAM_WORDS]) -> SupervisorParams<f32> {
    let mut p = SupervisorParams::<f32>::default();
    let mut words = w.iter().copied();
    supervisor_fields(&mut p, &mut |f| {
        let word = words.next().unwrap_or(0);
        match f {
            Field::F32(x) => *x = f32::from_bits(word),
            Field::U32(u) => *u = word,
            _ => {}
        }
    });
    p
}

/// The supervisor section's words (all zero for an unsupervised run).
pub fn encode_supervisor(sup: Option<&TraceSupervisor>) -> [u32; SUPERVISOR_WORDS] {
    let mut w = [0u32; SUPERVISOR_WORDS];
    let Some(sup) = sup else {
        return w;
    };
    let mut slots = w.iter_mut();
    let mut put = |v: u32| {
        if let Some(slot) = slots.next() {
            *slot = v;
        }
    };
    put(1);
    for v in encode_supervisor_params(&sup.params) {
        put(v);
    }
    put(sup.count as u32);
    for (step, r) in sup.requests {
        put(step);
        put(request_word(r));
    }
    w
}

/// The supervisor section back from its words: `Some(None)` for an unsupervised run, `None` if
/// a word is not valid (a flag, a count or a request out of range, requests out of order).
pub fn decode_supervisor(w: &[u32; SUPERVISOR_WORDS]) -> Option<Option<TraceSupervisor>> {
    let mut words = w.iter().copied();
    let mut next = || words.next().unwrap_or(u32::MAX);
    match next() {
        0 => return Some(None),
        1 => {}
        _ => return None,
    }
    let mut pw = [0u32; SUPERVISOR_PARAM_WORDS];
    for slot in &mut pw {
        *slot = next();
    }
    let params = decode_supervisor_params(&pw);
    let count = next() as usize;
    if count > MAX_TRACE_REQUESTS {
        return None;
    }
    let mut sup = TraceSupervisor::new(params);
    for i in 0..MAX_TRACE_REQUESTS {
        let (step, word) = (next(), next());
        let request = request_from_word(word)?;
        if i < count && !sup.push(step, request) {
            return None;
        }
    }
    Some(Some(sup))
}

/// The controller of a trace, under the trace's supervisor if it has one: what the MCU and
/// the host both run over a trace's records, one call a record.
pub struct TraceController {
    controller: Controller<f32>,
    vehicle: crate::Vehicle<f32>,
    supervisor: Option<(Supervisor<f32>, TraceSupervisor)>,
    step: u32,
}

impl TraceController {
    /// The controller of `params` (validated), supervised by `supervisor` (validated).
    pub fn new(
        params: Params<f32>,
        supervisor: Option<TraceSupervisor>,
    ) -> Result<Self, ParamError<f32>> {
        if let Some(s) = &supervisor {
            s.params.validate()?;
        }
        Ok(Self {
            controller: Controller::new(params)?,
            vehicle: params.vehicle(),
            supervisor: supervisor.map(|s| (Supervisor::new(s.params), s)),
            step: 0,
        })
    }

    /// One record's step: the supervisor's (with the request of this record) or the
    /// controller's.
    #[inline]
    pub fn step(&mut self, sensors: &Sensors<f32>, setpoint: &Setpoint<f32>) -> Command<f32> {
        let cmd = match &mut self.supervisor {
            Some((sup, trace)) => {
                let request = trace.request_at(self.step);
                sup.step(
                    &mut self.controller,
                    &self.vehicle,
                    sensors,
                    setpoint,
                    request,
                )
                .0
            }
            None => self.controller.step(sensors, setpoint),
        };
        self.step = self.step.wrapping_add(1);
        cmd
    }

    /// The controller.
    pub fn controller(&self) -> &Controller<f32> {
        &self.controller
    }
}

/// The header of a trace file of `count` input records run with `params`, supervised by
/// `supervisor` if the run was.
pub fn trace_header(
    count: u32,
    params: &Params<f32>,
    supervisor: Option<&TraceSupervisor>,
) -> [u8; TRACE_HEADER_BYTES] {
    let mut h = [0u8; TRACE_HEADER_BYTES];
    let fields = [
        u32::from_le_bytes(TRACE_MAGIC),
        TRACE_FILE_VERSION,
        TRACE_VERSION,
        INPUT_WORDS as u32,
        count,
        PARAM_WORDS as u32,
    ]
    .into_iter()
    .chain(encode_params(params))
    .chain(encode_supervisor(supervisor));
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

/// Whether `bytes` starts with a trace header of this layout, and its record count.
fn trace_count(bytes: &[u8]) -> Option<usize> {
    let layout = [
        u32::from_le_bytes(TRACE_MAGIC),
        TRACE_FILE_VERSION,
        TRACE_VERSION,
        INPUT_WORDS as u32,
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

/// A trace file's parameters, or `None` if the bytes are not a trace of this layout or the
/// parameters' words are not valid ([`decode_params`]).
pub fn trace_params(bytes: &[u8]) -> Option<Params<f32>> {
    trace_count(bytes)?;
    let mut w = [0u32; PARAM_WORDS];
    for (i, slot) in w.iter_mut().enumerate() {
        *slot = word_at(bytes, 6 + i)?;
    }
    decode_params(&w)
}

/// A trace file's supervisor section: `Some(None)` for an unsupervised run, `None` if the
/// bytes are not a trace of this layout or the section's words are not valid.
pub fn trace_supervisor(bytes: &[u8]) -> Option<Option<TraceSupervisor>> {
    trace_count(bytes)?;
    let mut w = [0u32; SUPERVISOR_WORDS];
    for (i, slot) in w.iter_mut().enumerate() {
        *slot = word_at(bytes, 6 + PARAM_WORDS + i)?;
    }
    decode_supervisor(&w)
}

/// A trace file's records, or `None` if the bytes are not a trace of this layout.
pub fn trace_records(bytes: &[u8]) -> Option<impl Iterator<Item = [u32; INPUT_WORDS]> + '_> {
    let count = trace_count(bytes)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_parameter_has_one_word() {
        let mut n = 0;
        visit_params(&mut Params::default(), &mut |_| n += 1);
        assert_eq!(n, PARAM_WORDS);
    }

    #[test]
    fn every_supervisor_parameter_has_one_word() {
        let mut n = 0;
        supervisor_fields(&mut SupervisorParams::default(), &mut |_| n += 1);
        assert_eq!(n, SUPERVISOR_PARAM_WORDS);
    }

    #[test]
    fn the_supervisor_section_round_trips_and_refuses_bad_words() {
        assert_eq!(decode_supervisor(&encode_supervisor(None)), Some(None));
        let mut sup = TraceSupervisor::new(SupervisorParams {
            stand_up_s: 1.5,
            rejected_steps: 7,
            blend_s: 0.25,
            ..SupervisorParams::default()
        });
        assert!(sup.push(500, Request::StandUp));
        assert!(sup.push(500, Request::Stop));
        assert!(sup.push(900, Request::Reset));
        assert!(!sup.push(899, Request::SitDown), "out of order accepted");
        let w = encode_supervisor(Some(&sup));
        assert_eq!(decode_supervisor(&w), Some(Some(sup)));
        // the last of the requests at one step wins; none elsewhere
        assert_eq!(sup.request_at(500), Request::Stop);
        assert_eq!(sup.request_at(900), Request::Reset);
        assert_eq!(sup.request_at(501), Request::None);
        // a bad flag, an oversized count, an unknown request, requests out of order
        let count_at = 1 + SUPERVISOR_PARAM_WORDS;
        for (i, bad) in [
            (0, 2),
            (count_at, 17),
            (count_at + 2, 5),
            (count_at + 3, 400),
        ] {
            let mut b = w;
            b[i] = bad;
            assert_eq!(decode_supervisor(&b), None, "word {i} = {bad} accepted");
        }
        let mut full = TraceSupervisor::new(SupervisorParams::default());
        for k in 0..MAX_TRACE_REQUESTS as u32 {
            assert!(full.push(k, Request::None));
        }
        assert!(!full.push(100, Request::StandUp), "a 17th request accepted");
    }

    /// The section's size as documented (a flag, 22 parameters, a count, 16 pairs), filled to its
    /// last word by a full list, and read back from a whole trace file's bytes.
    #[test]
    fn the_supervisor_section_sits_after_the_parameters() {
        assert_eq!(SUPERVISOR_WORDS, 56);
        assert_eq!(TRACE_HEADER_BYTES, 24 + 4 * (75 + 56));
        let mut sup = TraceSupervisor::new(SupervisorParams {
            stand_up_s: 1.25,
            ..SupervisorParams::default()
        });
        for k in 0..MAX_TRACE_REQUESTS as u32 {
            assert!(sup.push(10 + k, Request::SitDown));
        }
        let w = encode_supervisor(Some(&sup));
        assert_eq!((w[SUPERVISOR_WORDS - 2], w[SUPERVISOR_WORDS - 1]), (25, 2));
        let params = Params::<f32> {
            ik_margin_rad: 0.03,
            ..Params::default()
        };
        let mut bytes = trace_header(1, &params, Some(&sup)).to_vec();
        bytes.extend([0u8; 4 * INPUT_WORDS]);
        assert_eq!(trace_supervisor(&bytes), Some(Some(sup)));
        assert_eq!(trace_params(&bytes), Some(params));
        assert_eq!(trace_records(&bytes).map(Iterator::count), Some(1));
        let bare = trace_header(1, &params, None);
        assert_eq!(trace_supervisor(&bare), Some(None));
    }

    #[test]
    fn a_full_request_list_round_trips() {
        let mut full = TraceSupervisor::new(SupervisorParams::default());
        for k in 0..MAX_TRACE_REQUESTS as u32 {
            assert!(full.push(k * 3, Request::Stop));
        }
        assert_eq!(
            decode_supervisor(&encode_supervisor(Some(&full))),
            Some(Some(full))
        );
    }

    /// The trace's controller is the bare controller without a supervisor, and under one it is
    /// that supervisor's step with each record's request (a stand-up at record 3).
    #[test]
    fn the_trace_controller_is_the_controller_or_the_supervisor() {
        let params = Params::<f32>::default();
        let s = crate::sensors_at_rest(
            &[wlv_kin::JointAngles::new(2.6, -2.1); 4],
            wlv_kin::Attitude::default(),
            0.001f32,
        );
        let sp = Setpoint::standing(0.335f32);
        let mut bare = TraceController::new(params, None).unwrap();
        let mut plain = Controller::new(params).unwrap();
        for _ in 0..5 {
            assert_eq!(bare.step(&s, &sp), plain.step(&s, &sp));
        }
        assert_eq!(bare.controller().state(), plain.state());

        let mut sup = TraceSupervisor::new(SupervisorParams::default());
        assert!(sup.push(3, Request::StandUp));
        let mut traced = TraceController::new(params, Some(sup)).unwrap();
        let mut by_hand = Supervisor::new(SupervisorParams::default());
        let mut inner = Controller::new(params).unwrap();
        let mut differs_from_bare = false;
        let mut bare = Controller::new(params).unwrap();
        for k in 0..20 {
            let request = if k == 3 {
                Request::StandUp
            } else {
                Request::None
            };
            let want = by_hand
                .step(&mut inner, &params.vehicle(), &s, &sp, request)
                .0;
            let got = traced.step(&s, &sp);
            assert_eq!(got, want, "record {k}");
            differs_from_bare |= got != bare.step(&s, &sp);
        }
        assert!(differs_from_bare, "the supervisor changed nothing");
        // invalid supervisor parameters are refused
        let mut bad = TraceSupervisor::new(SupervisorParams::default());
        bad.params.stand_up_s = -1.0;
        assert!(TraceController::new(params, Some(bad)).is_err());
    }

    #[test]
    fn a_bad_mode_or_flag_word_is_refused() {
        let good = encode_params(&Params::default());
        assert_eq!(decode_params(&good), Some(Params::default()));
        // the mode is word 14 (after the geometry), the first flag 38, the estimator source
        // 65, the attitude source 71
        for (i, bad) in [(14, 6), (38, 2), (65, 2), (71, 2)] {
            let mut w = good;
            w[i] = bad;
            assert_eq!(decode_params(&w), None, "word {i} = {bad} accepted");
        }
    }
}
