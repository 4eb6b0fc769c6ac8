//! The controller: one `step` from sensor readings and a setpoint to twelve motor torques.

use crate::io::{Command, LegKinematics, LegSensors, LegTorques, Sensors, Setpoint, Status};
use crate::motor::limit_leg;
use crate::{posture, skyhook, steering, vmc};
use crate::{Mode, ParamError, Params, PidState, PidTerms, VerticalState};
use wlv_kin::{
    IkLimits, JointAngles, LegId, LegVector, Mat2, Mat3, Posture, Real, Tilt, Vec2, Vec3,
    VehicleGeometry,
};

/// What the controller computed for one leg in its last step (for logging and plots).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegDiagnostics<T: Real> {
    /// Desired wheel centre in the hip frame (x forward, y down): the virtual spring's set
    /// point, after clamping to the reachable workspace, m.
    pub desired_m: Vec2<T>,
    /// Measured wheel centre in the hip frame (FK of the encoders), m.
    pub measured_m: Vec2<T>,
    /// Virtual force in the hip frame as the thesis writes it: x forward, z *up*, N (Eq 4-6,
    /// 4-7); the force the leg pushes on the ground with is `(x, -z)` in (x, down).
    pub virtual_force_n: Vec2<T>,
    /// Joint angles from the IK of the desired wheel centre; zero in [`Mode::Skyhook`], whose
    /// law uses no joint angles (the controller does not compute them there).
    pub desired_angles: JointAngles<T>,
}

/// What the controller computed in its last step besides the torques.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics<T: Real> {
    /// The posture handed to the leg-vector calculator: the set posture, or in
    /// [`Mode::Attitude`] the virtual desired posture (6.2).
    pub virtual_posture: Posture<T>,
    /// Stand height from the encoders and the IMU's attitude, m.
    pub measured_stand_height_m: T,
    /// The controller's estimate of the centre of mass's world height, m.
    pub world_height_estimate_m: T,
    /// The controller's estimate of the centre of mass's vertical speed, m/s.
    pub vertical_velocity_estimate_m_s: T,
    /// Pitch loop terms, degrees.
    pub pitch_pid: PidTerms<T>,
    /// Roll loop terms, degrees.
    pub roll_pid: PidTerms<T>,
    /// Height loop terms, m.
    pub height_pid: PidTerms<T>,
    /// The attitude the controller used: the IMU's reading, or the AHRS's estimate.
    pub attitude: wlv_kin::Attitude<T>,
    /// The body's yaw rate about the world's z from the gyro, rad/s.
    pub yaw_rate_rad_s: T,
    /// The steering's ground-speed difference, m/s: right wheels `+`, left `-`.
    pub wheel_differential_m_s: T,
    /// Per leg.
    pub legs: [LegDiagnostics<T>; 4],
}

/// The controller's mutable state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerState<T: Real> {
    /// Pitch PID state.
    pub pitch: PidState<T>,
    /// Roll PID state.
    pub roll: PidState<T>,
    /// Height PID state.
    pub height: PidState<T>,
    /// Wheel speed integrators, N m.
    pub wheel_integral_nm: [T; 4],
    /// The wheel speed set point after the rate limit, rad/s (when one is set).
    pub wheel_speed_target_rad_s: T,
    /// The steering's yaw-rate integral, m/s of wheel speed difference.
    pub yaw_integral_m_s: T,
    /// The wheels' inset in a turn, m (`SteeringGains::turn_inset_m`).
    pub turn_inset_m: T,
    /// Skyhook integrators of each hip's tilt error, N (up on the hip).
    pub skyhook_integral_n: [T; 4],
    /// Joint-servo integrators of [`Mode::Position`] (hip, knee per leg), N m.
    pub joint_integral_nm: [[T; 2]; 4],
    /// World height and vertical speed of the centre of mass, as estimated.
    pub vertical: VerticalState<T>,
    /// The hip and knee torques of the last step on valid input, N m (held while input is
    /// rejected).
    pub held_joint_nm: [[T; 2]; 4],
    /// The motors that were at their limit in the last step on valid input (status bits).
    pub last_torque_limited: u16,
    /// Whether a step on valid input has run yet.
    pub has_valid: bool,
    /// Running totals reported in the status.
    pub time_over_continuous_s: [T; 12],
    /// Consecutive rejected steps.
    pub rejected_steps: u32,
    /// The AHRS's attitude (with `attitude_source = "ahrs"`).
    pub ahrs: crate::AhrsState<T>,
}

