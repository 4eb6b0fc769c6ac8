//! Forward kinematics of one leg in its hip frame (Eq 3-11 to 3-13).

use crate::{JointAngles, Mat2, Real, Vec2};

/// The two link lengths of a leg: thigh `l1` (hip to knee) and calf `l2` (knee to wheel centre).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct LegLinks<T> {
    /// Thigh length l1, m.
    pub thigh_m: T,
    /// Calf length l2, m.
    pub calf_m: T,
}

impl<T: Real> LegLinks<T> {
    /// The longest distance hip to wheel centre (straight leg), m.
    #[inline]
    pub fn max_reach_m(self) -> T {
        self.thigh_m + self.calf_m
    }
    /// The shortest distance hip to wheel centre (folded leg), m.
    #[inline]
    pub fn min_reach_m(self) -> T {
        (self.thigh_m - self.calf_m).abs()
    }

    /// Wheel centre in the hip frame (x forward, y down), Eq 3-13:
    /// `x = l1 cos t1 + l2 cos(t1 + t2)`, `y = l1 sin t1 + l2 sin(t1 + t2)`.
    ///
    /// ```
    /// use wlv_kin::{JointAngles, LegLinks};
    /// let links = LegLinks { thigh_m: 0.29_f64, calf_m: 0.28 };
    /// // The thesis's default front posture (Table 3-2, 3-3): 150 and -120 degrees.
    /// let p = links.wheel_in_hip(JointAngles::from_deg(150.0, -120.0));
    /// assert!((p.x - -0.00866).abs() < 1e-5 && (p.y - 0.285).abs() < 1e-12);
    /// ```
    #[inline]
    pub fn wheel_in_hip(self, q: JointAngles<T>) -> Vec2<T> {
        let (s1, c1) = q.hip_rad.sin_cos();
        let (s12, c12) = (q.hip_rad + q.knee_rad).sin_cos();
        Vec2::new(
            self.thigh_m * c1 + self.calf_m * c12,
            self.thigh_m * s1 + self.calf_m * s12,
        )
    }

    /// [`LegLinks::wheel_in_hip`] and [`LegLinks::jacobian`] of one pose from one pair of
    /// sines and cosines (bit for bit the same as the two calls; half the trigonometry).
    #[inline]
    pub fn wheel_and_jacobian(self, q: JointAngles<T>) -> (Vec2<T>, Mat2<T>) {
        let (s1, c1) = q.hip_rad.sin_cos();
        let (s12, c12) = (q.hip_rad + q.knee_rad).sin_cos();
        let (l1, l2) = (self.thigh_m, self.calf_m);
        let wheel = Vec2::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12);
        let jacobian = Mat2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12);
        (wheel, jacobian)
    }

    /// Knee joint centre in the hip frame (x forward, y down), Eq 3-11.
    #[inline]
    pub fn knee_in_hip(self, q: JointAngles<T>) -> Vec2<T> {
        let (s1, c1) = q.hip_rad.sin_cos();
        Vec2::new(self.thigh_m * c1, self.thigh_m * s1)
    }
}
