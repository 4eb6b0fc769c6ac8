//! The simulation: the plant in rapier, the controller at its own rate, the motors between.

use crate::assemble::{assemble, Assembly, JointHandle};
use crate::config::{IntoValidConfig, JointModel, SimConfig};
use crate::convert::k3;
use crate::events::{parse_joint, Event, EventKind, Fault};
use crate::operator::Requests;
use crate::sensors::SensorPipeline;
use crate::tyre::{camber_couple, rolling_resistance_nm, TyreShape};
use crate::{Ground, Localization, Plant, SimError, WheelModel};
use rapier3d::glamx::EulerRot;
use rapier3d::prelude::*;
use wlv_ctrl::guidance::{GuidanceOutput, Odometry, Pose2};
use wlv_ctrl::{Command, OnBoard, RobotInput, Sensors, VehicleController};
use wlv_kin::{Attitude, LegId, Vec3};

/// One control step: when, what the robot's software was given and what it answered.
#[derive(Clone, Copy, Debug)]
pub struct ControlStep<'a> {
    /// Simulated time, s.
    pub t_s: f64,
    /// What the robot measured and the operator asked.
    pub input: &'a RobotInput<f32>,
    /// The set point the attitude controller was given (guidance's on a course).
    pub setpoint: &'a wlv_ctrl::Setpoint<f32>,
    /// The motors' command.
    pub command: &'a Command<f32>,
}

/// One joint's state in a sample.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct JointSample {
    /// Angle, rad (wheels: unbounded).
    pub angle_rad: f64,
    /// Speed, rad/s.
    pub speed_rad_s: f64,
    /// The controller's torque, N m.
    pub commanded_nm: f64,
    /// The torque the motor gave, N m.
    pub applied_nm: f64,
}

/// Ground truth and controller internals at one instant.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Sample {
    /// Simulated time, s.
    pub t_s: f64,
    /// Body centre of mass in the world, m.
    pub position_m: Vec3<f64>,
    /// Body orientation as a unit quaternion (x, y, z, w).
    pub orientation_xyzw: [f64; 4],
    /// Body attitude, rad.
    pub attitude: Attitude<f64>,
    /// Centre-of-mass velocity in the world, m/s.
    pub velocity_m_s: Vec3<f64>,
    /// Angular velocity in the body frame, rad/s.
    pub angular_velocity_rad_s: Vec3<f64>,
    /// Joints in `motor_index` order (leg-major: hip, knee, wheel).
    pub joints: [JointSample; 12],
    /// Per wheel, the ground's contact force on it in the world, N: the normal force and the
    /// friction (zero when off the ground).
    pub contact_force_n: [Vec3<f64>; 4],
    /// Per wheel, where the contact acts in the world, m (the centre of pressure: under the
    /// centre for a ball, within the tread for a tyre; zero when off the ground).
    pub contact_point_m: [Vec3<f64>; 4],
    /// Per wheel, its centre in the world, m.
    pub wheel_centre_m: [Vec3<f64>; 4],
    /// The sensor readings the controller was given.
    pub sensors: Sensors<f32>,
    /// The set point it was given.
    pub setpoint: wlv_ctrl::Setpoint<f32>,
    /// With a course: guidance's last output (target point, cross-track from its pose).
    pub guidance: Option<GuidanceOutput<f32>>,
    /// With a course: the pose guidance was given (odometry's estimate, or the truth).
    pub pose_estimate: Option<Pose2<f32>>,
    /// The command it answered.
    pub command: Command<f32>,
    /// Its internals.
    pub diagnostics: wlv_ctrl::Diagnostics<f32>,
    /// Bit `i` set: `config.event[i]` acts now (the first 64 events).
    pub active_events: u64,
    /// The ground's normal force on the body and the links (not the wheels), N.
    pub body_ground_force_n: f64,
    /// Links on the ground: bit `2 * leg + 0` the thigh, `+ 1` the calf.
    pub links_touching: u8,
    /// The supervisor's report, if one runs.
    pub supervisor: Option<wlv_ctrl::SupervisorReport<f32>>,
}

/// A wheel's contact at one step.
#[derive(Clone, Copy, Debug)]
struct WheelContactState {
    /// The normal load, N.
    load_n: f64,
    /// The ground's force on the wheel, N.
    force: Vector,
    /// The ground's normal, up.
    up: Vector,
    /// The contact points on the wheel, weighted by their normal impulses.
    point: Vector,
    radius_m: Real,
}