/// The attitude stability controller (thesis Fig 6-1), generic over f32/f64.
///
/// ```
/// use wlv_ctrl::{Controller, Params, Sensors, Setpoint};
/// let mut c = Controller::<f32>::new(Params::default())?;
/// let cmd = c.step(&Sensors::default(), &Setpoint::standing(0.335));
/// // All-zero sensors have dt = 0: rejected, and nothing valid came before, so all zero.
/// assert!(cmd.status.input_rejected && cmd.torques().iter().all(|t| *t == 0.0));
/// # Ok::<(), wlv_ctrl::ParamError<f32>>(())
/// ```
#[derive(Clone, Debug)]
pub struct Controller<T: Real> {
    params: Params<T>,
    state: ControllerState<T>,
    derived: Derived<T>,
    /// The last valid step's internals (written in place: copying them costs the MCU more
    /// than computing them).
    diag: Diagnostics<T>,
}

/// One step's view of the controller: what it reads, what it changes (the diagnostics are
/// borrowed beside it).
struct Step<'a, T: Real> {
    p: &'a Params<T>,
    dv: &'a Derived<T>,
    st: &'a mut ControllerState<T>,
}

/// What follows from the parameters alone, computed once in [`Controller::new`] rather than
/// every step.
#[derive(Clone, Copy, Debug)]
struct Derived<T> {
    /// The nominal wheel points on the construction plane (Eq 2-4).
    wheel_points: [Vec3<T>; 4],
    /// The clamping IK's margin and knee-cosine range.
    ik_limits: IkLimits<T>,
    /// The IK compensation gain, N m/rad.
    ik_comp_kp_nm_per_rad: T,
}

impl<T: Real> Derived<T> {
    fn of(p: &Params<T>) -> Self {
        Self {
            wheel_points: p.geometry.nominal_wheel_points(),
            ik_limits: IkLimits::new(p.ik_margin_rad),
            ik_comp_kp_nm_per_rad: p.ik_comp_kp_nm_per_rad(),
        }
    }
}

fn sensors_finite<T: Real>(s: &Sensors<T>) -> bool {
    // `x * 0` is 0 for every finite x and NaN for NaN and either infinity: one multiply and
    // one add a reading, and one test at the end (36 separate tests cost the MCU 250
    // instructions)
    let z = T::ZERO;
    let imu = &s.imu;
    let a = &imu.attitude;
    let (w, f) = (&imu.angular_velocity_rad_s, &imu.linear_acceleration_m_s2);
    let mut sum = a.roll_rad * z + a.pitch_rad * z + a.yaw_rad * z;
    sum += w.x * z + w.y * z + w.z * z + f.x * z + f.y * z + f.z * z;
    if imu.has_velocity {
        let v = &imu.velocity_m_s;
        sum += v.x * z + v.y * z + v.z * z;
    }
    if imu.has_height {
        sum += imu.height_m * z;
    }
    for l in &s.legs {
        sum += l.hip_rad * z + l.hip_rad_s * z + l.knee_rad * z + l.knee_rad_s * z;
        sum += l.wheel_rad_s * z;
    }
    sum == z && s.dt_s.is_finite() && s.dt_s > z
}

fn setpoint_finite<T: Real>(s: &Setpoint<T>) -> bool {
    let z = T::ZERO;
    let sum = s.roll_rad * z + s.pitch_rad * z + s.height_m * z + s.wheel_speed_rad_s * z;
    sum + s.speed_m_s * z + s.yaw_rate_rad_s * z == z
}

