//! The attitude from the gyro and the accelerometer (an AHRS): Mahony's complementary filter on
//! the unit quaternion. The gyro's rates are integrated; the accelerometer's direction of
//! gravity pulls the estimate back by a PI on the angle between the two "up"s, slowly, so the
//! gyro carries every fast motion. Three things keep the accelerometer's "up" honest on a
//! wheeled robot: the body's own acceleration, as the wheels measure it (speeding up, and a
//! turn's centripetal force), is taken out of the reading; the rest is low-passed over 50 ms
//! (turned with the gyro), so the legs' vibration averages out instead of being cut by the
//! gate unevenly; and the gate then ignores the reading while its magnitude is far from 1 g
//! (bumps, the terrain's heave). A constant accelerometer bias still reads as a tilt: the
//! level calibration learns it standing.

use crate::Imu;
use wlv_kin::{Attitude, Real, Vec3};

/// Where the controller's roll and pitch come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum AttitudeSource {
    /// The IMU's own attitude reading (the simulation fills it from the truth, with the
    /// sensor model's noise and bias).
    #[default]
    Imu,
    /// wlv-ctrl's AHRS from the gyro and the accelerometer ([`AhrsGains`]).
    Ahrs,
}

/// The AHRS's gains.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct AhrsGains<T> {
    /// Proportional gain on the angle between the estimated and the measured up, rad/s per
    /// rad (the crossover, in rad/s, between gyro and accelerometer). Default 0.1 (measured on
    /// terrains 2 and 3 at 1.0 m/s: 0.3 and above let the waves' accelerations in; 0.03 holds
    /// the body as well, and 0.1 corrects a wrong start three times faster).
    pub kp: T,
    /// Integral gain (the gyro's bias), rad/s^2 per rad. Default 0.01.
    pub ki: T,
    /// The accelerometer (its filtered reading, less the body's own acceleration) is used only
    /// while its magnitude is within this fraction of 1 g. Default 0.1.
    pub gate: T,
    /// Level calibration, s: standing still on level ground for this long at the start, the
    /// AHRS learns the accelerometer's bias as its mean reading less the gravity that the legs'
    /// tilt (the body against the plane of its wheel centres, the ground taken as level) says
    /// it should read; meanwhile it reports the legs' roll and pitch, then starts from them and
    /// takes the bias off every reading. A bias `b` reads as a tilt of about `b / g` that no
    /// gravity-referenced filter removes by itself (0.1 m/s^2: 0.58 deg). 0 (the default): no
    /// calibration. The wheels must not move meanwhile (their speed, differenced, is too noisy
    /// to take their acceleration out of a mean), and a robot that starts on a slope must not
    /// calibrate (the slope would be learnt as a bias).
    pub level_calibration_s: T,
}

impl<T: Real> Default for AhrsGains<T> {
    fn default() -> Self {
        let f = T::from_f64;
        Self {
            kp: f(0.1),
            ki: f(0.01),
            gate: f(0.1),
            level_calibration_s: T::ZERO,
        }
    }
}

impl<T: Real> AhrsGains<T> {
    /// Checks every gain (field names under `ahrs.`).
    pub fn validate(&self) -> Result<(), crate::ParamError<T>> {
        use crate::error::check;
        let z = T::ZERO;
        check("ahrs.kp", self.kp, self.kp >= z, ">= 0 rad/s per rad")?;
        check("ahrs.ki", self.ki, self.ki >= z, ">= 0")?;
        check(
            "ahrs.gate",
            self.gate,
            self.gate > z && self.gate <= T::ONE,
            "0 < gate <= 1 (a fraction of 1 g)",
        )?;
        check(
            "ahrs.level_calibration_s",
            self.level_calibration_s,
            self.level_calibration_s >= z && self.level_calibration_s <= T::from_f64(60.0),
            "0..60 s",
        )
    }
}

/// The AHRS's state: the attitude as a unit quaternion (w, x, y, z), world from body, and the
/// integral (the gyro bias estimate), rad/s.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AhrsState<T: Real> {
    /// The quaternion, (w, x, y, z); all zero before the first step.
    pub q: [T; 4],
    /// The integral term, rad/s, body frame.
    pub integral: Vec3<T>,
    /// The accelerometer's bias learnt by the level calibration, m/s^2, body frame.
    pub accel_bias: Vec3<T>,
    /// The calibration's sum of (reading - expected gravity), and its time so far, s.
    pub calibration_sum: Vec3<T>,
    /// See `calibration_sum`.
    pub calibration_s: T,
    /// The wheels' forward speed of the last step, m/s.
    pub last_speed_m_s: T,
    /// Gravity as the accelerometer reads it (less its bias and the body's own acceleration),
    /// low-passed over 50 ms, m/s^2, body frame.
    pub gravity_m_s2: Vec3<T>,
}

