//! The robot's whole on-board software behind one `step`: what the robot measures and what the
//! operator asks in, motor commands and a report out. Inside, in this order: dead reckoning
//! ([`Odometry`]) -> guidance along a course ([`Guidance`]) -> the [`Supervisor`] -> the
//! attitude controller (the thesis's [`Controller`] in any of its modes, or a controller of
//! your own through [`VehicleController`]).
//!
//! The same [`Robot`] runs on the MCU (`firmware/`), behind the C ABI (`wlv-ctrl-ffi`) and in
//! the simulation, which calls it through [`OnBoard`] once a control period and knows nothing
//! of what is inside.

use crate::guidance::{Guidance, GuidanceOutput, Odometry, OdometryTuning, Pose2};
use crate::{
    Command, Controller, Diagnostics, LegKinematics, MotorLimits, ParamError, Params, Request,
    Sensors, Setpoint, Supervisor, SupervisorParams, SupervisorReport,
};
use wlv_kin::{Real, VehicleGeometry};

/// An attitude controller: sensor readings and a set point in, the motors' command out, once a
/// control period. The thesis's [`Controller`] implements it; so can yours, and it then runs
/// inside the [`Robot`] (under the supervisor, behind guidance) exactly where the thesis's
/// would, on the MCU and in the simulation.
///
/// ```
/// use wlv_ctrl::{Command, Sensors, Setpoint, VehicleController};
///
/// /// Holds every motor unpowered.
/// struct Limp;
/// impl VehicleController<f32> for Limp {
///     fn step(&mut self, _: &Sensors<f32>, _: &Setpoint<f32>) -> Command<f32> {
///         Command::default()
///     }
/// }
/// ```
pub trait VehicleController<T: Real> {
    /// One control step. `sensors.dt_s` is the control period.
    fn step(&mut self, sensors: &Sensors<T>, setpoint: &Setpoint<T>) -> Command<T>;

    /// [`VehicleController::step`] given the legs' kinematics of these sensors, which the
    /// robot computed already this period for its dead reckoning (a controller that computes
    /// them too may take them; the default calls `step`).
    #[inline]
    fn step_with_legs(
        &mut self,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        legs: &LegKinematics<T>,
    ) -> Command<T> {
        let _ = legs;
        self.step(sensors, setpoint)
    }

    /// [`VehicleController::step_with_legs`] (or `step` without the legs) writing its answer
    /// into `command`, the robot's own output. The default assigns the answer; a controller
    /// that builds it in place saves the copy.
    #[inline]
    fn step_into(
        &mut self,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        legs: Option<&LegKinematics<T>>,
        command: &mut Command<T>,
    ) {
        *command = match legs {
            Some(legs) => self.step_with_legs(sensors, setpoint, legs),
            None => self.step(sensors, setpoint),
        };
    }

    /// The controller's internals after its last step, for the logs and for the supervisor's
    /// leg checks (a leg collapsing or astray compares the wheel's wanted and measured
    /// centres). `None` (the default) logs zeros and leaves those two checks out.
    fn diagnostics(&self) -> Option<&Diagnostics<T>> {
        None
    }

    /// Back to the initial state; the supervisor calls it when the robot starts to stand up,
    /// so no integrator carries over from before. The default does nothing.
    fn reset(&mut self) {}
}

impl<T: Real> VehicleController<T> for Controller<T> {
    #[inline]
    fn step(&mut self, sensors: &Sensors<T>, setpoint: &Setpoint<T>) -> Command<T> {
        Controller::step(self, sensors, setpoint)
    }

    #[inline]
    fn step_with_legs(
        &mut self,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        legs: &LegKinematics<T>,
    ) -> Command<T> {
        Controller::step_with_legs(self, sensors, setpoint, legs)
    }

    #[inline]
    fn step_into(
        &mut self,
        sensors: &Sensors<T>,
        setpoint: &Setpoint<T>,
        legs: Option<&LegKinematics<T>>,
        command: &mut Command<T>,
    ) {
        Controller::step_into(self, sensors, setpoint, legs, command);
    }

    #[inline]
    fn diagnostics(&self) -> Option<&Diagnostics<T>> {
        Some(Controller::diagnostics(self))
    }

