//! wlv-kin's types against nalgebra's (feature `nalgebra`): exact round trips, the attitude
//! convention against nalgebra's own roll-pitch-yaw, and the products against nalgebra's.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{Matrix2, Matrix3, Rotation3, UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;
use wlv_kin::{Attitude, JointAngles, Mat2, Mat3, Vec2, Vec3};

fn finite() -> impl Strategy<Value = f64> {
    -1e3..1e3f64
}

fn mat3() -> impl Strategy<Value = Mat3<f64>> {
    proptest::array::uniform3(proptest::array::uniform3(finite())).prop_map(|m| Mat3 { m })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// Every conversion and its way back give the same numbers, bit for bit, in the right
    /// places (rows are rows).
    #[test]
    fn round_trips_are_exact(a in finite(), b in finite(), c in finite(), m in mat3()) {
        let v2 = Vec2::new(a, b);
        let n2: Vector2<f64> = v2.into();
        prop_assert_eq!((n2.x, n2.y), (a, b));
        prop_assert_eq!(Vec2::from(n2), v2);
        let v3 = Vec3::new(a, b, c);
        let n3: Vector3<f64> = v3.into();
        prop_assert_eq!((n3.x, n3.y, n3.z), (a, b, c));
        prop_assert_eq!(Vec3::from(n3), v3);
        let q = JointAngles::new(a, b);
        let nq: Vector2<f64> = q.into();
        prop_assert_eq!(JointAngles::from(nq), q);
        let m2 = Mat2::from_rows([a, b], [c, -a]);
        let n: Matrix2<f64> = m2.into();
        prop_assert_eq!((n[(0, 1)], n[(1, 0)]), (b, c));
        prop_assert_eq!(Mat2::from(n), m2);
        let n: Matrix3<f64> = m.into();
        for r in 0..3 {
            for k in 0..3 {
                prop_assert_eq!(n[(r, k)], m.m[r][k]);
            }
        }
        prop_assert_eq!(Mat3::from(n), m);
    }

    /// Matrix times vector and matrix times matrix agree with nalgebra's to rounding (the
    /// same sums, possibly in another order).
    #[test]
    fn products_agree_with_nalgebra(m in mat3(), o in mat3(), x in finite(), y in finite(), z in finite()) {
        let v = Vec3::new(x, y, z);
        let ours = Vector3::from(m * v);
        let theirs = Matrix3::from(m) * Vector3::from(v);
        prop_assert!((ours - theirs).norm() <= 1e-9 * (1.0 + theirs.norm()), "{ours} vs {theirs}");
        let ours = Matrix3::from(m * o);
        let theirs = Matrix3::from(m) * Matrix3::from(o);
        prop_assert!((ours - theirs).norm() <= 1e-9 * (1.0 + theirs.norm()), "{ours} vs {theirs}");
    }

    /// Eq 2-6's roll-pitch-yaw is nalgebra's `from_euler_angles` (Rz Ry Rx), and the attitude
    /// comes back through a rotation and a quaternion.
    #[test]
    fn the_attitude_is_nalgebras_roll_pitch_yaw(
        roll in -3.1..3.1f64, pitch in -1.5..1.5f64, yaw in -3.1..3.1f64,
    ) {
        let a = Attitude::new(roll, pitch, yaw);
        let r: Rotation3<f64> = a.into();
        let theirs = Rotation3::from_euler_angles(roll, pitch, yaw);
        prop_assert!((r.matrix() - theirs.matrix()).norm() < 1e-12);
        let (nr, np, ny) = theirs.euler_angles();
        let back = Attitude::from(theirs);
        prop_assert!((back.roll_rad - nr).abs() < 1e-9 && (back.pitch_rad - np).abs() < 1e-9
            && (back.yaw_rad - ny).abs() < 1e-9, "{back:?} vs {nr} {np} {ny}");
        let q: UnitQuaternion<f64> = a.into();
        prop_assert!((q.to_rotation_matrix().matrix() - theirs.matrix()).norm() < 1e-12);
        let back = Attitude::from(q);
        prop_assert!((back.roll_rad - roll).abs() < 1e-9 && (back.pitch_rad - pitch).abs() < 1e-9
            && (back.yaw_rad - yaw).abs() < 1e-9, "{back:?}");
    }
}

/// The same conversions in f32, the controller's type.
#[test]
fn f32_converts_too() {
    let a = Attitude::new(0.1f32, 0.2, -0.3);
    let r: Rotation3<f32> = a.into();
    let theirs = Rotation3::from_euler_angles(0.1f32, 0.2, -0.3);
    assert!((r.matrix() - theirs.matrix()).norm() < 1e-6);
    let v: Vector3<f32> = Vec3::new(1.0f32, 2.0, 3.0).into();
    assert_eq!(v, Vector3::new(1.0, 2.0, 3.0));
}
