//! The wheels: the speed set point, rate-limited when asked, and a PI per wheel.

use crate::WheelGains;
use wlv_kin::Real;

impl<T: Real> WheelGains<T> {
    /// The speed the wheels aim at this step: `asked` itself, or with `max_accel_rad_s2` set,
    /// `target` moved toward it by at most that times `dt`.
    #[inline]
    pub fn target(&self, target: &mut T, asked: T, dt: T) -> T {
        if self.max_accel_rad_s2 > T::ZERO {
            let step = self.max_accel_rad_s2 * dt;
            *target += (asked - *target).clamp_to(-step, step);
            *target
        } else {
            asked
        }
    }

    /// The PI on one wheel's speed error: `kp e + integral`, the integral held within
    /// `peak_nm` (the motor's peak) so it cannot wind up past what the motor gives.
    #[inline]
    pub fn torque(&self, integral: &mut T, error_rad_s: T, peak_nm: T, dt: T) -> T {
        *integral = (*integral + self.ki_nm_per_rad * error_rad_s * dt).clamp_to(-peak_nm, peak_nm);
        self.kp_nm_s_per_rad * error_rad_s + *integral
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains(max_accel: f64) -> WheelGains<f64> {
        WheelGains {
            kp_nm_s_per_rad: 8.0,
            ki_nm_per_rad: 40.0,
            max_accel_rad_s2: max_accel,
        }
    }

    #[test]
    fn the_rate_limit_moves_the_target_by_at_most_a_step() {
        let mut t = 0.0;
        assert_eq!(gains(0.0).target(&mut t, 5.0, 0.001), 5.0);
        assert_eq!(t, 0.0);
        let g = gains(100.0);
        assert!((g.target(&mut t, 5.0, 0.001) - 0.1).abs() < 1e-12);
        assert!((g.target(&mut t, 0.15, 0.001) - 0.15).abs() < 1e-12);
    }

    #[test]
    fn the_integral_is_held_within_the_peak() {
        let g = gains(0.0);
        let mut i = 0.0;
        // 8 * 2 + 40 * 2 * 0.001 = 16.08
        assert!((g.torque(&mut i, 2.0, 27.0, 0.001) - 16.08).abs() < 1e-12);
        let mut i = 26.99;
        let t = g.torque(&mut i, 2.0, 27.0, 1.0);
        assert_eq!(i, 27.0);
        assert!((t - 43.0).abs() < 1e-12);
    }
}
