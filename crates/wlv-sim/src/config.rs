//! What a run needs, as the plant takes it: the vehicle, the terrain, the robot's software's
//! parameters, the physics' settings, checked once ([`SimConfig::validate`]).

use crate::events::Event;
use crate::{Course, Ground, Plant, SensorModel, SetpointSchedule, SimError, Terrain};
use wlv_ctrl::guidance::Pose2;
use wlv_ctrl::Params;
/// How the joints are simulated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum JointModel {
    /// Reduced coordinates: exact joints, the dense mass matrix rebuilt every step.
    #[default]
    Multibody,
    /// Impulse-based constraints between free bodies.
    Impulse,
}

/// How the multibody's velocity-product forces (gyroscopic and Coriolis) enter a step.
///
/// Either way the multibody's joints are exact and damping, armature and joint springs are
/// implicit; the two differ in how the forces that grow with the velocities are integrated,
/// both to first order in the step. At 1 ms they are closer to each other than either is to a
/// step five times finer (docs/rapier.md), and explicit terms cost about a quarter less a step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum VelocityTerms {
    /// Forces of the current velocities, the accelerations solved with the mass matrix alone
    /// (as MuJoCo's Euler integrator does). No effect on impulse joints.
    #[default]
    Explicit,
    /// rapier's: the accelerations solve with the mass matrix plus `dt` times the forces'
    /// derivative with respect to the velocities (each link's Coriolis Jacobian and a second
    /// factorization every step), with an energy check that falls back to the plain solve.
    SemiImplicit,
}

/// The ground's extent, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Region {
    /// x from, to.
    pub x_m: (f64, f64),
    /// y from, to.
    pub y_m: (f64, f64),
}

/// How the legs start.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum StartPosture {
    /// In the plant's default posture, the wheels on the ground.
    #[default]
    Standing,
    /// Folded: each knee at its fold stop (`plant.knee_fold_stop_deg` from fully folded), its
    /// wheel straight below its hip, on the ground (the lowest the legs go within their joint
    /// domains: the body rests on them, 0.2 m up on the thesis's vehicle).
    Folded,
}

/// The arithmetic of the multibody's mass matrices: each of the vendored rapier's two changes
/// on or off (vendor/README.md). Results differ by rounding, which a contact event can amplify
/// (vendor/README.md says how much).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MassArithmetic {
    /// Both mass matrices formed in one pass per link (else two quadratic forms and a
    /// Coriolis product, as published).
    pub fused_mass_matrix: bool,
    /// The solves by the legs' blocks (else nalgebra's dense LU, as published).
    pub leg_block_factorization: bool,
}

impl MassArithmetic {
    /// The vendored crate's (the default).
    pub const VENDORED: Self = Self {
        fused_mass_matrix: true,
        leg_block_factorization: true,
    };
    /// The published crate's.
    pub const PUBLISHED: Self = Self {
        fused_mass_matrix: false,
        leg_block_factorization: false,
    };
}

impl Default for MassArithmetic {
    fn default() -> Self {
        Self::VENDORED
    }
}