/// The accelerometer's reading, less the body's own acceleration, is low-passed (first order,
/// turned with the gyro) with this time constant before it is compared with gravity, s: long
/// enough to take out the
/// legs' vibration and the encoders' steps in the wheels' speed (a hard gate on raw readings
/// under vibration keeps a biased share of them), short beside the AHRS's own time constant
/// (1 / kp, 10 s).
pub const GRAVITY_FILTER_S: f64 = 0.05;

impl<T: Real> AhrsState<T> {
    /// The attitude of the estimate.
    pub fn attitude(&self) -> Attitude<T> {
        let [w, x, y, z] = self.q;
        let two = T::TWO;
        let roll = atan2(two * (w * x + y * z), T::ONE - two * (x * x + y * y));
        let s = (two * (w * y - z * x)).clamp_to(-T::ONE, T::ONE);
        let pitch = atan2(s, (T::ONE - s * s).max_of(T::ZERO).sqrt());
        let yaw = atan2(two * (w * z + x * y), T::ONE - two * (y * y + z * z));
        Attitude::new(roll, pitch, yaw)
    }

    /// The quaternion of an attitude.
    fn from_attitude(a: Attitude<T>) -> [T; 4] {
        let h = T::HALF;
        let (sr, cr) = (a.roll_rad * h).sin_cos();
        let (sp, cp) = (a.pitch_rad * h).sin_cos();
        let (sy, cy) = (a.yaw_rad * h).sin_cos();
        [
            cr * cp * cy + sr * sp * sy,
            sr * cp * cy - cr * sp * sy,
            cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy,
        ]
    }
}

impl<T: Real> AhrsGains<T> {
    /// [`AhrsGains::update`] with what the legs and wheels measure: the body's roll and pitch
    /// against the plane of its wheel centres (`level`, rad), which the level calibration uses
    /// while it runs (`level_calibration_s`), and the wheels' forward speed over the ground
    /// (m/s), whose change and whose product with the yaw rate are the body's own acceleration,
    /// taken out of the accelerometer's reading. A speed that is not finite counts as none.
    pub fn update_with_legs(
        &self,
        st: &mut AhrsState<T>,
        imu: &Imu<T>,
        dt: T,
        level: (T, T),
        forward_speed_m_s: T,
    ) -> Attitude<T> {
        let own = own_acceleration(st, imu, dt, forward_speed_m_s);
        // (the time so far is never negative: a calibration of 0 never runs)
        if !(st.calibration_s < self.level_calibration_s && dt > T::ZERO) {
            return self.step(st, imu, dt, own);
        }
        self.calibrate(st, imu, dt, level, own)
    }

    /// One step of the level calibration (out of line: the first seconds only).
    #[cold]
    #[inline(never)]
    fn calibrate(
        &self,
        st: &mut AhrsState<T>,
        imu: &Imu<T>,
        dt: T,
        level: (T, T),
        own: Vec3<T>,
    ) -> Attitude<T> {
        let cal = self.level_calibration_s;
        // the gravity a still accelerometer reads at the legs' tilt
        let (sr, cr) = level.0.sin_cos();
        let (sp, cp) = level.1.sin_cos();
        let g = T::from_f64(crate::GRAVITY_M_S2);
        let a = imu.linear_acceleration_m_s2;
        let d = Vec3::new(a.x + g * sp, a.y - g * sr * cp, a.z - g * cr * cp);
        st.calibration_sum += d * dt;
        st.calibration_s += dt;
        // the gyro's heading; roll and pitch from the legs meanwhile, so the body is held
        // level against its wheels and does not move while it is being measured
        let yaw = self.step(st, imu, dt, own).yaw_rad;
        if st.calibration_s >= cal {
            st.accel_bias = st.calibration_sum / st.calibration_s;
            st.gravity_m_s2 -= st.accel_bias;
            st.q = AhrsState::from_attitude(Attitude::new(level.0, level.1, yaw));
            return st.attitude();
        }
        Attitude::new(level.0, level.1, yaw)
    }

    /// One step from the IMU's gyro and accelerometer (less the bias the level calibration
    /// learnt); returns the new attitude. The first step starts from the accelerometer's roll
    /// and pitch (yaw 0).
    pub fn update(&self, st: &mut AhrsState<T>, imu: &Imu<T>, dt: T) -> Attitude<T> {
        self.step(st, imu, dt, Vec3::zeros())
    }

