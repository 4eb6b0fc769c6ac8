//! Skid steering: the left and right wheels' speed difference that turns the body at the set
//! yaw rate, a feed-forward plus a PI on the gyro's yaw rate (skid steering always slips, so
//! the rolling difference alone turns the body too slowly).

use crate::{Setpoint, SteeringGains};
use wlv_kin::{Attitude, Real, Tilt, Vec3};

/// The body's yaw rate about the world's z from the gyro (body-frame rates) and the attitude:
/// `(sin roll w_y + cos roll w_z) / cos pitch` (the ZYX Euler rates).
#[inline]
pub fn world_yaw_rate<T: Real>(attitude: &Attitude<T>, body_rate_rad_s: &Vec3<T>) -> T {
    world_yaw_rate_tilted(&attitude.tilt(), body_rate_rad_s)
}

/// [`world_yaw_rate`] from the attitude's sines and cosines, computed once for the step.
#[inline]
pub fn world_yaw_rate_tilted<T: Real>(tilt: &Tilt<T>, body_rate_rad_s: &Vec3<T>) -> T {
    let (s, c) = (tilt.sin_roll, tilt.cos_roll);
    let cp = tilt.cos_pitch;
    // |pitch| is far below 90 deg while driving; the floor keeps the division finite
    let cp = if cp.abs() < T::from_f64(0.1) {
        T::from_f64(0.1)
    } else {
        cp
    };
    (s * body_rate_rad_s.y + c * body_rate_rad_s.z) / cp
}

impl<T: Real> SteeringGains<T> {
    /// The ground-speed difference each side's wheels get, m/s: the right side `+d`, the left
    /// `-d` (turning left is positive yaw). `half_track_m` is the wheels' distance from the
    /// centre plane. `d = feed-forward + kp e + g I`, `e` the set yaw rate less the measured.
    ///
    /// `wheelbase_share` is the wheels' half wheelbase now over the hips' (below 1 while the
    /// legs pull the wheels in): the slip part of the feed-forward, `a^2 / b^2`, scales with
    /// its square, and so does the integral's output: `g` is the feed-forward's factor
    /// `1 + (feedforward - 1) share^2` over its value at full wheelbase. The integral `I` holds
    /// the slip the feed-forward does not model, in full-wheelbase terms, so that when the
    /// inset shortens the wheelbase (and the skid's resistance falls) what it learnt falls with
    /// it instead of overshooting the turn.
    ///
    /// The integral is frozen while `saturated` (a wheel motor at its torque-speed line: more
    /// difference would not turn faster) and while the difference is at its
    /// `max_differential_m_s` clamp and the error pushes it further; it is held within the
    /// clamp. Without `yaw_control` the difference and the integral are zero.
    #[inline]
    #[allow(clippy::too_many_arguments)]
    pub fn differential(
        &self,
        integral_m_s: &mut T,
        sp: &Setpoint<T>,
        yaw_rate_rad_s: T,
        half_track_m: T,
        wheelbase_share: T,
        saturated: bool,
        dt: T,
    ) -> T {
        if !sp.yaw_control {
            *integral_m_s = T::ZERO;
            return T::ZERO;
        }
        let limit = self.max_differential_m_s;
        let error = sp.yaw_rate_rad_s - yaw_rate_rad_s;
        let slip = (self.feedforward - T::ONE) * wheelbase_share * wheelbase_share;
        let feedforward = (T::ONE + slip) * half_track_m * sp.yaw_rate_rad_s;
        // the factor over its value at full wheelbase (`feedforward` itself)
        let scale = if self.feedforward > T::ZERO {
            (T::ONE + slip) / self.feedforward
        } else {
            T::ONE
        };
        let proportional = feedforward + self.kp_m_s_per_rad_s * error;
        let out = proportional + *integral_m_s * scale;
        let deeper = (out >= limit && error > T::ZERO) || (out <= -limit && error < T::ZERO);
        // (scale > 0: 1 + slip >= min(feedforward, 1) for any share in 0..1)
        if !saturated && !deeper {
            *integral_m_s =
                (*integral_m_s + self.ki_m_s_per_rad * error * dt / scale).clamp_to(-limit, limit);
        }
        (proportional + *integral_m_s * scale).clamp_to(-limit, limit)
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
        let mut i = 0.0;
        // asked 1 rad/s, turning at 0.6: 1.5 * 0.2 * 1 + 0.5 * 0.4 + 2 * 0.4 * 0.01
        let d = g.differential(&mut i, &turning(1.0), 0.6, 0.2, 1.0, false, 0.01);
        assert!((i - 0.008).abs() < 1e-12);
        assert!((d - (0.3 + 0.2 + 0.008)).abs() < 1e-12);
        let d = g.differential(&mut i, &turning(1.0), 0.6, 0.2, 1.0, true, 0.01);
        assert!((i - 0.008).abs() < 1e-12);
        assert!((d - 0.508).abs() < 1e-12);
        // the wheels pulled in to half the wheelbase: a quarter of the slip part
        let mut j = 0.0;
        let d = g.differential(&mut j, &turning(1.0), 1.0, 0.2, 0.5, false, 0.01);
        assert!((d - (1.0 + 0.5 * 0.25) * 0.2).abs() < 1e-12, "{d}");
        // held within the limit, and the integral not driven further into it
        let mut i = 0.0;
        assert_eq!(
            g.differential(&mut i, &turning(10.0), 0.0, 0.2, 1.0, false, 1.0),
            1.0
        );
        assert_eq!(i, 0.0);
        // at the limit, an error the other way still integrates (within the limit)
        g.differential(&mut i, &turning(10.0), 12.0, 0.2, 1.0, false, 1.0);
        assert_eq!(i, -1.0);
        // turning right is the other sign
        let mut i = 0.0;
        assert!(g.differential(&mut i, &turning(-1.0), 0.0, 0.2, 1.0, false, 0.01) < 0.0);
    }