/// Everything a run needs.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SimConfig {
    /// The physical vehicle.
    pub plant: Plant,
    /// The controller's parameters (its own copy: they may differ from the plant).
    pub controller: Params<f32>,
    /// The ground.
    pub terrain: Terrain,
    /// Setpoints over time.
    pub setpoint: SetpointSchedule,
    /// Sensor noise, bias and latency (ideal by default).
    pub sensors: SensorModel,
    /// Where the body's centre of mass starts, m.
    pub start_x_m: f64,
    /// Where it starts across, m. Default 0.
    pub start_y_m: f64,
    /// Its heading at the start, degrees from +x, left positive. Default 0.
    pub start_yaw_deg: f64,
    /// A course to drive (guidance then sets the speed and yaw rate; the vehicle starts at
    /// its first waypoint, facing the second, whatever `start_*` say).
    pub course: Option<Course>,
    /// Height of the lowest wheel above the ground at the start, m.
    pub drop_height_m: f64,
    /// How the legs start: `standing` (default) or `folded`.
    pub start_posture: StartPosture,
    /// Run length, s (a course run ends 1 s after the course is finished, if that is sooner).
    pub duration_s: f64,
    /// Physics step, s. Default 0.001.
    pub physics_dt_s: f64,
    /// How rapier simulates the joints. Default multibody.
    pub joints: JointModel,
    /// How the multibody's gyroscopic and Coriolis forces enter a step: `explicit` (default)
    /// or `semi-implicit` (rapier's own, slower; see [`VelocityTerms`]).
    pub velocity_terms: VelocityTerms,
    /// How the multibody's mass matrices are formed and factorized: the vendored rapier's
    /// arithmetic (the default) or the published crate's, for timing the two against each
    /// other (`wlv bench`) and for tests; not a scenario's setting. This simulation's own:
    /// simulations in one process may differ in it.
    #[cfg_attr(feature = "serde", serde(skip))]
    pub mass_arithmetic: MassArithmetic,
    /// Continuous collision detection: rapier sweeps a body that moves farther in a step than
    /// a fraction of its thickness. Default false: with this vehicle's links and 1 ms steps no
    /// body comes near that (no run of the reproduction, the faults or the design study ever
    /// triggered it), and the test of every body each step costs 2 % of the loop. Turn it on
    /// for long steps or fast falls.
    pub continuous_collision: bool,
    /// Solver iterations (substeps) per step; 0 picks the model's default: 1 for the
    /// multibody, 4 for impulse joints (fewer diverge with these mass ratios).
    pub solver_iterations: u32,
    /// Control period, s (a multiple of the physics step). Default 0.001.
    pub control_dt_s: f64,
    /// Samples per second handed to the recorder. Default 100.
    pub log_rate_hz: f64,
    /// Run the controller. Default true; false leaves every motor unpowered (a passive plant,
    /// joints free), for energy checks.
    pub control_enabled: bool,
    /// The run fails when |roll| or |pitch| exceeds this, degrees. Default 45.
    pub max_tilt_deg: f64,
    /// The run fails when the commanded wheel speed is non-zero and the body has moved less
    /// than 5 mm in this long, s. Default 3.
    pub stall_time_s: f64,
    /// End the run (completed) once every wheel is this far past the terrain's feature, m;
    /// 0 runs the whole duration. For sweeps over speed, where one duration does not fit all.
    pub end_past_terrain_m: f64,
    /// Faults and disturbances (`[[event]]` in a scenario): pushes, motor and IMU faults,
    /// payloads.
    pub event: Vec<Event>,
    /// The supervisor around the controller (start-up, shut-down, faults), with the
    /// operator's requests; none: the controller drives from the start.
    pub supervisor: Option<crate::SupervisorConfig>,
    /// A learned policy on top of the controller (`[policy]`); none: the controller alone.
    pub policy: Option<crate::PolicyConfig>,
    /// The controller's model of the vehicle differs from the plant on purpose (a study of a
    /// wrong model): `wlv check` does not warn about it ([`SimConfig::model_mismatches`]).
    /// Default false.
    pub model_mismatch_deliberate: bool,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            plant: Plant::default(),
            controller: Params::default(),
            terrain: Terrain::Flat {},
            setpoint: SetpointSchedule::default(),
            sensors: SensorModel::default(),
            start_x_m: 0.0,
            start_y_m: 0.0,
            start_yaw_deg: 0.0,
            course: None,
            drop_height_m: 0.0005,
            start_posture: StartPosture::Standing,
            duration_s: 5.0,
            physics_dt_s: 0.001,
            joints: JointModel::Multibody,
            velocity_terms: VelocityTerms::Explicit,
            mass_arithmetic: MassArithmetic::VENDORED,
            continuous_collision: false,
            solver_iterations: 0,
            control_dt_s: 0.001,
            log_rate_hz: 100.0,
            control_enabled: true,
            max_tilt_deg: 45.0,
            stall_time_s: 3.0,
            end_past_terrain_m: 0.0,
            event: Vec::new(),
            supervisor: None,
            policy: None,
            model_mismatch_deliberate: false,
        }
    }
}

fn check(field: &str, value: f64, ok: bool, allowed: &str) -> Result<(), SimError> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::invalid(field, value, allowed))
    }
}

impl SimConfig {
    /// Whether the controller reads anything the simulation fills from its ground truth: the
    /// IMU's velocity or height (`controller.estimator.source = "truth"`) used by the skyhook
    /// legs or by a height loop holding a world height. A robot needs an external estimator
    /// for that (motion capture, visual-inertial odometry).
    pub fn uses_ground_truth(&self) -> bool {
        let c = &self.controller;
        let vertical_used = match c.mode {
            wlv_ctrl::Mode::Skyhook => true,
            wlv_ctrl::Mode::Attitude => {
                c.attitude.height_enabled
                    && self.setpoint.height_reference == wlv_ctrl::HeightReference::World
            }
            _ => false,
        };
        vertical_used && c.estimator.source == wlv_ctrl::VerticalSource::Truth
    }

