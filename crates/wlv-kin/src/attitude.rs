//! Roll-pitch-yaw attitude and its rotation matrix (Eq 2-6).
//!
//! Angle order: `world_from_body = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, then y, then z).
//! Right-hand rule in a z-up world, so positive pitch is nose *down* and positive roll is the
//! left side *up*.

use crate::{Mat3, Real};

/// Body attitude as roll, pitch and yaw, radians.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Attitude<T> {
    /// Rotation about x (forward), rad; positive = left side up.
    pub roll_rad: T,
    /// Rotation about y (left), rad; positive = nose down.
    pub pitch_rad: T,
    /// Rotation about z (up), rad; positive = nose to the left.
    pub yaw_rad: T,
}

impl<T: Real> Attitude<T> {
    /// A new attitude, radians.
    #[inline]
    pub const fn new(roll_rad: T, pitch_rad: T, yaw_rad: T) -> Self {
        Self {
            roll_rad,
            pitch_rad,
            yaw_rad,
        }
    }

    /// All three angles finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.roll_rad.is_finite() && self.pitch_rad.is_finite() && self.yaw_rad.is_finite()
    }

    /// The rotation matrix `world_from_body = Rz(yaw) Ry(pitch) Rx(roll)`, Eq 2-6: its columns
    /// are the body axes expressed in the world.
    ///
    /// ```
    /// use wlv_kin::{Attitude, Vec3};
    /// // 10 degrees nose down: the body's forward axis points below the horizon.
    /// let r = Attitude::new(0.0_f64, 10f64.to_radians(), 0.0).world_from_body();
    /// let nose = r * Vec3::new(1.0, 0.0, 0.0);
    /// assert!((nose.z - -(10f64.to_radians().sin())).abs() < 1e-15);
    /// ```
    pub fn world_from_body(self) -> Mat3<T> {
        // level frames (yaw 0, and a set posture of roll and pitch 0) are many of the calls:
        // sin_cos(+-0) is exactly (+-0, 1)
        // (roll and pitch tested together: a tilted frame pays one test)
        let (r, p) = (self.roll_rad, self.pitch_rad);
        let ((sr, cr), (sp, cp)) = if r == T::ZERO && p == T::ZERO {
            ((r, T::ONE), (p, T::ONE))
        } else {
            (r.sin_cos(), p.sin_cos())
        };
        let (sy, cy) = if self.yaw_rad == T::ZERO {
            (self.yaw_rad, T::ONE)
        } else {
            self.yaw_rad.sin_cos()
        };
        Mat3::new(
            cy * cp,
            -sy * cr + cy * sp * sr,
            sy * sr + cy * sp * cr,
            sy * cp,
            cy * cr + sy * sp * sr,
            -cy * sr + sy * sp * cr,
            -sp,
            cp * sr,
            cp * cr,
        )
    }

    /// Roll, pitch and yaw of a rotation matrix (`world_from_body`), the inverse of
    /// [`Attitude::world_from_body`], with pitch in [-pi/2, pi/2].
    ///
    /// At the gimbal lock (|pitch| = pi/2, where only roll - yaw or roll + yaw is defined) yaw
    /// is set to 0 and roll carries the whole rotation about the vertical; the matrix is still
    /// reproduced exactly. Input that is not finite gives non-finite angles.
    pub fn from_world_from_body(m: Mat3<T>) -> Self {
        let cp = m.m11.hypot(m.m21);
        let pitch = (-m.m31).atan2(cp);
        // Below this, yaw and roll are no longer separable in the given precision.
        let gimbal = cp < T::from_f64(16.0) * T::EPSILON;
        if gimbal {
            // R = [[0, sin(r - y*s), ..], [0, cos(r - y*s), ..], ..] with s = sign(pitch).
            let roll = if pitch > T::ZERO {
                m.m12.atan2(m.m22)
            } else {
                (-m.m12).atan2(m.m22)
            };
            Self::new(roll, pitch, T::ZERO)
        } else {
            Self::new(m.m32.atan2(m.m33), pitch, m.m21.atan2(m.m11))
        }
    }
}
