//! nalgebra's rotation types for wlv-kin's [`Attitude`], and its vectors for [`JointAngles`]:
//! `From`/`Into` both ways. wlv-kin's vectors and matrices are nalgebra's own
//! ([`Vec3`](crate::Vec3) is `nalgebra::Vector3`), so they need no conversion.
//!
//! | wlv-kin | nalgebra |
//! |---|---|
//! | [`JointAngles`] (hip, knee) | `Vector2` |
//! | [`Attitude`] (roll, pitch, yaw) | `Rotation3` (its `world_from_body`), `UnitQuaternion` |
//!
//! Why wlv-kin's square root and trigonometry are its own rather than nalgebra's (simba's) is
//! in the project's `docs/embedded.md` ("nalgebra inside the controller"): measured
//! instructions on the MCU, and the last bits of the reproduction.
//!
//! ```
//! use nalgebra::{Rotation3, Vector3};
//! use wlv_kin::{Attitude, Vec3};
//! let attitude = Attitude::new(0.1_f64, -0.2, 0.3);
//! // nalgebra's roll-pitch-yaw is the same convention (Rz Ry Rx, Eq 2-6)
//! let r: Rotation3<f64> = attitude.into();
//! let ours = attitude.world_from_body() * Vec3::new(1.0, 2.0, 3.0);
//! let theirs = Rotation3::from_euler_angles(0.1, -0.2, 0.3) * Vector3::new(1.0, 2.0, 3.0);
//! assert!((ours - theirs).norm() < 1e-12);
//! assert!((r.matrix() - Rotation3::from_euler_angles(0.1, -0.2, 0.3).matrix()).norm() < 1e-12);
//! ```

use crate::{Attitude, JointAngles, Real};
use nalgebra as na;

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

impl<T: Real> From<Attitude<T>> for na::Rotation3<T> {
    /// The rotation `world_from_body` of Eq 2-6 (wlv-kin's own sines and cosines).
    #[inline]
    fn from(a: Attitude<T>) -> Self {
        na::Rotation3::from_matrix_unchecked(a.world_from_body())
    }
}

impl<T: Real> From<na::Rotation3<T>> for Attitude<T> {
    /// Roll, pitch and yaw of a `world_from_body` rotation
    /// ([`Attitude::from_world_from_body`]: pitch within +-pi/2, yaw 0 at the gimbal lock).
    #[inline]
    fn from(r: na::Rotation3<T>) -> Self {
        Attitude::from_world_from_body(r.into_inner())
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
