//! The robot's software of a configuration with its sensor model and its motors' limits, for a
//! plant that is not wlv's: another engine (MuJoCo, in `wlv.crosscheck`), a test bench. The
//! other plant reads its ideal sensors once a control period and applies the torques; in
//! between, everything the robot does is exactly what [`crate::Simulation`] would do.

use crate::operator::Requests;
use crate::sensors::SensorPipeline;
use crate::{thesis_robot, IntoValidConfig, SimConfig, SimError};
use wlv_ctrl::{OnBoard, RobotInput, RobotOutput, Sensors};

/// The scenario's robot (controller, supervisor, course, learned policy), its sensor model
/// (noise, latency, rates) and its operator (the set point schedule, the supervisor's
/// requests), clocked by its control period. Not modelled here: the scenario's events (faults,
/// pushes; they act on wlv's plant) and a course's outside pose fix.
pub struct RobotHarness {
    config: SimConfig,
    software: Box<dyn OnBoard<f32> + Send>,
    pipeline: SensorPipeline,
    requests: Requests,
    steps: u64,
}

impl RobotHarness {
    /// The robot of `config`, before its first control step.
    pub fn new(config: impl IntoValidConfig) -> Result<Self, SimError> {
        let (config, _ground) = config.into_valid()?.into_parts();
        let software = thesis_robot(&config)?;
        let pipeline = SensorPipeline::new(config.sensors.clone(), config.control_dt_s);
        let requests = Requests::new(config.supervisor.as_ref());
        Ok(Self {
            config,
            software,
            pipeline,
            requests,
            steps: 0,
        })
    }

    /// The configuration.
    pub fn config(&self) -> &SimConfig {
        &self.config
    }

    /// Time of the next control step, s (`steps * control_every * physics_dt`, as
    /// [`crate::Simulation`] counts it).
    pub fn time_s(&self) -> f64 {
        (self.steps * self.config.control_every()) as f64 * self.config.physics_dt_s
    }

    /// One control period: `ideal` is what perfect sensors read now (its `dt_s` is set to the
    /// control period); the sensor model corrupts and delays it, the operator's set point and
    /// request for now join it, and the software answers. Errors on a reading that is not
    /// finite: another plant that diverged, not a sensor fault to model.
    pub fn step(&mut self, mut ideal: Sensors<f32>) -> Result<&RobotOutput<f32>, SimError> {
        if let Some((field, value)) = first_not_finite(&ideal) {
            return Err(SimError::Reading {
                t_s: self.time_s(),
                field,
                value,
            });
        }
        ideal.dt_s = self.config.control_dt_s as f32;
        let sensors = self.pipeline.process(ideal);
        let input = RobotInput {
            sensors,
            setpoint: self.config.setpoint.at(self.time_s()),
            request: self.requests.next(sensors.dt_s),
            pose_fix: None,
        };
        self.steps += 1;
        Ok(self.software.step(&input))
    }

    /// The torques the plant's motors deliver for the `asked` ones at the joints' `speeds`
    /// (rad/s), both in `motor_index` order: each motor's peak and torque-speed line
    /// (`plant.joint_motor`, `plant.wheel_motor`), as wlv's plant applies them every physics
    /// step.
    pub fn motor_torques(&self, asked: [f64; 12], speeds: [f64; 12]) -> [f64; 12] {
        let plant = &self.config.plant;
        std::array::from_fn(|k| {
            let motor = if k % 3 == 2 {
                &plant.wheel_motor
            } else {
                &plant.joint_motor
            };
            let speed = if speeds[k].is_finite() {
                speeds[k]
            } else {
                0.0
            };
            motor.limit(asked[k], speed).0
        })
    }
}

/// The first value of a reading that is not finite, with its path.
fn first_not_finite(s: &Sensors<f32>) -> Option<(String, f32)> {
    let i = &s.imu;
    let (w, a, v) = (
        i.angular_velocity_rad_s,
        i.linear_acceleration_m_s2,
        i.velocity_m_s,
    );
    let imu = [
        ("imu.attitude.roll_rad", i.attitude.roll_rad),
        ("imu.attitude.pitch_rad", i.attitude.pitch_rad),
        ("imu.attitude.yaw_rad", i.attitude.yaw_rad),
        ("imu.angular_velocity_rad_s.x", w.x),
        ("imu.angular_velocity_rad_s.y", w.y),
        ("imu.angular_velocity_rad_s.z", w.z),
        ("imu.linear_acceleration_m_s2.x", a.x),
        ("imu.linear_acceleration_m_s2.y", a.y),
        ("imu.linear_acceleration_m_s2.z", a.z),
        ("imu.velocity_m_s.x", v.x),
        ("imu.velocity_m_s.y", v.y),
        ("imu.velocity_m_s.z", v.z),
        ("imu.height_m", i.height_m),
    ];
    if let Some((name, value)) = imu.into_iter().find(|(_, v)| !v.is_finite()) {
        return Some((name.to_string(), value));
    }
    s.legs.iter().enumerate().find_map(|(k, l)| {
        [
            ("hip_rad", l.hip_rad),
            ("hip_rad_s", l.hip_rad_s),
            ("knee_rad", l.knee_rad),
            ("knee_rad_s", l.knee_rad_s),
            ("wheel_rad_s", l.wheel_rad_s),
        ]
        .into_iter()
        .find(|(_, v)| !v.is_finite())
        .map(|(name, value)| (format!("legs[{k}].{name}"), value))
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Simulation;

    /// Fed the readings of wlv's own plant, the harness answers what the simulation's robot
    /// answered, step for step.
    #[test]
    fn answers_as_the_simulations_robot() {
        let config = SimConfig {
            duration_s: 0.3,
            ..SimConfig::default()
        };
        let mut sim = Simulation::new(config.clone()).unwrap();
        let mut harness = RobotHarness::new(config).unwrap();
        let mut compared = 0;
        for _ in 0..300 {
            sim.step();
            if let Some(step) = sim.control_step() {
                let t = harness.time_s();
                assert!((t - step.t_s).abs() < 1e-12, "{t} vs {}", step.t_s);
                // the default sensors are ideal: what the robot received is what they read
                let out = harness.step(step.input.sensors).unwrap();
                assert_eq!(out.command.torques(), step.command.torques());
                compared += 1;
            }
        }
        assert!(compared >= 300 / SimConfig::default().control_every() as usize);
    }

    #[test]
    fn refuses_a_nan_reading() {
        let mut harness = RobotHarness::new(SimConfig::default()).unwrap();
        let mut s = Sensors::default();
        s.legs[2].knee_rad = f32::NAN;
        let e = harness.step(s).expect_err("a NaN reading is an error");
        assert!(e.to_string().contains("`legs[2].knee_rad` = NaN"), "{e}");
    }

    #[test]
    fn limits_torques_as_the_motors_do() {
        let harness = RobotHarness::new(SimConfig::default()).unwrap();
        let peak = harness.config().plant.joint_motor.peak_torque_nm;
        let wheel_peak = harness.config().plant.wheel_motor.peak_torque_nm;
        let out = harness.motor_torques([1e4; 12], [0.0; 12]);
        assert_eq!(out[0], peak);
        assert_eq!(out[2], wheel_peak);
        let no_load = harness.config().plant.joint_motor.no_load_speed_rad_s;
        let out = harness.motor_torques([1e4; 12], [no_load; 12]);
        assert!(out[1].abs() < 1e-9, "{}", out[1]);
    }
}