    #[inline]
    fn reset(&mut self) {
        Controller::reset(self);
    }
}

/// A controller behind a reference or a box answers as the controller itself.
macro_rules! forward_vehicle_controller {
    ($($(#[$attr:meta])* $ty:ty;)*) => {$(
        $(#[$attr])*
        impl<T: Real, C: VehicleController<T> + ?Sized> VehicleController<T> for $ty {
            #[inline]
            fn step(&mut self, sensors: &Sensors<T>, setpoint: &Setpoint<T>) -> Command<T> {
                (**self).step(sensors, setpoint)
            }

            #[inline]
            fn step_with_legs(
                &mut self,
                sensors: &Sensors<T>,
                setpoint: &Setpoint<T>,
                legs: &LegKinematics<T>,
            ) -> Command<T> {
                (**self).step_with_legs(sensors, setpoint, legs)
            }

            #[inline]
            fn step_into(
                &mut self,
                sensors: &Sensors<T>,
                setpoint: &Setpoint<T>,
                legs: Option<&LegKinematics<T>>,
                command: &mut Command<T>,
            ) {
                (**self).step_into(sensors, setpoint, legs, command);
            }

            #[inline]
            fn diagnostics(&self) -> Option<&Diagnostics<T>> {
                (**self).diagnostics()
            }

            #[inline]
            fn reset(&mut self) {
                (**self).reset();
            }
        }
    )*};
}

forward_vehicle_controller! {
    &mut C;
    #[cfg(feature = "alloc")]
    alloc::boxed::Box<C>;
}

/// What the robot's software knows of its vehicle besides the controller's gains: the
/// geometry (for dead reckoning and the supervisor's stand height) and the motors' ratings
/// (for the supervisor's overload watch). The controller's copy: it may differ from the plant.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Vehicle<T: Real> {
    /// The legs, wheels and body.
    pub geometry: VehicleGeometry<T>,
    /// Hip and knee motors.
    pub joint_motor: MotorLimits<T>,
    /// Wheel motors.
    pub wheel_motor: MotorLimits<T>,
}

impl<T: Real> Default for Vehicle<T> {
    /// The thesis's vehicle and motors.
    fn default() -> Self {
        Params::default().vehicle()
    }
}

impl<T: Real> Params<T> {
    /// The vehicle these parameters describe.
    pub fn vehicle(&self) -> Vehicle<T> {
        Vehicle {
            geometry: self.geometry,
            joint_motor: self.joint_motor,
            wheel_motor: self.wheel_motor,
        }
    }
}

/// A course as the robot drives it: the path and its guidance, the dead reckoning's tuning,
/// where the robot starts, and how long it stands before it drives off.
#[derive(Clone, Copy, Debug)]
pub struct CoursePlan<T> {
    /// Guidance along the course's path (at its start).
    pub guidance: Guidance<T>,
    /// The dead reckoning's noise figures.
    pub odometry: OdometryTuning<T>,
    /// The robot's pose at its first step (dead reckoning starts from it).
    pub start_pose: Pose2<T>,
    /// Control steps the robot stands before guidance drives it (a robot with an
    /// uncalibrated accelerometer learns its bias standing); guidance runs from the step of
    /// this index on (0: from the first).
    pub start_step: u32,
}

/// What the robot measures and what its operator asks, one control period.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotInput<T: Real> {
    /// The IMU and the encoders.
    pub sensors: Sensors<T>,
    /// The operator's set point (guidance adds its speed and sets the yaw rate on a course).
    pub setpoint: Setpoint<T>,
    /// The operator's request to the supervisor this step (`None` most steps).
    pub request: Request,
    /// A pose from outside the robot's own sensors (motion capture, an RTK fix): guidance
    /// follows it instead of dead reckoning. `None` on a robot that has only its own sensors.
    pub pose_fix: Option<Pose2<T>>,
}

