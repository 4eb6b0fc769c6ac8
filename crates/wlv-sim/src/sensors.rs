//! Sensor imperfections: seeded white noise, constant bias, quantisation and latency, applied
//! to the ideal readings before the controller sees them. All off by default.

use crate::rng::SplitMix64;
use crate::SimError;
use std::collections::VecDeque;
use wlv_ctrl::Sensors;

/// How the sensors differ from the truth. Noise figures are standard deviations per reading.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SensorModel {
    /// Seed of the noise.
    pub seed: u64,
    /// Every reading reaches the controller this late, s (rounded to whole control periods).
    pub latency_s: f64,
    /// IMU attitude noise, degrees.
    pub attitude_noise_deg: f64,
    /// IMU attitude bias (roll, pitch, yaw), degrees.
    pub attitude_bias_deg: [f64; 3],
    /// Gyro noise, deg/s.
    pub gyro_noise_deg_s: f64,
    /// Gyro bias (x, y, z), deg/s.
    pub gyro_bias_deg_s: [f64; 3],
    /// Accelerometer noise, m/s^2.
    pub accel_noise_m_s2: f64,
    /// Accelerometer bias (x, y, z in the body frame), m/s^2.
    pub accel_bias_m_s2: [f64; 3],
    /// Velocity-estimate noise, m/s.
    pub velocity_noise_m_s: f64,
    /// Joint-encoder noise, degrees.
    pub encoder_noise_deg: f64,
    /// Joint-encoder resolution, degrees (0: continuous). E.g. 14 bits: 0.022.
    pub encoder_resolution_deg: f64,
    /// Joint-speed noise, deg/s.
    pub joint_speed_noise_deg_s: f64,
    /// Wheel-speed noise, deg/s.
    pub wheel_speed_noise_deg_s: f64,
    /// The gyro's step (one count), deg/s; 0: continuous. A BMI088 at +-2000 deg/s: 0.061.
    pub gyro_resolution_deg_s: f64,
    /// The gyro's range, +-deg/s (readings beyond it read at its end); 0: unlimited.
    pub gyro_range_deg_s: f64,
    /// The gyro's output rate, Hz: a reading is held until the next sample; 0: a fresh one
    /// every control period.
    pub gyro_rate_hz: f64,
    /// The accelerometer's step, m/s^2; 0: continuous. A BMI088 at +-6 g: 0.0018.
    pub accel_resolution_m_s2: f64,
    /// The accelerometer's range, +-m/s^2; 0: unlimited. A BMI088 at +-6 g: 58.8.
    pub accel_range_m_s2: f64,
    /// The accelerometer's output rate, Hz; 0: every control period. A BMI088 at its reset
    /// configuration: 100.
    pub accel_rate_hz: f64,
}

/// A chip's sample: the reading kept until the next one is due, and the control periods left.
#[derive(Clone, Copy, Debug, Default)]
struct Held {
    value: [f32; 3],
    left: u64,
}

impl Held {
    /// The reading now: a new sample every `every` control periods, else the one held.
    fn sample(&mut self, fresh: [f32; 3], every: u64) -> [f32; 3] {
        if self.left == 0 {
            self.value = fresh;
            self.left = every;
        }
        self.left -= 1;
        self.value
    }
}

/// A chip's step and range applied: quantised to its count, kept within its range (its
/// largest whole count).
fn chip(x: f32, resolution: f64, range: f64) -> f32 {
    let mut v = f64::from(x);
    if resolution > 0.0 {
        v = (v / resolution).round() * resolution;
    }
    if range > 0.0 {
        let top = if resolution > 0.0 {
            (range / resolution).floor() * resolution
        } else {
            range
        };
        v = v.clamp(-top, top);
    }
    v as f32
}

