//! Skid steering: the left and right wheels' speed difference that turns the body at the set
//! yaw rate, a feed-forward plus a PI on the gyro's yaw rate (skid steering always slips, so
//! the rolling difference alone turns the body too slowly).

use crate::{Setpoint, SteeringGains};
use wlv_kin::{Attitude, Real, Vec3};

/// The body's yaw rate about the world's z from the gyro (body-frame rates) and the attitude:
/// `(sin roll w_y + cos roll w_z) / cos pitch` (the ZYX Euler rates).
#[inline]
pub fn world_yaw_rate<T: Real>(attitude: &Attitude<T>, body_rate_rad_s: &Vec3<T>) -> T {
    let (s, c) = attitude.roll_rad.sin_cos();
    let cp = attitude.pitch_rad.cos();
    // |pitch| is far below 90 deg while driving; the floor keeps the division finite
    let cp = if cp.abs() < T::from_f64(0.1) {
        T::from_f64(0.1)
    } else {
        cp
    };
    (s * body_rate_rad_s.y + c * body_rate_rad_s.z) / cp
}

/// The yaw-rate loop's reference model, s: the PI corrects the error against the set rate
/// filtered to first order over this time, while the feed-forward takes the set rate itself.
/// A step of the set rate then asks the PI for no more than the plant can follow, and its
/// integral does not wind up while the turn gets going (a step of 30 deg/s at 0.5 m/s overshot
/// to 49 deg/s without it; docs/steering.md).
pub const YAW_REFERENCE_TIME_S: f64 = 0.15;

