//! The attitude from the gyro and the accelerometer (an AHRS): Mahony's complementary filter on
//! the unit quaternion. The gyro's rates are integrated; the accelerometer's direction of
//! gravity pulls the estimate back by a PI on the angle between the two "up"s, but only while
//! the specific force is near 1 g (braking, turns and the terrain's heave tilt it), so it can
//! only correct slowly and the gyro carries every fast motion.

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
    /// The accelerometer is used only while its magnitude is within this fraction of 1 g.
    /// Default 0.1.
    pub gate: T,
    /// Level calibration, s: standing on level ground this long at the start, the AHRS learns
    /// the accelerometer's bias as its mean reading less the gravity that the legs' tilt (the
    /// body against the plane of its wheel centres, the ground taken as level) says it should
    /// read, then starts from the legs' roll and pitch and takes the bias off every reading.
    /// A bias `b` reads as a tilt of about `b / g` that no gravity-referenced filter removes by
    /// itself (0.1 m/s^2: 0.58 deg). 0 (the default): no calibration.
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
}

impl<T: Real> AhrsState<T> {
    /// The attitude of the estimate.
    pub fn attitude(&self) -> Attitude<T> {
        let [w, x, y, z] = self.q;
        let two = T::TWO;
        let roll = (two * (w * x + y * z)).atan2(T::ONE - two * (x * x + y * y));
        let s = (two * (w * y - z * x)).clamp_to(-T::ONE, T::ONE);
        let pitch = s.atan2((T::ONE - s * s).max_of(T::ZERO).sqrt());
        let yaw = (two * (w * z + x * y)).atan2(T::ONE - two * (y * y + z * z));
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
    /// [`AhrsGains::update`] with the body's roll and pitch against the plane of its wheel
    /// centres (`level`, rad; from the encoders), which the level calibration uses while it
    /// runs (`level_calibration_s`); without a calibration, `update` itself.
    pub fn update_with_level(
        &self,
        st: &mut AhrsState<T>,
        imu: &Imu<T>,
        dt: T,
        level: (T, T),
    ) -> Attitude<T> {
        // (the time so far is never negative: a calibration of 0 never runs)
        if !(st.calibration_s < self.level_calibration_s && dt > T::ZERO) {
            return self.update(st, imu, dt);
        }
        self.calibrate(st, imu, dt, level)
    }

    /// One step of the level calibration (out of line: the first seconds only).
    #[cold]
    #[inline(never)]
    fn calibrate(&self, st: &mut AhrsState<T>, imu: &Imu<T>, dt: T, level: (T, T)) -> Attitude<T> {
        let cal = self.level_calibration_s;
        // the gravity a still accelerometer reads at the legs' tilt
        let (sr, cr) = level.0.sin_cos();
        let (sp, cp) = level.1.sin_cos();
        let g = T::from_f64(crate::GRAVITY_M_S2);
        let a = imu.linear_acceleration_m_s2;
        let d = Vec3::new(a.x + g * sp, a.y - g * sr * cp, a.z - g * cr * cp);
        st.calibration_sum += d * dt;
        st.calibration_s += dt;
        let out = self.update(st, imu, dt);
        if st.calibration_s >= cal {
            st.accel_bias = st.calibration_sum / st.calibration_s;
            // from the legs' tilt, the gyro's heading kept
            let yaw = st.attitude().yaw_rad;
            st.q = AhrsState::from_attitude(Attitude::new(level.0, level.1, yaw));
            return st.attitude();
        }
        out
    }

    /// One step from the IMU's gyro and accelerometer (less the bias the level calibration
    /// learnt); returns the new attitude. The first step starts from the accelerometer's roll
    /// and pitch (yaw 0).
    pub fn update(&self, st: &mut AhrsState<T>, imu: &Imu<T>, dt: T) -> Attitude<T> {
        let a = imu.linear_acceleration_m_s2 - st.accel_bias;
        let g = T::from_f64(crate::GRAVITY_M_S2);
        let norm_a = (a.x * a.x + a.y * a.y + a.z * a.z).sqrt();
        if st.q == [T::ZERO; 4] {
            let roll = a.y.atan2(a.z);
            let pitch = (-a.x).atan2((a.y * a.y + a.z * a.z).sqrt());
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

    /// One step written out another way: the estimated up in the body frame is the third row
    /// of the estimate's rotation matrix, the correction the cross product of the measured and
    /// the estimated up (used only inside the gate), the quaternion advanced by the product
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
            let mut st = AhrsState {
                q: q0,
                integral,
                ..AhrsState::default()
            };
            let reading = Imu {
                angular_velocity_rad_s: gyro,
                linear_acceleration_m_s2: accel,
                ..Imu::default()
            };
            gains.update(&mut st, &reading, dt);

            let up = matrix_of(q0)[2];
            let n = (accel.x * accel.x + accel.y * accel.y + accel.z * accel.z).sqrt();
            let m = [accel.x / n, accel.y / n, accel.z / n];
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
        for _ in 0..1000 {
            gains.update(&mut st, &hard, 0.001);
        }
        assert!(st.attitude().pitch_rad.abs() < 1e-9, "{:?}", st.attitude());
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
                gains.update_with_level(&mut st, &reading, 0.001, level);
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
            gains.update_with_level(&mut st, &r, 0.125, level);
        }
        let learnt = st.accel_bias;
        assert!((learnt - bias).norm() < 1e-9, "{learnt:?}");
        let mut later = reading;
        later.linear_acceleration_m_s2.x += 0.5;
        gains.update_with_level(&mut st, &later, 0.125, level);
        assert_eq!(st.accel_bias, learnt);
    }
}
