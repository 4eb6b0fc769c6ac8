//! The supervisor: the controller's whole day around [`Controller::step`]. States `passive`
//! (no torque), `stand-up` (from the folded legs: the height set point ramped up from where
//! the body is), `drive` (the controller as configured), `sit-down` (the height ramped down to
//! the folded legs, then passive), `damping` (the e-stop: joints damped, wheels braked) and
//! `fault` (damping, latched, with the reason). Faults are detected while the legs carry the
//! body: tip-over, a stale or rejected sensor, a joint outside its range, a motor over its
//! continuous torque for too long (derated first, then stopped), a wheel spinning free. After
//! every transition each motor's torque moves towards the new state's by at most a stated step
//! per control period, so no transition kicks.

use crate::{Command, Controller, Imu, Sensors, Setpoint};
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
        use crate::params::check;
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

/// The supervisor around a [`Controller`].
#[derive(Clone, Copy, Debug)]
pub struct Supervisor<T> {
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
    /// states that use it), blended after a transition.
    pub fn step(
        &mut self,
        controller: &mut Controller<T>,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        request: Request,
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
                self.ramp_from_m = self.current_height(controller, sensors, setpoint);
                self.enter(S::StandUp);
            }
            (Request::SitDown, S::Drive | S::StandUp) => {
                self.ramp_from_m = self.current_height(controller, sensors, setpoint);
                self.enter(S::SitDown);
            }
            _ => {}
        }
        // the state's torques
        let mut cmd = match self.state {
            S::Passive => Command::default(),
            S::Damping | S::Fault => self.damping(sensors),
            S::StandUp | S::Drive | S::SitDown => {
                let sp = self.ramped(setpoint, controller.params().geometry.wheel_radius_m);
                let c = controller.step(sensors, &sp);
                self.watch(controller, sensors, &c, dt);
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
    fn current_height(
        &self,
        controller: &Controller<T>,
        sensors: &Sensors<T>,
        sp: &Setpoint<T>,
    ) -> T {
        let g = &controller.params().geometry;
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

    /// The e-stop's torques: joints damped, wheels braked (within the peaks).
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

    /// The faults to look for while the legs carry the body.
    fn watch(&mut self, controller: &Controller<T>, s: &Sensors<T>, c: &Command<T>, dt: T) {
        let p = self.params;
        let a = &s.imu.attitude;
        if a.roll_rad.abs() > p.max_tilt_rad || a.pitch_rad.abs() > p.max_tilt_rad {
            return self.stop(FaultReason::TipOver);
        }
        // stale: every IMU reading the same as the last step's
        if self.previous_imu == Some(s.imu) {
            self.stale_steps = self.stale_steps.saturating_add(1);
        } else {
            self.stale_steps = 0;
        }
        self.previous_imu = Some(s.imu);
        if self.stale_steps >= p.stale_imu_steps {
            return self.stop(FaultReason::StaleImu);
        }
        if c.status.rejected_steps >= p.rejected_steps {
            return self.stop(FaultReason::RejectedInput);
        }
        for (i, (l, leg)) in s.legs.iter().zip(LegId::ALL).enumerate() {
            let b = leg.branch();
            let (h0, h1) = b.hip_domain::<T>();
            let (k0, k1) = b.knee_domain::<T>();
            let m = p.joint_margin_rad;
            if l.hip_rad < h0 - m || l.hip_rad > h1 + m {
                return self.stop(FaultReason::JointRange((3 * i) as u8));
            }
            if l.knee_rad < k0 - m || l.knee_rad > k1 + m {
                return self.stop(FaultReason::JointRange((3 * i + 1) as u8));
            }
        }
        // overload: each motor's I^2 t heat against its budget (twice the continuous torque
        // heats at 3 units a second)
        let cp = controller.params();
        let three = T::from_f64(3.0);
        for (k, (heat, torque)) in self.heat.iter_mut().zip(c.torques()).enumerate() {
            let rating = if k % 3 == 2 {
                cp.wheel_motor.continuous_torque_nm
            } else {
                cp.joint_motor.continuous_torque_nm
            };
            let ratio = torque / rating;
            *heat = (*heat + (ratio * ratio - T::ONE) * dt).max_of(T::ZERO);
            if *heat >= p.overload_stop_s * three {
                return self.stop(FaultReason::Overload(k as u8));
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
                return self.stop(FaultReason::Saturated(k as u8));
            }
        }
        // a leg collapsing: its wheel far above where the controller wants it
        for (i, (t, d)) in self
            .collapse_s
            .iter_mut()
            .zip(controller.diagnostics().legs.iter())
            .enumerate()
        {
            *t = if d.desired_m.y - d.measured_m.y > p.collapse_m {
                *t + dt
            } else {
                T::ZERO
            };
            if *t >= p.collapse_s {
                return self.stop(FaultReason::LegCollapse(i as u8));
            }
        }
        // a wheel spinning free: far from the median of the four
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
    use crate::{sensors_at_rest, Params};
    use wlv_kin::Attitude;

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
        let (cmd, r) = sup.step(&mut c, &s, &sp, Request::None);
        assert_eq!(r.state, SupervisorState::Passive);
        assert!(cmd.torques().iter().all(|t| *t == 0.0));
        let mut states = [SupervisorState::Passive; 5];
        let mut n = 1;
        let mut request = Request::StandUp;
        for k in 0..6000 {
            // the IMU's noise, so the reading is not stale
            s.imu.angular_velocity_rad_s.x = 1e-4 * f64::from(k % 7);
            let (_, r) = sup.step(&mut c, &s, &sp, request);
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
            let (cmd, r) = sup.step(&mut c, &s, &sp, request);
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
                let (_, r) = sup.step(&mut c, &s, &sp, req);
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
    }
}
