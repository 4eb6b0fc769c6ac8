//! Motor limits: peak torque, and torque falling linearly to zero at the no-load speed.

use wlv_kin::Real;

/// The ratings of one kind of motor (Table 2-1).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(deny_unknown_fields))]
pub struct MotorLimits<T> {
    /// Peak torque, N m.
    pub peak_torque_nm: T,
    /// Continuous torque, N m (<= peak).
    pub continuous_torque_nm: T,
    /// No-load speed, rad/s: the motor can push no torque in the direction of motion there.
    pub no_load_speed_rad_s: T,
}

/// rpm to rad/s.
fn rpm<T: Real>(v: f64) -> T {
    T::from_f64(v * core::f64::consts::TAU / 60.0)
}

impl<T: Real> MotorLimits<T> {
    /// The hip and knee motors: 150 N m peak, 50 N m continuous, 250 rpm.
    pub fn thesis_joint() -> Self {
        Self {
            peak_torque_nm: T::from_f64(150.0),
            continuous_torque_nm: T::from_f64(50.0),
            no_load_speed_rad_s: rpm(250.0),
        }
    }
    /// The wheel motors: 27 N m peak, 9 N m continuous, 1000 rpm.
    pub fn thesis_wheel() -> Self {
        Self {
            peak_torque_nm: T::from_f64(27.0),
            continuous_torque_nm: T::from_f64(9.0),
            no_load_speed_rad_s: rpm(1000.0),
        }
    }

    /// The largest torque the motor can give in the direction of `sign_of` while turning at
    /// `speed_rad_s`: the peak, falling linearly to zero at the no-load speed when torque and
    /// speed have the same sign (motoring); the full peak when they oppose (braking).
    pub fn available(&self, torque_sign_positive: bool, speed_rad_s: T) -> T {
        let motoring_speed = if torque_sign_positive {
            speed_rad_s
        } else {
            -speed_rad_s
        };
        if motoring_speed <= T::ZERO {
            return self.peak_torque_nm;
        }
        let fraction = (T::ONE - motoring_speed / self.no_load_speed_rad_s).max_of(T::ZERO);
        self.peak_torque_nm * fraction
    }

    /// `torque_nm` cut to what the motor can give at `speed_rad_s`. Returns the torque and
    /// whether it was cut, and whether the torque-speed line (not the peak) did it.
    ///
    /// ```
    /// use wlv_ctrl::MotorLimits;
    /// let m = MotorLimits::<f64>::thesis_joint();
    /// assert_eq!(m.limit(200.0, 0.0).0, 150.0);
    /// // At half the no-load speed, half the peak in the direction of motion ...
    /// let half = m.no_load_speed_rad_s / 2.0;
    /// assert!((m.limit(200.0, half).0 - 75.0).abs() < 1e-9);
    /// // ... and the full peak against it.
    /// assert_eq!(m.limit(-200.0, half).0, -150.0);
    /// ```
    pub fn limit(&self, torque_nm: T, speed_rad_s: T) -> (T, bool, bool) {
        let positive = torque_nm >= T::ZERO;
        let available = self.available(positive, speed_rad_s);
        let magnitude = torque_nm.abs();
        if magnitude <= available {
            return (torque_nm, false, false);
        }
        let by_speed = magnitude <= self.peak_torque_nm;
        let cut = if positive { available } else { -available };
        (cut, true, by_speed)
    }
}
