//! The body's vertical state (height and vertical speed of the centre of mass) as the robot
//! can know it: from the accelerometer and the legs' encoders, no external velocity.
//!
//! A third-order complementary filter. The accelerometer's vertical specific force, rotated
//! into a level frame by the IMU's attitude, minus gravity, is integrated twice: right at high
//! frequency, drifting at low frequency. The legs give the centre of mass's height above the
//! plane through the wheel centres: right at low frequency (the mean of the ground), wrong at
//! high frequency (it moves with every bump). With `e = h_legs - h`,
//!
//! ```text
//! h' = v + k1 e
//! v' = a_z - b + k2 e
//! b' = -k3 e
//! ```
//!
//! so that `h = ((k1 s^2 + k2 s + k3) h_legs + s a_z) / (s^3 + k1 s^2 + k2 s + k3)`: the legs
//! below the crossover, the accelerometer above it, and a constant accelerometer bias `b` is
//! learnt instead of shifting the height or the velocity. The poles are a pair at the crossover
//! `wc` (damping `zeta`) and a slower real one at the bias crossover `wb`:
//! `(s^2 + 2 zeta wc s + wc^2)(s + wb)`. Above the crossover the legs still leak in by about
//! `(2 zeta wc + wb) / w`: the estimate follows a fifth of a bump at five times `wc`.

use crate::io::Imu;
use wlv_kin::{Mat3, Real};

/// Where the controller takes the body's world height and vertical speed from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum VerticalSource {
    /// The IMU's `height_m` / `velocity_m_s` fields, from an external estimator (motion
    /// capture, visual-inertial odometry). The simulation fills them from its ground truth, so
    /// a run with this source is flagged as using ground truth. Without them: the velocity
    /// integrated, or the legs' height. The thesis's assumption; the default. (`"imu"` in
    /// older scenario files.)
    #[default]
    #[cfg_attr(feature = "serde", serde(alias = "imu"))]
    Truth,
    /// The complementary filter of this module: accelerometer and legs only.
    Inertial,
}

/// Settings of the vertical estimator.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
#[cfg_attr(
    feature = "serde",
    serde(bound(
        serialize = "T: serde::Serialize",
        deserialize = "T: Real + serde::Deserialize<'de>"
    ))
)]
pub struct VerticalEstimator<T> {
    /// Where the vertical state comes from. Default [`VerticalSource::Truth`].
    pub source: VerticalSource,
    /// Crossover frequency between legs and accelerometer, Hz. Default 0.3: well below the
    /// sinewave terrains' 2.5 Hz at 1 m/s (a fifth of the waves leaks in), fast enough to
    /// follow a slope's start within a few seconds.
    pub crossover_hz: T,
    /// Damping ratio of the crossover's pole pair. Default 0.7.
    pub damping: T,
    /// Crossover of the accelerometer-bias estimate, Hz (below `crossover_hz`). Default 0.05.
    pub bias_crossover_hz: T,
}

impl<T: Real> Default for VerticalEstimator<T> {
    fn default() -> Self {
        Self {
            source: VerticalSource::Truth,
            crossover_hz: T::from_f64(0.3),
            damping: T::from_f64(0.7),
            bias_crossover_hz: T::from_f64(0.05),
        }
    }
}

/// The estimator's state.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct VerticalState<T> {
    /// Height of the centre of mass, m.
    pub height_m: T,
    /// Vertical speed of the centre of mass, m/s, up positive.
    pub velocity_m_s: T,
    /// Accelerometer bias (vertical, level frame), m/s^2.
    pub accel_bias_m_s2: T,
    /// Whether the state has been initialised (from the legs, at rest).
    pub started: bool,
}

/// Standard gravity, m/s^2 (what an accelerometer at rest reads).
pub const GRAVITY_M_S2: f64 = 9.80665;

