//! The leg Jacobian (Eq 4-9) and the map from a force at the wheel to joint torques (Eq 4-10).

use crate::{JointAngles, LegLinks, Mat2, Real, Vec2};

impl<T: Real> LegLinks<T> {
    /// The Jacobian of [`LegLinks::wheel_in_hip`] with respect to (t1, t2), Eq 4-9, in the hip
    /// frame (x forward, y down):
    ///
    /// ```text
    /// J = [ -l1 s1 - l2 s12   -l2 s12 ]
    ///     [  l1 c1 + l2 c12    l2 c12 ]
    /// ```
    ///
    /// (The thesis's Eq 4-8 writes `cos t2` for `cos(t1 + t2)`; this uses the correct FK. Its
    /// `z` is `-y`: negate the second row to get d(x, z)/d(t1, t2).)
    #[inline]
    pub fn jacobian(self, q: JointAngles<T>) -> Mat2<T> {
        let (s1, c1) = q.hip_rad.sin_cos();
        let (s12, c12) = (q.hip_rad + q.knee_rad).sin_cos();
        let (l1, l2) = (self.thigh_m, self.calf_m);
        Mat2::new(-l1 * s1 - l2 * s12, -l2 * s12, l1 * c1 + l2 * c12, l2 * c12)
    }

    /// Joint torques `tau = J^T F` (Eq 4-10) that make the leg push with `force_n` at the wheel
    /// centre, the force given in the hip frame (x forward, y down) as exerted *by the leg* on
    /// whatever the wheel touches. Returns (hip, knee) torques in N m.
    ///
    /// ```
    /// use wlv_kin::{JointAngles, LegLinks, Vec2};
    /// let links = LegLinks { thigh_m: 0.29_f64, calf_m: 0.28 };
    /// let q = JointAngles::from_deg(150.0, -120.0);
    /// // Pushing 150 N straight down (to carry a quarter of a 60 kg body, roughly):
    /// let tau = links.joint_torques(q, Vec2::new(0.0, 150.0));
    /// // hip: 150 N times the wheel's forward offset (x = -8.66 mm) from the hip.
    /// assert!((tau.hip_nm - 150.0 * -0.0086603).abs() < 1e-4);
    /// ```
    #[inline]
    pub fn joint_torques(self, q: JointAngles<T>, force_n: Vec2<T>) -> JointTorques<T> {
        let t = self.jacobian(q).transpose() * force_n;
        JointTorques {
            hip_nm: t.x,
            knee_nm: t.y,
        }
    }

    /// How far the leg is from its singular (straight or fully folded) pose: `|sin t2|`, from
    /// 0 (singular: `det J = l1 l2 sin t2 = 0`, the leg cannot push along itself by torque)
    /// to 1 (knee at a right angle, the best-conditioned pose).
    #[inline]
    pub fn singularity_margin(self, q: JointAngles<T>) -> T {
        q.knee_rad.sin().abs()
    }

    /// Wheel-centre velocity in the hip frame from joint rates: `J q'`.
    #[inline]
    pub fn wheel_velocity_in_hip(self, q: JointAngles<T>, q_dot: JointAngles<T>) -> Vec2<T> {
        self.jacobian(q) * Vec2::new(q_dot.hip_rad, q_dot.knee_rad)
    }
}

/// Torques on the two joints of one leg, N m, positive in the sense of increasing angle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointTorques<T> {
    /// Hip torque, N m.
    pub hip_nm: T,
    /// Knee torque, N m.
    pub knee_nm: T,
}