    /// Everything the robot's software reads that the simulation fills from its ground truth,
    /// in words: the attitude (`controller.attitude_source = "imu"`: the IMU's attitude reading
    /// is the true attitude plus `sensors.attitude_noise_deg`, as an IMU with a perfect fusion
    /// of its own would give), the vertical velocity and height ([`Self::uses_ground_truth`]),
    /// the pose on a course (`course.localization = "truth"`). Empty: the robot could measure
    /// all it reads.
    pub fn ground_truth_read(&self) -> Vec<&'static str> {
        let mut out = Vec::new();
        if self.controller.attitude_source == wlv_ctrl::AttitudeSource::Imu {
            out.push("attitude");
        }
        if self.uses_ground_truth() {
            out.push("vertical velocity and height");
        }
        if self
            .course
            .as_ref()
            .is_some_and(|c| c.localization == crate::Localization::Truth)
        {
            out.push("pose");
        }
        out
    }

    /// Checks every field (the error names it by its path, e.g. `terrain.length_m`) and builds
    /// the ground.
    pub fn validate(&self) -> Result<Ground, SimError> {
        self.validate_timing()?;
        self.validate_start()?;
        self.validate_run_limits()?;
        self.plant.validate()?;
        self.validate_events()?;
        if let Some(s) = &self.supervisor {
            s.validate()?;
        }
        self.setpoint.validate(&self.plant)?;
        self.sensors.validate()?;
        self.controller.validate().map_err(SimError::controller)?;
        if let Some(p) = &self.policy {
            p.mlp()?;
        }
        self.terrain.build()
    }

    /// Checks the physics and control steps, the duration and the log rate.
    fn validate_timing(&self) -> Result<(), SimError> {
        let dt = self.physics_dt_s;
        check(
            "physics_dt_s",
            dt,
            dt > 0.0 && dt <= 0.01,
            "0 < dt <= 0.01 s",
        )?;
        let ratio = self.control_dt_s / dt;
        check(
            "control_dt_s",
            self.control_dt_s,
            ratio >= 1.0 - 1e-9 && (ratio - ratio.round()).abs() < 1e-6,
            "a whole multiple of physics_dt_s",
        )?;
        let d = self.duration_s;
        check(
            "duration_s",
            d,
            d > 0.0 && d <= 3600.0,
            "0 < duration <= 3600 s",
        )?;
        let r = self.log_rate_hz;
        check(
            "log_rate_hz",
            r,
            r > 0.0 && r <= 1.0 / dt + 1e-9,
            "0 < rate <= 1 / physics_dt_s",
        )
    }

    /// Checks the start pose and the course.
    fn validate_start(&self) -> Result<(), SimError> {
        check("start_x_m", self.start_x_m, true, "finite")?;
        check("start_y_m", self.start_y_m, true, "finite")?;
        check(
            "start_yaw_deg",
            self.start_yaw_deg,
            self.start_yaw_deg.abs() <= 360.0,
            "-360..360 deg",
        )?;
        if let Some(course) = &self.course {
            course.guidance()?;
        }
        Ok(())
    }

    /// Checks the solver's iterations, the drop height and when a run ends or fails.
    fn validate_run_limits(&self) -> Result<(), SimError> {
        check(
            "solver_iterations",
            f64::from(self.solver_iterations),
            self.solver_iterations <= 64,
            "0 (the model's default) to 64",
        )?;
        check(
            "end_past_terrain_m",
            self.end_past_terrain_m,
            self.end_past_terrain_m >= 0.0,
            ">= 0 m (0: off)",
        )?;
        let h = self.drop_height_m;
        check("drop_height_m", h, (0.0..=1.0).contains(&h), "0..1 m")?;
        check(
            "max_tilt_deg",
            self.max_tilt_deg,
            self.max_tilt_deg > 0.0 && self.max_tilt_deg <= 90.0,
            "0 < limit <= 90 deg",
        )?;
        check(
            "stall_time_s",
            self.stall_time_s,
            self.stall_time_s > 0.0,
            "> 0 s",
        )
    }

    /// Checks the number of scheduled events and each one.
    fn validate_events(&self) -> Result<(), SimError> {
        check(
            "event",
            self.event.len() as f64,
            self.event.len() <= 64,
            "at most 64 events",
        )?;
        for (i, e) in self.event.iter().enumerate() {
            e.validate(i)?;
        }
        Ok(())
    }
}

