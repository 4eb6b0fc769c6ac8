//! A learned policy as one more mode of the robot's software: a small multilayer perceptron
//! ([`Mlp`]) reads what the robot measures ([`observe`]) and answers, every few control
//! periods, with an action ([`ActionKind`]) on top of an attitude controller ([`Learned`]):
//! offsets on its set posture, residual hip and knee torques, or all twelve torques itself.
//!
//! The same code builds the observation and applies the action in training (the Python
//! environments fill the action from outside through a [`Policy`] of their own) and on the
//! robot (the [`Mlp`] is the policy), so a policy trained in the simulator runs on the MCU on
//! exactly the inputs it was trained on. `no_std`, no allocation, no panics; f32.

use crate::io::{Command, Sensors, Setpoint};
use crate::motor::MotorLimits;
use crate::robot::{Vehicle, VehicleController};
use crate::Diagnostics;
use core::fmt;
use wlv_kin::Attitude;

/// Entries of the observation before the previous action ([`observe`]).
pub const SENSOR_OBSERVATIONS: usize = 31;
/// The most actions any [`ActionKind`] has (all twelve torques).
pub const MAX_ACTIONS: usize = 12;
/// The longest observation: the sensors' entries and the previous action.
pub const MAX_OBSERVATIONS: usize = SENSOR_OBSERVATIONS + MAX_ACTIONS;
/// The most layers an [`Mlp`] has (hidden and output).
pub const MAX_LAYERS: usize = 4;
/// The widest layer of an [`Mlp`] (its input included).
pub const MAX_WIDTH: usize = 256;

/// What the policy's action drives; every entry of an action is in -1..1 and scaled by
/// [`ActionScale`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum ActionKind {
    /// Three offsets on the controller's set point: roll, pitch (rad) and height (m).
    #[default]
    Posture,
    /// Eight residual torques added to the controller's hips and knees (FL hip, FL knee, FR
    /// hip, ...), N m, before the motor limits; the wheels stay the controller's.
    LegTorques,
    /// All twelve torques in `motor_index` order, N m, before the motor limits: the
    /// controller is not run.
    Torques,
}

impl ActionKind {
    /// Entries of an action of this kind.
    pub const fn actions(self) -> usize {
        match self {
            ActionKind::Posture => 3,
            ActionKind::LegTorques => 8,
            ActionKind::Torques => 12,
        }
    }

    /// Entries of the observation of a policy with actions of this kind.
    pub const fn observations(self) -> usize {
        SENSOR_OBSERVATIONS + self.actions()
    }

    /// The kind's name, as scenario files and the Python environments write it.
    pub const fn name(self) -> &'static str {
        match self {
            ActionKind::Posture => "posture",
            ActionKind::LegTorques => "leg-torques",
            ActionKind::Torques => "torques",
        }
    }
}

/// What an action of 1 means.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct ActionScale {
    /// [`ActionKind::Posture`]: roll and pitch offset, rad.
    pub tilt_rad: f32,
    /// [`ActionKind::Posture`]: height offset, m.
    pub height_m: f32,
    /// [`ActionKind::LegTorques`]: residual torque, N m.
    pub residual_nm: f32,
}

impl Default for ActionScale {
    /// 3 deg, 3 cm, 20 N m (an eighth of the thesis's joint motors' peak).
    fn default() -> Self {
        Self {
            tilt_rad: 0.052_359_88,
            height_m: 0.03,
            residual_nm: 20.0,
        }
    }
}

/// A policy: an observation in, an action (each entry in -1..1) out.
pub trait Policy {
    /// Writes the action for `observation` (its length: [`ActionKind::observations`]) into
    /// `action` (its length: [`ActionKind::actions`]).
    fn act(&mut self, observation: &[f32], action: &mut [f32]);
}

