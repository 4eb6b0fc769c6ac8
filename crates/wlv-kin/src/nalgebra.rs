//! Conversions between wlv-kin's types and [nalgebra](https://nalgebra.org)'s (feature
//! `nalgebra`), for code built on nalgebra that calls into wlv-kin and wlv-ctrl: `From`/`Into`
//! both ways, exact (the same numbers, moved).
//!
//! | wlv-kin | nalgebra |
//! |---|---|
//! | [`Vec2`], [`JointAngles`] (hip, knee) | `Vector2` |
//! | [`Vec3`] | `Vector3` |
//! | [`Mat2`], [`Mat3`] (by rows) | `Matrix2`, `Matrix3` |
//! | [`Attitude`] (roll, pitch, yaw) | `Rotation3` (its `world_from_body`), `UnitQuaternion` |
//!
//! Why the controller's own maths stays on these small types rather than nalgebra's is in the
//! project's `docs/embedded.md` ("nalgebra inside the controller"): measured instructions on the
//! MCU, and the last bits of the reproduction.
//!
//! ```
//! use nalgebra::{Rotation3, Vector3};
//! use wlv_kin::{Attitude, Vec3};
//! let attitude = Attitude::new(0.1_f64, -0.2, 0.3);
//! // nalgebra's roll-pitch-yaw is the same convention (Rz Ry Rx, Eq 2-6)
//! let r: Rotation3<f64> = attitude.into();
//! let ours = attitude.world_from_body() * Vec3::new(1.0, 2.0, 3.0);
//! let theirs = Rotation3::from_euler_angles(0.1, -0.2, 0.3) * Vector3::new(1.0, 2.0, 3.0);
//! assert!((Vector3::from(ours) - theirs).norm() < 1e-12);
//! assert!((r.matrix() - Rotation3::from_euler_angles(0.1, -0.2, 0.3).matrix()).norm() < 1e-12);
//! ```

use crate::{Attitude, JointAngles, Mat2, Mat3, Real, Vec2, Vec3};
use nalgebra as na;

impl<T: Real> From<Vec2<T>> for na::Vector2<T> {
    #[inline]
    fn from(v: Vec2<T>) -> Self {
        na::Vector2::new(v.x, v.y)
    }
}

impl<T: Real> From<na::Vector2<T>> for Vec2<T> {
    #[inline]
    fn from(v: na::Vector2<T>) -> Self {
        Vec2::new(v.x, v.y)
    }
}

impl<T: Real> From<Vec3<T>> for na::Vector3<T> {
    #[inline]
    fn from(v: Vec3<T>) -> Self {
        na::Vector3::new(v.x, v.y, v.z)
    }
}

impl<T: Real> From<na::Vector3<T>> for Vec3<T> {
    #[inline]
    fn from(v: na::Vector3<T>) -> Self {
        Vec3::new(v.x, v.y, v.z)
    }
}

impl<T: Real> From<JointAngles<T>> for na::Vector2<T> {
    /// (hip, knee), rad.
    #[inline]
    fn from(q: JointAngles<T>) -> Self {
        na::Vector2::new(q.hip_rad, q.knee_rad)
    }
}

impl<T: Real> From<na::Vector2<T>> for JointAngles<T> {
    /// From (hip, knee), rad.
    #[inline]
    fn from(v: na::Vector2<T>) -> Self {
        JointAngles::new(v.x, v.y)
    }
}

impl<T: Real> From<Mat2<T>> for na::Matrix2<T> {
    #[inline]
    fn from(m: Mat2<T>) -> Self {
        let [[a, b], [c, d]] = m.m;
        // (nalgebra's `new` takes the elements row by row)
        na::Matrix2::new(a, b, c, d)
    }
}

impl<T: Real> From<na::Matrix2<T>> for Mat2<T> {
    #[inline]
    fn from(m: na::Matrix2<T>) -> Self {
        Mat2::from_rows([m.m11, m.m12], [m.m21, m.m22])
    }
}

impl<T: Real> From<Mat3<T>> for na::Matrix3<T> {
    #[inline]
    fn from(m: Mat3<T>) -> Self {
        let [[a, b, c], [d, e, f], [g, h, i]] = m.m;
        na::Matrix3::new(a, b, c, d, e, f, g, h, i)
    }
}

impl<T: Real> From<na::Matrix3<T>> for Mat3<T> {
    #[inline]
    fn from(m: na::Matrix3<T>) -> Self {
        Mat3::from_rows(
            [m.m11, m.m12, m.m13],
            [m.m21, m.m22, m.m23],
            [m.m31, m.m32, m.m33],
        )
    }
}

impl<T: Real> From<Attitude<T>> for na::Rotation3<T> {
    /// The rotation `world_from_body` of Eq 2-6 (wlv-kin's own sines and cosines).
    #[inline]
    fn from(a: Attitude<T>) -> Self {
        na::Rotation3::from_matrix_unchecked(a.world_from_body().into())
    }
}

impl<T: Real> From<na::Rotation3<T>> for Attitude<T> {
    /// Roll, pitch and yaw of a `world_from_body` rotation
    /// ([`Attitude::from_world_from_body`]: pitch within +-pi/2, yaw 0 at the gimbal lock).
    #[inline]
    fn from(r: na::Rotation3<T>) -> Self {
        Attitude::from_world_from_body(r.into_inner().into())
    }
}

impl<T: Real + na::RealField> From<Attitude<T>> for na::UnitQuaternion<T> {
    /// The quaternion of `world_from_body`.
    #[inline]
    fn from(a: Attitude<T>) -> Self {
        na::UnitQuaternion::from_rotation_matrix(&a.into())
    }
}

impl<T: Real + na::RealField> From<na::UnitQuaternion<T>> for Attitude<T> {
    /// Roll, pitch and yaw of the quaternion's rotation.
    #[inline]
    fn from(q: na::UnitQuaternion<T>) -> Self {
        q.to_rotation_matrix().into()
    }
}
