//! The vectors and matrices (nalgebra's) against their component formulas, written out here:
//! the sums and products bit for bit (the firmware's bit-identity to the host rests on them
//! being the plain formulas, in this order), and what wlv-kin adds (length, finiteness,
//! determinant) in code generic over `Real`, as the controller calls them.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use proptest::prelude::*;
use wlv_kin::{Mat2, Mat3, MatrixExt, Real, Vec2, Vec3, VectorExt};

fn v3() -> impl Strategy<Value = Vec3<f64>> {
    (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn m3() -> impl Strategy<Value = Mat3<f64>> {
    prop::array::uniform9(-5.0f64..5.0).prop_map(|a| Mat3::from_row_slice(&a))
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// Element (r, c) of a matrix given by rows, by the public fields.
fn rows(m: &Mat3<f64>) -> [[f64; 3]; 3] {
    [
        [m.m11, m.m12, m.m13],
        [m.m21, m.m22, m.m23],
        [m.m31, m.m32, m.m33],
    ]
}

// As the controller calls them: generic over `Real`, so wlv-kin's own (`VectorExt`).
fn length<T: Real, V: VectorExt<T>>(v: &V) -> T {
    v.norm()
}
fn finite<T: Real, V: VectorExt<T>>(v: &V) -> bool {
    v.is_finite()
}
fn finite_matrix<T: Real, M: MatrixExt<T>>(m: &M) -> bool {
    m.is_finite()
}
fn det<T: Real, M: MatrixExt<T>>(m: &M) -> T {
    m.determinant()
}

proptest! {
    #[test]
    fn vec3_operations(a in v3(), b in v3(), s in -5.0f64..5.0) {
        prop_assert_eq!(a.dot(&b), a.x * b.x + a.y * b.y + a.z * b.z);
        prop_assert_eq!(length(&a), (a.x * a.x + a.y * a.y + a.z * a.z).sqrt());
        let c = a.cross(&b);
        prop_assert_eq!(c.x, a.y * b.z - a.z * b.y);
        prop_assert_eq!(c.y, a.z * b.x - a.x * b.z);
        prop_assert_eq!(c.z, a.x * b.y - a.y * b.x);
        let k = a * s;
        prop_assert!(k.x == a.x * s && k.y == a.y * s && k.z == a.z * s);
        let (p, m, n) = (a + b, a - b, -a);
        prop_assert!(p.x == a.x + b.x && p.y == a.y + b.y && p.z == a.z + b.z);
        prop_assert!(m.x == a.x - b.x && m.y == a.y - b.y && m.z == a.z - b.z);
        prop_assert!(n.x == -a.x && n.y == -a.y && n.z == -a.z);
    }

    #[test]
    fn vec2_operations(ax in -10.0f64..10.0, ay in -10.0f64..10.0, bx in -10.0f64..10.0, by in -10.0f64..10.0, s in -5.0f64..5.0) {
        let (a, b) = (Vec2::new(ax, ay), Vec2::new(bx, by));
        prop_assert_eq!(a.dot(&b), ax * bx + ay * by);
        // wlv-kin's length of a 2-vector is `hypot` (the IK's), not nalgebra's sqrt(x^2 + y^2)
        prop_assert_eq!(length(&a), Real::hypot(ax, ay));
        prop_assert!(near(length(&a), a.norm()));
        let k = a * s;
        prop_assert!(k.x == ax * s && k.y == ay * s);
        let (p, m) = (a + b, a - b);
        prop_assert!(p.x == ax + bx && p.y == ay + by && m.x == ax - bx && m.y == ay - by);
    }

    #[test]
    fn mat3_operations(m in m3(), o in m3(), v in v3()) {
        let r = rows(&m);
        let mv = m * v;
        let want = [
            r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z,
            r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
            r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z,
        ];
        prop_assert_eq!((mv.x, mv.y, mv.z), (want[0], want[1], want[2]));
        let (t, p, ro) = (rows(&m.transpose()), rows(&(m * o)), rows(&o));
        for i in 0..3 {
            for j in 0..3 {
                prop_assert_eq!(t[i][j], r[j][i]);
                let e = r[i][0] * ro[0][j] + r[i][1] * ro[1][j] + r[i][2] * ro[2][j];
                prop_assert_eq!(p[i][j], e);
            }
        }
        prop_assert_eq!(Mat3::<f64>::identity() * m, m);
        let d = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
            - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
            + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
        prop_assert_eq!(det(&m), d);
        prop_assert!(near(det(&m), m.determinant()));
    }

    #[test]
    fn mat2_operations(a in prop::array::uniform4(-5.0f64..5.0), vx in -5.0f64..5.0, vy in -5.0f64..5.0) {
        let m = Mat2::new(a[0], a[1], a[2], a[3]);
        prop_assert_eq!(det(&m), a[0] * a[3] - a[1] * a[2]);
        let t = m.transpose();
        prop_assert_eq!((t.m11, t.m12, t.m21, t.m22), (a[0], a[2], a[1], a[3]));
        let v = m * Vec2::new(vx, vy);
        prop_assert_eq!((v.x, v.y), (a[0] * vx + a[1] * vy, a[2] * vx + a[3] * vy));
    }
}

#[test]
fn finiteness() {
    assert!(finite(&Vec3::new(1.0f64, 2.0, 3.0)));
    for k in 0..3 {
        let mut a = [1.0f64, 2.0, 3.0];
        a[k] = f64::NAN;
        assert!(!finite(&Vec3::new(a[0], a[1], a[2])), "component {k}");
    }
    assert!(finite(&Vec2::new(1.0f64, 2.0)));
    assert!(!finite(&Vec2::new(f64::INFINITY, 2.0)));
    assert!(!finite(&Vec2::new(1.0, f64::NAN)));
    // every element of a matrix counts, NaN and both infinities alike
    let i = Mat3::<f64>::identity();
    assert!(finite_matrix(&i));
    let j = Mat2::<f64>::identity();
    assert!(finite_matrix(&j));
    // finite and nowhere zero (`x * 0` must stay a product for every element)
    assert!(finite_matrix(&Mat2::new(1.5f64, -2.0, 3.0, 4.0)));
    assert!(finite_matrix(&Mat3::from_fn(
        |r, c| 1.0 + (3 * r + c) as f64
    )));
    assert!(finite(&Vec2::new(-1.5f64, 2.5)) && finite(&Vec3::new(-1.5f64, 2.5, 7.0)));
    for k in 0..9 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = i;
            m[k] = bad;
            assert!(!finite_matrix(&m), "element {k} = {bad}");
            if k < 4 {
                let mut m = j;
                m[k] = bad;
                assert!(!finite_matrix(&m), "2x2 element {k} = {bad}");
            }
        }
    }
}

/// A rotation that is not finite is refused by the leg-vector calculator even when the posture
/// is finite (its own check, not the posture's).
#[test]
fn a_non_finite_rotation_is_refused() {
    use wlv_kin::{Posture, VehicleGeometry};
    let g = VehicleGeometry::<f64>::default();
    let posture = Posture {
        roll_rad: 0.0,
        pitch_rad: 0.0,
        stand_height_m: 0.335,
    };
    let points = [Vec3::zeros(); 4];
    let mut r = Mat3::identity();
    assert!(g.leg_vectors_rotated(posture, &r, &points).is_ok());
    r.m23 = f64::NAN;
    assert!(g.leg_vectors_rotated(posture, &r, &points).is_err());
}

fn real_helpers<T: wlv_kin::Real + std::fmt::Debug>() {
    let f = T::from_f64;
    assert_eq!(f(1.0).max_of(f(2.0)), f(2.0));
    assert_eq!(f(3.0).max_of(f(2.0)), f(3.0));
    assert_eq!(f(1.0).min_of(f(2.0)), f(1.0));
    assert_eq!(f(3.0).min_of(f(2.0)), f(2.0));
    // `self` when the other is NaN
    assert_eq!(f(1.0).max_of(f(f64::NAN)), f(1.0));
    assert_eq!(f(1.0).min_of(f(f64::NAN)), f(1.0));
    // at the bounds and between them the value itself; outside, the bound
    assert_eq!(f(0.5).clamp_to(f(0.0), f(1.0)), f(0.5));
    assert_eq!(f(-0.5).clamp_to(f(0.0), f(1.0)), f(0.0));
    assert_eq!(f(1.5).clamp_to(f(0.0), f(1.0)), f(1.0));
    assert_eq!(f(0.0).clamp_to(f(0.0), f(1.0)), f(0.0));
    assert_eq!(f(1.0).clamp_to(f(0.0), f(1.0)), f(1.0));
    let nan = f(f64::NAN).clamp_to(f(0.0), f(1.0));
    assert!(!nan.is_finite() && nan.partial_cmp(&nan).is_none());
    assert!((f(180.0).deg_to_rad() - T::PI).abs() < f(1e-6));
    assert!((T::PI.rad_to_deg() - f(180.0)).abs() < f(1e-4));
    assert!((f(0.5).rad_to_deg() - f(28.64788975654116)).abs() < f(1e-4));
}

#[test]
fn real_helpers_in_f32_and_f64() {
    real_helpers::<f32>();
    real_helpers::<f64>();
}