impl SimConfig {
    /// Physics steps per control period.
    pub fn control_every(&self) -> u64 {
        (self.control_dt_s / self.physics_dt_s).round().max(1.0) as u64
    }

    /// Where the body starts in the plane: the course's start, or `start_*`.
    pub fn start_pose(&self) -> Pose2<f64> {
        match &self.course {
            Some(c) => c.start_pose(),
            None => Pose2 {
                x_m: self.start_x_m,
                y_m: self.start_y_m,
                yaw_rad: self.start_yaw_deg.to_radians(),
            },
        }
    }

    /// Whether the vehicle leaves the x axis: a course, a start off it or turned, or a yaw
    /// rate asked (the ground is then meshed as a plane, not a strip).
    pub fn drives_in_the_plane(&self) -> bool {
        self.course.is_some()
            || self.start_y_m != 0.0
            || self.start_yaw_deg != 0.0
            || !self.setpoint.yaw_rate_deg_s.0.is_empty()
            || matches!(self.terrain, Terrain::Composite { .. })
    }
}

impl SimConfig {
    /// The ground's extent around what the run can reach, m: a strip along x for runs that
    /// drive straight, the plane around the course (or what the speed can reach) otherwise.
    pub fn ground_region(&self, ground: &Ground) -> Region {
        ground_region(self, ground)
    }
}

fn ground_region(config: &SimConfig, ground: &Ground) -> Region {
    let r = config.plant.geometry.wheel_radius_m;
    let speed = config.setpoint.wheel_speed_deg_s.max_abs().to_radians() * r
        + config.setpoint.speed_m_s.max_abs();
    let reach = speed * config.duration_s + 1.0;
    if !config.drives_in_the_plane() {
        return Region {
            x_m: (config.start_x_m - 2.0, config.start_x_m + reach + 2.0),
            y_m: (-1.0, 1.0),
        };
    }
    let start = config.start_pose();
    let (mut x, mut y) = match &config.course {
        Some(c) => c.bounds(),
        None => (
            (start.x_m - reach, start.x_m + reach),
            (start.y_m - reach, start.y_m + reach),
        ),
    };
    x = (x.0.min(start.x_m), x.1.max(start.x_m));
    y = (y.0.min(start.y_m), y.1.max(start.y_m));
    if let Some((px, py)) = ground.patch_bounds() {
        x = (x.0.min(px.0), x.1.max(px.1));
        y = (y.0.min(py.0), y.1.max(py.1));
    }
    let margin = 3.0;
    Region {
        x_m: (x.0 - margin, x.1 + margin),
        y_m: (y.0 - margin, y.1 + margin),
    }
}

/// A configuration checked once ([`SimConfig::check`]), with the ground it describes built:
/// what the plant takes. Nothing hands out its configuration mutably, so it stays checked.
#[derive(Clone, Debug, PartialEq)]
pub struct ValidConfig {
    config: SimConfig,
    ground: Ground,
}

impl ValidConfig {
    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// The ground it describes, its random parts drawn.
    pub fn ground(&self) -> &Ground {
        &self.ground
    }

    /// The configuration and the ground.
    pub fn into_parts(self) -> (SimConfig, Ground) {
        (self.config, self.ground)
    }
}

impl SimConfig {
    /// Checks every field once ([`SimConfig::validate`]) and builds the ground: the
    /// configuration as the plant takes it.
    pub fn check(self) -> Result<ValidConfig, SimError> {
        let ground = self.validate()?;
        Ok(ValidConfig {
            config: self,
            ground,
        })
    }
}

/// What the plant's constructors take: a [`SimConfig`] (checked there) or a [`ValidConfig`]
/// (checked already, not again).
pub trait IntoValidConfig {
    /// The configuration checked.
    fn into_valid(self) -> Result<ValidConfig, SimError>;
}

impl IntoValidConfig for SimConfig {
    fn into_valid(self) -> Result<ValidConfig, SimError> {
        self.check()
    }
}

impl IntoValidConfig for ValidConfig {
    fn into_valid(self) -> Result<ValidConfig, SimError> {
        Ok(self)
    }
}