/// The observation of one control period, written into `out[..SENSOR_OBSERVATIONS]`:
/// what the robot measures and is asked, in SI units.
///
/// | entries | what |
/// |---|---|
/// | 0, 1 | roll, pitch the controller used (the IMU's, or the AHRS's estimate), rad |
/// | 2-4 | gyro, body frame, rad/s |
/// | 5-7 | accelerometer (specific force), body frame, m/s^2 |
/// | 8-15 | hip and knee angles, FL hip, FL knee, FR hip, ..., rad |
/// | 16-23 | hip and knee speeds, same order, rad/s |
/// | 24-27 | wheel speeds relative to the calves, FL, FR, RL, RR, rad/s |
/// | 28 | the set forward speed (`speed_m_s` + wheel speed x radius), m/s |
/// | 29 | the set yaw rate, rad/s |
/// | 30 | the set height minus the measured stand height, m |
///
/// Non-finite readings are written as 0 (the controller rejects such a period and holds).
pub fn observe(
    sensors: &Sensors<f32>,
    setpoint: &Setpoint<f32>,
    attitude: &Attitude<f32>,
    measured_stand_height_m: f32,
    wheel_radius_m: f32,
    out: &mut [f32],
) {
    let imu = &sensors.imu;
    let mut v = [0.0f32; SENSOR_OBSERVATIONS];
    v[0] = attitude.roll_rad;
    v[1] = attitude.pitch_rad;
    v[2] = imu.angular_velocity_rad_s.x;
    v[3] = imu.angular_velocity_rad_s.y;
    v[4] = imu.angular_velocity_rad_s.z;
    v[5] = imu.linear_acceleration_m_s2.x;
    v[6] = imu.linear_acceleration_m_s2.y;
    v[7] = imu.linear_acceleration_m_s2.z;
    for (i, leg) in sensors.legs.iter().enumerate() {
        v[8 + 2 * i] = leg.hip_rad;
        v[9 + 2 * i] = leg.knee_rad;
        v[16 + 2 * i] = leg.hip_rad_s;
        v[17 + 2 * i] = leg.knee_rad_s;
        v[24 + i] = leg.wheel_rad_s;
    }
    v[28] = setpoint.speed_m_s + setpoint.wheel_speed_rad_s * wheel_radius_m;
    v[29] = setpoint.yaw_rate_rad_s;
    v[30] = setpoint.height_m - measured_stand_height_m;
    for (o, x) in out.iter_mut().zip(v) {
        *o = if x.is_finite() { x } else { 0.0 };
    }
}

/// The activation of an [`Mlp`]'s hidden layers.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Activation {
    /// tanh (stable-baselines3's default for PPO).
    #[default]
    Tanh,
    /// max(0, x).
    Relu,
}

/// Why an [`Mlp`] cannot be built.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolicyError {
    /// The layer widths: between 2 and `MAX_LAYERS + 1` of them, each 1..=`MAX_WIDTH`.
    Shape,
    /// The parameters' count is not the layers' weights and biases (`expected`).
    Parameters {
        /// How many the shape needs.
        expected: usize,
        /// How many were given.
        given: usize,
    },
    /// A parameter is NaN or infinite (its index).
    NotFinite(usize),
    /// The input or output width is not the observation's or the action's.
    Io {
        /// The width the action kind needs.
        expected: usize,
        /// The network's.
        given: usize,
    },
}

impl fmt::Display for PolicyError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            PolicyError::Shape => write!(
                f,
                "policy shape: 2 to {} layer widths, each 1 to {MAX_WIDTH}",
                MAX_LAYERS + 1
            ),
            PolicyError::Parameters { expected, given } => {
                write!(
                    f,
                    "policy parameters: {given} given, the shape needs {expected}"
                )
            }
            PolicyError::NotFinite(i) => write!(f, "policy parameter {i} is not finite"),
            PolicyError::Io { expected, given } => {
                write!(f, "policy width {given}, the action kind needs {expected}")
            }
        }
    }
}

impl core::error::Error for PolicyError {}

/// A multilayer perceptron over borrowed or owned parameters `P`: per layer its weights
/// (`outputs x inputs`, row-major, as PyTorch's `nn.Linear` keeps them) then its biases;
/// the hidden layers' [`Activation`], the output layer linear.
#[derive(Clone, Debug)]
pub struct Mlp<P> {
    widths: [usize; MAX_LAYERS + 1],
    layers: usize,
    activation: Activation,
    params: P,
}

impl<P: AsRef<[f32]>> Mlp<P> {
    /// The network of layer `widths` (input first, output last) over `params`.
    pub fn new(widths: &[usize], activation: Activation, params: P) -> Result<Self, PolicyError> {
        if widths.len() < 2
            || widths.len() > MAX_LAYERS + 1
            || widths.iter().any(|&w| w == 0 || w > MAX_WIDTH)
        {
            return Err(PolicyError::Shape);
        }
        let expected: usize = widths.windows(2).map(|w| w[1] * (w[0] + 1)).sum();
        let p = params.as_ref();
        if p.len() != expected {
            return Err(PolicyError::Parameters {
                expected,
                given: p.len(),
            });
        }
        if let Some(i) = p.iter().position(|x| !x.is_finite()) {
            return Err(PolicyError::NotFinite(i));
        }
        let mut w = [0; MAX_LAYERS + 1];
        for (slot, &width) in w.iter_mut().zip(widths) {
            *slot = width;
        }
        Ok(Self {
            widths: w,
            layers: widths.len() - 1,
            activation,
            params,
        })
    }

