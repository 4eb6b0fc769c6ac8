//! The controller: one `step` from sensor readings and a setpoint to twelve motor torques.

use crate::io::{motor_index, Command, HeightReference, LegTorques, Sensors, Setpoint, Status};
use crate::{Mode, ParamError, Params, PidState, PidTerms, VerticalSource, VerticalState};
use wlv_kin::{JointAngles, LegId, Posture, Real, Vec2, Vec3};

/// What the controller computed for one leg in its last step (for logging and plots).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegDiagnostics<T> {
    /// Desired wheel centre in the hip frame (x forward, y down): the virtual spring's set
    /// point, after clamping to the reachable workspace, m.
    pub desired_m: Vec2<T>,
    /// Measured wheel centre in the hip frame (FK of the encoders), m.
    pub measured_m: Vec2<T>,
    /// Virtual force in the hip frame as the thesis writes it: x forward, z *up*, N (Eq 4-6,
    /// 4-7); the force the leg pushes on the ground with is `(x, -z)` in (x, down).
    pub virtual_force_n: Vec2<T>,
    /// Joint angles from the IK of the desired wheel centre.
    pub desired_angles: JointAngles<T>,
}

/// What the controller computed in its last step besides the torques.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics<T> {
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
    /// Per leg.
    pub legs: [LegDiagnostics<T>; 4],
}

/// The controller's mutable state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ControllerState<T> {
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
    /// Skyhook integrators of each hip's tilt error, N (up on the hip).
    pub skyhook_integral_n: [T; 4],
    /// Joint-servo integrators of [`Mode::Position`] (hip, knee per leg), N m.
    pub joint_integral_nm: [[T; 2]; 4],
    /// World height and vertical speed of the centre of mass, as estimated.
    pub vertical: VerticalState<T>,
    /// The last command computed from valid input.
    pub last_valid: Command<T>,
    /// Whether `last_valid` holds anything yet.
    pub has_valid: bool,
    /// Running totals reported in the status.
    pub time_over_continuous_s: [T; 12],
    /// Consecutive rejected steps.
    pub rejected_steps: u32,
    /// The last step's internals.
    pub diagnostics: Diagnostics<T>,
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
pub struct Controller<T> {
    params: Params<T>,
    state: ControllerState<T>,
}

fn sensors_finite<T: Real>(s: &Sensors<T>) -> bool {
    let imu = &s.imu;
    let mut ok = s.dt_s.is_finite()
        && s.dt_s > T::ZERO
        && imu.attitude.is_finite()
        && imu.angular_velocity_rad_s.is_finite()
        && imu.linear_acceleration_m_s2.is_finite()
        && (!imu.has_velocity || imu.velocity_m_s.is_finite())
        && (!imu.has_height || imu.height_m.is_finite());
    for l in &s.legs {
        ok &= l.hip_rad.is_finite()
            && l.hip_rad_s.is_finite()
            && l.knee_rad.is_finite()
            && l.knee_rad_s.is_finite()
            && l.wheel_rad_s.is_finite();
    }
    ok
}

fn setpoint_finite<T: Real>(s: &Setpoint<T>) -> bool {
    s.roll_rad.is_finite()
        && s.pitch_rad.is_finite()
        && s.height_m.is_finite()
        && s.wheel_speed_rad_s.is_finite()
}

