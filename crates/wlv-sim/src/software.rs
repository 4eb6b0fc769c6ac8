//! The robot's software of a configuration: wlv-ctrl's [`Robot`] with the scenario's
//! controller, supervisor and course. The simulation only calls it ([`OnBoard`]).

use crate::{Localization, SimConfig, SimError};
use wlv_ctrl::guidance::Pose2;
use wlv_ctrl::{Controller, CoursePlan, OnBoard, Robot, VehicleController};

/// The software `config` describes around `controller`: under the supervisor if the scenario
/// has one, driving its course if it has one.
pub fn robot_of<C: VehicleController<f32>>(
    config: &SimConfig,
    controller: C,
) -> Result<Robot<f32, C>, SimError> {
    let mut robot = Robot::with_controller(controller, config.controller.vehicle());
    if let Some(s) = &config.supervisor {
        robot = robot.supervised(s.params).map_err(SimError::controller)?;
    }
    if let Some(plan) = course_plan(config)? {
        robot = robot.driving(plan);
    }
    Ok(robot)
}

/// The thesis's controller of `config.controller` in the robot's software, with the
/// scenario's learned policy on top if it has one.
pub fn thesis_robot(config: &SimConfig) -> Result<Box<dyn OnBoard<f32> + Send>, SimError> {
    let controller = Controller::new(config.controller).map_err(SimError::controller)?;
    Ok(match &config.policy {
        Some(p) => Box::new(robot_of(
            config,
            p.on(controller, config.controller.vehicle())?,
        )?),
        None => Box::new(robot_of(config, controller)?),
    })
}

/// The course as the robot drives it, if the scenario has one.
pub fn course_plan(config: &SimConfig) -> Result<Option<CoursePlan<f32>>, SimError> {
    let Some(course) = &config.course else {
        return Ok(None);
    };
    let start = config.start_pose();
    Ok(Some(CoursePlan {
        guidance: course.guidance()?,
        odometry: course
            .odometry
            .tuning(course.localization != Localization::WheelOdometry),
        start_pose: Pose2 {
            x_m: start.x_m as f32,
            y_m: start.y_m as f32,
            yaw_rad: start.yaw_rad as f32,
        },
        start_step: first_step_at(config, course.start_s),
    }))
}

/// The index of the first control step at or after `t_s` (control step `n` runs at physics
/// step `n * control_every`, time `steps * physics_dt_s`, exactly as the simulation counts).
fn first_step_at(config: &SimConfig, t_s: f64) -> u32 {
    let every = config.control_every();
    let time = |n: u64| (n * every) as f64 * config.physics_dt_s;
    let period = every as f64 * config.physics_dt_s;
    let mut n = ((t_s / period).floor() as u64).saturating_sub(1);
    while time(n) < t_s {
        n += 1;
    }
    u32::try_from(n).unwrap_or(u32::MAX)
}