    /// The wheels pulled in to half the wheelbase: the feed-forward's factor is
    /// `1 + 0.5 * 0.25` = 1.125 of its 1.5 at full wheelbase, and the integral's output is
    /// scaled by the same 0.75 (what it learnt at full wheelbase falls with the resistance);
    /// it integrates by `ki e dt / 0.75`, so that its output's rate is the plain `ki e`.
    #[test]
    fn the_integral_scales_with_the_wheelbase() {
        let g = gains();
        let mut i = 0.3;
        let d = g.differential(&mut i, &turning(1.0), 1.0, 0.2, 0.5, true, 0.01);
        assert!((d - (1.125 * 0.2 + 0.3 * 0.75)).abs() < 1e-12, "{d}");
        g.differential(&mut i, &turning(1.0), 0.9, 0.2, 0.5, false, 0.01);
        assert!((i - (0.3 + 2.0 * 0.1 * 0.01 / 0.75)).abs() < 1e-12, "{i}");
        // the clamp is judged on the scaled output: 0.225 + 0.1 + 0.7 * 0.75 = 0.85 integrates
        // (0.7 / 0.75 would put it beyond the clamp)
        let mut i = 0.7;
        g.differential(&mut i, &turning(1.0), 0.8, 0.2, 0.5, false, 0.01);
        assert!((i - (0.7 + 2.0 * 0.2 * 0.01 / 0.75)).abs() < 1e-12, "{i}");
        // without a feed-forward the integral is not scaled
        let plain = SteeringGains {
            feedforward: 0.0,
            ..g
        };
        let mut i = 0.3;
        let d = plain.differential(&mut i, &turning(1.0), 1.0, 0.2, 0.5, true, 0.01);
        assert!((d - ((1.0 - 0.25) * 0.2 + 0.3)).abs() < 1e-12, "{d}");
    }

    /// The integral is frozen only while the difference is at its clamp and the error pushes
    /// further: at the clamp (because of what the integral holds) it stays; within the clamp
    /// it follows either sign of the error; at the negative clamp, likewise mirrored.
    #[test]
    fn the_integral_stops_only_at_the_clamp_pushed_further() {
        let g = gains();
        // 1.5 * 0.2 * 1 + 0.5 * 0.2 = 0.4, with the integral's 0.9: 1.3, beyond the 1.0 clamp
        let mut i = 0.9;
        assert_eq!(
            g.differential(&mut i, &turning(1.0), 0.8, 0.2, 1.0, false, 0.01),
            1.0
        );
        assert_eq!(i, 0.9);
        // within the clamp, turning too fast: the integral falls
        let mut i = 0.1;
        g.differential(&mut i, &turning(1.0), 1.2, 0.2, 1.0, false, 0.01);
        assert!((i - (0.1 - 2.0 * 0.2 * 0.01)).abs() < 1e-12, "{i}");
        // at the negative clamp turning right too slowly: frozen; the other way: it integrates
        let mut i = 0.0;
        assert_eq!(
            g.differential(&mut i, &turning(-10.0), 0.0, 0.2, 1.0, false, 0.01),
            -1.0
        );
        assert_eq!(i, 0.0);
        g.differential(&mut i, &turning(-10.0), -12.0, 0.2, 1.0, false, 0.01);
        assert!((i - 2.0 * 2.0 * 0.01).abs() < 1e-12, "{i}");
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
        let mut i = 0.3;
        let sp = Setpoint {
            yaw_control: false,
            ..turning(1.0)
        };
        assert_eq!(g.differential(&mut i, &sp, 0.0, 0.2, 1.0, false, 0.01), 0.0);
        assert_eq!(i, 0.0);
    }
}
