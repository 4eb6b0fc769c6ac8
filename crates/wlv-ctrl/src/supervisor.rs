//! The supervisor: the controller's whole day around its step ([`VehicleController::step`]). States `passive`
//! (no torque), `stand-up` (from the folded legs: the height set point ramped up from where
//! the body is), `drive` (the controller as configured), `sit-down` (the height ramped down to
//! the folded legs, then passive), `damping` (the e-stop: joints damped, wheels braked) and
//! `fault` (damping, latched, with the reason). Faults are detected while the legs carry the
//! body: tip-over, a stale or rejected sensor, a joint outside its range, a motor over its
//! continuous torque for too long (derated first, then stopped), a wheel spinning free. After
//! every transition each motor's torque moves towards the new state's by at most a stated step
//! per control period, so no transition kicks.

use crate::{
    Command, Diagnostics, Imu, LegKinematics, Sensors, Setpoint, Vehicle, VehicleController,
};
use wlv_kin::{LegId, Real};

/// What the operator asks of the supervisor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Request {
    /// Nothing new: stay, or finish what is under way.
    #[default]
    None,
    /// Stand up (from passive).
    StandUp,
    /// Sit down (from drive).
    SitDown,
    /// Emergency stop: damping, from anywhere.
    Stop,
    /// Out of damping or a fault, to passive.
    Reset,
}

/// The supervisor's states.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum SupervisorState {
    /// Every torque zero.
    #[default]
    Passive,
    /// Rising from the folded legs to the set height.
    StandUp,
    /// The controller drives.
    Drive,
    /// Lowering to the folded legs, then passive.
    SitDown,
    /// The e-stop: joints damped, wheels braked.
    Damping,
    /// A fault stopped the vehicle as damping does; latched until a reset.
    Fault,
}

impl SupervisorState {
    /// The name in logs.
    pub const fn name(self) -> &'static str {
        match self {
            SupervisorState::Passive => "passive",
            SupervisorState::StandUp => "stand-up",
            SupervisorState::Drive => "drive",
            SupervisorState::SitDown => "sit-down",
            SupervisorState::Damping => "damping",
            SupervisorState::Fault => "fault",
        }
    }
}

/// Why the supervisor stopped the vehicle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum FaultReason {
    /// |roll| or |pitch| past `max_tilt_rad`.
    TipOver,
    /// The IMU's readings did not change for `stale_imu_steps` periods.
    StaleImu,
    /// The controller rejected its input (NaN, infinite) for `rejected_steps` periods.
    RejectedInput,
    /// A hip or knee (motor index) outside its domain by more than `joint_margin_rad`.
    JointRange(u8),
    /// A motor (index) whose thermal budget reached `overload_stop_s`.
    Overload(u8),
    /// A wheel (leg index) spinning `wheel_spin_rad_s` faster or slower than the others'
    /// median for `wheel_spin_s`.
    WheelSpin(u8),
    /// A leg (index) folded `collapse_m` shorter than asked for `collapse_s`: it no longer
    /// carries its share (a limp or stalled knee).
    LegCollapse(u8),
    /// A hip or knee (motor index) asked its peak torque for `saturated_s` without a break: it
    /// cannot do what the controller needs (a limp or stuck joint, a load beyond the robot).
    Saturated(u8),
    /// A leg (index) whose wheel was `astray_m` from where the controller wants it, in any
    /// direction, for `astray_s` while driving: it no longer follows (a limp leg swinging
    /// free).
    LegAstray(u8),
}

/// The supervisor's limits and timings.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SupervisorParams<T> {
    /// Stand-up: how long the height ramp takes, s. Default 2.
    pub stand_up_s: T,
    /// Sit-down: how long the height ramp takes, s. Default 2.
    pub sit_down_s: T,
    /// The stand height (centre of mass above the wheel centres) asked at the end of sitting
    /// down, m. Default 0.16 (the thesis's vehicle rests on its folded legs at 0.15).
    pub sit_stand_height_m: T,
    /// Tip-over: the largest |roll| or |pitch|, rad. Default 30 deg.
    pub max_tilt_rad: T,
    /// Control periods of an unchanged IMU reading that make it stale. Default 200.
    pub stale_imu_steps: u32,
    /// Control periods of rejected input before the fault. Default 100.
    pub rejected_steps: u32,
    /// How far past its domain a joint may go, rad. Default 0.1.
    pub joint_margin_rad: T,
    /// A motor's heat, as an I^2 t budget: it grows by `((torque / continuous)^2 - 1) dt` and
    /// shrinks (to zero) below the continuous torque. At this much, in seconds at twice the
    /// continuous torque (3 units a second), the motor is derated. Default 10.
    pub overload_derate_s: T,
    /// ... and at this much the vehicle stops. Default 20.
    pub overload_stop_s: T,
    /// A derated motor's torque factor. Default 0.7.
    pub derate_factor: T,
    /// A wheel this far from the others' median speed is spinning free, rad/s. Default 40.
    pub wheel_spin_rad_s: T,
    /// ... for this long, s. Default 0.3.
    pub wheel_spin_s: T,
    /// A leg this much shorter than asked (its wheel centre higher in its hip frame) is
    /// collapsing, m. Default 0.1.
    pub collapse_m: T,
    /// ... for this long, s. Default 0.3.
    pub collapse_s: T,
    /// A hip or knee at its peak torque this long without a break stops the vehicle, s.
    /// Default 1.
    pub saturated_s: T,
    /// A leg whose wheel is this far from where the controller wants it (in its hip frame, any
    /// direction) is astray, m. Default 0.2 (measured with `attitude-tuned` on terrain 2 at
    /// 1 m/s: a healthy leg strays at most 0.125 m, a 300 N push's over 0.2 m for 20 ms, a
    /// limp knee's 0.2-0.5 m for 170 ms and more).
    pub astray_m: T,
    /// ... for this long, s. Default 0.1.
    pub astray_s: T,
    /// Damping: joint damping, N m s/rad (within the motor's peak): the body sinks onto its
    /// folded legs at a few cm/s. Default 150.
    pub joint_damping_nm_s_per_rad: T,
    /// Damping: wheel brake, N m s/rad. Default 3.
    pub wheel_damping_nm_s_per_rad: T,
    /// After a transition, the largest change of a hip or knee torque per control period,
    /// N m. Default 2.
    pub max_joint_step_nm: T,
    /// ... of a wheel torque, N m. Default 0.5.
    pub max_wheel_step_nm: T,
    /// How long after a transition the steps are limited, s. Default 0.5.
    pub blend_s: T,
}