    /// Inputs.
    pub fn inputs(&self) -> usize {
        self.widths[0]
    }

    /// Outputs.
    pub fn outputs(&self) -> usize {
        self.widths.get(self.layers).copied().unwrap_or(0)
    }

    /// The network's output for `input` into `output` (as many entries as both have).
    pub fn forward(&self, input: &[f32], output: &mut [f32]) {
        let mut a = [0.0f32; MAX_WIDTH];
        let mut b = [0.0f32; MAX_WIDTH];
        for (x, &v) in a.iter_mut().zip(input.iter().take(self.inputs())) {
            *x = v;
        }
        let mut params = self.params.as_ref();
        // (checked access throughout, though `new` made every width and count fit: the MCU's
        // image proves that no panic is reachable, and that proof cannot see `new`)
        for (layer, pair) in self.widths.windows(2).take(self.layers).enumerate() {
            let (n_in, n_out) = (pair[0].max(1), pair[1]);
            let Some((weights, rest)) = params.split_at_checked(n_in * n_out) else {
                break;
            };
            let Some((bias, rest)) = rest.split_at_checked(n_out) else {
                break;
            };
            params = rest;
            let last = layer + 1 == self.layers;
            for ((y, row), &bias) in b.iter_mut().zip(weights.chunks_exact(n_in)).zip(bias) {
                let mut sum = bias;
                for (&w, &x) in row.iter().zip(&a) {
                    sum += w * x;
                }
                *y = match (last, self.activation) {
                    (true, _) => sum,
                    (false, Activation::Tanh) => libm::tanhf(sum),
                    (false, Activation::Relu) => sum.max(0.0),
                };
            }
            core::mem::swap(&mut a, &mut b);
        }
        for (o, &v) in output.iter_mut().zip(a.iter().take(self.outputs())) {
            *o = v;
        }
    }
}

impl<P: AsRef<[f32]>> Policy for Mlp<P> {
    /// The network's output, each entry clipped to -1..1 (NaN to 0).
    fn act(&mut self, observation: &[f32], action: &mut [f32]) {
        self.forward(observation, action);
        for a in action.iter_mut() {
            *a = if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) };
        }
    }
}

/// An attitude controller `C` with a policy `P` on top: every `every` control periods the
/// policy reads the observation of the period before ([`observe`] and the previous action)
/// and sets the action held until its next turn. The first `every` periods run with a zero
/// action (the first observation is then at hand).
#[derive(Clone, Debug)]
pub struct Learned<C, P> {
    base: C,
    policy: P,
    kind: ActionKind,
    scale: ActionScale,
    every: u32,
    vehicle: Vehicle<f32>,
    steps: u32,
    observation: [f32; MAX_OBSERVATIONS],
    action: [f32; MAX_ACTIONS],
    /// Diagnostics of a controller that keeps none ([`ActionKind::Torques`]).
    attitude: Attitude<f32>,
}

impl<C: VehicleController<f32>, P: Policy> Learned<C, P> {
    /// `policy` on top of `base` on `vehicle` (its motors limit the torques; its wheel radius
    /// makes the set forward speed), acting every `every` periods (at least 1).
    pub fn new(
        base: C,
        policy: P,
        kind: ActionKind,
        scale: ActionScale,
        every: u32,
        vehicle: Vehicle<f32>,
    ) -> Self {
        Self {
            base,
            policy,
            kind,
            scale,
            every: every.max(1),
            vehicle,
            steps: 0,
            observation: [0.0; MAX_OBSERVATIONS],
            action: [0.0; MAX_ACTIONS],
            attitude: Attitude::default(),
        }
    }

    /// The controller underneath.
    pub fn base(&self) -> &C {
        &self.base
    }

    /// The policy.
    pub fn policy(&self) -> &P {
        &self.policy
    }

    /// The policy, to change it between periods (the Python environments set their action
    /// through it).
    pub fn policy_mut(&mut self) -> &mut P {
        &mut self.policy
    }

    /// The action kind.
    pub fn kind(&self) -> ActionKind {
        self.kind
    }

    /// The observation the policy reads at its next turn (of the last period).
    pub fn observation(&self) -> &[f32] {
        &self.observation[..self.kind.observations()]
    }

    /// The action now held.
    pub fn action(&self) -> &[f32] {
        &self.action[..self.kind.actions()]
    }

    /// Whether the next period is the policy's turn.
    pub fn policy_due(&self) -> bool {
        self.steps > 0 && self.steps.checked_rem(self.every) == Some(0)
    }