impl SensorModel {
    /// Checks every figure is finite and non-negative (biases: finite).
    pub fn validate(&self) -> Result<(), SimError> {
        let scalars = [
            ("sensors.latency_s", self.latency_s, 1.0),
            ("sensors.attitude_noise_deg", self.attitude_noise_deg, 90.0),
            ("sensors.gyro_noise_deg_s", self.gyro_noise_deg_s, 1e4),
            ("sensors.accel_noise_m_s2", self.accel_noise_m_s2, 1e3),
            ("sensors.velocity_noise_m_s", self.velocity_noise_m_s, 100.0),
            ("sensors.encoder_noise_deg", self.encoder_noise_deg, 90.0),
            (
                "sensors.encoder_resolution_deg",
                self.encoder_resolution_deg,
                90.0,
            ),
            (
                "sensors.joint_speed_noise_deg_s",
                self.joint_speed_noise_deg_s,
                1e4,
            ),
            (
                "sensors.wheel_speed_noise_deg_s",
                self.wheel_speed_noise_deg_s,
                1e4,
            ),
            (
                "sensors.gyro_resolution_deg_s",
                self.gyro_resolution_deg_s,
                100.0,
            ),
            ("sensors.gyro_range_deg_s", self.gyro_range_deg_s, 1e5),
            ("sensors.gyro_rate_hz", self.gyro_rate_hz, 1e5),
            (
                "sensors.accel_resolution_m_s2",
                self.accel_resolution_m_s2,
                10.0,
            ),
            ("sensors.accel_range_m_s2", self.accel_range_m_s2, 1e4),
            ("sensors.accel_rate_hz", self.accel_rate_hz, 1e5),
        ];
        for (field, v, max) in scalars {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(SimError::invalid(field, v, format!("0 to {max}")));
            }
        }
        for (field, b) in [
            ("sensors.attitude_bias_deg", self.attitude_bias_deg),
            ("sensors.gyro_bias_deg_s", self.gyro_bias_deg_s),
            ("sensors.accel_bias_m_s2", self.accel_bias_m_s2),
        ] {
            if let Some(v) = b.iter().copied().find(|v| !v.is_finite()) {
                return Err(SimError::invalid(field, v, "finite"));
            }
        }
        Ok(())
    }
}

/// The sensor model at work: its generator and the readings in flight.
#[derive(Clone, Debug)]
pub(crate) struct SensorPipeline {
    model: SensorModel,
    rng: SplitMix64,
    in_flight: VecDeque<Sensors<f32>>,
    delay: usize,
    /// With quantised encoders: each hip's and knee's last quantised angle (rad), and the
    /// control period, for their speeds by differences as a robot gets them.
    last_angles: Option<[[f64; 2]; 4]>,
    dt_s: f64,
    /// The gyro's and the accelerometer's held samples, and their periods in control steps.
    gyro: (Held, u64),
    accel: (Held, u64),
}

/// A chip's output period in control periods (at least 1: a chip faster than the loop is read
/// fresh each period).
fn every(rate_hz: f64, dt_s: f64) -> u64 {
    if rate_hz > 0.0 {
        ((1.0 / (rate_hz * dt_s)).round() as u64).max(1)
    } else {
        1
    }
}

impl SensorPipeline {
    pub(crate) fn new(model: SensorModel, control_dt_s: f64) -> Self {
        let gyro_every = every(model.gyro_rate_hz, control_dt_s);
        let accel_every = every(model.accel_rate_hz, control_dt_s);
        let delay = (model.latency_s / control_dt_s).round() as usize;
        Self {
            rng: SplitMix64::new(model.seed),
            model,
            in_flight: VecDeque::with_capacity(delay + 1),
            delay,
            last_angles: None,
            dt_s: control_dt_s,
            gyro: (Held::default(), gyro_every),
            accel: (Held::default(), accel_every),
        }
    }

    /// Takes an ideal reading, returns what the controller receives now.
    pub(crate) fn process(&mut self, ideal: Sensors<f32>) -> Sensors<f32> {
        let reading = self.corrupt(ideal);
        self.in_flight.push_back(reading);
        // until the pipe is full, the controller sees the first reading
        if self.in_flight.len() > self.delay + 1 {
            self.in_flight.pop_front();
        }
        self.in_flight.front().copied().unwrap_or(reading)
    }