impl<T: Real> Default for SupervisorParams<T> {
    fn default() -> Self {
        let f = T::from_f64;
        Self {
            stand_up_s: f(2.0),
            sit_down_s: f(2.0),
            sit_stand_height_m: f(0.16),
            max_tilt_rad: f(30.0).deg_to_rad(),
            stale_imu_steps: 200,
            rejected_steps: 100,
            joint_margin_rad: f(0.1),
            overload_derate_s: f(10.0),
            overload_stop_s: f(20.0),
            derate_factor: f(0.7),
            wheel_spin_rad_s: f(40.0),
            wheel_spin_s: f(0.3),
            collapse_m: f(0.1),
            collapse_s: f(0.3),
            saturated_s: f(1.0),
            astray_m: f(0.2),
            astray_s: f(0.1),
            joint_damping_nm_s_per_rad: f(150.0),
            wheel_damping_nm_s_per_rad: f(3.0),
            max_joint_step_nm: f(2.0),
            max_wheel_step_nm: f(0.5),
            blend_s: f(0.5),
        }
    }
}

impl<T: Real> SupervisorParams<T> {
    /// Checks every field (names under `supervisor.params.`).
    pub fn validate(&self) -> Result<(), crate::ParamError<T>> {
        use crate::error::check;
        let z = T::ZERO;
        for (field, v) in [
            ("supervisor.params.stand_up_s", self.stand_up_s),
            ("supervisor.params.sit_down_s", self.sit_down_s),
            (
                "supervisor.params.sit_stand_height_m",
                self.sit_stand_height_m,
            ),
            ("supervisor.params.max_tilt_rad", self.max_tilt_rad),
            ("supervisor.params.joint_margin_rad", self.joint_margin_rad),
            (
                "supervisor.params.overload_derate_s",
                self.overload_derate_s,
            ),
            ("supervisor.params.wheel_spin_rad_s", self.wheel_spin_rad_s),
            ("supervisor.params.wheel_spin_s", self.wheel_spin_s),
            ("supervisor.params.collapse_m", self.collapse_m),
            ("supervisor.params.collapse_s", self.collapse_s),
            ("supervisor.params.saturated_s", self.saturated_s),
            ("supervisor.params.astray_m", self.astray_m),
            ("supervisor.params.astray_s", self.astray_s),
            (
                "supervisor.params.max_joint_step_nm",
                self.max_joint_step_nm,
            ),
            (
                "supervisor.params.max_wheel_step_nm",
                self.max_wheel_step_nm,
            ),
        ] {
            check(field, v, v > z, "> 0")?;
        }
        for (field, v) in [
            ("supervisor.params.blend_s", self.blend_s),
            (
                "supervisor.params.joint_damping_nm_s_per_rad",
                self.joint_damping_nm_s_per_rad,
            ),
            (
                "supervisor.params.wheel_damping_nm_s_per_rad",
                self.wheel_damping_nm_s_per_rad,
            ),
        ] {
            check(field, v, v >= z, ">= 0")?;
        }
        check(
            "supervisor.params.overload_stop_s",
            self.overload_stop_s,
            self.overload_stop_s >= self.overload_derate_s,
            ">= overload_derate_s",
        )?;
        check(
            "supervisor.params.derate_factor",
            self.derate_factor,
            self.derate_factor > z && self.derate_factor <= T::ONE,
            "0 < factor <= 1",
        )
    }
}

/// What the supervisor did in a step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SupervisorReport<T> {
    /// The state after the step.
    pub state: SupervisorState,
    /// The state changed in this step.
    pub changed: bool,
    /// Why it stopped (in `fault`).
    pub fault: Option<FaultReason>,
    /// Motors derated for overload (bit = motor index).
    pub derated: u16,
    /// Time in the state, s.
    pub in_state_s: T,
}

/// The supervisor around a controller ([`VehicleController`]).
#[derive(Clone, Copy, Debug)]
pub struct Supervisor<T: Real> {
    params: SupervisorParams<T>,
    state: SupervisorState,
    in_state_s: T,
    fault: Option<FaultReason>,
    /// The height the ramp starts from, m.
    ramp_from_m: T,
    blend_left_s: T,
    /// Last step's torques, as given.
    last: [T; 12],
    previous_imu: Option<Imu<T>>,
    stale_steps: u32,
    /// Each motor's heat, in units of `((torque / continuous)^2 - 1) s`.
    heat: [T; 12],
    spin_s: [T; 4],
    collapse_s: [T; 4],
    astray_s: [T; 4],
    saturated_s: [T; 12],
    derated: u16,
    changed: bool,
}

impl<T: Real> Supervisor<T> {
    /// A supervisor in `passive`.
    pub fn new(params: SupervisorParams<T>) -> Self {
        Self {
            params,
            state: SupervisorState::Passive,
            in_state_s: T::ZERO,
            fault: None,
            ramp_from_m: T::ZERO,
            blend_left_s: T::ZERO,
            last: [T::ZERO; 12],
            previous_imu: None,
            stale_steps: 0,
            heat: [T::ZERO; 12],
            spin_s: [T::ZERO; 4],
            collapse_s: [T::ZERO; 4],
            astray_s: [T::ZERO; 4],
            saturated_s: [T::ZERO; 12],
            derated: 0,
            changed: false,
        }
    }

    /// The state.
    pub fn state(&self) -> SupervisorState {
        self.state
    }

    /// The parameters.
    pub fn params(&self) -> &SupervisorParams<T> {
        &self.params
    }

    fn enter(&mut self, s: SupervisorState) {
        if s != self.state {
            self.state = s;
            self.in_state_s = T::ZERO;
            self.blend_left_s = self.params.blend_s;
            self.changed = true;
        }
    }

    fn stop(&mut self, why: FaultReason) {
        self.fault = Some(why);
        self.enter(SupervisorState::Fault);
    }

    /// One control step: the request, then the state's torques (the controller's in the
    /// states that use it), blended after a transition. `vehicle` is the controller's model of
    /// the vehicle (its stand height and its motors' ratings).
    pub fn step<C: VehicleController<T> + ?Sized>(
        &mut self,
        controller: &mut C,
        vehicle: &Vehicle<T>,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        request: Request,
    ) -> (Command<T>, SupervisorReport<T>) {
        self.step_with_legs(controller, vehicle, sensors, setpoint, request, None)
    }