    /// Control periods run.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// One control period (see the type's doc).
    pub fn step_into(
        &mut self,
        sensors: &Sensors<f32>,
        setpoint: &Setpoint<f32>,
        out: &mut Command<f32>,
    ) {
        let n = self.kind.actions();
        if self.policy_due() {
            let (obs, act) = (
                &self.observation[..self.kind.observations()],
                &mut self.action[..n],
            );
            self.policy.act(obs, act);
            for a in act.iter_mut() {
                *a = if a.is_nan() { 0.0 } else { a.clamp(-1.0, 1.0) };
            }
        }
        let a = &self.action;
        match self.kind {
            ActionKind::Posture => {
                let mut sp = *setpoint;
                sp.roll_rad += a[0] * self.scale.tilt_rad;
                sp.pitch_rad += a[1] * self.scale.tilt_rad;
                sp.height_m += a[2] * self.scale.height_m;
                self.base.step_into(sensors, &sp, None, out);
            }
            ActionKind::LegTorques => {
                self.base.step_into(sensors, setpoint, None, out);
                for (leg, (l, s)) in out.legs.iter_mut().zip(&sensors.legs).enumerate() {
                    let m = &self.vehicle.joint_motor;
                    l.hip_nm = limited(
                        m,
                        l.hip_nm + a[2 * leg] * self.scale.residual_nm,
                        s.hip_rad_s,
                    );
                    l.knee_nm = limited(
                        m,
                        l.knee_nm + a[2 * leg + 1] * self.scale.residual_nm,
                        s.knee_rad_s,
                    );
                }
            }
            ActionKind::Torques => {
                *out = Command::default();
                for (leg, (l, s)) in out.legs.iter_mut().zip(&sensors.legs).enumerate() {
                    let (j, w) = (&self.vehicle.joint_motor, &self.vehicle.wheel_motor);
                    l.hip_nm = limited(j, a[3 * leg] * j.peak_torque_nm, s.hip_rad_s);
                    l.knee_nm = limited(j, a[3 * leg + 1] * j.peak_torque_nm, s.knee_rad_s);
                    l.wheel_nm = limited(w, a[3 * leg + 2] * w.peak_torque_nm, s.wheel_rad_s);
                }
                self.attitude = sensors.imu.attitude;
            }
        }
        self.steps = self.steps.saturating_add(1);
        if self.policy_due() {
            let (attitude, stand) = match (self.kind, self.base.diagnostics()) {
                (ActionKind::Torques, _) | (_, None) => (sensors.imu.attitude, setpoint.height_m),
                (_, Some(d)) => (d.attitude, d.measured_stand_height_m),
            };
            let r = self.vehicle.geometry.wheel_radius_m;
            observe(
                sensors,
                setpoint,
                &attitude,
                stand,
                r,
                &mut self.observation,
            );
            let (_, previous) = self.observation.split_at_mut(SENSOR_OBSERVATIONS);
            for (o, &x) in previous.iter_mut().zip(&self.action[..n]) {
                *o = x;
            }
        }
    }
}

/// `torque` (NaN as 0) cut by the motor's limits at `speed`.
fn limited(m: &MotorLimits<f32>, torque: f32, speed: f32) -> f32 {
    let t = if torque.is_nan() { 0.0 } else { torque };
    let s = if speed.is_finite() { speed } else { 0.0 };
    m.limit(t, s).0
}

impl<C: VehicleController<f32>, P: Policy> VehicleController<f32> for Learned<C, P> {
    fn step(&mut self, sensors: &Sensors<f32>, setpoint: &Setpoint<f32>) -> Command<f32> {
        let mut out = Command::default();
        Learned::step_into(self, sensors, setpoint, &mut out);
        out
    }

    fn step_into(
        &mut self,
        sensors: &Sensors<f32>,
        setpoint: &Setpoint<f32>,
        _legs: Option<&crate::LegKinematics<f32>>,
        command: &mut Command<f32>,
    ) {
        Learned::step_into(self, sensors, setpoint, command);
    }

    fn diagnostics(&self) -> Option<&Diagnostics<f32>> {
        match self.kind {
            ActionKind::Torques => None,
            _ => self.base.diagnostics(),
        }
    }