impl<T: Real> Controller<T> {
    /// A controller with validated parameters, in its initial state.
    pub fn new(params: Params<T>) -> Result<Self, ParamError<T>> {
        params.validate()?;
        Ok(Self {
            derived: Derived::of(&params),
            params,
            state: ControllerState::default(),
            diag: Diagnostics::default(),
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Params<T> {
        &self.params
    }

    /// The state (integrators, filters, last command).
    pub fn state(&self) -> &ControllerState<T> {
        &self.state
    }

    /// The internals of the last valid step.
    pub fn diagnostics(&self) -> &Diagnostics<T> {
        &self.diag
    }

    /// Back to the initial state (integrators and filters cleared).
    pub fn reset(&mut self) {
        self.state = ControllerState::default();
        self.diag = Diagnostics::default();
    }

    /// One control step.
    ///
    /// If any sensor reading or setpoint field is NaN or infinite, or `dt_s <= 0`, the input
    /// is rejected: the status says so, the state is left untouched, and the command is the
    /// safe output: the last valid joint torques (so the legs keep carrying the body) with the
    /// wheel torques at zero (coasting), for up to `max_hold_steps` steps, then all torques
    /// zero. The controller resumes normally on the first sane input.
    pub fn step(&mut self, sensors: &Sensors<T>, setpoint: &Setpoint<T>) -> Command<T> {
        let mut command = Command::default();
        self.step_into(sensors, setpoint, None, &mut command);
        command
    }

    /// [`Controller::step`] with the legs' kinematics of these sensors computed already (the
    /// same values the step would compute; kinematics of other links are not used).
    pub fn step_with_legs(
        &mut self,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        legs: &LegKinematics<T>,
    ) -> Command<T> {
        let mut command = Command::default();
        self.step_into(sensors, setpoint, Some(legs), &mut command);
        command
    }

    /// [`Controller::step`] (with the legs' kinematics, if given) writing every field of
    /// `command` in place: a robot's own output is not built elsewhere and copied.
    #[inline]
    pub fn step_into(
        &mut self,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        legs: Option<&LegKinematics<T>>,
        command: &mut Command<T>,
    ) {
        if !(sensors_finite(sensors) && setpoint_finite(setpoint)) {
            *command = self.safe_output();
            return;
        }
        self.state.rejected_steps = 0;
        // with the AHRS, its roll and pitch (and yaw) in place of the IMU's reading
        let estimated;
        let sensors = match self.params.attitude_source {
            crate::AttitudeSource::Imu => sensors,
            crate::AttitudeSource::Ahrs => {
                let mut s = *sensors;
                let ahrs = &self.params.ahrs;
                // the legs' tilt only while the level calibration runs
                let level = if self.state.ahrs.calibration_s < ahrs.level_calibration_s {
                    legs_tilt(&self.params.geometry, sensors)
                } else {
                    (T::ZERO, T::ZERO)
                };
                let speed = rolling_speed(self.params.geometry.wheel_radius_m, sensors);
                s.imu.attitude = ahrs.update_with_legs(
                    &mut self.state.ahrs,
                    &sensors.imu,
                    sensors.dt_s,
                    level,
                    speed,
                );
                estimated = s;
                &estimated
            }
        };
        self.diag.attitude = sensors.imu.attitude;
        let mut step = Step {
            p: &self.params,
            dv: &self.derived,
            st: &mut self.state,
        };
        step.compute(sensors, setpoint, legs, &mut self.diag, command);
        let st = &mut self.state;
        for (held, leg) in st.held_joint_nm.iter_mut().zip(command.legs.iter()) {
            *held = [leg.hip_nm, leg.knee_nm];
        }
        st.last_torque_limited = command.status.torque_limited;
        st.has_valid = true;
    }

    fn safe_output(&mut self) -> Command<T> {
        let st = &mut self.state;
        st.rejected_steps = st.rejected_steps.saturating_add(1);
        let mut cmd = Command::default();
        if st.has_valid && st.rejected_steps <= self.params.max_hold_steps {
            for (out, [hip, knee]) in cmd.legs.iter_mut().zip(st.held_joint_nm) {
                out.hip_nm = hip;
                out.knee_nm = knee;
            }
        }
        cmd.status.input_rejected = true;
        cmd.status.rejected_steps = st.rejected_steps;
        cmd.status.time_over_continuous_s = st.time_over_continuous_s;
        cmd
    }
}

impl<T: Real> Step<'_, T> {
    /// One step on valid input, as the thesis's Fig 6-1 draws it.
    fn compute(
        &mut self,
        s: &Sensors<T>,
        sp: &Setpoint<T>,
        legs: Option<&LegKinematics<T>>,
        diag: &mut Diagnostics<T>,
        out: &mut Command<T>,
    ) {
        let Command {
            legs: torques,
            status,
        } = out;
        // field by field: the motors' times are written at the end (no array zeroed first)
        status.torque_limited = 0;
        status.speed_limited = 0;
        status.ik_clamped = 0;
        status.posture_limited = false;
        status.input_rejected = false;
        status.rejected_steps = 0;
        // What a step may leave unwritten: the steering's, with yaw control off. (The loop
        // terms and the virtual forces are written every step or, as the mode and the loops'
        // switches never change, never: then they stay zero from `new`.)
        diag.yaw_rate_rad_s = T::ZERO;
        diag.wheel_differential_m_s = T::ZERO;
        // what the sensors say of the body and the legs
        let m = self.measure(s, sp, legs, diag);
        // the posture for the leg-vector calculator, and its leg vectors (Eq 2-8; the inputs
        // are finite here, so this cannot fail)
        let posture = self.posture(sp, &m, status, diag);
        let rotation =
            wlv_kin::Attitude::new(posture.roll_rad, posture.pitch_rad, T::ZERO).world_from_body();
        let mut vectors = self
            .p
            .geometry
            .leg_vectors_rotated(posture, &rotation, &self.dv.wheel_points)
            .unwrap_or_default();
        self.inset_wheels(sp, s.dt_s, &mut vectors);
        // the skyhook's vertical forces, the wheels' speed targets
        let sky_force = self.skyhook_forces(s, &m, &rotation);
        let wheel_targets = self.wheel_targets(s, sp, &m.tilt, diag);
        // each leg: IK, VMC (or servo, or skyhook), wheel loop, motor limits, into the command
        for (&leg, out) in LegId::ALL.iter().zip(torques.iter_mut()) {
            let i = leg.index();
            *out = match (
                vectors.get(i),
                s.legs.get(i),
                diag.legs.get_mut(i),
                sky_force.get(i),
                wheel_targets.get(i),
            ) {
                (Some(v), Some(ls), Some(d), Some(f), Some(w)) => {
                    let cmd = LegCommand {
                        vector: v.in_hip_m,
                        sky_force_n: *f,
                        wheel_target_rad_s: *w,
                    };
                    self.leg(i, leg, &cmd, &m, ls, status, d)
                }
                _ => LegTorques::default(),
            };
        }
        status.time_over_continuous_s = self.st.time_over_continuous_s;
    }

    /// In a turn, the wheels pulled in towards the body's middle (a shorter wheelbase); nothing
    /// (and no cost) without yaw control once the inset is back at zero.
    #[inline]
    fn inset_wheels(&mut self, sp: &Setpoint<T>, dt: T, vectors: &mut [LegVector<T>; 4]) {
        let gains = &self.p.steering;
        if !sp.yaw_control && self.st.turn_inset_m == T::ZERO {
            return;
        }
        let inset = gains.inset(&mut self.st.turn_inset_m, sp, dt);
        for (v, leg) in vectors.iter_mut().zip(LegId::ALL) {
            v.in_hip_m.x += if leg.is_front() { -inset } else { inset };
        }
    }

    /// The joints as measured, the stand height they give with the IMU's attitude, and the
    /// world height and vertical speed of the centre of mass.
    #[inline]
    fn measure(
        &mut self,
        s: &Sensors<T>,
        sp: &Setpoint<T>,
        legs: Option<&LegKinematics<T>>,
        diag: &mut Diagnostics<T>,
    ) -> Measurement<T> {
        let g = &self.p.geometry;
        let (q, q_dot) = measured_joints(s);
        // each leg's wheel centre and Jacobian, from one set of sines and cosines for the step
        // (the robot's, if it computed them with these links)
        let links = g.links();
        let (wheel_m, jacobian) = match legs.filter(|k| k.links == links) {
            Some(k) => (k.wheel_m, k.jacobian),
            None => {
                let solved = q.map(|qi| links.wheel_and_jacobian(qi));
                (solved.map(|(w, _)| w), solved.map(|(_, j)| j))
            }
        };
        let attitude = s.imu.attitude;
        // the roll's and pitch's sines and cosines once for the step
        let tilt = attitude.tilt();
        let level_from_body = tilt.level_from_body();
        let stand_height = stand_height(g, &level_from_body, &wheel_m);
        diag.measured_stand_height_m = stand_height;
        let vertical = self.p.estimator.estimate(
            &mut self.st.vertical,
            &s.imu,
            &level_from_body,
            stand_height + g.wheel_radius_m,
            s.dt_s,
        );
        diag.world_height_estimate_m = vertical.height_m;
        diag.vertical_velocity_estimate_m_s = vertical.velocity_m_s;
        Measurement {
            q,
            q_dot,
            wheel_m,
            jacobian,
            roll_rad: attitude.roll_rad,
            pitch_rad: attitude.pitch_rad,
            tilt,
            level_from_body,
            stand_height_m: stand_height,
            vertical,
            set_stand_height_m: posture::set_stand_height(sp, g.wheel_radius_m),
            dt: s.dt_s,
        }
    }

    /// The set posture, or in attitude mode the virtual desired posture (6.2), within the
    /// posture limits.
    #[inline]
    fn posture(
        &mut self,
        sp: &Setpoint<T>,
        m: &Measurement<T>,
        status: &mut Status<T>,
        diag: &mut Diagnostics<T>,
    ) -> Posture<T> {
        let p = self.p;
        let st = &mut *self.st;
        let wanted = if p.mode == Mode::Attitude {
            let states = posture::LoopStates {
                pitch: &mut st.pitch,
                roll: &mut st.roll,
                height: &mut st.height,
            };
            let measured = posture::Measured {
                roll_rad: m.roll_rad,
                pitch_rad: m.pitch_rad,
                stand_height_m: m.stand_height_m,
                world_height_m: m.vertical.height_m,
            };
            posture::virtual_posture(
                &p.attitude,
                states,
                sp,
                m.set_stand_height_m,
                measured,
                m.dt,
                diag,
            )
        } else {
            Posture {
                roll_rad: sp.roll_rad,
                pitch_rad: sp.pitch_rad,
                stand_height_m: m.set_stand_height_m,
            }
        };
        let (limited, moved) = p.posture_limits.apply(wanted);
        status.posture_limited = moved;
        diag.virtual_posture = limited;
        limited
    }

    /// In skyhook mode, each leg's vertical force on its wheel against the desired body pose in
    /// the world; zero otherwise.
    #[inline]
    /// `want` is the desired attitude's rotation (the set point's roll and pitch, within the
    /// posture limits).
    fn skyhook_forces(&mut self, s: &Sensors<T>, m: &Measurement<T>, want: &Mat3<T>) -> [T; 4] {
        let p = self.p;
        if p.mode != Mode::Skyhook {
            return [T::ZERO; 4];
        }
        let body = skyhook::BodyState {
            level_from_body: m.level_from_body,
            angular_velocity_rad_s: s.imu.angular_velocity_rad_s,
            height_m: m.vertical.height_m,
            vertical_speed_m_s: m.vertical.velocity_m_s,
        };
        p.skyhook.wheel_forces(
            &p.geometry,
            &body,
            m.set_stand_height_m + p.geometry.wheel_radius_m,
            want,
            &mut self.st.skyhook_integral_n,
            m.dt,
        )
    }

    /// Each wheel's speed target: the set wheel speed plus the set ground speed, rate-limited,
    /// and with yaw control the steering's difference, right side faster to turn left.
    #[inline]
    fn wheel_targets(
        &mut self,
        s: &Sensors<T>,
        sp: &Setpoint<T>,
        tilt: &Tilt<T>,
        diag: &mut Diagnostics<T>,
    ) -> [T; 4] {
        let p = self.p;
        let st = &mut *self.st;
        let g = &p.geometry;
        let radius = g.wheel_radius_m;
        let base = p.wheel.target(
            &mut st.wheel_speed_target_rad_s,
            sp.wheel_speed_rad_s + sp.speed_m_s / radius,
            s.dt_s,
        );
        if !sp.yaw_control {
            // the thesis's drive: one target, and nothing of the steering's to pay for
            st.yaw_integral_m_s = T::ZERO;
            return [base; 4];
        }
        let yaw_rate = steering::world_yaw_rate_tilted(tilt, &s.imu.angular_velocity_rad_s);
        let saturated = st.last_torque_limited & WHEEL_MOTORS != 0;
        // the wheels' half wheelbase now (pulled in by the inset) over the hips'
        let half_base = (g.hip_front_x_m - g.hip_rear_x_m) / T::from_f64(2.0);
        let share = if half_base > T::ZERO {
            ((half_base - st.turn_inset_m) / half_base).clamp_to(T::ZERO, T::ONE)
        } else {
            T::ONE
        };
        let d = p.steering.differential(
            &mut st.yaw_integral_m_s,
            sp,
            yaw_rate,
            g.hip_y_m + g.wheel_outboard_m,
            share,
            saturated,
            s.dt_s,
        );
        diag.yaw_rate_rad_s = yaw_rate;
        diag.wheel_differential_m_s = d;
        let mut out = [base; 4];
        for (w, leg) in out.iter_mut().zip(LegId::ALL) {
            let side = if leg.is_left() { -d } else { d };
            *w += side / radius;
        }
        out
    }

    /// One leg's torques: the IK of its leg vector (clamped into the workspace), the mode's
    /// hip and knee law, the wheel speed loop, the motor limits.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    fn leg(
        &mut self,
        i: usize,
        leg: LegId,
        cmd: &LegCommand<T>,
        m: &Measurement<T>,
        ls: &LegSensors<T>,
        status: &mut Status<T>,
        d: &mut LegDiagnostics<T>,
    ) -> LegTorques<T> {
        let p = self.p;
        let st = &mut *self.st;
        let g = &p.geometry;
        let links = g.links();
        let dt = m.dt;
        let (qi, qdi, measured, jacobian) = match (
            m.q.get(i),
            m.q_dot.get(i),
            m.wheel_m.get(i),
            m.jacobian.get(i),
        ) {
            (Some(q), Some(qd), Some(w), Some(j)) => (*q, *qd, *w, *j),
            _ => return LegTorques::default(),
        };
        // The leg vector clamped into the workspace; the joint angles only where the mode's
        // law uses them (the skyhook's does not: two atan2 a leg saved)
        let limits = &self.dv.ik_limits;
        let solved = if p.mode == Mode::Skyhook {
            links
                .reach_clamped_within(leg.branch(), cmd.vector, limits)
                .map(|c| (JointAngles::default(), c.reached_m, c.clamped))
        } else {
            links
                .ik_clamped_within(leg.branch(), cmd.vector, limits)
                .map(|c| (c.angles, c.reached_m, c.clamped))
        };
        let (q_des, target) = match solved {
            Ok((angles, reached, clamped)) => {
                if clamped {
                    status.ik_clamped |= 1 << i;
                }
                (angles, reached)
            }
            Err(_) => (
                g.default_angles(leg),
                links.wheel_in_hip(g.default_angles(leg)),
            ),
        };
        let velocity = jacobian * Vec2::new(qdi.hip_rad, qdi.knee_rad);
        d.desired_m = target;
        d.measured_m = measured;
        d.desired_angles = q_des;

        let (hip, knee) = match p.mode {
            Mode::Position => match st.joint_integral_nm.get_mut(i) {
                Some(integral) => {
                    p.position
                        .torques(integral, q_des, qi, qdi, p.joint_motor.peak_torque_nm, dt)
                }
                None => (T::ZERO, T::ZERO),
            },
            Mode::Skyhook => {
                let fx = vmc::forward_force(&p.vmc, target, measured, velocity);
                let fz = cmd.sky_force_n + p.skyhook.leg_kdz * velocity.y;
                d.virtual_force_n = Vec2::new(fx, fz);
                vmc::joint_torques(&jacobian, d.virtual_force_n)
            }
            Mode::Vmc | Mode::VmcIk | Mode::GroundRelative | Mode::Attitude => {
                d.virtual_force_n = vmc::virtual_force(&p.vmc, target, measured, velocity);
                let tau = vmc::joint_torques(&jacobian, d.virtual_force_n);
                // 6.3: inverse-kinematics compensation
                let kp = if p.mode == Mode::Vmc {
                    T::ZERO
                } else {
                    self.dv.ik_comp_kp_nm_per_rad
                };
                vmc::ik_compensation(tau, kp, q_des, qi)
            }
        };

        let wheel = match st.wheel_integral_nm.get_mut(i) {
            Some(integral) => p.wheel.torque(
                integral,
                cmd.wheel_target_rad_s - ls.wheel_rad_s,
                p.wheel_motor.peak_torque_nm,
                dt,
            ),
            None => T::ZERO,
        };

        limit_leg(
            &p.joint_motor,
            &p.wheel_motor,
            leg,
            [
                (hip, ls.hip_rad_s),
                (knee, ls.knee_rad_s),
                (wheel, ls.wheel_rad_s),
            ],
            status,
            &mut st.time_over_continuous_s,
            dt,
        )
    }
}

/// The status bits of the four wheel motors.
const WHEEL_MOTORS: u16 = 0b100_100_100_100;

/// What [`Controller::compute`]'s stages share: the measured state of this step.
struct Measurement<T> {
    q: [JointAngles<T>; 4],
    q_dot: [JointAngles<T>; 4],
    /// Each wheel centre in its hip frame (FK of the encoders), m.
    wheel_m: [Vec2<T>; 4],
    /// Each leg's Jacobian at the encoders' angles (Eq 4-9).
    jacobian: [Mat2<T>; 4],
    /// The IMU's roll and pitch, rad.
    roll_rad: T,
    pitch_rad: T,
    /// Their sines and cosines.
    tilt: Tilt<T>,
    /// Level frame from body frame, by the IMU's roll and pitch.
    level_from_body: Mat3<T>,
    stand_height_m: T,
    vertical: VerticalState<T>,
    /// The stand height the set point asks.
    set_stand_height_m: T,
    dt: T,
}

/// What one leg is asked.
struct LegCommand<T> {
    /// Desired wheel centre in the hip frame, m.
    vector: Vec2<T>,
    /// The skyhook's vertical force, N (zero in other modes).
    sky_force_n: T,
    /// The wheels' speed target, rad/s.
    wheel_target_rad_s: T,
}

/// The wheels' mean rolling speed over the ground, m/s: the radius times each wheel's spin
/// (the sum of the rates down its chain, the body's pitch rate included). It leaves out the
/// wheel centres' motion relative to the body (the legs' flexing), which the AHRS, filtering
/// its change over 50 ms against a 10 s time constant, does not need.
fn rolling_speed<T: Real>(wheel_radius_m: T, s: &Sensors<T>) -> T {
    let pitch_rate = s.imu.angular_velocity_rad_s.y;
    let spin = s.legs.iter().fold(T::ZERO, |sum, l| {
        sum + l.wheel_rad_s + l.hip_rad_s + l.knee_rad_s + pitch_rate
    });
    wheel_radius_m * spin / T::from_f64(4.0)
}

/// The body's roll and pitch against the plane of its wheel centres, rad (from the encoders):
/// the plane's normal `(front - rear) x (left - right)` in the body frame, read as the AHRS
/// reads the accelerometer's up. Out of line: only the calibration's first seconds need it.
#[cold]
#[inline(never)]
fn legs_tilt<T: Real>(g: &VehicleGeometry<T>, s: &Sensors<T>) -> (T, T) {
    let w = LegId::ALL.map(|leg| {
        let l = s.legs.get(leg.index()).copied().unwrap_or_default();
        g.wheel_in_body(leg, JointAngles::new(l.hip_rad, l.knee_rad))
    });
    plane_tilt(w)
}

/// The roll and pitch of a body frame against the plane of four points given in it (FL, FR,
/// RL, RR): up as the normal `(front - rear) x (left - right)`.
fn plane_tilt<T: Real>([fl, fr, rl, rr]: [Vec3<T>; 4]) -> (T, T) {
    // (twice the mean differences: only the normal's direction counts)
    let along = fl + fr - rl - rr;
    let across = fl + rl - fr - rr;
    let n = Vec3::new(
        along.y * across.z - along.z * across.y,
        along.z * across.x - along.x * across.z,
        along.x * across.y - along.y * across.x,
    );
    let roll = crate::ahrs::atan2(n.y, n.z);
    let pitch = crate::ahrs::atan2(-n.x, n.y.hypot(n.z));
    (roll, pitch)
}

/// The encoders' joint angles and speeds per leg (built in place: no array zeroed first).
#[inline]
fn measured_joints<T: Real>(s: &Sensors<T>) -> ([JointAngles<T>; 4], [JointAngles<T>; 4]) {
    (
        s.legs.map(|l| JointAngles::new(l.hip_rad, l.knee_rad)),
        s.legs.map(|l| JointAngles::new(l.hip_rad_s, l.knee_rad_s)),
    )
}

/// The stand height from the encoders: the wheel centres put into a level frame by the IMU's
/// roll and pitch, then the centre of mass's height above their mean (2.5's construction
/// plane).
#[inline]
fn stand_height<T: Real>(
    g: &VehicleGeometry<T>,
    level_from_body: &Mat3<T>,
    wheel_in_hip: &[Vec2<T>; 4],
) -> T {
    let mut mean_z = T::ZERO;
    for (leg, w) in LegId::ALL.iter().zip(wheel_in_hip.iter()) {
        mean_z += (*level_from_body * g.hip_to_body(*leg, *w)).z;
    }
    -mean_z / T::from_f64(4.0)
}

/// Synthesises the sensor readings of a vehicle standing at rest in a posture, from the
/// kinematics alone: useful for tests and for initialising estimators.
pub fn sensors_at_rest<T: Real>(
    angles: &[JointAngles<T>; 4],
    attitude: wlv_kin::Attitude<T>,
    dt_s: T,
) -> Sensors<T> {
    let mut s = Sensors {
        dt_s,
        ..Sensors::default()
    };
    s.imu.attitude = attitude;
    let g = T::from_f64(9.80665);
    let body_from_world = attitude.world_from_body().transpose();
    s.imu.linear_acceleration_m_s2 = body_from_world * Vec3::new(T::ZERO, T::ZERO, g);
    for (l, q) in s.legs.iter_mut().zip(angles.iter()) {
        l.hip_rad = q.hip_rad;
        l.knee_rad = q.knee_rad;
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlv_kin::Attitude;

    /// Four points on level ground, a rectangle turned by any heading, seen from a body at a
    /// roll and pitch: the plane's tilt is the body's.
    #[test]
    fn the_plane_of_four_points_gives_the_tilt() {
        for (roll, pitch, heading) in [(0.03, -0.04, 0.3), (-0.2, 0.1, -1.1), (0.0, 0.0, 0.7)] {
            let body_from_world = Attitude::new(roll, pitch, 0.0)
                .world_from_body()
                .transpose();
            let (s, c) = f64::sin_cos(heading);
            let corner =
                |x: f64, y: f64| body_from_world * Vec3::new(c * x - s * y, s * x + c * y, -0.4);
            let (r, p) = plane_tilt([
                corner(0.3, 0.2),
                corner(0.3, -0.2),
                corner(-0.3, 0.2),
                corner(-0.3, -0.2),
            ]);
            assert!(
                (r - roll).abs() < 1e-12 && (p - pitch).abs() < 1e-12,
                "({r}, {p}) for ({roll}, {pitch}) at heading {heading}"
            );
        }
    }
}