    /// [`Supervisor::step`] handing the controller the legs' kinematics of these sensors that
    /// the robot computed already (on a course, for its dead reckoning).
    pub fn step_with_legs<C: VehicleController<T> + ?Sized>(
        &mut self,
        controller: &mut C,
        vehicle: &Vehicle<T>,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        request: Request,
        legs: Option<&LegKinematics<T>>,
    ) -> (Command<T>, SupervisorReport<T>) {
        use SupervisorState as S;
        self.changed = false;
        let dt = if sensors.dt_s.is_finite() && sensors.dt_s > T::ZERO {
            sensors.dt_s
        } else {
            T::ZERO
        };
        // the operator
        match (request, self.state) {
            (Request::Stop, S::Fault) => {}
            (Request::Stop, _) => self.enter(S::Damping),
            (Request::Reset, S::Damping | S::Fault) => {
                self.fault = None;
                self.enter(S::Passive);
            }
            (Request::StandUp, S::Passive) => {
                controller.reset();
                self.ramp_from_m = self.current_height(vehicle, sensors, setpoint);
                self.enter(S::StandUp);
            }
            (Request::SitDown, S::Drive | S::StandUp) => {
                self.ramp_from_m = self.current_height(vehicle, sensors, setpoint);
                self.enter(S::SitDown);
            }
            _ => {}
        }
        // the state's torques
        let mut cmd = match self.state {
            S::Passive => Command::default(),
            S::Damping | S::Fault => self.damping(sensors),
            S::StandUp | S::Drive | S::SitDown => {
                let sp = self.ramped(setpoint, vehicle.geometry.wheel_radius_m);
                let c = match legs {
                    Some(legs) => controller.step_with_legs(sensors, &sp, legs),
                    None => controller.step(sensors, &sp),
                };
                self.watch(controller.diagnostics(), vehicle, sensors, &c, dt);
                c
            }
        };
        self.derate(&mut cmd);
        self.in_state_s += dt;
        // ramps finished
        match self.state {
            S::StandUp if self.in_state_s >= self.params.stand_up_s => self.enter(S::Drive),
            S::SitDown if self.in_state_s >= self.params.sit_down_s => self.enter(S::Passive),
            _ => {}
        }
        self.blend(&mut cmd, dt);
        Self::within_peaks(vehicle, &mut cmd);
        let report = SupervisorReport {
            state: self.state,
            changed: self.changed,
            fault: self.fault,
            derated: self.derated,
            in_state_s: self.in_state_s,
        };
        (cmd, report)
    }

    /// The set point's height for a stand height: the stand height itself above the ground,
    /// plus the wheel radius in the world (on flat ground).
    fn in_reference(stand_height_m: T, sp: &Setpoint<T>, wheel_radius_m: T) -> T {
        match sp.height_reference {
            crate::HeightReference::Ground => stand_height_m,
            crate::HeightReference::World => stand_height_m + wheel_radius_m,
        }
    }

    /// The height now, in the set point's reference.
    fn current_height(&self, vehicle: &Vehicle<T>, sensors: &Sensors<T>, sp: &Setpoint<T>) -> T {
        let g = &vehicle.geometry;
        let q = sensors
            .legs
            .iter()
            .zip(LegId::ALL)
            .map(|(l, leg)| {
                let w = g.wheel_in_body(leg, wlv_kin::JointAngles::new(l.hip_rad, l.knee_rad));
                let r = wlv_kin::Attitude::new(
                    sensors.imu.attitude.roll_rad,
                    sensors.imu.attitude.pitch_rad,
                    T::ZERO,
                )
                .world_from_body();
                (r * w).z
            })
            .fold(T::ZERO, |a, z| a + z);
        let stand = -q / T::from_f64(4.0);
        let stand = if stand.is_finite() {
            stand
        } else {
            g.stand_height_m
        };
        Self::in_reference(stand, sp, g.wheel_radius_m)
    }

    /// The set point of this state: in stand-up and sit-down the height ramped (smoothstep)
    /// and no driving.
    fn ramped(&self, sp: &Setpoint<T>, wheel_radius_m: T) -> Setpoint<T> {
        let p = &self.params;
        let (to, length) = match self.state {
            SupervisorState::StandUp => (sp.height_m, p.stand_up_s),
            SupervisorState::SitDown => (
                Self::in_reference(p.sit_stand_height_m, sp, wheel_radius_m),
                p.sit_down_s,
            ),
            _ => return *sp,
        };
        let x = if length > T::ZERO {
            (self.in_state_s / length).clamp_to(T::ZERO, T::ONE)
        } else {
            T::ONE
        };
        let smooth = x * x * (T::from_f64(3.0) - T::TWO * x);
        Setpoint {
            height_m: self.ramp_from_m + (to - self.ramp_from_m) * smooth,
            wheel_speed_rad_s: T::ZERO,
            speed_m_s: T::ZERO,
            yaw_rate_rad_s: T::ZERO,
            yaw_control: false,
            ..*sp
        }
    }

    /// The e-stop's torques: joints damped, wheels braked (the step holds them within the
    /// motors' peaks).
    fn damping(&self, s: &Sensors<T>) -> Command<T> {
        let p = &self.params;
        let mut c = Command::default();
        let finite = |v: T| if v.is_finite() { v } else { T::ZERO };
        for (out, l) in c.legs.iter_mut().zip(s.legs.iter()) {
            out.hip_nm = -p.joint_damping_nm_s_per_rad * finite(l.hip_rad_s);
            out.knee_nm = -p.joint_damping_nm_s_per_rad * finite(l.knee_rad_s);
            out.wheel_nm = -p.wheel_damping_nm_s_per_rad * finite(l.wheel_rad_s);
        }
        c
    }

    /// Every torque within its motor's peak. Only the e-stop's damping of a fast joint or
    /// wheel asks for more; a motor brakes with its full peak at any speed, so this is what
    /// it gives. (After the blend, whose history keeps the damping's own values: the torques
    /// the motors give stay as they were.)
    fn within_peaks(vehicle: &Vehicle<T>, c: &mut Command<T>) {
        let (joint, wheel) = (
            vehicle.joint_motor.peak_torque_nm,
            vehicle.wheel_motor.peak_torque_nm,
        );
        for l in &mut c.legs {
            l.hip_nm = l.hip_nm.clamp_to(-joint, joint);
            l.knee_nm = l.knee_nm.clamp_to(-joint, joint);
            l.wheel_nm = l.wheel_nm.clamp_to(-wheel, wheel);
        }
    }

    /// The faults to look for while the legs carry the body, in this order: the readings, the
    /// motors, the legs (with the controller's diagnostics), the wheels.
    fn watch(
        &mut self,
        diagnostics: Option<&Diagnostics<T>>,
        vehicle: &Vehicle<T>,
        s: &Sensors<T>,
        c: &Command<T>,
        dt: T,
    ) {
        let fault = self
            .reading_fault(s, c)
            .or_else(|| self.motor_fault(vehicle, c, dt));
        if let Some(reason) = fault {
            return self.stop(reason);
        }
        // the leg checks need the controller's wanted and measured wheel centres
        if let Some(d) = diagnostics {
            if let Some(reason) = self.leg_fault(d, dt) {
                return self.stop(reason);
            }
        }
        self.watch_wheels(s, dt);
    }