impl WheelContactState {
    /// The ball's contact point on `wheel`: under its centre along the normal.
    fn ball_point(&self, wheel: &RigidBody) -> Vector {
        wheel.translation() - self.up * self.radius_m
    }

    /// The tyre's centre of pressure on `wheel`.
    fn tyre_point(&self, wheel: &RigidBody, shape: &TyreShape) -> Vector {
        let axle = (wheel.rotation() * Vector::Y).normalize();
        shape
            .contact(wheel.translation(), axle, -self.up, self.load_n as Real)
            .point
    }

    /// The camber couple on `wheel` (see `tyre.rs`).
    fn couple(&self, wheel: &RigidBody, shape: &TyreShape) -> Vector {
        camber_couple(
            self.tyre_point(wheel, shape),
            self.ball_point(wheel),
            self.force,
        )
    }
}

/// A running simulation.
pub struct Simulation {
    config: SimConfig,
    ground: Ground,
    pipeline: SensorPipeline,
    asm: Assembly,
    /// The robot's software, called once a control period.
    software: Box<dyn OnBoard<f32> + Send>,
    /// The operator's requests to the supervisor.
    requests: Requests,
    /// The last control period's input to the software (its sensors are `sensors`).
    input: RobotInput<f32>,
    command: Command<f32>,
    sensors: Sensors<f32>,
    setpoint: wlv_ctrl::Setpoint<f32>,
    /// Simulated time of the controller's step during the last physics step, if it ran.
    control_ran_at: Option<f64>,
    applied: [f64; 12],
    /// Each wheel's contact at the last step.
    contacts: [Option<WheelContactState>; 4],
    /// A force on the body's centre of mass from outside (a push), world frame, N.
    external_force: Vector,
    /// Bit `i`: `config.event[i]` acted in the last step.
    active_events: u64,
    /// Per event: the joint angle a `stuck` motor holds, the IMU reading a `freeze` keeps.
    held_angle: Vec<f64>,
    frozen_imu: Vec<wlv_ctrl::Imu<f32>>,
    previous_velocity: Vector,
    time_s: f64,
    steps: u64,
    control_every: u64,
}

impl Simulation {
    /// Builds the world and the robot's software: the thesis's controller of
    /// `config.controller`, under the supervisor and driving the course if the scenario has
    /// them.
    pub fn new(config: impl IntoValidConfig) -> Result<Self, SimError> {
        let (config, ground) = config.into_valid()?.into_parts();
        let software = crate::software::thesis_robot(&config)?;
        Self::build(config, ground, software)
    }

    /// Builds the world around an attitude controller of the caller's, in the robot's software
    /// in the thesis's controller's place (under the supervisor and behind guidance if the
    /// scenario has them; `config.controller`'s gains are then only validated, not used, its
    /// geometry and motors are the software's model of the vehicle).
    pub fn with_controller(
        config: impl IntoValidConfig,
        controller: Box<dyn VehicleController<f32> + Send>,
    ) -> Result<Self, SimError> {
        let (config, ground) = config.into_valid()?.into_parts();
        if config.policy.is_some() {
            // the policy sits on the scenario's controller, and the caller's replaces it
            return Err(SimError::invalid(
                "policy",
                "a policy file",
                "none with a controller of the caller's (the policy acts on the scenario's)",
            ));
        }
        let software = Box::new(crate::software::robot_of(&config, controller)?);
        Self::build(config, ground, software)
    }

    /// Builds the world around the caller's whole robot software (the scenario's controller,
    /// supervisor and course are then only validated: the software stands for all of them).
    pub fn with_software(
        config: impl IntoValidConfig,
        software: Box<dyn OnBoard<f32> + Send>,
    ) -> Result<Self, SimError> {
        let (config, ground) = config.into_valid()?.into_parts();
        Self::build(config, ground, software)
    }

