//! # wlv-sim
//!
//! A multibody simulation of a four-legged wheel-legged vehicle on rapier3d, replacing the
//! thesis's Simscape model: the plant ([`Plant`]) on a generated [`Terrain`], the motors'
//! torque limits between controller and plant, and a controller (the thesis's, from `wlv-ctrl`,
//! or any [`VehicleController`]) seeing the plant only through [`wlv_ctrl::Sensors`] and acting
//! only through [`wlv_ctrl::Command`].
//! Files are not written here: runs hand [`Sample`]s to a [`Recorder`].

mod assemble;
mod config;
mod convert;
mod course;
mod error;
mod events;
mod harness;
mod model;
mod model_check;
mod operator;
mod policy;
pub mod profile;
pub mod rng;
mod runner;
mod schedule;
mod sensors;
mod sim;
mod software;
mod terrain;
mod tyre;

pub use config::{
    IntoValidConfig, JointModel, MassArithmetic, Region, SimConfig, StartPosture, ValidConfig,
    VelocityTerms,
};
pub use course::{Course, Localization, OdometryNoise, CIRCLE_POINTS};
pub use error::SimError;
pub use events::{parse_joint, Event, EventKind, Fault};
pub use harness::RobotHarness;
pub use model::Plant;
pub use operator::{Requests as OperatorRequests, SupervisorConfig};
pub use policy::PolicyConfig;
pub use rng::SplitMix64;
pub use runner::{
    run, run_with, run_with_software, FailureCheck, Outcome, Recorder, RunSummary, VecRecorder,
};
pub use schedule::{SetpointSchedule, Signal};
pub use sensors::SensorModel;
pub use sim::{ControlStep, JointSample, Sample, Simulation};
pub use software::{course_plan, robot_of, thesis_robot};
pub use terrain::{Footprint, Ground, Mesh, Patch, Terrain, MESH_DXY_2D_M, MESH_DX_M};
pub use tyre::{WheelContact, WheelModel};
pub use wlv_ctrl::{OnBoard, VehicleController};