    /// A tilt beyond the limit, a stale IMU, rejected input, a joint out of its range.
    fn reading_fault(&mut self, s: &Sensors<T>, c: &Command<T>) -> Option<FaultReason> {
        let p = self.params;
        let a = &s.imu.attitude;
        if a.roll_rad.abs() > p.max_tilt_rad || a.pitch_rad.abs() > p.max_tilt_rad {
            return Some(FaultReason::TipOver);
        }
        // stale: every IMU reading the same as the last step's
        if self.previous_imu == Some(s.imu) {
            self.stale_steps = self.stale_steps.saturating_add(1);
        } else {
            self.stale_steps = 0;
        }
        self.previous_imu = Some(s.imu);
        if self.stale_steps >= p.stale_imu_steps {
            return Some(FaultReason::StaleImu);
        }
        if c.status.rejected_steps >= p.rejected_steps {
            return Some(FaultReason::RejectedInput);
        }
        for (i, (l, leg)) in s.legs.iter().zip(LegId::ALL).enumerate() {
            let b = leg.branch();
            let (h0, h1) = b.hip_domain::<T>();
            let (k0, k1) = b.knee_domain::<T>();
            let m = p.joint_margin_rad;
            if l.hip_rad < h0 - m || l.hip_rad > h1 + m {
                return Some(FaultReason::JointRange((3 * i) as u8));
            }
            if l.knee_rad < k0 - m || l.knee_rad > k1 + m {
                return Some(FaultReason::JointRange((3 * i + 1) as u8));
            }
        }
        None
    }

    /// A motor overloaded (it is derated first) or a hip or knee held at its peak.
    fn motor_fault(&mut self, vehicle: &Vehicle<T>, c: &Command<T>, dt: T) -> Option<FaultReason> {
        let p = self.params;
        // overload: each motor's I^2 t heat against its budget (twice the continuous torque
        // heats at 3 units a second)
        let three = T::from_f64(3.0);
        for (k, (heat, torque)) in self.heat.iter_mut().zip(c.torques()).enumerate() {
            let rating = if k % 3 == 2 {
                vehicle.wheel_motor.continuous_torque_nm
            } else {
                vehicle.joint_motor.continuous_torque_nm
            };
            let ratio = torque / rating;
            *heat = (*heat + (ratio * ratio - T::ONE) * dt).max_of(T::ZERO);
            if *heat >= p.overload_stop_s * three {
                return Some(FaultReason::Overload(k as u8));
            }
            if *heat >= p.overload_derate_s * three {
                self.derated |= 1 << k;
            }
        }
        // a hip or knee held at its peak
        for (k, t) in self.saturated_s.iter_mut().enumerate() {
            let at_peak = k % 3 != 2 && c.status.torque_limited & (1 << k) != 0;
            *t = if at_peak { *t + dt } else { T::ZERO };
            if *t >= p.saturated_s {
                return Some(FaultReason::Saturated(k as u8));
            }
        }
        None
    }

    /// A leg collapsing or astray: its wheel far from where the controller wants it.
    fn leg_fault(&mut self, diagnostics: &Diagnostics<T>, dt: T) -> Option<FaultReason> {
        let p = self.params;
        // a leg collapsing: its wheel far above where the controller wants it
        for (i, (t, d)) in self
            .collapse_s
            .iter_mut()
            .zip(diagnostics.legs.iter())
            .enumerate()
        {
            *t = if d.desired_m.y - d.measured_m.y > p.collapse_m {
                *t + dt
            } else {
                T::ZERO
            };
            if *t >= p.collapse_s {
                return Some(FaultReason::LegCollapse(i as u8));
            }
        }
        // a leg astray: its wheel far from where the controller wants it, any way (while
        // driving: the ramps of standing up and sitting down move the targets ahead of the legs)
        let driving = self.state == SupervisorState::Drive;
        for (i, (t, d)) in self
            .astray_s
            .iter_mut()
            .zip(diagnostics.legs.iter())
            .enumerate()
        {
            let off = d.desired_m - d.measured_m;
            *t = if driving && off.dot(&off) > p.astray_m * p.astray_m {
                *t + dt
            } else {
                T::ZERO
            };
            if *t >= p.astray_s {
                return Some(FaultReason::LegAstray(i as u8));
            }
        }
        None
    }

    /// A wheel spinning free: far from the median of the four.
    fn watch_wheels(&mut self, s: &Sensors<T>, dt: T) {
        let p = self.params;
        let mut speeds = [T::ZERO; 4];
        for (v, l) in speeds.iter_mut().zip(s.legs.iter()) {
            *v = l.wheel_rad_s;
        }
        let median = median4(speeds);
        for (i, (t, v)) in self.spin_s.iter_mut().zip(speeds).enumerate() {
            *t = if (v - median).abs() > p.wheel_spin_rad_s {
                *t + dt
            } else {
                T::ZERO
            };
            if *t >= p.wheel_spin_s {
                return self.stop(FaultReason::WheelSpin(i as u8));
            }
        }
    }

    /// Derated motors' torques scaled.
    fn derate(&self, c: &mut Command<T>) {
        if self.derated == 0 {
            return;
        }
        let f = self.params.derate_factor;
        for (i, l) in c.legs.iter_mut().enumerate() {
            for (j, t) in [&mut l.hip_nm, &mut l.knee_nm, &mut l.wheel_nm]
                .into_iter()
                .enumerate()
            {
                if self.derated & (1 << (3 * i + j)) != 0 {
                    *t *= f;
                }
            }
        }
    }

    /// After a transition, each torque moves from the last one given by at most the step.
    fn blend(&mut self, c: &mut Command<T>, dt: T) {
        let p = &self.params;
        let blending = self.blend_left_s > T::ZERO;
        self.blend_left_s = (self.blend_left_s - dt).max_of(T::ZERO);
        for (i, l) in c.legs.iter_mut().enumerate() {
            for (j, t) in [&mut l.hip_nm, &mut l.knee_nm, &mut l.wheel_nm]
                .into_iter()
                .enumerate()
            {
                let Some(last) = self.last.get_mut(3 * i + j) else {
                    continue;
                };
                if blending {
                    let step = if j == 2 {
                        p.max_wheel_step_nm
                    } else {
                        p.max_joint_step_nm
                    };
                    *t = *last + (*t - *last).clamp_to(-step, step);
                }
                *last = *t;
            }
        }
    }
}

