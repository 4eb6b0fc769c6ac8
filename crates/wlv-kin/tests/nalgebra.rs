//! wlv-kin on nalgebra: its vectors and matrices are nalgebra's, its lengths and determinants
//! (its own square root, for the MCU) against nalgebra's, the attitude convention against
//! nalgebra's own roll-pitch-yaw, and the joint angles' conversion.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use nalgebra::{Matrix2, Matrix3, Rotation3, UnitQuaternion, Vector2, Vector3};
use proptest::prelude::*;
use wlv_kin::{Attitude, JointAngles, Mat3, MatrixExt, Real, Vec2, Vec3, VectorExt};

fn finite() -> impl Strategy<Value = f64> {
    -1e3..1e3f64
}

fn mat3() -> impl Strategy<Value = Mat3<f64>> {
    proptest::array::uniform9(finite()).prop_map(|m| Mat3::from_row_slice(&m))
}

/// What generic code (the controller's) gets for `norm`: wlv-kin's.
fn generic_norm<T: Real, V: VectorExt<T>>(v: &V) -> T {
    v.norm()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(500))]

    /// A 3-vector's length through `Real::sqrt` is nalgebra's to the bit; a 2-vector's
    /// (`hypot`) within one rounding; determinants to rounding; the joint angles' round trip
    /// is exact.
    #[test]
    fn lengths_and_determinants_are_nalgebras(a in finite(), b in finite(), c in finite(), m in mat3()) {
        let v3 = Vec3::new(a, b, c);
        prop_assert_eq!(generic_norm(&v3).to_bits(), v3.norm().to_bits());
        let v2 = Vec2::new(a, b);
        let theirs = Vector2::new(a, b).norm();
        prop_assert!((generic_norm(&v2) - theirs).abs() <= 2.0 * f64::EPSILON * theirs);
        let m2 = Matrix2::new(a, b, c, -a);
        prop_assert!((MatrixExt::determinant(&m2) - m2.determinant()).abs() <= 1e-12 * (1.0 + a * a + (b * c).abs()));
        let theirs = Matrix3::determinant(&m);
        let scale = m.iter().fold(1.0f64, |s, x| s.max(x.abs()));
        prop_assert!((MatrixExt::determinant(&m) - theirs).abs() <= 1e-12 * scale.powi(3), "{m}");
        prop_assert!(MatrixExt::is_finite(&m) && VectorExt::is_finite(&v3) && VectorExt::is_finite(&v2));
        let q = JointAngles::new(a, b);
        let nq: Vector2<f64> = q.into();
        prop_assert_eq!((nq.x, nq.y), (a, b));
        prop_assert_eq!(JointAngles::from(nq), q);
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

/// The same conversions in f32, the controller's type; a NaN anywhere is not finite.
#[test]
fn f32_converts_too() {
    let a = Attitude::new(0.1f32, 0.2, -0.3);
    let r: Rotation3<f32> = a.into();
    let theirs = Rotation3::from_euler_angles(0.1f32, 0.2, -0.3);
    assert!((r.matrix() - theirs.matrix()).norm() < 1e-6);
    for i in 0..9 {
        let mut m = Matrix3::<f32>::identity();
        m[i] = f32::NAN;
        assert!(!MatrixExt::is_finite(&m), "{i}");
    }
    for i in 0..3 {
        let mut v = Vector3::<f32>::zeros();
        v[i] = f32::INFINITY;
        assert!(!VectorExt::is_finite(&v), "{i}");
    }
    assert!(!VectorExt::is_finite(&Vector2::new(0.0f32, f32::NAN)));
    assert!(!VectorExt::is_finite(&Vector2::new(f32::NAN, 0.0)));
}