impl<T: Real> Controller<T> {
    /// A controller with validated parameters, in its initial state.
    pub fn new(params: Params<T>) -> Result<Self, ParamError<T>> {
        params.validate()?;
        Ok(Self {
            params,
            state: ControllerState::default(),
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
        &self.state.diagnostics
    }

    /// Back to the initial state (integrators and filters cleared).
    pub fn reset(&mut self) {
        self.state = ControllerState::default();
    }

    /// One control step.
    ///
    /// If any sensor reading or setpoint field is NaN or infinite, or `dt_s <= 0`, the input
    /// is rejected: the status says so, the state is left untouched, and the command is the
    /// safe output: the last valid joint torques (so the legs keep carrying the body) with the
    /// wheel torques at zero (coasting), for up to `max_hold_steps` steps, then all torques
    /// zero. The controller resumes normally on the first sane input.
    pub fn step(&mut self, sensors: &Sensors<T>, setpoint: &Setpoint<T>) -> Command<T> {
        if !(sensors_finite(sensors) && setpoint_finite(setpoint)) {
            return self.safe_output();
        }
        self.state.rejected_steps = 0;
        let cmd = self.compute(sensors, setpoint);
        self.state.last_valid = cmd;
        self.state.has_valid = true;
        cmd
    }

    fn safe_output(&mut self) -> Command<T> {
        let st = &mut self.state;
        st.rejected_steps = st.rejected_steps.saturating_add(1);
        let mut cmd = Command::default();
        if st.has_valid && st.rejected_steps <= self.params.max_hold_steps {
            for (out, held) in cmd.legs.iter_mut().zip(st.last_valid.legs.iter()) {
                out.hip_nm = held.hip_nm;
                out.knee_nm = held.knee_nm;
            }
        }
        cmd.status.input_rejected = true;
        cmd.status.rejected_steps = st.rejected_steps;
        cmd.status.time_over_continuous_s = st.time_over_continuous_s;
        cmd
    }

    fn compute(&mut self, s: &Sensors<T>, sp: &Setpoint<T>) -> Command<T> {
        let p = &self.params;
        let st = &mut self.state;
        let g = &p.geometry;
        let links = g.links();
        let dt = s.dt_s;
        let mut status = Status::default();
        let mut diag = Diagnostics::default();

        // measured leg state
        let mut q = [JointAngles::default(); 4];
        let mut q_dot = [JointAngles::default(); 4];
        for ((qi, qdi), l) in q.iter_mut().zip(q_dot.iter_mut()).zip(s.legs.iter()) {
            *qi = JointAngles::new(l.hip_rad, l.knee_rad);
            *qdi = JointAngles::new(l.hip_rad_s, l.knee_rad_s);
        }

        // stand height from the encoders: wheel centres into a level frame by the IMU's roll
        // and pitch, then the centre of mass's height above their mean
        let attitude = s.imu.attitude;
        let level_from_body =
            wlv_kin::Attitude::new(attitude.roll_rad, attitude.pitch_rad, T::ZERO)
                .world_from_body();
        let mut mean_z = T::ZERO;
        for (leg, qi) in LegId::ALL.iter().zip(q.iter()) {
            mean_z += (level_from_body * g.wheel_in_body(*leg, *qi)).z;
        }
        let stand_height = -mean_z / T::from_f64(4.0);
        diag.measured_stand_height_m = stand_height;

        // world height and vertical speed of the centre of mass
        let kinematic_world = stand_height + g.wheel_radius_m;
        let vs = &mut st.vertical;
        match p.estimator.source {
            VerticalSource::Imu => {
                // the IMU's estimate, or its vertical velocity integrated from a start on
                // flat ground
                vs.velocity_m_s = if s.imu.has_velocity {
                    s.imu.velocity_m_s.z
                } else {
                    T::ZERO
                };
                vs.height_m = if s.imu.has_height {
                    s.imu.height_m
                } else if vs.started && s.imu.has_velocity {
                    vs.height_m + vs.velocity_m_s * dt
                } else {
                    kinematic_world
                };
                vs.started = true;
            }
            VerticalSource::Inertial => {
                let f = (level_from_body * s.imu.linear_acceleration_m_s2).z;
                p.estimator.update(vs, f, kinematic_world, dt);
            }
        }
        let world_height = vs.height_m;
        let vertical_velocity = vs.velocity_m_s;
        diag.world_height_estimate_m = world_height;
        diag.vertical_velocity_estimate_m_s = vertical_velocity;

        // the posture handed to the leg-vector calculator
        let base_height = match sp.height_reference {
            HeightReference::Ground => sp.height_m,
            HeightReference::World => sp.height_m - g.wheel_radius_m,
        };
        let mut posture = Posture {
            roll_rad: sp.roll_rad,
            pitch_rad: sp.pitch_rad,
            stand_height_m: base_height,
        };
        if p.mode == Mode::Attitude {
            let a = &p.attitude;
            if a.pitch_enabled {
                let t = a.pitch.update(
                    &mut st.pitch,
                    sp.pitch_rad.rad_to_deg(),
                    attitude.pitch_rad.rad_to_deg(),
                    dt,
                );
                posture.pitch_rad += t.output.deg_to_rad();
                diag.pitch_pid = t;
            }
            if a.roll_enabled {
                let t = a.roll.update(
                    &mut st.roll,
                    sp.roll_rad.rad_to_deg(),
                    attitude.roll_rad.rad_to_deg(),
                    dt,
                );
                posture.roll_rad += t.output.deg_to_rad();
                diag.roll_pid = t;
            }
            if a.height_enabled {
                let measured = match sp.height_reference {
                    HeightReference::Ground => stand_height,
                    HeightReference::World => world_height,
                };
                let t = a.height.update(&mut st.height, sp.height_m, measured, dt);
                posture.stand_height_m += t.output;
                diag.height_pid = t;
            }
        }
        let lim = &p.posture_limits;
        let limited = Posture {
            roll_rad: posture
                .roll_rad
                .clamp_to(-lim.max_tilt_rad, lim.max_tilt_rad),
            pitch_rad: posture
                .pitch_rad
                .clamp_to(-lim.max_tilt_rad, lim.max_tilt_rad),
            stand_height_m: posture
                .stand_height_m
                .clamp_to(lim.min_stand_height_m, lim.max_stand_height_m),
        };
        status.posture_limited = limited != posture;
        diag.virtual_posture = limited;

        // leg vectors (Eq 2-8); the inputs are finite here, so this cannot fail
        let vectors = g.leg_vectors(limited).unwrap_or_default();

        // skyhook: each hip's world height and vertical speed against the desired body pose
        let mut sky_force = [T::ZERO; 4];
        if p.mode == Mode::Skyhook {
            let sk = &p.skyhook;
            let z_des = base_height + g.wheel_radius_m;
            let want = wlv_kin::Attitude::new(sp.roll_rad, sp.pitch_rad, T::ZERO).world_from_body();
            let v_z = vertical_velocity;
            let w = level_from_body * s.imu.angular_velocity_rad_s;
            // the weight's static shares: the front pair carries W (-x_rear) / (x_front - x_rear)
            let weight = sk.supported_mass_kg * T::from_f64(crate::GRAVITY_M_S2);
            let axle_x = |a: LegId, b: LegId| {
                (g.hip_frame_origin_in_body(a).x + g.hip_frame_origin_in_body(b).x)
                    / T::from_f64(2.0)
            };
            let x_front = axle_x(LegId::FrontLeft, LegId::FrontRight);
            let x_rear = axle_x(LegId::RearLeft, LegId::RearRight);
            let span = x_front - x_rear;
            let front_share = if span > T::from_f64(1e-6) {
                (-x_rear / span).clamp_to(T::ZERO, T::ONE)
            } else {
                T::from_f64(0.5)
            };
            let half = T::from_f64(0.5);
            for ((f, leg), integral) in sky_force
                .iter_mut()
                .zip(LegId::ALL)
                .zip(st.skyhook_integral_n.iter_mut())
            {
                let share = if leg.is_front() {
                    front_share
                } else {
                    T::ONE - front_share
                };
                let carried = weight * half * share;
                let h = level_from_body * g.hip_frame_origin_in_body(leg);
                let h_des = want * g.hip_frame_origin_in_body(leg);
                // (w x h).z
                let v_hip = v_z + w.x * h.y - w.y * h.x;
                let error = (z_des + h_des.z) - (world_height + h.z);
                // the integral sees the tilt only: the heave's low frequencies are the
                // estimator's (it follows the legs there), an integral on them would fight it
                let tilt_error = h_des.z - h.z;
                *integral = (*integral + sk.ki * tilt_error * dt).clamp_to(-carried, carried);
                // the force on the wheel, up positive, is minus the lift on the hip
                *f = -(carried + sk.kpz * error - sk.kdz * v_hip + *integral);
            }
        }

        // the wheel speed set point, rate-limited if asked
        let wheel_target = if p.wheel.max_accel_rad_s2 > T::ZERO {
            let step = p.wheel.max_accel_rad_s2 * dt;
            let t = &mut st.wheel_speed_target_rad_s;
            *t += (sp.wheel_speed_rad_s - *t).clamp_to(-step, step);
            *t
        } else {
            sp.wheel_speed_rad_s
        };

        let ik_kp = p.ik_comp_kp_nm_per_rad();
        let mut legs = [LegTorques::default(); 4];
        for (i, leg) in LegId::ALL.iter().enumerate() {
            let (Some(v), Some(qi), Some(qdi), Some(ls), Some(out), Some(d)) = (
                vectors.get(i),
                q.get(i),
                q_dot.get(i),
                s.legs.get(i),
                legs.get_mut(i),
                diag.legs.get_mut(i),
            ) else {
                continue;
            };
            // desired joint angles: the IK of the leg vector, clamped into the workspace
            let ik = links.ik_clamped(leg.branch(), v.in_hip_m, p.ik_margin_rad);
            let (q_des, target) = match ik {
                Ok(c) => {
                    if c.clamped {
                        status.ik_clamped |= 1 << i;
                    }
                    (c.angles, c.reached_m)
                }
                Err(_) => (
                    g.default_angles(*leg),
                    links.wheel_in_hip(g.default_angles(*leg)),
                ),
            };
            let measured = links.wheel_in_hip(*qi);
            let velocity = links.wheel_velocity_in_hip(*qi, *qdi);
            d.desired_m = target;
            d.measured_m = measured;
            d.desired_angles = q_des;

            let (hip, knee) = match p.mode {
                Mode::Position => {
                    let pd = &p.position;
                    let peak = p.joint_motor.peak_torque_nm;
                    let mut out = [T::ZERO; 2];
                    if let Some(integral) = st.joint_integral_nm.get_mut(i) {
                        let errors = [
                            (q_des.hip_rad - qi.hip_rad, qdi.hip_rad),
                            (q_des.knee_rad - qi.knee_rad, qdi.knee_rad),
                        ];
                        for ((o, acc), (e, rate)) in
                            out.iter_mut().zip(integral.iter_mut()).zip(errors)
                        {
                            *acc = (*acc + pd.ki_nm_per_rad_s * e * dt).clamp_to(-peak, peak);
                            *o = pd.kp_nm_per_rad * e - pd.kd_nm_s_per_rad * rate + *acc;
                        }
                    }
                    (out[0], out[1])
                }
                Mode::Skyhook => {
                    let vmc = &p.vmc;
                    let fx = vmc.kpx * (target.x - measured.x) - vmc.kdx * velocity.x;
                    let fz = sky_force.get(i).copied().unwrap_or(T::ZERO)
                        + p.skyhook.leg_kdz * velocity.y;
                    d.virtual_force_n = Vec2::new(fx, fz);
                    let tau = links.joint_torques(*qi, Vec2::new(fx, -fz));
                    (tau.hip_nm, tau.knee_nm)
                }
                Mode::Vmc | Mode::VmcIk | Mode::GroundRelative | Mode::Attitude => {
                    // Eq 4-6, 4-7 with z up (z = -y) and zero desired velocities: differentiating
                    // the virtual posture feeds its noise into the dampers
                    let vmc = &p.vmc;
                    let fx = vmc.kpx * (target.x - measured.x) - vmc.kdx * velocity.x;
                    let fz = vmc.kpz * (measured.y - target.y) + vmc.kdz * velocity.y;
                    d.virtual_force_n = Vec2::new(fx, fz);
                    // Eq 4-10, the force in (x, down)
                    let tau = links.joint_torques(*qi, Vec2::new(fx, -fz));
                    // 6.3: inverse-kinematics compensation
                    let kp = if p.mode == Mode::Vmc { T::ZERO } else { ik_kp };
                    (
                        tau.hip_nm + kp * (q_des.hip_rad - qi.hip_rad),
                        tau.knee_nm + kp * (q_des.knee_rad - qi.knee_rad),
                    )
                }
            };

            // wheel speed PI, the integrator held within the motor's peak
            let w = &p.wheel;
            let peak = p.wheel_motor.peak_torque_nm;
            let err = wheel_target - ls.wheel_rad_s;
            let mut wheel = T::ZERO;
            if let Some(integral) = st.wheel_integral_nm.get_mut(i) {
                *integral = (*integral + w.ki_nm_per_rad * err * dt).clamp_to(-peak, peak);
                wheel = w.kp_nm_s_per_rad * err + *integral;
            }

            // motor limits
            let mut limited = [T::ZERO; 3];
            for (j, (torque, speed)) in [
                (hip, ls.hip_rad_s),
                (knee, ls.knee_rad_s),
                (wheel, ls.wheel_rad_s),
            ]
            .into_iter()
            .enumerate()
            {
                let motor = if j == 2 {
                    &p.wheel_motor
                } else {
                    &p.joint_motor
                };
                let (t, cut, by_speed) = motor.limit(torque, speed);
                let bit = 1u16 << motor_index(*leg, j);
                if cut {
                    status.torque_limited |= bit;
                }
                if by_speed {
                    status.speed_limited |= bit;
                }
                if let (Some(slot), Some(total)) = (
                    limited.get_mut(j),
                    st.time_over_continuous_s.get_mut(motor_index(*leg, j)),
                ) {
                    *slot = t;
                    if t.abs() > motor.continuous_torque_nm {
                        *total += dt;
                    }
                }
            }
            let [h, k, wl] = limited;
            *out = LegTorques {
                hip_nm: h,
                knee_nm: k,
                wheel_nm: wl,
            };
        }
        status.time_over_continuous_s = st.time_over_continuous_s;
        st.diagnostics = diag;
        Command { legs, status }
    }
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