    /// [`AhrsGains::update`] with the body's own acceleration `own` (body frame, m/s^2) taken
    /// out of the accelerometer's reading: what is left is gravity alone.
    fn step(&self, st: &mut AhrsState<T>, imu: &Imu<T>, dt: T, own: Vec3<T>) -> Attitude<T> {
        let reading = imu.linear_acceleration_m_s2 - st.accel_bias - own;
        let first = st.q == [T::ZERO; 4];
        if first || !(reading.x + reading.y + reading.z).is_finite() {
            st.gravity_m_s2 = reading;
        } else {
            // turned with the body first (a vector fixed in the world turns by -omega in the
            // body's frame), so that the filter lags the body's accelerations, not its turns
            let w = imu.angular_velocity_rad_s;
            let f = st.gravity_m_s2;
            let turned = f - w.cross(&f) * dt;
            let tau = T::from_f64(GRAVITY_FILTER_S);
            st.gravity_m_s2 = turned + (reading - turned) * (dt / (tau + dt));
        }
        let a = st.gravity_m_s2;
        let g = T::from_f64(crate::GRAVITY_M_S2);
        let norm_a = (a.x * a.x + a.y * a.y + a.z * a.z).sqrt();
        if first {
            let roll = atan2(a.y, a.z);
            let pitch = atan2(-a.x, (a.y * a.y + a.z * a.z).sqrt());
            st.q = AhrsState::from_attitude(Attitude::new(roll, pitch, T::ZERO));
            return st.attitude();
        }
        let [w, x, y, z] = st.q;
        let mut omega = imu.angular_velocity_rad_s;
        if norm_a > T::ZERO && (norm_a - g).abs() <= self.gate * g {
            // up in the body frame: estimated (the world's z by the quaternion) and measured
            let two = T::TWO;
            let est = Vec3::new(
                two * (x * z - w * y),
                two * (w * x + y * z),
                w * w - x * x - y * y + z * z,
            );
            let inv = T::ONE / norm_a;
            let meas = Vec3::new(a.x * inv, a.y * inv, a.z * inv);
            // the rotation that takes the estimate to the measurement
            let e = Vec3::new(
                meas.y * est.z - meas.z * est.y,
                meas.z * est.x - meas.x * est.z,
                meas.x * est.y - meas.y * est.x,
            );
            st.integral = Vec3::new(
                st.integral.x + self.ki * e.x * dt,
                st.integral.y + self.ki * e.y * dt,
                st.integral.z + self.ki * e.z * dt,
            );
            omega = Vec3::new(
                omega.x + self.kp * e.x + st.integral.x,
                omega.y + self.kp * e.y + st.integral.y,
                omega.z + self.kp * e.z + st.integral.z,
            );
        } else {
            omega = Vec3::new(
                omega.x + st.integral.x,
                omega.y + st.integral.y,
                omega.z + st.integral.z,
            );
        }
        // q' = q (x) (0, omega) / 2
        let h = dt * T::HALF;
        let q = [
            w - h * (x * omega.x + y * omega.y + z * omega.z),
            x + h * (w * omega.x + y * omega.z - z * omega.y),
            y + h * (w * omega.y - x * omega.z + z * omega.x),
            z + h * (w * omega.z + x * omega.y - y * omega.x),
        ];
        let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]).sqrt();
        if n > T::ZERO && n.is_finite() {
            let inv = T::ONE / n;
            st.q = [q[0] * inv, q[1] * inv, q[2] * inv, q[3] * inv];
        }
        st.attitude()
    }
}

/// `y.atan2(x)`, out of line: the AHRS's and the calibration's five calls share one copy
/// (inlined, each is some 300 bytes of the M4F's flash).
#[inline(never)]
pub(crate) fn atan2<T: Real>(y: T, x: T) -> T {
    y.atan2(x)
}