    fn build(
        config: SimConfig,
        ground: Ground,
        software: Box<dyn OnBoard<f32> + Send>,
    ) -> Result<Self, SimError> {
        let region = config.ground_region(&ground);
        let iterations = match (config.solver_iterations, config.joints) {
            (0, JointModel::Multibody) => 1,
            (0, JointModel::Impulse) => 4,
            (n, _) => n as usize,
        };
        let asm = assemble(&config, &ground, region, iterations)?;
        let previous_velocity = Vector::ZERO;
        let control_every = config.control_every();
        let pipeline = SensorPipeline::new(config.sensors.clone(), config.control_dt_s);
        let requests = Requests::new(config.supervisor.as_ref());
        let mut sim = Self {
            config,
            ground,
            pipeline,
            asm,
            software,
            requests,
            input: RobotInput::default(),
            command: Command::default(),
            sensors: Sensors::default(),
            setpoint: wlv_ctrl::Setpoint::standing(0.0),
            control_ran_at: None,
            applied: [0.0; 12],
            contacts: [None; 4],
            external_force: Vector::ZERO,
            active_events: 0,
            held_angle: Vec::new(),
            frozen_imu: Vec::new(),
            previous_velocity,
            time_s: 0.0,
            steps: 0,
            control_every,
        };
        sim.sensors = sim.read_sensors();
        Ok(sim)
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// If the last [`Simulation::step`] ran the robot's software: when, and exactly what it
    /// was given and answered (for controller-I/O logs and replays).
    pub fn control_step(&self) -> Option<ControlStep<'_>> {
        self.control_ran_at.map(|t_s| ControlStep {
            t_s,
            input: &self.input,
            setpoint: &self.setpoint,
            command: &self.command,
        })
    }

    /// The ground, built from the configuration's terrain.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// Simulated time, s.
    pub fn time_s(&self) -> f64 {
        self.time_s
    }

    /// The body's rigid body.
    fn body(&self) -> Option<&RigidBody> {
        self.asm.world.bodies.get(self.asm.body)
    }

    fn joint_state(&self, handle: JointHandle) -> (f64, f64) {
        joint_state(&self.asm.world, handle)
    }

    /// The ideal sensors as they read now (the pipeline adds noise and latency).
    fn read_sensors(&self) -> Sensors<f32> {
        let mut s = Sensors {
            dt_s: self.config.control_dt_s as f32,
            ..Sensors::default()
        };
        if let Some(body) = self.body() {
            let rot = body.rotation().normalize();
            let (yaw, pitch, roll) = rot.to_euler(EulerRot::ZYX);
            s.imu.attitude = Attitude::new(roll, pitch, yaw);
            let w = rot.inverse() * body.angvel();
            s.imu.angular_velocity_rad_s = wlv_kin::Vec3::new(w.x, w.y, w.z);
            let v = body.linvel();
            let accel = (v - self.previous_velocity) / self.config.physics_dt_s as Real
                - self.asm.world.gravity;
            let a = rot.inverse() * accel;
            s.imu.linear_acceleration_m_s2 = wlv_kin::Vec3::new(a.x, a.y, a.z);
            s.imu.velocity_m_s = wlv_kin::Vec3::new(v.x, v.y, v.z);
            s.imu.has_velocity = true;
        }
        for (l, parts) in s.legs.iter_mut().zip(self.asm.legs.iter()) {
            let (h, hd) = self.joint_state(parts.hip);
            let (k, kd) = self.joint_state(parts.knee);
            let (_, wd) = self.joint_state(parts.axle);
            l.hip_rad = h as f32;
            l.hip_rad_s = hd as f32;
            l.knee_rad = k as f32;
            l.knee_rad_s = kd as f32;
            l.wheel_rad_s = wd as f32;
        }
        s
    }

    /// Pushes the body's centre of mass with `force_n` (world frame) from the next step on,
    /// until changed (zero to stop).
    pub fn set_external_force(&mut self, force_n: Vec3<f64>) {
        self.external_force = crate::convert::v3(force_n);
    }

    /// One physics step (and a control step when one is due). Returns false once the state is
    /// no longer finite.
    pub fn step(&mut self) -> bool {
        self.update_events();
        if self.steps % self.control_every == 0 {
            let ideal = self.read_sensors();
            self.sensors = self.pipeline.process(ideal);
            self.sensor_faults();
            self.control_ran_at = None;
            if self.config.control_enabled {
                self.input = RobotInput {
                    sensors: self.sensors,
                    setpoint: self.config.setpoint.at(self.time_s),
                    request: self.requests.next(self.sensors.dt_s),
                    pose_fix: self.pose_fix(),
                };
                let out = self.software.step(&self.input);
                self.command = out.command;
                self.setpoint = out.report.setpoint;
                self.control_ran_at = Some(self.time_s);
            }
        } else {
            self.control_ran_at = None;
        }
        if let Some(body) = self.body() {
            self.previous_velocity = body.linvel();
        }
        self.apply_torques();
        self.asm.world.step();
        self.contacts = std::array::from_fn(|i| self.wheel_contact(i));
        self.steps += 1;
        self.time_s = self.steps as f64 * self.config.physics_dt_s;
        self.body().is_some_and(|b| {
            b.translation().is_finite() && b.rotation().is_finite() && b.linvel().is_finite()
        })
    }

