//! # wlv-ctrl
//!
//! The attitude stability controller of a wheel-legged vehicle (thesis Chapters 4 and 6,
//! Fig 6-1), as a library that runs unchanged on the robot's MCU and in the simulation:
//!
//! 1. attitude loop: PID on pitch, roll and height forms the *virtual desired posture* (6.2);
//! 2. the leg-vector calculator turns it into four desired wheel centres (`wlv-kin`, Eq 2-8);
//! 3. virtual model control: a spring-damper per leg in the hip frame, `tau = J^T F`
//!    (Eq 4-6, 4-7, 4-10);
//! 4. inverse-kinematics compensation: `tau += Kp (t_desired - t)` (6.3);
//! 5. wheel speed loop, with skid steering when the set point asks for a yaw rate;
//! 6. every torque limited by its motor (peak, torque-speed line).
//!
//! The controller sees only [`Sensors`] and answers only with a [`Command`]; its
//! [`Params`] are its own copy. `#![no_std]`, no allocation, no panics, generic over f32/f64.
//! NaN or infinite input never produces NaN torques: see [`Controller::step`].
#![no_std]
#![deny(missing_docs)]

#[cfg(feature = "alloc")]
extern crate alloc;

mod ahrs;
mod controller;
mod error;
mod estimator;
pub mod guidance;
mod io;
mod motor;
mod params;
mod pid;
pub mod policy;
mod posture;
mod robot;
mod servo;
mod skyhook;
mod steering;
mod supervisor;
pub mod trace;
mod vmc;
mod wheel;

pub use ahrs::{AhrsGains, AhrsState, AttitudeSource};
pub use controller::{sensors_at_rest, Controller, ControllerState, Diagnostics, LegDiagnostics};
pub use error::ParamError;
pub use estimator::{VerticalEstimator, VerticalSource, VerticalState, GRAVITY_M_S2};
pub use io::{
    motor_index, Command, HeightReference, Imu, LegKinematics, LegSensors, LegTorques, Sensors,
    Setpoint, Status,
};
pub use motor::MotorLimits;
pub use params::{
    AttitudeLoops, Mode, Params, PositionGains, PostureLimits, SkyhookGains, SteeringGains,
    VmcGains, WheelGains,
};
pub use pid::{PidConfig, PidState, PidTerms};
pub use robot::{
    CoursePlan, OnBoard, Robot, RobotInput, RobotOutput, RobotReport, Vehicle, VehicleController,
};
pub use steering::world_yaw_rate;
pub use supervisor::{
    FaultReason, Request, Supervisor, SupervisorParams, SupervisorReport, SupervisorState,
};
pub use wlv_kin;