impl<T: Real> VerticalEstimator<T> {
    /// One step of the filter. `vertical_specific_force_m_s2`: the accelerometer's reading
    /// rotated into a level frame, its z component (about +9.81 at rest); `leg_height_m`: the
    /// centre of mass's height above the ground from the encoders; `dt_s` > 0.
    pub fn update(
        &self,
        state: &mut VerticalState<T>,
        vertical_specific_force_m_s2: T,
        leg_height_m: T,
        dt_s: T,
    ) -> VerticalState<T> {
        if !state.started {
            *state = VerticalState {
                height_m: leg_height_m,
                started: true,
                ..VerticalState::default()
            };
            return *state;
        }
        let two_pi = T::from_f64(2.0 * core::f64::consts::PI);
        let (wc, wb) = (two_pi * self.crossover_hz, two_pi * self.bias_crossover_hz);
        let zeta2 = T::from_f64(2.0) * self.damping;
        // (s^2 + 2 zeta wc s + wc^2)(s + wb) = s^3 + k1 s^2 + k2 s + k3
        let k1 = zeta2 * wc + wb;
        let k2 = wc * wc + zeta2 * wc * wb;
        let k3 = wc * wc * wb;
        let error = leg_height_m - state.height_m;
        let accel = vertical_specific_force_m_s2 - T::from_f64(GRAVITY_M_S2);
        // the height with the previous velocity, then the velocity with this reading: the
        // double integral's discrete form T^2 z / (z - 1)^2 is then in phase with the reading
        state.height_m += (state.velocity_m_s + k1 * error) * dt_s;
        state.accel_bias_m_s2 -= k3 * error * dt_s;
        state.velocity_m_s += (accel - state.accel_bias_m_s2 + k2 * error) * dt_s;
        *state
    }
}