    fn corrupt(&mut self, mut s: Sensors<f32>) -> Sensors<f32> {
        let m = &self.model;
        let rng = &mut self.rng;
        let mut noisy = |v: &mut f32, sigma: f64, bias: f64| {
            let n = if sigma > 0.0 {
                sigma * rng.normal()
            } else {
                0.0
            };
            *v = (f64::from(*v) + bias + n) as f32;
        };
        let a = &mut s.imu.attitude;
        let (an, ab) = (m.attitude_noise_deg.to_radians(), m.attitude_bias_deg);
        noisy(&mut a.roll_rad, an, ab[0].to_radians());
        noisy(&mut a.pitch_rad, an, ab[1].to_radians());
        noisy(&mut a.yaw_rad, an, ab[2].to_radians());
        let w = &mut s.imu.angular_velocity_rad_s;
        let (gn, gb) = (m.gyro_noise_deg_s.to_radians(), m.gyro_bias_deg_s);
        noisy(&mut w.x, gn, gb[0].to_radians());
        noisy(&mut w.y, gn, gb[1].to_radians());
        noisy(&mut w.z, gn, gb[2].to_radians());
        let f = &mut s.imu.linear_acceleration_m_s2;
        // (x, y, z in turn)
        for (c, b) in f.iter_mut().zip(m.accel_bias_m_s2) {
            noisy(c, m.accel_noise_m_s2, b);
        }
        // the chips' counts, ranges and output rates
        let w = &mut s.imu.angular_velocity_rad_s;
        let (gr, gq) = (
            m.gyro_range_deg_s.to_radians(),
            m.gyro_resolution_deg_s.to_radians(),
        );
        let fresh = [w.x, w.y, w.z].map(|c| chip(c, gq, gr));
        let [x, y, z] = self.gyro.0.sample(fresh, self.gyro.1);
        *w = wlv_kin::Vec3::new(x, y, z);
        let f = &mut s.imu.linear_acceleration_m_s2;
        let fresh = [f.x, f.y, f.z].map(|c| chip(c, m.accel_resolution_m_s2, m.accel_range_m_s2));
        let [x, y, z] = self.accel.0.sample(fresh, self.accel.1);
        *f = wlv_kin::Vec3::new(x, y, z);
        let v = &mut s.imu.velocity_m_s;
        for c in v.iter_mut() {
            noisy(c, m.velocity_noise_m_s, 0.0);
        }
        let (en, q) = (
            m.encoder_noise_deg.to_radians(),
            m.encoder_resolution_deg.to_radians(),
        );
        let (jn, wn) = (
            m.joint_speed_noise_deg_s.to_radians(),
            m.wheel_speed_noise_deg_s.to_radians(),
        );
        let mut angles = [[0.0f64; 2]; 4];
        for (leg, now) in s.legs.iter_mut().zip(angles.iter_mut()) {
            for (angle, slot) in [&mut leg.hip_rad, &mut leg.knee_rad]
                .into_iter()
                .zip(now.iter_mut())
            {
                noisy(angle, en, 0.0);
                if q > 0.0 {
                    *angle = ((f64::from(*angle) / q).round() * q) as f32;
                }
                *slot = f64::from(*angle);
            }
        }
        // Quantised encoders: the joints' speeds are their angles' differences over a control
        // period, as the robot's firmware computes them (a 14-bit encoder at 1 kHz steps them
        // by 22 deg/s); the first reading has no difference yet and keeps the exact speed.
        let differences = if q > 0.0 { self.last_angles } else { None };
        if q > 0.0 {
            self.last_angles = Some(angles);
        }
        for (i, leg) in s.legs.iter_mut().enumerate() {
            if let (Some(before), Some(now)) = (differences, angles.get(i)) {
                let b = before.get(i).copied().unwrap_or(*now);
                leg.hip_rad_s = ((now[0] - b[0]) / self.dt_s) as f32;
                leg.knee_rad_s = ((now[1] - b[1]) / self.dt_s) as f32;
            }
            noisy(&mut leg.hip_rad_s, jn, 0.0);
            noisy(&mut leg.knee_rad_s, jn, 0.0);
            noisy(&mut leg.wheel_rad_s, wn, 0.0);
        }
        s
    }
}