impl<T: Real> SteeringGains<T> {
    /// The ground-speed difference each side's wheels get, m/s: the right side `+d`, the left
    /// `-d` (turning left is positive yaw). `half_track_m` is the wheels' distance from the
    /// centre plane. `*reference_rad_s` follows the set rate ([`YAW_REFERENCE_TIME_S`]); the PI
    /// acts on it less the measured rate. The integral is frozen while `saturated` (a wheel
    /// motor at its torque-speed line: more difference would not turn faster) and held within
    /// `max_differential_m_s`; without `yaw_control` the difference, the integral and the
    /// reference are zero.
    ///
    /// `wheelbase_share` is the wheels' half wheelbase now over the hips' (below 1 while the
    /// legs pull the wheels in): the slip part of the feed-forward, `a^2 / b^2`, scales with
    /// its square.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn differential(
        &self,
        integral_m_s: &mut T,
        reference_rad_s: &mut T,
        sp: &Setpoint<T>,
        yaw_rate_rad_s: T,
        half_track_m: T,
        wheelbase_share: T,
        saturated: bool,
        dt: T,
    ) -> T {
        if !sp.yaw_control {
            *integral_m_s = T::ZERO;
            *reference_rad_s = T::ZERO;
            return T::ZERO;
        }
        let follow = (dt / T::from_f64(YAW_REFERENCE_TIME_S)).clamp_to(T::ZERO, T::ONE);
        *reference_rad_s += (sp.yaw_rate_rad_s - *reference_rad_s) * follow;
        let limit = self.max_differential_m_s;
        let error = *reference_rad_s - yaw_rate_rad_s;
        if !saturated {
            *integral_m_s =
                (*integral_m_s + self.ki_m_s_per_rad * error * dt).clamp_to(-limit, limit);
        }
        let slip = (self.feedforward - T::ONE) * wheelbase_share * wheelbase_share;
        let feedforward = (T::ONE + slip) * half_track_m * sp.yaw_rate_rad_s;
        (feedforward + self.kp_m_s_per_rad_s * error + *integral_m_s).clamp_to(-limit, limit)
    }

    /// The wheels' inset towards the body's middle, m, moved from `*inset_m` towards
    /// `turn_inset_m * min(1, |yaw rate asked| / inset_full_rate_rad_s)` at `inset_rate_m_s`
    /// (towards zero without yaw control).
    #[inline]
    pub fn inset(&self, inset_m: &mut T, sp: &Setpoint<T>, dt: T) -> T {
        let share = if sp.yaw_control && self.inset_full_rate_rad_s > T::ZERO {
            (sp.yaw_rate_rad_s.abs() / self.inset_full_rate_rad_s).clamp_to(T::ZERO, T::ONE)
        } else {
            T::ZERO
        };
        let step = self.inset_rate_m_s * dt;
        let want = self.turn_inset_m * share;
        *inset_m = want.clamp_to(*inset_m - step, *inset_m + step);
        *inset_m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gains() -> SteeringGains<f64> {
        SteeringGains {
            kp_m_s_per_rad_s: 0.5,
            ki_m_s_per_rad: 2.0,
            feedforward: 1.5,
            max_differential_m_s: 1.0,
            turn_inset_m: 0.1,
            inset_full_rate_rad_s: 0.5,
            inset_rate_m_s: 0.2,
        }
    }

    fn turning(rate: f64) -> Setpoint<f64> {
        Setpoint {
            yaw_rate_rad_s: rate,
            yaw_control: true,
            ..Setpoint::standing(0.335)
        }
    }

    #[test]
    fn the_yaw_rate_is_the_euler_rate_about_world_z() {
        let level = Attitude::new(0.0, 0.0, 1.0);
        assert_eq!(world_yaw_rate(&level, &Vec3::new(0.3, 0.2, 0.5)), 0.5);
        // rolled 90 deg, the body's y axis is the world's z
        let rolled = Attitude::new(core::f64::consts::FRAC_PI_2, 0.0, 0.0);
        assert!((world_yaw_rate(&rolled, &Vec3::new(0.0, 0.7, 0.0)) - 0.7).abs() < 1e-12);
        // pitched 60 deg: a body z rate of 0.5 is a yaw rate of 1
        let pitched = Attitude::new(0.0, 60f64.to_radians(), 0.0);
        assert!((world_yaw_rate(&pitched, &Vec3::new(0.0, 0.0, 0.5)) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn feed_forward_plus_pi_and_the_integral_frozen_when_saturated() {
        let g = gains();
        // the reference already at the set rate
        let (mut i, mut r) = (0.0, 1.0);
        // asked 1 rad/s, turning at 0.6: 1.5 * 0.2 * 1 + 0.5 * 0.4 + 2 * 0.4 * 0.01
        let d = g.differential(&mut i, &mut r, &turning(1.0), 0.6, 0.2, 1.0, false, 0.01);
        assert!((i - 0.008).abs() < 1e-12);
        assert!((d - (0.3 + 0.2 + 0.008)).abs() < 1e-12);
        let d = g.differential(&mut i, &mut r, &turning(1.0), 0.6, 0.2, 1.0, true, 0.01);
        assert!((i - 0.008).abs() < 1e-12);
        assert!((d - 0.508).abs() < 1e-12);
        // the wheels pulled in to half the wheelbase: a quarter of the slip part
        let mut j = 0.0;
        let d = g.differential(&mut j, &mut r, &turning(1.0), 1.0, 0.2, 0.5, false, 0.01);
        assert!((d - (1.0 + 0.5 * 0.25) * 0.2).abs() < 1e-12, "{d}");
        // held within the limit
        let (mut i, mut r) = (0.0, 10.0);
        assert_eq!(
            g.differential(&mut i, &mut r, &turning(10.0), 0.0, 0.2, 1.0, false, 1.0),
            1.0
        );
        assert_eq!(i, 1.0);
        // turning right is the other sign
        let (mut i, mut r) = (0.0, -1.0);
        assert!(g.differential(&mut i, &mut r, &turning(-1.0), 0.0, 0.2, 1.0, false, 0.01) < 0.0);
    }

    /// A step of the set rate: the feed-forward takes it at once, the PI the reference, which
    /// follows to first order over `YAW_REFERENCE_TIME_S` (63 % in one time constant).
    #[test]
    fn the_pi_follows_a_reference_model_of_the_set_rate() {
        let g = gains();
        let (mut i, mut r) = (0.0, 0.0);
        let dt = 0.001;
        let d = g.differential(&mut i, &mut r, &turning(1.0), 0.0, 0.2, 1.0, false, dt);
        let first = dt / YAW_REFERENCE_TIME_S;
        assert!((r - first).abs() < 1e-12, "{r}");
        assert!(
            (d - (0.3 + 0.5 * first + 2.0 * first * dt)).abs() < 1e-12,
            "{d}"
        );
        let steps = (YAW_REFERENCE_TIME_S / dt).round() as usize - 1;
        for _ in 0..steps {
            g.differential(&mut i, &mut r, &turning(1.0), 0.0, 0.2, 1.0, true, dt);
        }
        assert!((r - (1.0 - (-1.0f64).exp())).abs() < 2e-3, "{r}");
        // a step longer than the time constant takes the set rate at once
        g.differential(&mut i, &mut r, &turning(-0.5), 0.0, 0.2, 1.0, true, 1.0);
        assert_eq!(r, -0.5);
    }

    #[test]
    fn the_inset_follows_the_asked_rate_at_its_rate_limit() {
        let g = gains();
        let mut inset = 0.0;
        // half the full rate: half the inset, reached at 0.2 m/s
        assert!((g.inset(&mut inset, &turning(0.25), 0.1) - 0.02).abs() < 1e-12);
        for _ in 0..10 {
            g.inset(&mut inset, &turning(-0.25), 0.1);
        }
        assert!((inset - 0.05).abs() < 1e-12);
        // above the full rate: all of it
        for _ in 0..10 {
            g.inset(&mut inset, &turning(2.0), 0.1);
        }
        assert!((inset - 0.1).abs() < 1e-12);
        // without yaw control it goes back, at the same rate
        let straight = Setpoint {
            yaw_control: false,
            ..turning(1.0)
        };
        assert!((g.inset(&mut inset, &straight, 0.1) - 0.08).abs() < 1e-12);
    }

    #[test]
    fn without_yaw_control_there_is_no_difference_and_no_memory() {
        let g = gains();
        let (mut i, mut r) = (0.3, 0.4);
        let sp = Setpoint {
            yaw_control: false,
            ..turning(1.0)
        };
        assert_eq!(
            g.differential(&mut i, &mut r, &sp, 0.0, 0.2, 1.0, false, 0.01),
            0.0
        );
        assert_eq!((i, r), (0.0, 0.0));
    }
}