impl<T: Real> VerticalEstimator<T> {
    /// The vertical state from this step's readings, by the configured source: the IMU's own
    /// estimate (its height, or its vertical velocity integrated from the legs' height at the
    /// first step, which assumes flat ground there), or the complementary filter of
    /// [`VerticalEstimator::update`] on the accelerometer levelled by `level_from_body`.
    /// `leg_height_m` is the centre of mass's height above the ground from the encoders.
    #[inline]
    pub fn estimate(
        &self,
        state: &mut VerticalState<T>,
        imu: &Imu<T>,
        level_from_body: &Mat3<T>,
        leg_height_m: T,
        dt_s: T,
    ) -> VerticalState<T> {
        match self.source {
            VerticalSource::Truth => {
                state.velocity_m_s = if imu.has_velocity {
                    imu.velocity_m_s.z
                } else {
                    T::ZERO
                };
                state.height_m = if imu.has_height {
                    imu.height_m
                } else if state.started && imu.has_velocity {
                    state.height_m + state.velocity_m_s * dt_s
                } else {
                    leg_height_m
                };
                state.started = true;
                *state
            }
            VerticalSource::Inertial => {
                let f = (*level_from_body * imu.linear_acceleration_m_s2).z;
                self.update(state, f, leg_height_m, dt_s)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;
    use core::f64::consts::PI;

    fn inertial() -> VerticalEstimator<f64> {
        VerticalEstimator {
            source: VerticalSource::Inertial,
            ..VerticalEstimator::default()
        }
    }

    /// The first step starts at the legs' height, at rest, with no bias; the second moves.
    #[test]
    fn it_starts_at_the_legs_height() {
        let e = inertial();
        let mut st = VerticalState::default();
        let first = e.update(&mut st, GRAVITY_M_S2 + 1.0, 0.4, 0.001);
        assert!(first.started);
        assert_eq!(
            (first.height_m, first.velocity_m_s, first.accel_bias_m_s2),
            (0.4, 0.0, 0.0)
        );
        // then 1 m/s^2 up for one step: the speed gains 1 mm/s, the height none yet
        let second = e.update(&mut st, GRAVITY_M_S2 + 1.0, 0.4, 0.001);
        assert!(
            (second.velocity_m_s - 0.001).abs() < 1e-12,
            "{}",
            second.velocity_m_s
        );
        assert_eq!(second.height_m, 0.4);
    }

    /// Runs the filter on `inputs(t) = (specific force, leg height)` at 1 kHz for `seconds`;
    /// returns the last state and the largest |height - truth(t)| after `settle_s`.
    fn run(
        seconds: f64,
        settle_s: f64,
        inputs: impl Fn(f64) -> (f64, f64),
        truth: impl Fn(f64) -> f64,
    ) -> (VerticalState<f64>, f64) {
        let est = inertial();
        let mut st = VerticalState::default();
        let mut worst: f64 = 0.0;
        let dt = 1e-3;
        for i in 0..(seconds / dt) as usize {
            let t = i as f64 * dt;
            let (a, h) = inputs(t);
            est.update(&mut st, a, h, dt);
            if t > settle_s {
                worst = worst.max((st.height_m - truth(t)).abs());
            }
        }
        (st, worst)
    }

    /// |low-pass part of the filter| at `hz`, from the continuous-time design (the module's
    /// doc comment), with complex numbers as (re, im).
    fn legs_gain(hz: f64) -> f64 {
        let est = inertial();
        let (wc, wb, z2) = (
            2.0 * PI * est.crossover_hz,
            2.0 * PI * est.bias_crossover_hz,
            2.0 * est.damping,
        );
        let (k1, k2, k3) = (z2 * wc + wb, wc * wc + z2 * wc * wb, wc * wc * wb);
        let w = 2.0 * PI * hz;
        // s = j w: s^2 = -w^2, s^3 = -j w^3
        let num = (k3 - k1 * w * w, k2 * w);
        let den = (k3 - k1 * w * w, k2 * w - w * w * w);
        (num.0.hypot(num.1)) / (den.0.hypot(den.1))
    }

    #[test]
    fn follows_a_body_heaving_over_flat_ground() {
        // 20 mm at 3 Hz over flat ground, from rest: legs and accelerometer agree
        let w = 2.0 * PI * 3.0;
        let truth = |t: f64| 0.435 + 0.02 * (1.0 - (w * t).cos());
        let accel = |t: f64| GRAVITY_M_S2 + 0.02 * w * w * (w * t).cos();
        let (st, worst) = run(30.0, 20.0, |t| (accel(t), truth(t)), truth);
        assert!(worst < 1e-4, "{worst} m");
        let v = 0.02 * w * (w * (30.0 - 1e-3)).sin();
        assert!((st.velocity_m_s - v).abs() < 0.01, "{st:?} vs {v}");
    }

    #[test]
    fn a_still_body_over_waves_moves_as_the_design_says() {
        // still in space over ground waving 40 mm: the legs read the waves, the accelerometer
        // 1 g; the estimate moves by the low-pass part's gain times 40 mm
        for hz in [1.0, 2.5, 5.0] {
            let w = 2.0 * PI * hz;
            let (_, worst) = run(
                60.0,
                40.0,
                |t| (GRAVITY_M_S2, 0.435 - 0.04 * (w * t).sin()),
                |_| 0.435,
            );
            let want = 0.04 * legs_gain(hz);
            assert!(
                (worst - want).abs() < 0.03 * want,
                "{hz} Hz: {worst} vs {want}"
            );
        }
        assert!(
            legs_gain(2.5) < 0.25,
            "the default leaks {}",
            legs_gain(2.5)
        );
    }

    #[test]
    fn learns_an_accelerometer_bias() {
        let bias = 0.1;
        let (st, worst) = run(300.0, 200.0, |_| (GRAVITY_M_S2 + bias, 0.435), |_| 0.435);
        assert!(worst < 1e-4, "{worst} m");
        assert!(st.velocity_m_s.abs() < 1e-4, "{st:?}");
        assert!((st.accel_bias_m_s2 - bias).abs() < 1e-3, "{st:?}");
    }

    #[test]
    fn comes_back_to_the_stand_height_on_a_slope() {
        // at t = 5 s the ground starts rising at 0.1 m/s and the body rides up with it: the
        // accelerometer feels the kink as one step's impulse, the legs keep reading 0.435 m;
        // the estimate is the height above the ground's slow mean, so it returns there
        let impulse = |t: f64| {
            if (t - 5.0).abs() < 0.5e-3 {
                0.1 / 1e-3
            } else {
                0.0
            }
        };
        let (moved, _) = run(6.0, 0.0, |t| (GRAVITY_M_S2 + impulse(t), 0.435), |_| 0.435);
        assert!(
            moved.height_m - 0.435 > 0.005,
            "did not feel the kink: {moved:?}"
        );
        let (st, worst) = run(
            40.0,
            30.0,
            |t| (GRAVITY_M_S2 + impulse(t), 0.435),
            |_| 0.435,
        );
        assert!(worst < 1e-3, "{worst} m");
        assert!(st.velocity_m_s.abs() < 1e-3, "{st:?}");
    }
}