    /// Which events act now; at their start, what a stuck joint holds, what a frozen IMU
    /// keeps, a payload's mass on the body (and off it at their end).
    fn update_events(&mut self) {
        let n = self.config.event.len();
        if n == 0 {
            return;
        }
        if self.held_angle.len() != n {
            self.held_angle = vec![0.0; n];
            self.frozen_imu = vec![wlv_ctrl::Imu::default(); n];
        }
        let t = self.time_s;
        let before = self.active_events;
        let mut now = 0u64;
        for (i, e) in self.config.event.iter().enumerate() {
            if e.active_at(t) {
                now |= 1 << i;
            }
        }
        let started = now & !before;
        let changed = now ^ before;
        for i in (0..n).filter(|i| started & (1 << i) != 0) {
            let e = &self.config.event[i];
            if let (EventKind::Motor, Some((leg, j))) = (e.kind, parse_joint(&e.joint)) {
                let parts = self.asm.legs[leg.index()];
                let handle = [parts.hip, parts.knee, parts.axle][j];
                self.held_angle[i] = self.joint_state(handle).0;
            }
            self.frozen_imu[i] = self.sensors.imu;
        }
        let payload_changed = self
            .config
            .event
            .iter()
            .enumerate()
            .any(|(i, e)| e.kind == EventKind::Payload && changed & (1 << i) != 0);
        self.active_events = now;
        if payload_changed {
            let extra: Vec<(f64, [f64; 3])> = self
                .config
                .event
                .iter()
                .enumerate()
                .filter(|(i, e)| e.kind == EventKind::Payload && now & (1 << i) != 0)
                .map(|(_, e)| (e.mass_kg, e.point_m))
                .collect();
            let props = crate::assemble::body_mass_properties(&self.config.plant, &extra);
            if let Some(b) = self.asm.world.bodies.get_mut(self.asm.body) {
                b.set_additional_mass_properties(props, true);
            }
        }
    }

    /// The events that act on the sensors: encoders lost, the IMU frozen, dropped, saturated.
    fn sensor_faults(&mut self) {
        for (i, e) in self.config.event.iter().enumerate() {
            if self.active_events & (1 << i) == 0 {
                continue;
            }
            match (e.kind, e.fault) {
                (EventKind::Motor, Some(Fault::EncoderLoss)) => {
                    if let Some(k) = e.motor_index() {
                        crate::events::encoder_loss(&mut self.sensors, k);
                    }
                }
                (EventKind::Imu, Some(_)) => {
                    let frozen = self.frozen_imu.get(i).copied().unwrap_or_default();
                    self.sensors.imu = crate::events::imu_fault(e, &self.sensors.imu, &frozen);
                }
                _ => {}
            }
        }
    }

    /// The pushes acting now: the force and its point in the world.
    fn pushes(&self) -> Vec<(Vector, Vector)> {
        let Some(body) = self.body() else {
            return Vec::new();
        };
        self.config
            .event
            .iter()
            .enumerate()
            .filter(|(i, e)| e.kind == EventKind::Push && self.active_events & (1 << i) != 0)
            .map(|(_, e)| {
                let [fx, fy, fz] = e.force_n;
                let [px, py, pz] = e.point_m;
                let local = Vector::new(px as Real, py as Real, pz as Real);
                let at = body.translation() + body.rotation() * local;
                (Vector::new(fx as Real, fy as Real, fz as Real), at)
            })
            .collect()
    }

    /// A motor fault on motor `k` acting now, and the event's index.
    fn motor_fault(&self, k: usize) -> Option<(usize, &Event)> {
        self.config.event.iter().enumerate().find(|(i, e)| {
            e.kind == EventKind::Motor
                && self.active_events & (1 << i) != 0
                && e.motor_index() == Some(k)
                && e.fault != Some(Fault::EncoderLoss)
        })
    }

    /// The true pose in the plane, handed to the robot's guidance as an outside fix when the
    /// course's localization is `truth` (ground truth: the robot would need motion capture or
    /// an RTK fix for it).
    fn pose_fix(&self) -> Option<Pose2<f32>> {
        match self.config.course.as_ref()?.localization {
            Localization::Truth => self.true_pose(),
            Localization::Odometry | Localization::WheelOdometry => None,
        }
    }