/// What the software reports of a step besides the command.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotReport<T: Real> {
    /// The set point the controller was given (the operator's, with guidance's speed and yaw
    /// rate on a course; the supervisor ramps its height while standing up or sitting down).
    pub setpoint: Setpoint<T>,
    /// With a course: the pose guidance was given (dead reckoning's, or the input's fix).
    pub pose: Option<Pose2<T>>,
    /// With a course: guidance's last output (`None` until it first runs).
    pub guidance: Option<GuidanceOutput<T>>,
    /// With a supervisor: its report on the step.
    pub supervisor: Option<SupervisorReport<T>>,
}

/// One step's answer: the motors' command and the report.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotOutput<T: Real> {
    /// The torques for the twelve motors, and the controller's status.
    pub command: Command<T>,
    /// What the software did.
    pub report: RobotReport<T>,
}

/// The vehicle's software as the plant sees it: one call a control period. [`Robot`]
/// implements it; so can anything that answers for a robot (a processor in the loop, a
/// learned policy's whole stack).
pub trait OnBoard<T: Real> {
    /// One control period: what the robot measures and is asked in, its answer out.
    fn step(&mut self, input: &RobotInput<T>) -> &RobotOutput<T>;

    /// The last step's answer (before the first step: no torques, and the report's parts
    /// that the software has, at their start).
    fn output(&self) -> &RobotOutput<T>;

    /// The attitude controller's internals after the last step, for the logs.
    fn diagnostics(&self) -> Option<&Diagnostics<T>> {
        None
    }

    /// The dead reckoning, if the software runs one.
    fn odometry(&self) -> Option<&Odometry<T>> {
        None
    }
}

/// The course being driven: its guidance and when it starts.
#[derive(Clone, Copy, Debug)]
struct Driving<T> {
    guidance: Guidance<T>,
    start_step: u32,
}

/// The robot's whole software: dead reckoning, guidance along a course, the supervisor and the
/// attitude controller, each optional but the last. `no_std`, no allocation, no panics; f32 on
/// the MCU, f32 or f64 on a host.
///
/// ```
/// use wlv_ctrl::{Params, Robot, RobotInput, Setpoint};
/// let mut robot = Robot::<f32>::new(Params::default())?;
/// let input = RobotInput { setpoint: Setpoint::standing(0.335), ..RobotInput::default() };
/// // all-zero sensors have dt = 0: rejected, and nothing valid came before, so all zero
/// let out = robot.step(&input);
/// assert!(out.command.status.input_rejected);
/// # Ok::<(), wlv_ctrl::ParamError<f32>>(())
/// ```
#[derive(Clone, Debug)]
pub struct Robot<T: Real, C = Controller<T>> {
    vehicle: Vehicle<T>,
    controller: C,
    supervisor: Option<Supervisor<T>>,
    course: Option<Driving<T>>,
    odometry: Odometry<T>,
    steps: u32,
    out: RobotOutput<T>,
}

impl<T: Real> Robot<T> {
    /// The thesis's controller of `params`, alone (no supervisor, no course).
    pub fn new(params: Params<T>) -> Result<Self, ParamError<T>> {
        let vehicle = params.vehicle();
        Ok(Self::with_controller(Controller::new(params)?, vehicle))
    }
}

impl<T: Real, C: VehicleController<T>> Robot<T, C> {
    /// A controller of your own on `vehicle`, alone (no supervisor, no course).
    pub fn with_controller(controller: C, vehicle: Vehicle<T>) -> Self {
        Self {
            vehicle,
            controller,
            supervisor: None,
            course: None,
            odometry: Odometry::new(Pose2::default()),
            steps: 0,
            out: RobotOutput::default(),
        }
    }

    /// The supervisor of `params` (validated) around the controller: the robot starts passive
    /// and stands up when the operator asks.
    pub fn supervised(mut self, params: SupervisorParams<T>) -> Result<Self, ParamError<T>> {
        params.validate()?;
        self.supervisor = Some(Supervisor::new(params));
        self.out.report.supervisor = Some(SupervisorReport::default());
        Ok(self)
    }

    /// A course to drive: dead reckoning from its start pose, guidance from its start step.
    pub fn driving(mut self, plan: CoursePlan<T>) -> Self {
        self.odometry = Odometry::with_tuning(plan.start_pose, plan.odometry);
        self.course = Some(Driving {
            guidance: plan.guidance,
            start_step: plan.start_step,
        });
        self.out.report.pose = Some(plan.start_pose);
        self
    }

