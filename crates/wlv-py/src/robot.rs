//! `wlv.Robot`: a scenario's robot software stepped from another plant's readings (MuJoCo's,
//! in `wlv.crosscheck`), through wlv-sim's [`RobotHarness`].

use crate::{find_run, locked, scenario_error, simulation_error, to_python, Scenario};
use numpy::{IntoPyArray, PyArray1};
use pyo3::prelude::*;
use std::sync::Mutex;
use wlv_ctrl::wlv_kin::{Attitude, Vec3};
use wlv_ctrl::{RobotOutput, Sensors};
use wlv_sim::RobotHarness;

/// The robot's software of a scenario's variant (its controller, supervisor, course and
/// learned policy), its sensor model and its operator, for a plant that is not wlv's: give it
/// what ideal sensors read once a control period, apply the torques it answers.
#[pyclass(module = "wlv._wlv", frozen)]
pub(crate) struct Robot {
    inner: Mutex<(RobotHarness, RobotOutput<f32>)>,
}

/// Three values from a length-3 sequence, as f32.
fn v3(v: [f64; 3]) -> Vec3<f32> {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

#[pymethods]
impl Robot {
    /// The robot of `scenario`'s variant `variant` (default: the first).
    #[new]
    #[pyo3(signature = (scenario, variant = None))]
    fn new(scenario: &Scenario, variant: Option<&str>) -> PyResult<Self> {
        let run = find_run(&scenario.inner, variant)?;
        let harness = RobotHarness::new(run.config.clone()).map_err(scenario_error)?;
        Ok(Self {
            inner: Mutex::new((harness, RobotOutput::default())),
        })
    }

    /// Time of the next control step, s.
    #[getter]
    fn time_s(&self) -> PyResult<f64> {
        Ok(locked(&self.inner)?.0.time_s())
    }

    /// The control period, s.
    #[getter]
    fn control_dt_s(&self) -> PyResult<f64> {
        Ok(locked(&self.inner)?.0.config().control_dt_s)
    }

    /// The scenario's physics step, s.
    #[getter]
    fn physics_dt_s(&self) -> PyResult<f64> {
        Ok(locked(&self.inner)?.0.config().physics_dt_s)
    }

    /// One control step from what ideal sensors read now: the body's `attitude_rad` (roll,
    /// pitch, yaw; `world_from_body = Rz Ry Rx`), `angular_velocity_rad_s` and
    /// `linear_acceleration_m_s2` (specific force) in the body frame, `velocity_m_s` (world),
    /// and `joint_angle_rad`, `joint_speed_rad_s` (12 each in `motor_index` order: hip, knee,
    /// wheel of FL, FR, RL, RR; the wheels' angles are not read). Returns the twelve torques
    /// asked (N m, the same order), before the plant's motors (see `motor_torques`). Raises
    /// SimulationError on a reading that is not finite, naming it.
    #[allow(clippy::too_many_arguments)] // Python's keywords, one a reading
    #[pyo3(signature = (attitude_rad, angular_velocity_rad_s, linear_acceleration_m_s2, velocity_m_s, joint_angle_rad, joint_speed_rad_s))]
    fn step<'py>(
        &self,
        py: Python<'py>,
        attitude_rad: [f64; 3],
        angular_velocity_rad_s: [f64; 3],
        linear_acceleration_m_s2: [f64; 3],
        velocity_m_s: [f64; 3],
        joint_angle_rad: [f64; 12],
        joint_speed_rad_s: [f64; 12],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let mut s = Sensors::<f32>::default();
        let [roll, pitch, yaw] = attitude_rad.map(|a| a as f32);
        s.imu.attitude = Attitude::new(roll, pitch, yaw);
        s.imu.angular_velocity_rad_s = v3(angular_velocity_rad_s);
        s.imu.linear_acceleration_m_s2 = v3(linear_acceleration_m_s2);
        s.imu.velocity_m_s = v3(velocity_m_s);
        s.imu.has_velocity = true;
        for (k, leg) in s.legs.iter_mut().enumerate() {
            leg.hip_rad = joint_angle_rad[3 * k] as f32;
            leg.hip_rad_s = joint_speed_rad_s[3 * k] as f32;
            leg.knee_rad = joint_angle_rad[3 * k + 1] as f32;
            leg.knee_rad_s = joint_speed_rad_s[3 * k + 1] as f32;
            leg.wheel_rad_s = joint_speed_rad_s[3 * k + 2] as f32;
        }
        let mut guard = locked(&self.inner)?;
        let (harness, last) = &mut *guard;
        *last = *harness.step(s).map_err(simulation_error)?;
        let torques: Vec<f64> = last.command.torques().iter().map(|&t| t.into()).collect();
        Ok(torques.into_pyarray(py))
    }

    /// The torques the plant's motors give for the `asked` ones at the joints' speeds
    /// `joint_speed_rad_s` (12 each, `motor_index` order): each motor's peak and its
    /// torque-speed line, as wlv's plant applies them every physics step.
    fn motor_torques<'py>(
        &self,
        py: Python<'py>,
        asked: [f64; 12],
        joint_speed_rad_s: [f64; 12],
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let out = locked(&self.inner)?
            .0
            .motor_torques(asked, joint_speed_rad_s);
        Ok(out.to_vec().into_pyarray(py))
    }

    /// The last step's set point as the controller was given it, and its status (a dict:
    /// `setpoint`, `status`).
    fn report<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let guard = locked(&self.inner)?;
        let out = &guard.1;
        let d = pyo3::types::PyDict::new(py);
        d.set_item("setpoint", to_python(py, &out.report.setpoint)?)?;
        d.set_item("status", to_python(py, &out.command.status)?)?;
        Ok(d.into_any())
    }
}