    /// The body's true pose in the plane (ground truth).
    fn true_pose(&self) -> Option<Pose2<f32>> {
        let b = self.body()?;
        let (yaw, _, _) = b.rotation().normalize().to_euler(EulerRot::ZYX);
        Some(Pose2 {
            x_m: b.translation().x,
            y_m: b.translation().y,
            yaw_rad: yaw,
        })
    }

    /// The pose guidance was given, as the logs show it: the robot's own estimate, or with
    /// `localization = "truth"` the true pose now.
    fn guidance_pose(&self) -> Option<Pose2<f32>> {
        match self.config.course.as_ref()?.localization {
            Localization::Truth => self.true_pose(),
            Localization::Odometry | Localization::WheelOdometry => {
                self.software.output().report.pose
            }
        }
    }

    /// The robot's dead reckoning, if its software runs one (it does on a course).
    pub fn odometry(&self) -> Option<&Odometry<f32>> {
        self.software.odometry()
    }

    /// Puts each motor's torque (within its limits, or as its fault has it) on its joint's
    /// bodies, the ground's torques on the wheels, and the external forces on the body.
    fn apply_torques(&mut self) {
        let torques = self.command.torques();
        let shape = self.tyre_shape();
        let pushes = self.pushes();
        let faults = self.motor_faults();
        self.reset_forces(pushes);
        let body_rot = self
            .asm
            .world
            .bodies
            .get(self.asm.body)
            .map(|b| *b.rotation())
            .unwrap_or_default();
        // every joint axis is the body's y (the legs are planar)
        let axis = body_rot * Vector::Y;
        for (leg, parts) in LegId::ALL.iter().zip(self.asm.legs) {
            let joints = [
                (self.asm.body, parts.thigh, parts.hip),
                (parts.thigh, parts.calf, parts.knee),
                (parts.calf, parts.wheel, parts.axle),
            ];
            for (j, (parent, child, handle)) in joints.into_iter().enumerate() {
                let k = wlv_ctrl::motor_index(*leg, j);
                let (angle, speed) = joint_state(&self.asm.world, handle);
                let speed = if speed.is_finite() { speed } else { 0.0 };
                let asked = torques.get(k).copied().map_or(0.0, f64::from);
                let tau =
                    self.motor_torque(j, faults.get(k).copied().flatten(), asked, angle, speed);
                if let Some(slot) = self.applied.get_mut(k) {
                    *slot = tau;
                }
                let t = axis * tau as Real;
                let world = &mut self.asm.world;
                if let Some(mut c) = world.bodies.forces_mut(child) {
                    c.add_torque(t, true);
                    if j == 2 {
                        let contact = self.contacts[leg.index()];
                        add_wheel_ground_torques(
                            &mut c,
                            &self.config.plant,
                            contact,
                            axis,
                            speed,
                            &shape,
                        );
                    }
                }
                if let Some(mut p) = world.bodies.forces_mut(parent) {
                    p.add_torque(-t, true);
                }
            }
        }
    }

    /// Per motor: a fault acting on it (limp, stuck at an angle, derated), with the angle it
    /// is held at and its derating factor.
    fn motor_faults(&self) -> [Option<(Fault, f64, f64)>; 12] {
        std::array::from_fn(|k| {
            self.motor_fault(k).and_then(|(i, e)| {
                e.fault
                    .map(|f| (f, self.held_angle.get(i).copied().unwrap_or(0.0), e.factor))
            })
        })
    }

    /// Clears every body's torques and the body's forces, then puts on the external force
    /// and the pushes (force, point in the world).
    fn reset_forces(&mut self, pushes: Vec<(Vector, Vector)>) {
        let world = &mut self.asm.world;
        // forces only (`forces_mut`): the step's caches stay valid, as with a motor's torque on
        // the robot
        let bodies = std::iter::once(self.asm.body).chain(
            self.asm
                .legs
                .iter()
                .flat_map(|l| [l.thigh, l.calf, l.wheel]),
        );
        for handle in bodies {
            if let Some(mut rb) = world.bodies.forces_mut(handle) {
                rb.reset_torques(false);
            }
        }
        if let Some(mut b) = world.bodies.forces_mut(self.asm.body) {
            b.reset_forces(false);
            b.add_force(self.external_force, true);
            for (force, at) in pushes {
                b.add_force_at_point(force, at, true);
            }
        }
    }

