//! Motor limits: peak torque, and torque falling linearly to zero at the no-load speed.

use crate::io::{motor_index, LegTorques, Status};
use wlv_kin::{LegId, Real};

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

/// A leg's (torque, speed) pairs (hip, knee, wheel) cut by their motors. Each cut sets
/// the joint's bit in `status` (`torque_limited`, and `speed_limited` when the torque-speed
/// line did it); time above the continuous torque accumulates in `over_continuous_s`.
#[inline]
pub(crate) fn limit_leg<T: Real>(
    joint_motor: &MotorLimits<T>,
    wheel_motor: &MotorLimits<T>,
    leg: LegId,
    torque_and_speed: [(T, T); 3],
    status: &mut Status<T>,
    over_continuous_s: &mut [T; 12],
    dt: T,
) -> LegTorques<T> {
    let mut limited = [T::ZERO; 3];
    for (j, (torque, speed)) in torque_and_speed.into_iter().enumerate() {
        let motor = if j == 2 { wheel_motor } else { joint_motor };
        let (t, cut, by_speed) = motor.limit(torque, speed);
        let bit = 1u16 << motor_index(leg, j);
        if cut {
            status.torque_limited |= bit;
        }
        if by_speed {
            status.speed_limited |= bit;
        }
        if let (Some(slot), Some(total)) = (
            limited.get_mut(j),
            over_continuous_s.get_mut(motor_index(leg, j)),
        ) {
            *slot = t;
            if t.abs() > motor.continuous_torque_nm {
                *total += dt;
            }
        }
    }
    let [hip_nm, knee_nm, wheel_nm] = limited;
    LegTorques {
        hip_nm,
        knee_nm,
        wheel_nm,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_leg_is_cut_joint_by_joint_and_flagged() {
        let (j, w) = (
            MotorLimits::<f64>::thesis_joint(),
            MotorLimits::<f64>::thesis_wheel(),
        );
        let mut status = Status::default();
        let mut over = [0.0; 12];
        let half = j.no_load_speed_rad_s / 2.0;
        let out = limit_leg(
            &j,
            &w,
            LegId::RearLeft,
            [(200.0, 0.0), (60.0, half), (-30.0, 0.0)],
            &mut status,
            &mut over,
            0.001,
        );
        // hip: the 150 N m peak; knee: 60 is under the 75 N m left at half the no-load speed
        // but over the 50 continuous; wheel: the 27 N m peak
        assert_eq!(
            (out.hip_nm, out.knee_nm, out.wheel_nm),
            (150.0, 60.0, -27.0)
        );
        let (hip, knee, wheel) = (
            motor_index(LegId::RearLeft, 0),
            motor_index(LegId::RearLeft, 1),
            motor_index(LegId::RearLeft, 2),
        );
        assert_eq!(status.torque_limited, (1 << hip) | (1 << wheel));
        assert_eq!(status.speed_limited, 0);
        assert_eq!((over[hip], over[knee], over[wheel]), (0.001, 0.001, 0.001));
        let other: f64 = over.iter().sum::<f64>() - 0.003;
        assert!(other.abs() < 1e-15);
        // at three quarters of the no-load speed the knee has 37.5 N m left: 60 is cut by the
        // torque-speed line, not by the peak
        let mut status = Status::default();
        let out = limit_leg(
            &j,
            &w,
            LegId::FrontLeft,
            [(0.0, 0.0), (60.0, 0.75 * j.no_load_speed_rad_s), (0.0, 0.0)],
            &mut status,
            &mut over,
            0.001,
        );
        assert!((out.knee_nm - 37.5).abs() < 1e-9, "{}", out.knee_nm);
        let bit = 1 << motor_index(LegId::FrontLeft, 1);
        assert_eq!((status.torque_limited, status.speed_limited), (bit, bit));
    }
}