    fn reset(&mut self) {
        self.base.reset();
        self.steps = 0;
        self.observation = [0.0; MAX_OBSERVATIONS];
        self.action = [0.0; MAX_ACTIONS];
        self.attitude = Attitude::default();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{sensors_at_rest, Controller, Params};

    /// A policy that answers a fixed action and remembers what it was shown.
    struct Fixed {
        action: [f32; MAX_ACTIONS],
        seen: [f32; MAX_OBSERVATIONS],
        calls: u32,
    }

    impl Policy for Fixed {
        fn act(&mut self, observation: &[f32], action: &mut [f32]) {
            self.seen[..observation.len()].copy_from_slice(observation);
            action.copy_from_slice(&self.action[..action.len()]);
            self.calls += 1;
        }
    }

    fn fixed(a: f32) -> Fixed {
        Fixed {
            action: [a; MAX_ACTIONS],
            seen: [0.0; MAX_OBSERVATIONS],
            calls: 0,
        }
    }

    #[test]
    fn an_mlp_computes_what_its_layers_say() {
        // 2 -> 2 (tanh) -> 1: y = 0.5 tanh(x0 + 2 x1 + 0.1) - tanh(-x0 + 0.2) + 0.3
        let params = [1.0, 2.0, -1.0, 0.0, 0.1, 0.2, 0.5, -1.0, 0.3];
        let mlp = Mlp::new(&[2, 2, 1], Activation::Tanh, params).unwrap();
        let (x0, x1) = (0.3f32, -0.7f32);
        let mut y = [0.0];
        mlp.forward(&[x0, x1], &mut y);
        let want = 0.5 * (x0 + 2.0 * x1 + 0.1).tanh() - (-x0 + 0.2).tanh() + 0.3;
        assert!((y[0] - want).abs() < 1e-6, "{} vs {want}", y[0]);
        let relu = Mlp::new(&[2, 2, 1], Activation::Relu, params).unwrap();
        relu.forward(&[x0, x1], &mut y);
        let want = 0.5 * (x0 + 2.0 * x1 + 0.1).max(0.0) - (-x0 + 0.2f32).max(0.0) + 0.3;
        assert!((y[0] - want).abs() < 1e-6, "{} vs {want}", y[0]);
    }

    #[test]
    fn an_mlp_of_a_wrong_shape_or_with_nan_is_refused() {
        assert_eq!(
            Mlp::new(&[2, 2, 1], Activation::Tanh, [0.0; 8]).err(),
            Some(PolicyError::Parameters {
                expected: 9,
                given: 8
            })
        );
        assert_eq!(
            Mlp::new(&[2], Activation::Tanh, [0.0; 0]).err(),
            Some(PolicyError::Shape)
        );
        assert_eq!(
            Mlp::new(&[MAX_WIDTH + 1, 1], Activation::Tanh, [0.0; 0]).err(),
            Some(PolicyError::Shape)
        );
        let mut p = [0.0; 9];
        p[4] = f32::NAN;
        assert_eq!(
            Mlp::new(&[2, 2, 1], Activation::Tanh, p).err(),
            Some(PolicyError::NotFinite(4))
        );
    }

    fn at_rest() -> Sensors<f32> {
        let g = Params::<f32>::default().geometry;
        let legs = [
            g.front_default,
            g.front_default,
            g.rear_default,
            g.rear_default,
        ];
        sensors_at_rest(&legs, Attitude::default(), 0.001)
    }

    fn learned(kind: ActionKind, every: u32, a: f32) -> Learned<Controller<f32>, Fixed> {
        let params = Params::<f32>::default();
        let vehicle = params.vehicle();
        let base = Controller::new(params).unwrap();
        Learned::new(base, fixed(a), kind, ActionScale::default(), every, vehicle)
    }

    #[test]
    fn the_policy_acts_every_few_periods_on_the_period_before() {
        let mut l = learned(ActionKind::Posture, 4, 0.5);
        let sp = Setpoint::standing(0.335f32);
        let sensors = at_rest();
        let mut out = Command::default();
        for _ in 0..4 {
            l.step_into(&sensors, &sp, &mut out);
        }
        // the first four periods: no call, a zero action
        assert_eq!(l.policy().calls, 0);
        assert_eq!(l.action(), &[0.0; 3]);
        assert!(l.policy_due());
        l.step_into(&sensors, &sp, &mut out);
        assert_eq!(l.policy().calls, 1);
        assert_eq!(l.action(), &[0.5; 3]);
        // it saw the encoders of the period before
        assert_eq!(l.policy().seen[8], sensors.legs[0].hip_rad);
        assert_eq!(
            l.policy().seen[30],
            0.335 - l.base().diagnostics().measured_stand_height_m
        );
        for _ in 0..7 {
            l.step_into(&sensors, &sp, &mut out);
        }
        assert_eq!(l.policy().calls, 2);
        // the previous action is the observation's tail
        assert_eq!(&l.observation()[SENSOR_OBSERVATIONS..], &[0.5; 3]);
    }

    #[test]
    fn residual_torques_add_to_the_controllers_and_stay_within_the_motors() {
        let params = Params::<f32>::default();
        let sensors = at_rest();
        let sp = Setpoint::standing(0.335f32);
        let mut plain = Controller::new(params).unwrap();
        let mut l = learned(ActionKind::LegTorques, 1, 1.0);
        let mut out = Command::default();
        let mut base = Command::default();
        // step 0 runs with a zero action, step 1 with the policy's
        l.step_into(&sensors, &sp, &mut out);
        plain.step_into(&sensors, &sp, None, &mut base);
        assert_eq!(out.legs, base.legs);
        l.step_into(&sensors, &sp, &mut out);
        plain.step_into(&sensors, &sp, None, &mut base);
        for (o, b) in out.legs.iter().zip(&base.legs) {
            assert!((o.hip_nm - (b.hip_nm + 20.0).min(150.0)).abs() < 1e-4);
            assert!((o.knee_nm - (b.knee_nm + 20.0).min(150.0)).abs() < 1e-4);
            assert_eq!(o.wheel_nm, b.wheel_nm);
        }
        // small residuals, a different one each joint (0.2 to 1.6 N m, both signs; no limit
        // near): exactly the controller's torque plus its own
        for sign in [1.0f32, -1.0] {
            let mut policy = fixed(0.0);
            for (k, a) in policy.action.iter_mut().enumerate() {
                *a = sign * 0.01 * (k as f32 + 1.0);
            }
            let vehicle = params.vehicle();
            let under = Controller::new(params).unwrap();
            let scale = ActionScale::default();
            let mut small = Learned::new(under, policy, ActionKind::LegTorques, scale, 1, vehicle);
            let mut plain = Controller::new(params).unwrap();
            for _ in 0..2 {
                small.step_into(&sensors, &sp, &mut out);
                plain.step_into(&sensors, &sp, None, &mut base);
            }
            for (leg, (o, b)) in out.legs.iter().zip(&base.legs).enumerate() {
                assert!(b.hip_nm.abs() < 100.0 && b.knee_nm.abs() < 100.0);
                let hip = sign * 0.2 * (2.0 * leg as f32 + 1.0);
                let knee = sign * 0.2 * (2.0 * leg as f32 + 2.0);
                assert!((o.hip_nm - (b.hip_nm + hip)).abs() < 1e-4, "{o:?} {b:?}");
                assert!((o.knee_nm - (b.knee_nm + knee)).abs() < 1e-4, "{o:?} {b:?}");
            }
        }
        // raw torques: a full action is each motor's peak at rest
        let mut raw = learned(ActionKind::Torques, 1, 1.0);
        raw.step_into(&sensors, &sp, &mut out);
        assert_eq!(out.torques(), [0.0; 12]);
        raw.step_into(&sensors, &sp, &mut out);
        assert_eq!(out.legs[2].hip_nm, 150.0);
        assert_eq!(out.legs[2].wheel_nm, 27.0);
    }

    #[test]
    fn posture_actions_offset_the_controllers_set_point() {
        let params = Params::<f32>::default();
        let sensors = at_rest();
        let sp = Setpoint::standing(0.335f32);
        let (a, s) = (0.5f32, ActionScale::default());
        let mut l = learned(ActionKind::Posture, 1, a);
        let mut plain = Controller::new(params).unwrap();
        let mut moved = sp;
        moved.roll_rad += a * s.tilt_rad;
        moved.pitch_rad += a * s.tilt_rad;
        moved.height_m += a * s.height_m;
        let (mut out, mut base) = (Command::default(), Command::default());
        // step 0 with a zero action (the plain controller on the set point itself), then the
        // policy's: the plain controller on the moved set point, bit for bit
        l.step_into(&sensors, &sp, &mut out);
        plain.step_into(&sensors, &sp, None, &mut base);
        l.step_into(&sensors, &sp, &mut out);
        plain.step_into(&sensors, &moved, None, &mut base);
        assert_eq!(out.torques(), base.torques());
        assert_eq!(l.base().diagnostics(), plain.diagnostics());
    }

    #[test]
    fn an_mlp_adds_its_terms_in_order_as_the_plain_loop_does() {
        // 39 -> 13 -> 8: each output against a plain term-by-term sum, bit for bit, on values
        // whose sums round (the MCU and the host must add in the same order)
        let widths = [39usize, 13, 8];
        let mut params = [0.0f32; 39 * 13 + 13 + 13 * 8 + 8];
        let mut seed = 12345u32;
        for p in params.iter_mut() {
            seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            *p = (seed >> 8) as f32 / (1u32 << 24) as f32 - 0.5;
        }
        let mlp = Mlp::new(&widths, Activation::Tanh, params).unwrap();
        let mut input = [0.0f32; 39];
        for (i, x) in input.iter_mut().enumerate() {
            *x = 0.37 * i as f32 - 6.1;
        }
        let mut got = [0.0f32; 8];
        mlp.forward(&input, &mut got);
        // the plain loop
        let (w1, rest) = params.split_at(39 * 13);
        let (b1, rest) = rest.split_at(13);
        let (w2, b2) = rest.split_at(13 * 8);
        let mut hidden = [0.0f32; 13];
        for (j, h) in hidden.iter_mut().enumerate() {
            let mut sum = b1[j];
            for i in 0..39 {
                sum += w1[j * 39 + i] * input[i];
            }
            *h = libm::tanhf(sum);
        }
        for (k, g) in got.iter().enumerate() {
            let mut sum = b2[k];
            for j in 0..13 {
                sum += w2[k * 13 + j] * hidden[j];
            }
            assert_eq!(g.to_bits(), sum.to_bits(), "output {k}");
        }
    }

    #[test]
    fn an_mlp_as_a_policy_clips_its_output() {
        // 1 -> 1: y = 2 x
        let mut mlp = Mlp::new(&[1, 1], Activation::Tanh, [2.0f32, 0.0]).unwrap();
        let mut a = [9.0f32];
        for (x, want) in [
            (1.0f32, 1.0f32),
            (-0.25, -0.5),
            (-3.0, -1.0),
            (f32::NAN, 0.0),
        ] {
            mlp.act(&[x], &mut a);
            assert_eq!(a[0], want, "x = {x}");
        }
    }

    #[test]
    fn the_action_kinds_sizes_and_names() {
        let kinds = [
            ActionKind::Posture,
            ActionKind::LegTorques,
            ActionKind::Torques,
        ];
        let sizes: [(usize, usize); 3] = kinds.map(|k| (k.actions(), k.observations()));
        assert_eq!(sizes, [(3, 34), (8, 39), (12, 43)]);
        assert_eq!(
            kinds.map(ActionKind::name),
            ["posture", "leg-torques", "torques"]
        );
        assert_eq!(MAX_OBSERVATIONS, 43);
    }

    #[test]
    fn the_observation_puts_each_reading_in_its_place() {
        // every reading a distinct value: its index in the observation, plus 0.5
        let mut sensors = Sensors::<f32>::default();
        sensors.imu.angular_velocity_rad_s = wlv_kin::Vec3::new(2.5, 3.5, 4.5);
        sensors.imu.linear_acceleration_m_s2 = wlv_kin::Vec3::new(5.5, 6.5, 7.5);
        for (i, leg) in sensors.legs.iter_mut().enumerate() {
            let i = i as f32;
            leg.hip_rad = 8.5 + 2.0 * i;
            leg.knee_rad = 9.5 + 2.0 * i;
            leg.hip_rad_s = 16.5 + 2.0 * i;
            leg.knee_rad_s = 17.5 + 2.0 * i;
            leg.wheel_rad_s = 24.5 + i;
        }
        let mut sp = Setpoint::standing(40.0f32);
        sp.speed_m_s = 0.5;
        sp.wheel_speed_rad_s = 70.0; // x 0.4 m: 28 m/s, so 28.5 in all
        sp.yaw_rate_rad_s = 29.5;
        let attitude = Attitude::new(0.5, 1.5, 9.0);
        let mut out = [f32::NAN; SENSOR_OBSERVATIONS];
        observe(&sensors, &sp, &attitude, 9.5, 0.4, &mut out);
        for (i, v) in out.iter().enumerate() {
            assert!((v - (i as f32 + 0.5)).abs() < 1e-4, "entry {i}: {v}");
        }
        // a reading that is not finite enters as 0
        sensors.legs[3].wheel_rad_s = f32::INFINITY;
        observe(&sensors, &sp, &attitude, 9.5, 0.4, &mut out);
        assert_eq!(out[27], 0.0);
    }

    #[test]
    fn an_mlp_knows_its_widths_and_its_errors_say_what_is_wrong() {
        let mlp = Mlp::new(
            &[3, 4, 2],
            Activation::Relu,
            [0.0f32; 3 * 4 + 4 + 4 * 2 + 2],
        )
        .unwrap();
        assert_eq!((mlp.inputs(), mlp.outputs()), (3, 2));
        let errors = [
            (PolicyError::Shape, "2 to 5 layer widths"),
            (
                PolicyError::Parameters {
                    expected: 9,
                    given: 8,
                },
                "8 given, the shape needs 9",
            ),
            (PolicyError::NotFinite(4), "parameter 4"),
            (
                PolicyError::Io {
                    expected: 39,
                    given: 12,
                },
                "39",
            ),
        ];
        for (e, part) in errors {
            let mut text = heapless_text::Text::default();
            core::fmt::write(&mut text, format_args!("{e}")).unwrap();
            assert!(text.as_str().contains(part), "{e:?}: {}", text.as_str());
        }
    }

    #[test]
    fn raw_torques_are_each_motors_share_of_its_peak() {
        let params = Params::<f32>::default();
        let vehicle = params.vehicle();
        let mut policy = fixed(0.0);
        for (k, a) in policy.action.iter_mut().enumerate() {
            *a = 0.01 * (k as f32 + 1.0);
        }
        let base = Controller::new(params).unwrap();
        let scale = ActionScale::default();
        let mut raw = Learned::new(base, policy, ActionKind::Torques, scale, 1, vehicle);
        let (sensors, sp) = (at_rest(), Setpoint::standing(0.335f32));
        let mut out = Command::default();
        raw.step_into(&sensors, &sp, &mut out);
        raw.step_into(&sensors, &sp, &mut out);
        let (j, w) = (
            vehicle.joint_motor.peak_torque_nm,
            vehicle.wheel_motor.peak_torque_nm,
        );
        for (leg, l) in out.legs.iter().enumerate() {
            let k = 3.0 * leg as f32;
            assert!((l.hip_nm - 0.01 * (k + 1.0) * j).abs() < 1e-4, "{l:?}");
            assert!((l.knee_nm - 0.01 * (k + 2.0) * j).abs() < 1e-4, "{l:?}");
            assert!((l.wheel_nm - 0.01 * (k + 3.0) * w).abs() < 1e-4, "{l:?}");
        }
        // no controller ran: no diagnostics
        assert!(VehicleController::diagnostics(&raw).is_none());
    }

    #[test]
    fn as_a_vehicle_controller_it_steps_reports_and_resets() {
        let mut l = learned(ActionKind::Posture, 1, 0.5);
        assert_eq!(l.kind(), ActionKind::Posture);
        assert_eq!(
            learned(ActionKind::Torques, 1, 0.0).kind(),
            ActionKind::Torques
        );
        let (sensors, sp) = (at_rest(), Setpoint::standing(0.335f32));
        let mut out = Command::default();
        let mut direct = learned(ActionKind::Posture, 1, 0.5);
        let mut direct_out = Command::default();
        for _ in 0..3 {
            VehicleController::step_into(&mut l, &sensors, &sp, None, &mut out);
            direct.step_into(&sensors, &sp, &mut direct_out);
        }
        assert_eq!(l.steps(), 3);
        assert_eq!(out.torques(), direct_out.torques());
        assert_ne!(out.torques(), [0.0; 12]);
        // the controller underneath's diagnostics
        let d = VehicleController::diagnostics(&l).expect("the base's diagnostics");
        assert_eq!(d, l.base().diagnostics());
        VehicleController::reset(&mut l);
        assert_eq!((l.steps(), l.action()), (0, &[0.0f32; 3][..]));
        assert!(l.observation().iter().all(|&x| x == 0.0));
    }

    /// A fixed-capacity `fmt::Write` for the error texts (the crate has no allocator).
    mod heapless_text {
        pub struct Text {
            buf: [u8; 128],
            len: usize,
        }
        impl Default for Text {
            fn default() -> Self {
                Self {
                    buf: [0; 128],
                    len: 0,
                }
            }
        }
        impl Text {
            pub fn as_str(&self) -> &str {
                core::str::from_utf8(&self.buf[..self.len]).unwrap()
            }
        }
        impl core::fmt::Write for Text {
            fn write_str(&mut self, s: &str) -> core::fmt::Result {
                let end = self.len + s.len();
                self.buf
                    .get_mut(self.len..end)
                    .ok_or(core::fmt::Error)?
                    .copy_from_slice(s.as_bytes());
                self.len = end;
                Ok(())
            }
        }
    }

    #[test]
    fn a_policys_nan_becomes_no_action() {
        let mut l = learned(ActionKind::Posture, 1, f32::NAN);
        let sensors = at_rest();
        let sp = Setpoint::standing(0.335f32);
        let mut out = Command::default();
        l.step_into(&sensors, &sp, &mut out);
        l.step_into(&sensors, &sp, &mut out);
        assert_eq!(l.action(), &[0.0; 3]);
        assert!(out.torques().iter().all(|t| t.is_finite()));
    }
}