    /// The torque of a leg's motor `j` (0 hip, 1 knee, 2 wheel) at its joint's `angle` and
    /// `speed`: the `asked` torque within its limits, or as its `fault` has it, N m.
    fn motor_torque(
        &self,
        j: usize,
        fault: Option<(Fault, f64, f64)>,
        asked: f64,
        angle: f64,
        speed: f64,
    ) -> f64 {
        let motor = if j == 2 {
            &self.config.plant.wheel_motor
        } else {
            &self.config.plant.joint_motor
        };
        match fault {
            None => motor.limit(asked, speed).0,
            Some((Fault::Limp, _, _)) => 0.0,
            Some((Fault::Stuck, held, _)) => stuck_torque(angle - held, speed),
            Some((_, _, factor)) => derated(motor, factor).limit(asked, speed).0,
        }
    }

    /// Bit `i` set: `config.event[i]` acts now.
    pub fn active_events(&self) -> u64 {
        self.active_events
    }

    /// The wheels' shape as the tyre contact sees it.
    fn tyre_shape(&self) -> TyreShape {
        let g = &self.config.plant.geometry;
        let w = &self.config.plant.wheel;
        TyreShape {
            radius_m: g.wheel_radius_m as Real,
            half_width_m: (g.wheel_width_m / 2.0) as Real,
            crown_radius_m: w.crown_radius_m as Real,
            tread_stiffness_n_m: w.tread_stiffness_n_m as Real,
        }
    }

    /// Wheel `i`'s contact with the ground at the last step, if it touches (summed over the
    /// ground's colliders: a wheel on a patch's edge touches two).
    /// The ground's normal force on one of its colliders' partners, N (0 if apart).
    fn ground_normal_n(&self, collider: ColliderHandle) -> f64 {
        let world = &self.asm.world;
        let mut impulse: Real = 0.0;
        for ground in std::iter::once(&self.asm.ground).chain(self.asm.patches.iter()) {
            if let Some(pair) = world.narrow_phase.contact_pair(*ground, collider) {
                impulse += pair
                    .solver_manifolds()
                    .iter()
                    .flat_map(|m| m.points.iter())
                    .map(|p| p.data.impulse)
                    .sum::<Real>();
            }
        }
        f64::from(impulse) / self.config.physics_dt_s
    }

    /// The ground's force on the body and the links, N, and which links touch it.
    fn body_contacts(&self) -> (f64, u8) {
        let mut force = self.ground_normal_n(self.asm.body_collider);
        let mut touching = 0u8;
        for (i, parts) in self.asm.legs.iter().enumerate() {
            for (j, c) in parts.link_colliders.iter().enumerate() {
                let f = self.ground_normal_n(*c);
                if f > 0.0 {
                    touching |= 1 << (2 * i + j);
                    force += f;
                }
            }
        }
        (force, touching)
    }

    fn wheel_contact(&self, i: usize) -> Option<WheelContactState> {
        let parts = self.asm.legs.get(i)?;
        let world = &self.asm.world;
        let dt = self.config.physics_dt_s as Real;
        let wheel_pose = world.colliders.get(parts.wheel_collider)?.position();
        let (mut normal, mut friction, mut up) = (0.0, Vector::ZERO, Vector::ZERO);
        let mut moment = Vector::ZERO;
        for ground in std::iter::once(&self.asm.ground).chain(self.asm.patches.iter()) {
            let Some(pair) = world
                .narrow_phase
                .contact_pair(*ground, parts.wheel_collider)
            else {
                continue;
            };
            // the impulses act on the pair's second collider along the normal out of the
            // first (measured: standing, the wheels' forces sum to +m g); the first gets the
            // opposite
            let sign: Real = if pair.collider1 == *ground { 1.0 } else { -1.0 };
            let wheel_first = pair.collider1 == parts.wheel_collider;
            for m in pair.solver_manifolds() {
                for p in &m.points {
                    normal += p.data.impulse;
                    friction += p.data.warmstart_tangent_world * sign;
                    let local = if wheel_first { p.local_p1 } else { p.local_p2 };
                    moment += (*wheel_pose * local) * p.data.impulse;
                }
                // the last manifold's normal (they differ little on a smooth mesh)
                up = m.data.normal * sign;
            }
        }
        if normal <= 0.0 {
            return None;
        }
        let load_n = f64::from(normal / dt);
        // friction: measured against the accelerating vehicle (the ground pushes it forward)
        let force = (up * normal - friction) / dt;
        let state = WheelContactState {
            load_n,
            force,
            up,
            point: moment / normal,
            radius_m: self.config.plant.geometry.wheel_radius_m as Real,
        };
        Some(state)
    }