/// The body's own acceleration in its frame, as the wheels and the gyro see it: forward, the
/// change of the wheels' speed; sideways, the turn's centripetal `yaw rate x speed`. A level
/// filter would take both for a tilt: 0.4 m/s^2 of speeding up reads as 2.3 deg of pitch, a
/// 1 m/s turn at 1 rad/s as 5.8 deg of roll, and the accelerometer's magnitude, within 1 % of
/// 1 g, passes the gate.
fn own_acceleration<T: Real>(st: &mut AhrsState<T>, imu: &Imu<T>, dt: T, speed: T) -> Vec3<T> {
    let last = st.last_speed_m_s;
    st.last_speed_m_s = speed;
    if st.q == [T::ZERO; 4] || !(dt > T::ZERO && speed.is_finite() && last.is_finite()) {
        return Vec3::zeros();
    }
    Vec3::new(
        (speed - last) / dt,
        imu.angular_velocity_rad_s.z * speed,
        T::ZERO,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn imu(att: Attitude<f64>, gyro: Vec3<f64>) -> Imu<f64> {
        let g = crate::GRAVITY_M_S2;
        let body_from_world = att.world_from_body().transpose();
        Imu {
            attitude: att,
            angular_velocity_rad_s: gyro,
            linear_acceleration_m_s2: body_from_world * Vec3::new(0.0, 0.0, g),
            ..Imu::default()
        }
    }

    /// The rotation matrix of a unit quaternion (w, x, y, z), world from body.
    fn matrix_of(q: [f64; 4]) -> [[f64; 3]; 3] {
        let [w, x, y, z] = q;
        [
            [
                1.0 - 2.0 * (y * y + z * z),
                2.0 * (x * y - w * z),
                2.0 * (x * z + w * y),
            ],
            [
                2.0 * (x * y + w * z),
                1.0 - 2.0 * (x * x + z * z),
                2.0 * (y * z - w * x),
            ],
            [
                2.0 * (x * z - w * y),
                2.0 * (y * z + w * x),
                1.0 - 2.0 * (x * x + y * y),
            ],
        ]
    }

    fn attitudes() -> impl Iterator<Item = Attitude<f64>> {
        let angles = [-2.9, -1.2, -0.3, 0.0, 0.4, 1.1, 3.0];
        let pitches = [-1.4, -0.6, -0.1, 0.0, 0.2, 0.7, 1.5];
        angles.into_iter().flat_map(move |r| {
            pitches
                .into_iter()
                .flat_map(move |p| angles.into_iter().map(move |y| Attitude::new(r, p, y)))
        })
    }

    /// The quaternion of an attitude turns vectors as wlv-kin's rotation matrix of the same
    /// roll, pitch and yaw does, and the attitude read back from it is the one it was made
    /// from (yaw included, though the AHRS's own start has yaw 0).
    #[test]
    fn the_quaternion_and_the_attitude_agree_both_ways() {
        for a in attitudes() {
            let q = AhrsState::from_attitude(a);
            let norm = q.iter().map(|c| c * c).sum::<f64>();
            assert!((norm - 1.0).abs() < 1e-12, "{a:?}: |q|^2 = {norm}");
            let want = a.world_from_body();
            let got = matrix_of(q);
            for (r, gr) in got.iter().enumerate() {
                for (c, g) in gr.iter().enumerate() {
                    let w = want[(r, c)];
                    assert!((g - w).abs() < 1e-12, "{a:?}: {got:?} vs {want:?}");
                }
            }
            let back = AhrsState {
                q,
                ..AhrsState::default()
            }
            .attitude();
            let wrap = |d: f64| {
                (d + core::f64::consts::PI).rem_euclid(core::f64::consts::TAU)
                    - core::f64::consts::PI
            };
            for (got, want) in [
                (back.roll_rad, a.roll_rad),
                (back.pitch_rad, a.pitch_rad),
                (back.yaw_rad, a.yaw_rad),
            ] {
                assert!(wrap(got - want).abs() < 1e-9, "{a:?} came back as {back:?}");
            }
        }
    }

    /// A constant body rate about a fixed axis, integrated with the accelerometer's gains off:
    /// the quaternion of the rotation by |omega| t about that axis.
    #[test]
    fn the_gyro_is_integrated_about_every_axis() {
        let gains = AhrsGains::<f64> {
            kp: 0.0,
            ki: 0.0,
            ..AhrsGains::default()
        };
        let omega = Vec3::new(0.3, -0.5, 0.7);
        let rate = (omega.x * omega.x + omega.y * omega.y + omega.z * omega.z).sqrt();
        let mut st = AhrsState::default();
        gains.update(&mut st, &imu(Attitude::default(), Vec3::zeros()), 0.001);
        let (dt, n) = (1e-4, 20_000);
        for _ in 0..n {
            gains.update(&mut st, &imu(Attitude::default(), omega), dt);
        }
        let angle = rate * dt * f64::from(n);
        let (s, c) = (angle / 2.0).sin_cos();
        let want = [
            c,
            s * omega.x / rate,
            s * omega.y / rate,
            s * omega.z / rate,
        ];
        for (g, w) in st.q.iter().zip(want) {
            assert!((g - w).abs() < 1e-6, "{:?} vs {want:?}", st.q);
        }
    }

    /// The Hamilton product p q of quaternions (w, x, y, z).
    fn product(p: [f64; 4], q: [f64; 4]) -> [f64; 4] {
        let [a, b, c, d] = p;
        let [e, f, g, h] = q;
        [
            a * e - b * f - c * g - d * h,
            a * f + b * e + c * h - d * g,
            a * g - b * h + c * e + d * f,
            a * h + b * g - c * f + d * e,
        ]
    }

    /// One step written out another way: the accelerometer's filter turned with the gyro and
    /// stepped toward the reading; the estimated up in the body frame is the third row of the
    /// estimate's rotation matrix, the correction the cross product of the filtered and the
    /// estimated up (used only inside the gate), the quaternion advanced by the product
    /// with (1, omega dt / 2) and normalised.
    #[test]
    fn one_step_is_the_filter_written_out() {
        let gains = AhrsGains::<f64> {
            kp: 0.7,
            ki: 0.3,
            gate: 0.1,
            ..AhrsGains::default()
        };
        let g = crate::GRAVITY_M_S2;
        let dt = 0.01;
        for (start, accel, gyro, used) in [
            // the accelerometer 5 % over 1 g (inside the gate), leaning another way
            (
                Attitude::new(0.2, -0.1, 0.4),
                Vec3::new(-1.1, 0.9, 1.05 * g),
                Vec3::new(0.3, -0.2, 0.5),
                true,
            ),
            // 9 % under
            (
                Attitude::new(-0.3, 0.25, -1.0),
                Vec3::new(0.8, -2.0, 0.91 * g),
                Vec3::new(-0.1, 0.4, 0.0),
                true,
            ),
            // 15 % over and 12 % under: not used
            (
                Attitude::new(0.1, 0.1, 0.1),
                Vec3::new(0.0, 0.0, 1.15 * g),
                Vec3::new(0.2, 0.0, -0.3),
                false,
            ),
            (
                Attitude::new(0.1, 0.1, 0.1),
                Vec3::new(0.5, 0.5, 0.88 * g),
                Vec3::new(0.2, 0.0, -0.3),
                false,
            ),
        ] {
            let integral = Vec3::new(0.01, -0.02, 0.03);
            let q0 = AhrsState::from_attitude(start);
            // (the accelerometer's filter already at this reading: it stays there)
            let mut st = AhrsState {
                q: q0,
                integral,
                gravity_m_s2: accel,
                ..AhrsState::default()
            };
            let reading = Imu {
                angular_velocity_rad_s: gyro,
                linear_acceleration_m_s2: accel,
                ..Imu::default()
            };
            gains.update(&mut st, &reading, dt);

            // the filter's last value turned by -gyro dt, then a first-order step to the reading
            let turned = [
                accel.x - (gyro.y * accel.z - gyro.z * accel.y) * dt,
                accel.y - (gyro.z * accel.x - gyro.x * accel.z) * dt,
                accel.z - (gyro.x * accel.y - gyro.y * accel.x) * dt,
            ];
            let k = dt / (GRAVITY_FILTER_S + dt);
            let f = [
                turned[0] + (accel.x - turned[0]) * k,
                turned[1] + (accel.y - turned[1]) * k,
                turned[2] + (accel.z - turned[2]) * k,
            ];
            for (got, want) in [st.gravity_m_s2.x, st.gravity_m_s2.y, st.gravity_m_s2.z]
                .iter()
                .zip(f)
            {
                assert!(
                    (got - want).abs() < 1e-12,
                    "{start:?}: {:?}",
                    st.gravity_m_s2
                );
            }
            let up = matrix_of(q0)[2];
            let n = (f[0] * f[0] + f[1] * f[1] + f[2] * f[2]).sqrt();
            let m = [f[0] / n, f[1] / n, f[2] / n];
            let e = if used {
                [
                    m[1] * up[2] - m[2] * up[1],
                    m[2] * up[0] - m[0] * up[2],
                    m[0] * up[1] - m[1] * up[0],
                ]
            } else {
                [0.0; 3]
            };
            let i1 = [
                integral.x + gains.ki * e[0] * dt,
                integral.y + gains.ki * e[1] * dt,
                integral.z + gains.ki * e[2] * dt,
            ];
            let w = [
                gyro.x + gains.kp * e[0] + i1[0],
                gyro.y + gains.kp * e[1] + i1[1],
                gyro.z + gains.kp * e[2] + i1[2],
            ];
            let h = dt / 2.0;
            let q1 = product(q0, [1.0, w[0] * h, w[1] * h, w[2] * h]);
            let len = q1.iter().map(|c| c * c).sum::<f64>().sqrt();
            for (got, want) in st.q.iter().zip(q1.map(|c| c / len)) {
                assert!(
                    (got - want).abs() < 1e-12,
                    "{start:?}: {:?} vs {q1:?}",
                    st.q
                );
            }
            for (got, want) in [st.integral.x, st.integral.y, st.integral.z].iter().zip(i1) {
                assert!((got - want).abs() < 1e-15, "{start:?}: {:?}", st.integral);
            }
        }
    }

    /// A step whose quaternion overflows (a gyro reading near f64's largest value) is not
    /// taken: the last estimate stays, finite.
    #[test]
    fn a_step_that_overflows_keeps_the_last_estimate() {
        let gains = AhrsGains::<f64>::default();
        let mut st = AhrsState::default();
        gains.update(
            &mut st,
            &imu(Attitude::new(0.1, 0.0, 0.0), Vec3::zeros()),
            0.001,
        );
        let before = st.q;
        let huge = Vec3::new(f64::MAX, f64::MAX, f64::MAX);
        let a = gains.update(&mut st, &imu(Attitude::new(0.1, 0.0, 0.0), huge), 0.5);
        assert_eq!(st.q, before);
        assert!(
            a.roll_rad.is_finite() && (a.roll_rad - 0.1).abs() < 1e-9,
            "{a:?}"
        );
    }

    #[test]
    fn every_gain_out_of_range_is_named() {
        let ok = AhrsGains::<f64>::default();
        assert_eq!(ok.validate(), Ok(()));
        let edges = AhrsGains::<f64> {
            kp: 0.0,
            ki: 0.0,
            gate: 1.0,
            level_calibration_s: 60.0,
        };
        assert_eq!(edges.validate(), Ok(()), "the closed ends are allowed");
        for (bad, field) in [
            (AhrsGains { kp: -0.1, ..ok }, "ahrs.kp"),
            (AhrsGains { kp: f64::NAN, ..ok }, "ahrs.kp"),
            (AhrsGains { ki: -1e-3, ..ok }, "ahrs.ki"),
            (AhrsGains { gate: 0.0, ..ok }, "ahrs.gate"),
            (AhrsGains { gate: 1.001, ..ok }, "ahrs.gate"),
            (AhrsGains { gate: -0.5, ..ok }, "ahrs.gate"),
            (
                AhrsGains {
                    level_calibration_s: -0.1,
                    ..ok
                },
                "ahrs.level_calibration_s",
            ),
            (
                AhrsGains {
                    level_calibration_s: 60.1,
                    ..ok
                },
                "ahrs.level_calibration_s",
            ),
        ] {
            match bad.validate() {
                Err(crate::ParamError::Invalid { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{bad:?}: {other:?}"),
            }
        }
    }

    #[test]
    fn it_starts_from_the_accelerometer_and_holds_a_still_tilt() {
        let gains = AhrsGains::<f64>::default();
        let mut st = AhrsState::default();
        let tilt = Attitude::new(0.1, -0.05, 0.0);
        for _ in 0..1000 {
            gains.update(&mut st, &imu(tilt, Vec3::zeros()), 0.001);
        }
        let a = st.attitude();
        assert!(
            (a.roll_rad - 0.1).abs() < 1e-9 && (a.pitch_rad + 0.05).abs() < 1e-9,
            "{a:?}"
        );
    }

    #[test]
    fn the_gyro_carries_a_turn_and_the_accelerometer_pulls_a_wrong_start_back() {
        let gains = AhrsGains::<f64> {
            kp: 0.3,
            ..AhrsGains::default()
        };
        let mut st = AhrsState::default();
        // start level, then roll at 0.5 rad/s for 0.4 s: the gyro's integral, 0.2 rad
        gains.update(&mut st, &imu(Attitude::default(), Vec3::zeros()), 0.001);
        for k in 0..400 {
            let att = Attitude::new(0.5 * f64::from(k + 1) * 0.001, 0.0, 0.0);
            gains.update(&mut st, &imu(att, Vec3::new(0.5, 0.0, 0.0)), 0.001);
        }
        assert!(
            (st.attitude().roll_rad - 0.2).abs() < 2e-3,
            "{:?}",
            st.attitude()
        );
        // a wrong estimate (0.1 rad off) decays at kp: after 10 s, e^-3
        st.q = AhrsState::from_attitude(Attitude::new(0.3, 0.0, 0.0));
        for _ in 0..10_000 {
            gains.update(
                &mut st,
                &imu(Attitude::new(0.2, 0.0, 0.0), Vec3::zeros()),
                0.001,
            );
        }
        let err = st.attitude().roll_rad - 0.2;
        assert!(err.abs() < 0.1 * 0.08 && err.abs() > 0.0, "{err}");
    }

    #[test]
    fn a_gyro_bias_is_learned_by_the_integral() {
        let gains = AhrsGains::<f64> {
            ki: 0.05,
            ..AhrsGains::default()
        };
        let mut st = AhrsState::default();
        let bias = Vec3::new(0.01, -0.02, 0.0);
        for _ in 0..120_000 {
            gains.update(&mut st, &imu(Attitude::default(), bias), 0.001);
        }
        let a = st.attitude();
        // without the integral the bias would hold roll at bias / kp = 0.033 rad
        assert!(a.roll_rad.abs() < 2e-3 && a.pitch_rad.abs() < 2e-3, "{a:?}");
        assert!((st.integral.x + 0.01).abs() < 2e-3, "{:?}", st.integral);
    }

    #[test]
    fn a_large_specific_force_is_not_trusted() {
        let gains = AhrsGains::<f64>::default();
        let mut st = AhrsState::default();
        gains.update(&mut st, &imu(Attitude::default(), Vec3::zeros()), 0.001);
        // braking at 3 m/s^2: the accelerometer leans 17 deg, its magnitude 4.6 % over 1 g
        // (inside the gate) ... and at 6 m/s^2, 18 % over (outside): not used
        let mut hard = imu(Attitude::default(), Vec3::zeros());
        hard.linear_acceleration_m_s2.x = 6.0;
        // while the filtered reading climbs to it (some 30 ms inside the gate) the estimate
        // moves by at most kp x the lean x that time ...
        for _ in 0..1000 {
            gains.update(&mut st, &hard, 0.001);
        }
        let lean = 6.0_f64.atan2(crate::GRAVITY_M_S2);
        let after = st.attitude().pitch_rad;
        assert!(after.abs() < gains.kp * lean * 0.05, "{after}");
        // ... and once it is there, only by the integral learnt meanwhile (ki x the lean x
        // that time, rad/s)
        for _ in 0..1000 {
            gains.update(&mut st, &hard, 0.001);
        }
        let drift = st.attitude().pitch_rad - after;
        assert!(drift.abs() < gains.ki * lean * 0.05, "{drift}");
    }

    /// Speeding up at 0.4 m/s^2 for 2 s on level ground: the accelerometer leans 2.3 deg, its
    /// magnitude 0.08 % over 1 g. Told the wheels' speed, the estimate stays level; without it,
    /// it leans toward the 2.3 deg at kp.
    #[test]
    fn the_wheels_speeding_up_is_not_taken_for_a_tilt() {
        let gains = AhrsGains::<f64>::default();
        let accel = 0.4;
        let run = |told: bool| {
            let mut st = AhrsState::default();
            let mut r = imu(Attitude::default(), Vec3::zeros());
            gains.update_with_legs(&mut st, &r, 0.001, (0.0, 0.0), 0.0);
            r.linear_acceleration_m_s2.x = accel;
            for k in 1..=2000 {
                let speed = if told {
                    accel * f64::from(k) * 0.001
                } else {
                    0.0
                };
                gains.update_with_legs(&mut st, &r, 0.001, (0.0, 0.0), speed);
            }
            st.attitude().pitch_rad
        };
        let lean = accel / crate::GRAVITY_M_S2;
        let told = run(true);
        assert!(told.abs() < 1e-4 * lean, "{told}");
        let untold = run(false);
        // 2 s at kp 0.1: about 18 % of the way (less the filter's first 50 ms)
        assert!(untold < -0.1 * lean && untold > -0.25 * lean, "{untold}");
    }

    /// Turning left at 1 rad/s and 1 m/s: the centripetal 1 m/s^2 reads as 5.8 deg of roll
    /// (the magnitude 0.5 % over 1 g, inside the gate). The yaw rate times the wheels' speed
    /// takes it out: the roll stays level while the heading turns.
    #[test]
    fn a_turns_centripetal_force_is_not_taken_for_a_roll() {
        let gains = AhrsGains::<f64>::default();
        let (rate, speed) = (1.0, 1.0);
        let mut st = AhrsState::default();
        gains.update_with_legs(
            &mut st,
            &imu(Attitude::default(), Vec3::zeros()),
            0.001,
            (0.0, 0.0),
            speed,
        );
        let mut r = imu(Attitude::default(), Vec3::new(0.0, 0.0, rate));
        r.linear_acceleration_m_s2.y = rate * speed;
        for _ in 0..3000 {
            gains.update_with_legs(&mut st, &r, 0.001, (0.0, 0.0), speed);
        }
        let a = st.attitude();
        assert!(a.roll_rad.abs() < 1e-6 && a.pitch_rad.abs() < 1e-6, "{a:?}");
        assert!((a.yaw_rad - 3.0).abs() < 1e-6, "{a:?}");
        // the plain filter leans (by 4 deg after 3 s: the lean turns with the heading)
        let mut plain = AhrsState::default();
        for _ in 0..3000 {
            gains.update(&mut plain, &r, 0.001);
        }
        let p = plain.attitude();
        assert!(p.roll_rad.hypot(p.pitch_rad) > 0.03, "{p:?}");
    }

    /// Vibration at 100 Hz whose forward part (twice the frequency) is correlated with its
    /// vertical one, 1.5 m/s^2, beyond the gate half the time: the mean reading is level
    /// gravity. A gate on raw readings would keep mostly those of one sign of the forward part
    /// (a lean of about 1.4 deg); the filtered reading keeps the mean, and the estimate stays
    /// within 0.02 deg of level.
    #[test]
    fn vibration_does_not_bias_the_estimate() {
        let gains = AhrsGains::<f64>::default();
        let mut st = AhrsState::default();
        gains.update(&mut st, &imu(Attitude::default(), Vec3::zeros()), 0.001);
        let mut r = imu(Attitude::default(), Vec3::zeros());
        let g = crate::GRAVITY_M_S2;
        let mut worst = 0.0_f64;
        for k in 0..20_000 {
            let s = (core::f64::consts::TAU * 100.0 * f64::from(k) * 1e-4).sin();
            r.linear_acceleration_m_s2 = Vec3::new(0.5 * (s * s - 0.5), 0.0, g + 1.5 * s);
            gains.update(&mut st, &r, 1e-4);
            worst = worst.max(st.attitude().pitch_rad.abs());
        }
        assert!(worst < 0.02_f64.to_radians(), "{}", worst.to_degrees());
    }

    /// An accelerometer bias reads as a tilt; the level calibration learns it against the
    /// legs' tilt and takes it off: after a second standing, the bias is known to rounding, the
    /// estimate is the true tilt and stays there; without it, it holds the biased tilt.
    #[test]
    fn the_level_calibration_learns_the_accelerometer_bias() {
        let tilt = Attitude::new(0.02, 0.03, 0.0);
        let bias = Vec3::new(0.1, -0.05, 0.1);
        let mut reading = imu(tilt, Vec3::zeros());
        reading.linear_acceleration_m_s2 += bias;
        let level = (tilt.roll_rad, tilt.pitch_rad);
        let run = |gains: AhrsGains<f64>| {
            let mut st = AhrsState::default();
            for _ in 0..3000 {
                gains.update_with_legs(&mut st, &reading, 0.001, level, 0.0);
            }
            st
        };
        let calibrated = run(AhrsGains {
            level_calibration_s: 0.5,
            ..AhrsGains::default()
        });
        assert!(
            (calibrated.accel_bias - bias).norm() < 1e-9,
            "{:?}",
            calibrated.accel_bias
        );
        let a = calibrated.attitude();
        assert!(
            (a.roll_rad - 0.02).abs() < 1e-9 && (a.pitch_rad - 0.03).abs() < 1e-9,
            "{a:?}"
        );
        // without the calibration the bias tilts the estimate by about b / g
        let a = run(AhrsGains::default()).attitude();
        let g = crate::GRAVITY_M_S2;
        assert!((a.pitch_rad - 0.03).abs() > 0.5 * bias.x / g, "{a:?}");
        // it ends at its time exactly: the first reading after it is not learnt
        let gains = AhrsGains {
            level_calibration_s: 0.5,
            ..AhrsGains::default()
        };
        let mut st = AhrsState::default();
        // readings that differ (by -1.5 to 1.5 cm/s^2 on x) and average to the bias: the mean
        // of all four, taken once at the end
        for k in 0..4 {
            let mut r = reading;
            r.linear_acceleration_m_s2.x += 0.01 * (f64::from(k) - 1.5);
            gains.update_with_legs(&mut st, &r, 0.125, level, 0.0);
        }
        let learnt = st.accel_bias;
        assert!((learnt - bias).norm() < 1e-9, "{learnt:?}");
        let mut later = reading;
        later.linear_acceleration_m_s2.x += 0.5;
        gains.update_with_legs(&mut st, &later, 0.125, level, 0.0);
        assert_eq!(st.accel_bias, learnt);
    }
}
