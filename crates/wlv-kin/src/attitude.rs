//! Roll-pitch-yaw attitude and its rotation matrix (Eq 2-6).
//!
//! Angle order: `world_from_body = Rz(yaw) Ry(pitch) Rx(roll)` (fixed axes x, then y, then z).
//! Right-hand rule in a z-up world, so positive pitch is nose *down* and positive roll is the
//! left side *up*.

use crate::{Mat3, Real, Vec3};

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

    /// The sines and cosines of the roll and the pitch, for the several rotations and rates
    /// of one step that use them: one evaluation each.
    #[inline]
    pub fn tilt(self) -> Tilt<T> {
        let (sin_roll, cos_roll) = self.roll_rad.sin_cos();
        let (sin_pitch, cos_pitch) = self.pitch_rad.sin_cos();
        Tilt {
            sin_roll,
            cos_roll,
            sin_pitch,
            cos_pitch,
        }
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
        let tilt = if r == T::ZERO && p == T::ZERO {
            Tilt {
                sin_roll: r,
                cos_roll: T::ONE,
                sin_pitch: p,
                cos_pitch: T::ONE,
            }
        } else {
            self.tilt()
        };
        let (sy, cy) = if self.yaw_rad == T::ZERO {
            (self.yaw_rad, T::ONE)
        } else {
            self.yaw_rad.sin_cos()
        };
        tilt.rotation(sy, cy)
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

/// An attitude's roll and pitch as sines and cosines ([`Attitude::tilt`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tilt<T> {
    /// sin(roll).
    pub sin_roll: T,
    /// cos(roll).
    pub cos_roll: T,
    /// sin(pitch).
    pub sin_pitch: T,
    /// cos(pitch).
    pub cos_pitch: T,
}

impl<T: Real> Tilt<T> {
    /// [`Attitude::world_from_body`] of this roll and pitch and the yaw of sine `sy` and cosine
    /// `cy`.
    #[inline]
    pub fn rotation(&self, sy: T, cy: T) -> Mat3<T> {
        let (sr, cr, sp, cp) = (self.sin_roll, self.cos_roll, self.sin_pitch, self.cos_pitch);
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

    /// The level frame from the body frame: the rotation at yaw 0 (bit for bit
    /// `Attitude::new(roll, pitch, 0).world_from_body()`).
    #[inline]
    pub fn level_from_body(&self) -> Mat3<T> {
        self.rotation(T::ZERO, T::ONE)
    }

    /// The world-vertical component of a body-frame vector, `(world_from_body() v).z`: the
    /// rotation's last row, which yaw does not enter (bit for bit that product's z).
    #[inline]
    pub fn world_z(&self, v: &Vec3<T>) -> T {
        let (sr, cr, sp, cp) = (self.sin_roll, self.cos_roll, self.sin_pitch, self.cos_pitch);
        -sp * v.x + cp * sr * v.y + cp * cr * v.z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The vertical component from the tilt is bit for bit the full rotation's (any yaw),
        /// and the tilt's sines and cosines are the angles' own.
        #[test]
        fn world_z_is_the_rotations_last_row(
            roll in -3.2f32..3.2, pitch in -1.6f32..1.6, yaw in -40.0f32..40.0,
            x in -10.0f32..10.0, y in -10.0f32..10.0, z in -10.0f32..10.0,
        ) {
            let a = Attitude::new(roll, pitch, yaw);
            let v = Vec3::new(x, y, z);
            let t = a.tilt();
            prop_assert_eq!(t.world_z(&v).to_bits(), (a.world_from_body() * v).z.to_bits());
            prop_assert_eq!(t.cos_pitch.to_bits(), Real::cos(pitch).to_bits());
            let level = Attitude::new(roll, pitch, 0.0).world_from_body();
            for (a, b) in t.level_from_body().iter().zip(level.iter()) {
                prop_assert_eq!(a.to_bits(), b.to_bits());
            }
            let f64_a = Attitude::new(f64::from(roll), f64::from(pitch), f64::from(yaw));
            let v64 = Vec3::new(f64::from(x), f64::from(y), f64::from(z));
            prop_assert_eq!(
                f64_a.tilt().world_z(&v64).to_bits(),
                (f64_a.world_from_body() * v64).z.to_bits()
            );
        }
    }
}