    /// How far the joints are from what they should be: the largest distance between the two
    /// bodies' anchors, m, and the largest angle between their joint axes, rad, over every
    /// joint. The multibody is exact by construction (what is left is f32 rounding); impulse
    /// joints drift.
    pub fn joint_constraint_error(&self) -> (f64, f64) {
        let world = &self.asm.world;
        let (mut gap, mut tilt) = (0.0f64, 0.0f64);
        for parts in &self.asm.legs {
            for h in [parts.hip, parts.knee, parts.axle] {
                let Some((data, a, b)) = joint_data(world, h) else {
                    continue;
                };
                let (Some(p), Some(c)) = (world.bodies.get(a), world.bodies.get(b)) else {
                    continue;
                };
                let (f1, f2) = (data.local_frame1, data.local_frame2);
                let a1 = p.position().transform_point(f1.translation);
                let a2 = c.position().transform_point(f2.translation);
                gap = gap.max(f64::from((a1 - a2).length()));
                let x1 = (*p.rotation() * f1.rotation) * Vector::X;
                let x2 = (*c.rotation() * f2.rotation) * Vector::X;
                // normalized: the multibody's link rotations drift off unit length
                let cos = x1.normalize().dot(x2.normalize());
                tilt = tilt.max(f64::from(cos.clamp(-1.0, 1.0).acos()));
            }
        }
        (gap, tilt)
    }

    /// Kinetic plus gravitational potential energy of every body, J (potential from z = 0).
    pub fn mechanical_energy_j(&self) -> f64 {
        let g = f64::from(-self.asm.world.gravity.z);
        self.asm
            .world
            .bodies
            .iter()
            .map(|(_, rb)| {
                f64::from(rb.kinetic_energy())
                    + f64::from(rb.mass()) * g * f64::from(rb.center_of_mass().z)
            })
            .sum()
    }

    /// Ground truth and controller internals now.
    pub fn sample(&self) -> Sample {
        let mut s = Sample {
            t_s: self.time_s,
            sensors: self.sensors,
            setpoint: self.setpoint,
            guidance: self.software.output().report.guidance,
            pose_estimate: self.guidance_pose(),
            command: self.command,
            diagnostics: self.software.diagnostics().copied().unwrap_or_default(),
            active_events: self.active_events,
            supervisor: self.software.output().report.supervisor,
            ..Sample::default()
        };
        (s.body_ground_force_n, s.links_touching) = self.body_contacts();
        if let Some(body) = self.body() {
            let rot = body.rotation().normalize();
            s.position_m = k3(body.translation());
            s.orientation_xyzw = [
                f64::from(rot.x),
                f64::from(rot.y),
                f64::from(rot.z),
                f64::from(rot.w),
            ];
            let (yaw, pitch, roll) = rot.to_euler(EulerRot::ZYX);
            s.attitude = Attitude::new(f64::from(roll), f64::from(pitch), f64::from(yaw));
            s.velocity_m_s = k3(body.linvel());
            s.angular_velocity_rad_s = k3(rot.inverse() * body.angvel());
        }
        let torques = self.command.torques();
        for (i, (leg, parts)) in LegId::ALL.iter().zip(self.asm.legs.iter()).enumerate() {
            for (j, handle) in [parts.hip, parts.knee, parts.axle].into_iter().enumerate() {
                let k = wlv_ctrl::motor_index(*leg, j);
                let (angle_rad, speed_rad_s) = self.joint_state(handle);
                if let Some(js) = s.joints.get_mut(k) {
                    *js = JointSample {
                        angle_rad,
                        speed_rad_s,
                        commanded_nm: torques.get(k).copied().map_or(0.0, f64::from),
                        applied_nm: self.applied.get(k).copied().unwrap_or(0.0),
                    };
                }
            }
            if let Some(w) = self.asm.world.bodies.get(parts.wheel) {
                if let Some(slot) = s.wheel_centre_m.get_mut(i) {
                    *slot = k3(w.translation());
                }
            }
            if let (Some(c), Some(w)) = (
                self.contacts.get(i).copied().flatten(),
                self.asm.world.bodies.get(parts.wheel),
            ) {
                if let Some(slot) = s.contact_force_n.get_mut(i) {
                    *slot = k3(c.force);
                }
                if let Some(slot) = s.contact_point_m.get_mut(i) {
                    *slot = k3(match self.config.plant.wheel.model {
                        WheelModel::Ball => c.ball_point(w),
                        WheelModel::Tyre => c.tyre_point(w, &self.tyre_shape()),
                        WheelModel::Cylinder => c.point,
                    });
                }
            }
        }
        s
    }
}