/// The median of four (the mean of the middle two).
fn median4<T: Real>(v: [T; 4]) -> T {
    let [a, b, c, d] = v;
    let (lo1, hi1) = if a < b { (a, b) } else { (b, a) };
    let (lo2, hi2) = if c < d { (c, d) } else { (d, c) };
    let second = lo1.max_of(lo2);
    let third = hi1.min_of(hi2);
    (second + third) * T::HALF
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{sensors_at_rest, Controller, Params};
    use wlv_kin::Attitude;

    fn vehicle() -> Vehicle<f64> {
        Params::<f64>::default().vehicle()
    }

    fn standing() -> (Controller<f64>, Sensors<f64>, Setpoint<f64>) {
        let p = Params::<f64>::default();
        let g = p.geometry;
        let s = sensors_at_rest(
            &[
                g.front_default,
                g.front_default,
                g.rear_default,
                g.rear_default,
            ],
            Attitude::default(),
            0.001,
        );
        (
            Controller::new(p).unwrap_or_else(|_| unreachable!()),
            s,
            Setpoint::standing(0.335),
        )
    }

    #[test]
    fn the_day_runs_passive_stand_up_drive_sit_down_passive() {
        let (mut c, mut s, sp) = standing();
        // the sensors stand still whatever the legs do: the knees' saturation is not a fault
        let mut sup = Supervisor::new(SupervisorParams {
            saturated_s: 100.0,
            ..SupervisorParams::default()
        });
        let (cmd, r) = sup.step(&mut c, &vehicle(), &s, &sp, Request::None);
        assert_eq!(r.state, SupervisorState::Passive);
        assert!(cmd.torques().iter().all(|t| *t == 0.0));
        let mut states = [SupervisorState::Passive; 5];
        let mut n = 1;
        let mut request = Request::StandUp;
        for k in 0..6000 {
            // the IMU's noise, so the reading is not stale
            s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
            let (_, r) = sup.step(&mut c, &vehicle(), &s, &sp, request);
            request = if k == 3000 {
                Request::SitDown
            } else {
                Request::None
            };
            if r.changed && n < 5 {
                states[n] = r.state;
                n += 1;
            }
        }
        use SupervisorState as S;
        assert_eq!(
            states,
            [S::Passive, S::StandUp, S::Drive, S::SitDown, S::Passive]
        );
    }

    #[test]
    fn no_transition_steps_a_torque_by_more_than_its_bound() {
        let (mut c, mut s, _) = standing();
        // a set height below the one the sensors say: the legs' springs pull
        let sp = Setpoint::standing(0.30);
        let p = SupervisorParams::default();
        let mut sup = Supervisor::new(p);
        let mut last = [0.0f64; 12];
        let mut worst = 0.0f64;
        for k in 0..2000 {
            s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
            let request = match k {
                0 => Request::StandUp,
                1500 => Request::Stop,
                _ => Request::None,
            };
            let (cmd, r) = sup.step(&mut c, &vehicle(), &s, &sp, request);
            let t = cmd.torques();
            if r.state != SupervisorState::Drive || r.in_state_s < p.blend_s {
                for (i, (a, b)) in t.iter().zip(last.iter()).enumerate() {
                    let bound = if i % 3 == 2 {
                        p.max_wheel_step_nm
                    } else {
                        p.max_joint_step_nm
                    };
                    assert!((a - b).abs() <= bound + 1e-12, "step {k}, motor {i}");
                    worst = worst.max((a - b).abs());
                }
            }
            last = t;
        }
        assert!(worst > 0.5, "nothing moved: {worst}");
    }

    #[test]
    fn faults_stop_the_vehicle_with_their_reason() {
        /// A sensor change at step k.
        type Change = fn(&mut Sensors<f64>, u32);
        let cases: [(&str, Change, FaultReason); 4] = [
            (
                "tip-over",
                |s, k| {
                    if k > 100 {
                        s.imu.attitude.roll_rad = 0.7;
                    }
                },
                FaultReason::TipOver,
            ),
            ("stale", |_, _| {}, FaultReason::StaleImu),
            (
                "NaN",
                |s, k| {
                    if k > 100 {
                        s.legs[2].knee_rad = f64::NAN;
                    }
                },
                FaultReason::RejectedInput,
            ),
            (
                "knee",
                |s, k| {
                    if k > 100 {
                        s.legs[1].knee_rad = 0.3; // FR is an elbow: its knee is negative
                    }
                },
                FaultReason::JointRange(4),
            ),
        ];
        for (name, change, reason) in cases {
            let (mut c, mut s, sp) = standing();
            let mut sup = Supervisor::new(SupervisorParams::default());
            let mut seen = None;
            for k in 0..600u32 {
                if name != "stale" {
                    s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
                }
                change(&mut s, k);
                let req = if k == 0 {
                    Request::StandUp
                } else {
                    Request::None
                };
                let (_, r) = sup.step(&mut c, &vehicle(), &s, &sp, req);
                if r.state == SupervisorState::Fault && seen.is_none() {
                    seen = r.fault;
                }
            }
            assert_eq!(seen, Some(reason), "{name}");
        }
    }

    #[test]
    fn the_median_of_four_is_the_middle_pair() {
        assert_eq!(median4([4.0, 1.0, 3.0, 2.0]), 2.5);
        assert_eq!(median4([10.0, 10.0, 10.0, 90.0]), 10.0);
        // every order of 1, 2, 3, 4
        let v = [1.0, 2.0, 3.0, 4.0];
        for a in 0..4 {
            for b in 0..4 {
                for c in 0..4 {
                    for d in 0..4 {
                        if [a, b, c, d].iter().fold(0u8, |m, &i| m | 1 << i) != 15 {
                            continue;
                        }
                        assert_eq!(median4([v[a], v[b], v[c], v[d]]), 2.5, "{a}{b}{c}{d}");
                    }
                }
            }
        }
    }

    /// A supervisor driving (the stand-up ramp skipped), with the controller it watches.
    fn driving(p: SupervisorParams<f64>) -> (Supervisor<f64>, Controller<f64>, Sensors<f64>) {
        let (c, s, _) = standing();
        let mut sup = Supervisor::new(p);
        sup.enter(SupervisorState::Drive);
        (sup, c, s)
    }

    #[test]
    fn every_parameter_out_of_range_is_named() {
        let ok = SupervisorParams::<f64>::default();
        assert_eq!(ok.validate(), Ok(()));
        let edges = SupervisorParams::<f64> {
            blend_s: 0.0,
            joint_damping_nm_s_per_rad: 0.0,
            wheel_damping_nm_s_per_rad: 0.0,
            overload_stop_s: ok.overload_derate_s,
            derate_factor: 1.0,
            ..ok
        };
        assert_eq!(edges.validate(), Ok(()), "the closed ends are allowed");
        let field = |bad: SupervisorParams<f64>| match bad.validate() {
            Err(crate::ParamError::Invalid { field, .. }) => field,
            other => panic!("{bad:?}: {other:?}"),
        };
        for (bad, name) in [
            (
                SupervisorParams {
                    stand_up_s: 0.0,
                    ..ok
                },
                "stand_up_s",
            ),
            (
                SupervisorParams {
                    sit_down_s: -1.0,
                    ..ok
                },
                "sit_down_s",
            ),
            (
                SupervisorParams {
                    max_tilt_rad: 0.0,
                    ..ok
                },
                "max_tilt_rad",
            ),
            (
                SupervisorParams {
                    collapse_m: f64::NAN,
                    ..ok
                },
                "collapse_m",
            ),
            (
                SupervisorParams {
                    astray_m: 0.0,
                    ..ok
                },
                "astray_m",
            ),
            (
                SupervisorParams {
                    astray_s: -0.1,
                    ..ok
                },
                "astray_s",
            ),
            (
                SupervisorParams {
                    max_wheel_step_nm: 0.0,
                    ..ok
                },
                "max_wheel_step_nm",
            ),
            (
                SupervisorParams {
                    blend_s: -0.1,
                    ..ok
                },
                "blend_s",
            ),
            (
                SupervisorParams {
                    wheel_damping_nm_s_per_rad: -1.0,
                    ..ok
                },
                "wheel_damping_nm_s_per_rad",
            ),
            (
                SupervisorParams {
                    overload_stop_s: 9.9,
                    ..ok
                },
                "overload_stop_s",
            ),
            (
                SupervisorParams {
                    derate_factor: 0.0,
                    ..ok
                },
                "derate_factor",
            ),
            (
                SupervisorParams {
                    derate_factor: 1.01,
                    ..ok
                },
                "derate_factor",
            ),
        ] {
            assert_eq!(field(bad).strip_prefix("supervisor.params."), Some(name));
        }
    }

    #[test]
    fn requests_move_between_the_states_they_name_and_no_others() {
        use SupervisorState as S;
        let (mut c, s, sp) = standing();
        let mut sup = Supervisor::new(SupervisorParams::default());
        let mut go = |sup: &mut Supervisor<f64>, r| sup.step(&mut c, &vehicle(), &s, &sp, r).1;
        // sitting down or a reset from passive: nothing
        assert_eq!(go(&mut sup, Request::SitDown).state, S::Passive);
        assert_eq!(go(&mut sup, Request::Reset).state, S::Passive);
        assert_eq!(go(&mut sup, Request::StandUp).state, S::StandUp);
        // standing up again while standing up: nothing; sitting down from it: yes
        let r = go(&mut sup, Request::StandUp);
        assert!(r.state == S::StandUp && !r.changed);
        assert_eq!(go(&mut sup, Request::SitDown).state, S::SitDown);
        let r = go(&mut sup, Request::Stop);
        assert!(r.state == S::Damping && r.changed && r.fault.is_none());
        // a stand-up from damping is refused: a reset first
        assert_eq!(go(&mut sup, Request::StandUp).state, S::Damping);
        assert_eq!(go(&mut sup, Request::Reset).state, S::Passive);
        // a fault is latched: a stop leaves it (and its reason), a reset clears both
        sup.stop(FaultReason::StaleImu);
        let r = go(&mut sup, Request::Stop);
        assert_eq!((r.state, r.fault), (S::Fault, Some(FaultReason::StaleImu)));
        let r = go(&mut sup, Request::Reset);
        assert_eq!((r.state, r.fault), (S::Passive, None));
    }

    /// The stand-up's set point: from the height the legs measure to the one asked, along
    /// 3 x^2 - 2 x^3 of the time, standing still; sitting down likewise to the sitting height.
    #[test]
    fn the_ramps_are_smoothsteps_in_the_set_points_reference() {
        let (c, s, mut sp) = standing();
        sp.speed_m_s = 0.8;
        sp.yaw_rate_rad_s = 0.3;
        sp.yaw_control = true;
        sp.roll_rad = 0.05;
        let r = c.params().geometry.wheel_radius_m;
        let mut sup = Supervisor::new(SupervisorParams::default());
        sup.enter(SupervisorState::StandUp);
        let from = sup.current_height(&vehicle(), &s, &sp);
        // the rest posture's stand height (the wheel centres below the hips' plane)
        let g = &c.params().geometry;
        let below = -LegId::ALL
            .iter()
            .map(|&l| g.wheel_in_body(l, g.default_angles(l)).z)
            .sum::<f64>()
            / 4.0;
        assert!((from - below).abs() < 1e-12, "{from} vs {below}");
        sup.ramp_from_m = 0.2;
        for (x, smooth) in [
            (0.0, 0.0),
            (0.25, 0.15625),
            (0.5, 0.5),
            (1.0, 1.0),
            (1.5, 1.0),
        ] {
            sup.in_state_s = x * sup.params.stand_up_s;
            let got = sup.ramped(&sp, r);
            let want = 0.2 + (sp.height_m - 0.2) * smooth;
            assert!(
                (got.height_m - want).abs() < 1e-12,
                "x {x}: {}",
                got.height_m
            );
            assert_eq!(
                (
                    got.speed_m_s,
                    got.yaw_rate_rad_s,
                    got.yaw_control,
                    got.wheel_speed_rad_s
                ),
                (0.0, 0.0, false, 0.0)
            );
            assert_eq!(got.roll_rad, sp.roll_rad, "the rest is the operator's");
        }
        // sitting down in the world's reference: the sitting height plus the wheel radius
        sp.height_reference = crate::HeightReference::World;
        sup.enter(SupervisorState::SitDown);
        sup.in_state_s = sup.params.sit_down_s;
        let want = sup.params.sit_stand_height_m + r;
        assert!((sup.ramped(&sp, r).height_m - want).abs() < 1e-12);
        assert!((sup.current_height(&vehicle(), &s, &sp) - (from + r)).abs() < 1e-12);
        // driving: the set point as given
        sup.enter(SupervisorState::Drive);
        assert_eq!(sup.ramped(&sp, r), sp);
    }

    #[test]
    fn damping_opposes_every_joints_motion_and_ignores_a_nan() {
        let (_, mut s, _) = standing();
        let p = SupervisorParams::<f64>::default();
        let sup = Supervisor::new(p);
        for (i, l) in s.legs.iter_mut().enumerate() {
            let k = i as f64 + 1.0;
            (l.hip_rad_s, l.knee_rad_s, l.wheel_rad_s) = (0.1 * k, -0.2 * k, 2.0 * k);
        }
        s.legs[3].knee_rad_s = f64::NAN;
        let c = sup.damping(&s);
        for (i, (t, l)) in c.legs.iter().zip(s.legs).enumerate() {
            assert_eq!(t.hip_nm, -150.0 * l.hip_rad_s, "leg {i}");
            assert_eq!(t.wheel_nm, -3.0 * l.wheel_rad_s, "leg {i}");
            if i < 3 {
                assert_eq!(t.knee_nm, -150.0 * l.knee_rad_s, "leg {i}");
            }
        }
        assert_eq!(c.legs[3].knee_nm, 0.0);
        // fast: the step holds them at the motors' peaks (150 N m a joint, 27 N m a wheel)
        (
            s.legs[0].hip_rad_s,
            s.legs[0].knee_rad_s,
            s.legs[0].wheel_rad_s,
        ) = (2.0, -5.0, 1e6);
        let mut c = sup.damping(&s);
        Supervisor::within_peaks(&vehicle(), &mut c);
        let t = c.legs[0];
        assert_eq!((t.hip_nm, t.knee_nm, t.wheel_nm), (-150.0, 150.0, -27.0));
        assert_eq!(c.legs[1].wheel_nm, -3.0 * s.legs[1].wheel_rad_s);
    }

    #[test]
    fn a_tilt_or_a_joint_past_its_range_stops_at_once() {
        let p = SupervisorParams::<f64>::default();
        let m = p.joint_margin_rad;
        let cmd = Command::default();
        let tilt = p.max_tilt_rad;
        type Bend = fn(&mut Sensors<f64>, f64, f64);
        let cases: [(Bend, Option<FaultReason>); 6] = [
            (
                |s, t, _| s.imu.attitude.pitch_rad = -t - 1e-6,
                Some(FaultReason::TipOver),
            ),
            (|s, t, _| s.imu.attitude.pitch_rad = t - 1e-6, None),
            (
                |s, t, _| s.imu.attitude.roll_rad = t + 1e-6,
                Some(FaultReason::TipOver),
            ),
            // RL is a knee (branch with hip and knee domains of its own): its hip just past
            // either end, its knee likewise
            (
                |s, _, m| {
                    let (lo, _) = LegId::RearLeft.branch().hip_domain::<f64>();
                    s.legs[2].hip_rad = lo - m - 1e-6;
                },
                Some(FaultReason::JointRange(6)),
            ),
            (
                |s, _, m| {
                    let (_, hi) = LegId::RearLeft.branch().knee_domain::<f64>();
                    s.legs[2].knee_rad = hi + m + 1e-6;
                },
                Some(FaultReason::JointRange(7)),
            ),
            (
                |s, _, m| {
                    let (lo, _) = LegId::FrontRight.branch().knee_domain::<f64>();
                    s.legs[1].knee_rad = lo - m + 1e-6;
                },
                None,
            ),
        ];
        for (k, (bend, want)) in cases.into_iter().enumerate() {
            let (mut sup, c, mut s) = driving(p);
            bend(&mut s, tilt, m);
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, 0.001);
            assert_eq!(sup.fault, want, "case {k}");
        }
        // the hips' other ends
        for (leg, high) in [(0, true), (3, false)] {
            let (mut sup, c, mut s) = driving(p);
            let (lo, hi) = LegId::ALL[leg].branch().hip_domain::<f64>();
            s.legs[leg].hip_rad = if high { hi + m + 1e-6 } else { lo - m - 1e-6 };
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, 0.001);
            assert_eq!(sup.fault, Some(FaultReason::JointRange(3 * leg as u8)));
        }
        // every end of every joint: just inside the margin is no fault, just past it is one
        for (leg, id) in LegId::ALL.iter().enumerate() {
            let b = id.branch();
            for (knee, (lo, hi)) in [
                (false, b.hip_domain::<f64>()),
                (true, b.knee_domain::<f64>()),
            ] {
                for (angle, fault) in [
                    (lo - m + 1e-6, false),
                    (lo - m - 1e-6, true),
                    (hi + m - 1e-6, false),
                    (hi + m + 1e-6, true),
                ] {
                    let (mut sup, c, mut s) = driving(p);
                    let l = &mut s.legs[leg];
                    *(if knee {
                        &mut l.knee_rad
                    } else {
                        &mut l.hip_rad
                    }) = angle;
                    sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, 0.001);
                    let motor = (3 * leg + usize::from(knee)) as u8;
                    let want = fault.then_some(FaultReason::JointRange(motor));
                    assert_eq!(sup.fault, want, "motor {motor} at {angle} rad");
                }
            }
        }
    }

    /// A motor at twice its continuous torque heats 3 units a second: derated after
    /// `overload_derate_s` (10 s), stopped after `overload_stop_s` (20 s); a wheel by its own
    /// rating (9 N m), a joint by the joints' (50 N m). Below the rating the heat goes.
    #[test]
    fn overload_derates_then_stops_by_each_motors_rating() {
        let p = SupervisorParams::<f64>::default();
        let dt = 0.01;
        for (k, torque) in [(4usize, 100.0), (5, 18.0), (0, -100.0)] {
            let (mut sup, c, mut s) = driving(p);
            let mut cmd = Command::default();
            let (leg, joint) = (k / 3, k % 3);
            let set = |cmd: &mut Command<f64>, t: f64| match joint {
                0 => cmd.legs[leg].hip_nm = t,
                1 => cmd.legs[leg].knee_nm = t,
                _ => cmd.legs[leg].wheel_nm = t,
            };
            // the IMU's noise, so that its reading is not stale
            let mut watch = |sup: &mut Supervisor<f64>, cmd: &Command<f64>, n: u32| {
                s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(n % 7);
                sup.watch(Some(c.diagnostics()), &vehicle(), &s, cmd, dt);
            };
            set(&mut cmd, torque);
            let mut steps = 0;
            while sup.derated == 0 && steps < 5000 {
                watch(&mut sup, &cmd, steps);
                steps += 1;
            }
            assert!(
                (999..=1001).contains(&steps),
                "motor {k}: derated after {steps}"
            );
            assert_eq!(sup.derated, 1 << k);
            assert_eq!(sup.fault, None);
            while sup.fault.is_none() && steps < 5000 {
                watch(&mut sup, &cmd, steps);
                steps += 1;
            }
            assert!(
                (1999..=2001).contains(&steps),
                "motor {k}: stopped after {steps}"
            );
            assert_eq!(sup.fault, Some(FaultReason::Overload(k as u8)));
            // a cool motor: the heat falls back at 1 unit a second, never below zero
            let (mut sup, _, _) = driving(p);
            for n in 0..100 {
                watch(&mut sup, &cmd, n);
            }
            assert!((sup.heat[k] - 3.0).abs() < 1e-9, "{}", sup.heat[k]);
            set(&mut cmd, 0.0);
            for n in 0..400 {
                watch(&mut sup, &cmd, n);
            }
            assert_eq!(sup.heat[k], 0.0);
        }
    }

    /// A derated motor's torque is scaled by the factor, the others' are not.
    #[test]
    fn only_the_derated_motors_are_scaled() {
        let mut sup = Supervisor::new(SupervisorParams::<f64>::default());
        sup.derated = 1 << 4 | 1 << 11;
        let mut c = Command::default();
        for l in &mut c.legs {
            (l.hip_nm, l.knee_nm, l.wheel_nm) = (10.0, 10.0, 10.0);
        }
        sup.derate(&mut c);
        for (k, t) in c.torques().iter().enumerate() {
            let want = if k == 4 || k == 11 { 7.0 } else { 10.0 };
            assert!((t - want).abs() < 1e-12, "motor {k}: {t}");
        }
    }

    #[test]
    fn a_joint_held_at_its_peak_stops_a_wheel_at_its_peak_does_not() {
        let p = SupervisorParams::<f64>::default();
        let dt = 0.01;
        let (mut sup, c, s) = driving(p);
        let mut cmd = Command::default();
        // the FL wheel (2) and the RR knee (10) at their peak; the RR knee with a break
        cmd.status.torque_limited = 1 << 2 | 1 << 10;
        for k in 0..150 {
            let mut this = cmd;
            if k == 50 {
                this.status.torque_limited = 1 << 2;
            }
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &this, dt);
            if k < 150 - 1 {
                assert_eq!(sup.fault, None, "step {k}");
            }
        }
        // 99 periods since the break: one more second's worth and it stops
        for _ in 0..2 {
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
        }
        assert_eq!(sup.fault, Some(FaultReason::Saturated(10)));
    }

    #[test]
    fn a_wheel_far_from_the_others_median_for_long_enough_is_spinning() {
        let p = SupervisorParams::<f64>::default();
        let dt = 0.01;
        let (mut sup, c, mut s) = driving(p);
        let cmd = Command::default();
        for (l, v) in s.legs.iter_mut().zip([10.0, 12.0, 11.0, 11.5 + 39.0]) {
            l.wheel_rad_s = v;
        }
        // 39 rad/s from the median (11.5): not spinning
        for _ in 0..100 {
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
        }
        assert_eq!(sup.fault, None);
        s.legs[3].wheel_rad_s = 11.5 + 41.0;
        for k in 0..29 {
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
            assert_eq!(sup.fault, None, "step {k}");
        }
        for _ in 0..2 {
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
        }
        assert_eq!(sup.fault, Some(FaultReason::WheelSpin(3)));
        // backwards too
        let (mut sup, c, mut s) = driving(p);
        s.legs[0].wheel_rad_s = -45.0;
        for _ in 0..31 {
            sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
        }
        assert_eq!(sup.fault, Some(FaultReason::WheelSpin(0)));
    }

    /// A leg whose wheel is 0.1 m or more above where the controller wants it for 0.3 s. (In
    /// `attitude` mode the posture is held relative to the plane of the wheels, so folding one
    /// leg by `f` asks every leg `f` longer: the folded one is `2 f` short, the others `f`.)
    #[test]
    fn a_leg_folded_short_of_its_target_collapses() {
        let p = SupervisorParams::<f64>::default();
        let dt = 0.001;
        let (mut sup, mut c, mut s) = driving(p);
        let sp = Setpoint::standing(0.335);
        let mut run = |sup: &mut Supervisor<f64>, s: &mut Sensors<f64>, periods: u32| {
            for k in 0..periods {
                s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
                let cmd = c.step(s, &sp);
                sup.watch(Some(c.diagnostics()), &vehicle(), s, &cmd, dt);
                if sup.fault.is_some() {
                    return (k + 1, c.diagnostics().legs);
                }
            }
            (periods, c.diagnostics().legs)
        };
        let (_, legs) = run(&mut sup, &mut s, 500);
        assert_eq!(sup.fault, None, "standing");
        let d = legs[1];
        assert!((d.desired_m.y - d.measured_m.y).abs() < 0.02, "{d:?}");
        // fold FR's knee (negative: more negative folds it) until its wheel is 0.06 m higher
        let links = Params::<f64>::default().geometry.links();
        let q = |knee: f64| wlv_kin::JointAngles::new(s.legs[1].hip_rad, knee);
        let mut knee = s.legs[1].knee_rad;
        while d.measured_m.y - links.wheel_in_hip(q(knee)).y < 0.06 {
            knee -= 0.0005;
        }
        s.legs[1].knee_rad = knee;
        let (n, legs) = run(&mut sup, &mut s, 1000);
        let shorts = legs.map(|d| d.desired_m.y - d.measured_m.y);
        assert_eq!(sup.fault, Some(FaultReason::LegCollapse(1)), "{shorts:?}");
        assert!((299..=301).contains(&n), "after {n} periods");
    }

    /// A leg whose wheel is `astray_m` from its target in any direction (here mostly
    /// sideways in its hip frame: swung about the hip, its length unchanged) for `astray_s`.
    #[test]
    fn a_leg_swung_away_from_its_target_is_astray() {
        let p = SupervisorParams::<f64>::default();
        let dt = 0.001;
        let sp = Setpoint::standing(0.335);
        // RR's hip swung by `by` rad: how far its wheel is from the target after a step, and
        // after how many periods (of at most 250) the supervisor stopped, and why
        let swing = |by: f64| {
            let (mut sup, mut c, mut s) = driving(p);
            for k in 0..200 {
                s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
                let cmd = c.step(&s, &sp);
                sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
            }
            assert_eq!(sup.fault, None, "standing");
            s.legs[3].hip_rad += by;
            let mut off = 0.0;
            for k in 0..250 {
                s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
                let cmd = c.step(&s, &sp);
                if k == 0 {
                    let d = c.diagnostics().legs[3];
                    off = (d.desired_m - d.measured_m).norm();
                }
                sup.watch(Some(c.diagnostics()), &vehicle(), &s, &cmd, dt);
                if sup.fault.is_some() {
                    return (off, k + 1, sup.fault);
                }
            }
            (off, 250, sup.fault)
        };
        let (off, n, fault) = swing(0.75);
        assert!(off > 0.2, "{off}");
        assert_eq!(fault, Some(FaultReason::LegAstray(3)), "{off} m");
        assert!((99..=101).contains(&n), "after {n} periods");
        // less than 0.2 m away: not astray (in 0.25 s, before the collapse check could see
        // the wheel a little higher)
        let (off, _, fault) = swing(0.45);
        assert!(off > 0.1 && off < 0.2, "{off}");
        assert_eq!(fault, None, "{off} m");
    }

    /// For `blend_s` after a transition each torque moves at most its step a period; then it
    /// goes straight to what the state asks.
    #[test]
    fn blending_lasts_its_time_and_then_lets_go() {
        let p = SupervisorParams::<f64>::default();
        let dt = 0.01;
        let mut sup = Supervisor::new(p);
        sup.enter(SupervisorState::Damping);
        let mut want = Command::default();
        for l in &mut want.legs {
            (l.hip_nm, l.knee_nm, l.wheel_nm) = (1000.0, -1000.0, 1000.0);
        }
        let periods = (p.blend_s / dt).round() as usize;
        for k in 1..=periods {
            let mut c = want;
            sup.blend(&mut c, dt);
            let n = k as f64;
            assert!((c.legs[0].hip_nm - 2.0 * n).abs() < 1e-9, "period {k}");
            assert!((c.legs[2].knee_nm + 2.0 * n).abs() < 1e-9, "period {k}");
            assert!((c.legs[3].wheel_nm - 0.5 * n).abs() < 1e-9, "period {k}");
        }
        let mut c = want;
        sup.blend(&mut c, dt);
        assert_eq!(c, want);
    }
}