    /// The controller.
    pub fn controller(&self) -> &C {
        &self.controller
    }

    /// The vehicle the software knows.
    pub fn vehicle(&self) -> &Vehicle<T> {
        &self.vehicle
    }

    /// The supervisor, if there is one.
    pub fn supervisor(&self) -> Option<&Supervisor<T>> {
        self.supervisor.as_ref()
    }

    /// Guidance, if the robot drives a course.
    pub fn guidance(&self) -> Option<&Guidance<T>> {
        self.course.as_ref().map(|c| &c.guidance)
    }

    /// Steps taken.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// The last step's answer (before the first: no torques, and the supervisor's and the
    /// course's reports at their start).
    pub fn output(&self) -> &RobotOutput<T> {
        &self.out
    }

    /// The dead reckoning, if the robot drives a course.
    pub fn odometry(&self) -> Option<&Odometry<T>> {
        self.course.as_ref().map(|_| &self.odometry)
    }

    /// One control period: dead reckoning and guidance (on a course) set the set point's
    /// speed and yaw rate, then the supervisor (if any) runs the controller.
    pub fn step(&mut self, input: &RobotInput<T>) -> &RobotOutput<T> {
        // the set point as asked, or as guidance steers it (written once, into the report)
        let report = &mut self.out.report;
        report.setpoint = input.setpoint;
        let legs = match &mut self.course {
            Some(course) => Some(Self::steer(
                course,
                &self.vehicle,
                &mut self.odometry,
                self.steps,
                input,
                report,
            )),
            None => None,
        };
        let setpoint = &self.out.report.setpoint;
        match &mut self.supervisor {
            Some(sup) => {
                let (command, report) = sup.step_with_legs(
                    &mut self.controller,
                    &self.vehicle,
                    &input.sensors,
                    setpoint,
                    input.request,
                    legs.as_ref(),
                );
                self.out.report.supervisor = Some(report);
                self.out.command = command;
            }
            // the command built in place, in the output
            None => self.controller.step_into(
                &input.sensors,
                setpoint,
                legs.as_ref(),
                &mut self.out.command,
            ),
        }
        self.steps = self.steps.saturating_add(1);
        &self.out
    }

    /// On a course: dead reckoning from this step's sensors, then (from the start step on)
    /// guidance from the pose into the report's set point's speed and yaw rate. Returns the
    /// legs' kinematics dead reckoning computed, for the controller.
    fn steer(
        course: &mut Driving<T>,
        vehicle: &Vehicle<T>,
        odometry: &mut Odometry<T>,
        steps: u32,
        input: &RobotInput<T>,
        report: &mut RobotReport<T>,
    ) -> LegKinematics<T> {
        let geometry = &vehicle.geometry;
        let legs = LegKinematics::of(geometry.links(), &input.sensors);
        let estimate = odometry.update_with_legs(geometry, &input.sensors, &legs);
        let pose = input.pose_fix.unwrap_or(estimate);
        report.pose = Some(pose);
        let dt = input.sensors.dt_s;
        // a rejected period (the controller holds its torques) leaves guidance where it was
        if steps < course.start_step || !(dt.is_finite() && dt > T::ZERO) {
            return legs;
        }
        let out = course.guidance.step(&pose, dt);
        let sp = &mut report.setpoint;
        sp.speed_m_s += out.speed_m_s;
        sp.yaw_rate_rad_s = out.yaw_rate_rad_s;
        // done, the wheels stop fighting over a heading
        sp.yaw_control = !out.done;
        report.guidance = Some(out);
        legs
    }
}

impl<T: Real, C: VehicleController<T>> OnBoard<T> for Robot<T, C> {
    #[inline]
    fn step(&mut self, input: &RobotInput<T>) -> &RobotOutput<T> {
        Robot::step(self, input)
    }

    fn output(&self) -> &RobotOutput<T> {
        Robot::output(self)
    }

    fn diagnostics(&self) -> Option<&Diagnostics<T>> {
        self.controller.diagnostics()
    }

    fn odometry(&self) -> Option<&Odometry<T>> {
        Robot::odometry(self)
    }
}