/// A joint's description and its parent and child bodies, in either model.
fn joint_data(
    world: &PhysicsWorld,
    handle: JointHandle,
) -> Option<(GenericJoint, RigidBodyHandle, RigidBodyHandle)> {
    match handle {
        JointHandle::Multibody(h) => {
            let (mb, link_id) = world.multibody_joints.get(h)?;
            let link = mb.link(link_id)?;
            let parent = mb.link(link.parent_id()?)?;
            Some((
                link.joint().data,
                parent.rigid_body_handle(),
                link.rigid_body_handle(),
            ))
        }
        JointHandle::Impulse(h, parent, child) => {
            Some((world.impulse_joints.get(h)?.data, parent, child))
        }
    }
}

/// A joint's angle and speed (child relative to parent about the joint axis), rad and rad/s.
/// Impulse joints report the angle wrapped to [-pi, pi].
fn joint_state(world: &PhysicsWorld, handle: JointHandle) -> (f64, f64) {
    match handle {
        JointHandle::Multibody(h) => {
            let Some((mb, link_id)) = world.multibody_joints.get(h) else {
                return (f64::NAN, f64::NAN);
            };
            let Some(link) = mb.link(link_id) else {
                return (f64::NAN, f64::NAN);
            };
            let angle = f64::from(link.joint().coords()[3]);
            let speed = mb
                .joint_velocity(link)
                .iter()
                .next()
                .copied()
                .map_or(f64::NAN, f64::from);
            (angle, speed)
        }
        JointHandle::Impulse(h, parent, child) => {
            let (Some(j), Some(p), Some(c)) = (
                world.impulse_joints.get(h),
                world.bodies.get(parent),
                world.bodies.get(child),
            ) else {
                return (f64::NAN, f64::NAN);
            };
            let Some(rev) = j.data.as_revolute() else {
                return (f64::NAN, f64::NAN);
            };
            let angle = rev.angle(p.rotation(), c.rotation());
            // every joint axis is the parent's y
            let axis = *p.rotation() * Vector::Y;
            let speed = (c.angvel() - p.angvel()).dot(axis);
            (f64::from(angle), f64::from(speed))
        }
    }
}

/// The ground's torques on a wheel turning at `speed` about `axis`: its rolling resistance
/// and, with tyres, the camber couple of its `contact`.
fn add_wheel_ground_torques(
    c: &mut RigidBodyForcesMut<'_>,
    plant: &Plant,
    contact: Option<WheelContactState>,
    axis: Vector,
    speed: f64,
    shape: &TyreShape,
) {
    // the ground's rolling resistance acts on the wheel alone
    let rr = rolling_resistance_nm(
        plant.wheel.rolling_resistance,
        contact.map_or(0.0, |c| c.load_n),
        plant.geometry.wheel_radius_m,
        speed,
    );
    c.add_torque(axis * rr as Real, true);
    if let (WheelModel::Tyre, Some(contact)) = (plant.wheel.model, contact) {
        c.add_torque(contact.couple(c.body(), shape), true);
    }
}

/// The torque of a seized joint `error_rad` past where it stuck: a stiff spring and damper (a
/// gearbox holds far beyond the motor's peak), N m.
fn stuck_torque(error_rad: f64, speed_rad_s: f64) -> f64 {
    const STIFFNESS_NM_PER_RAD: f64 = 2000.0;
    const DAMPING_NM_S_PER_RAD: f64 = 40.0;
    -STIFFNESS_NM_PER_RAD * error_rad - DAMPING_NM_S_PER_RAD * speed_rad_s
}

/// A motor's limits scaled by `factor`.
fn derated(m: &wlv_ctrl::MotorLimits<f64>, factor: f64) -> wlv_ctrl::MotorLimits<f64> {
    let mut d = *m;
    d.peak_torque_nm *= factor;
    d.continuous_torque_nm *= factor;
    d
}
