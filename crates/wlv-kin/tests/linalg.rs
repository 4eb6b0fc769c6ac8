//! The small vectors and matrices against their component formulas, written out here.

#![allow(clippy::unwrap_used, clippy::expect_used, clippy::needless_range_loop)]

use proptest::prelude::*;
use wlv_kin::{Mat2, Mat3, Vec2, Vec3};

fn v3() -> impl Strategy<Value = Vec3<f64>> {
    (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y, z)| Vec3::new(x, y, z))
}

fn m3() -> impl Strategy<Value = Mat3<f64>> {
    prop::array::uniform9(-5.0f64..5.0)
        .prop_map(|a| Mat3::from_rows([a[0], a[1], a[2]], [a[3], a[4], a[5]], [a[6], a[7], a[8]]))
}

fn near(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

proptest! {
    #[test]
    fn vec3_operations(a in v3(), b in v3(), s in -5.0f64..5.0) {
        prop_assert!(near(a.dot(b), a.x * b.x + a.y * b.y + a.z * b.z));
        prop_assert!(near(a.norm(), (a.x * a.x + a.y * a.y + a.z * a.z).sqrt()));
        let c = a.cross(b);
        prop_assert!(near(c.x, a.y * b.z - a.z * b.y));
        prop_assert!(near(c.y, a.z * b.x - a.x * b.z));
        prop_assert!(near(c.z, a.x * b.y - a.y * b.x));
        let k = a.scale(s);
        prop_assert!(near(k.x, a.x * s) && near(k.y, a.y * s) && near(k.z, a.z * s));
        let (p, m, n) = (a + b, a - b, -a);
        prop_assert!(near(p.x, a.x + b.x) && near(p.y, a.y + b.y) && near(p.z, a.z + b.z));
        prop_assert!(near(m.x, a.x - b.x) && near(m.y, a.y - b.y) && near(m.z, a.z - b.z));
        prop_assert!(n.x == -a.x && n.y == -a.y && n.z == -a.z);
    }

    #[test]
    fn vec2_operations(ax in -10.0f64..10.0, ay in -10.0f64..10.0, bx in -10.0f64..10.0, by in -10.0f64..10.0, s in -5.0f64..5.0) {
        let (a, b) = (Vec2::new(ax, ay), Vec2::new(bx, by));
        prop_assert!(near(a.dot(b), ax * bx + ay * by));
        prop_assert!(near(a.norm(), ax.hypot(ay)));
        let k = a.scale(s);
        prop_assert!(near(k.x, ax * s) && near(k.y, ay * s));
        let (p, m) = (a + b, a - b);
        prop_assert!(near(p.x, ax + bx) && near(p.y, ay + by) && near(m.x, ax - bx) && near(m.y, ay - by));
        let n = -a;
        prop_assert!(n.x == -ax && n.y == -ay);
    }

    #[test]
    fn mat3_operations(m in m3(), o in m3(), v in v3()) {
        let r = m.m;
        let mv = m.mul_vec(v);
        let want = [
            r[0][0] * v.x + r[0][1] * v.y + r[0][2] * v.z,
            r[1][0] * v.x + r[1][1] * v.y + r[1][2] * v.z,
            r[2][0] * v.x + r[2][1] * v.y + r[2][2] * v.z,
        ];
        prop_assert!(near(mv.x, want[0]) && near(mv.y, want[1]) && near(mv.z, want[2]));
        prop_assert_eq!(m * v, mv);
        let t = m.transpose();
        let p = m.mul_mat(o);
        for i in 0..3 {
            for j in 0..3 {
                prop_assert_eq!(t.m[i][j], r[j][i]);
                let e = r[i][0] * o.m[0][j] + r[i][1] * o.m[1][j] + r[i][2] * o.m[2][j];
                prop_assert!(near(p.m[i][j], e));
            }
            let c = m.column(i);
            prop_assert_eq!((c.x, c.y, c.z), (r[0][i], r[1][i], r[2][i]));
        }
        prop_assert_eq!(m * o, p);
        prop_assert_eq!(Mat3::identity().mul_mat(m), m);
    }

    #[test]
    fn mat2_operations(a in prop::array::uniform4(-5.0f64..5.0), vx in -5.0f64..5.0, vy in -5.0f64..5.0) {
        let m = Mat2::from_rows([a[0], a[1]], [a[2], a[3]]);
        prop_assert!(near(m.det(), a[0] * a[3] - a[1] * a[2]));
        let t = m.transpose();
        prop_assert_eq!(t.m, [[a[0], a[2]], [a[1], a[3]]]);
        let v = m.mul_vec(Vec2::new(vx, vy));
        prop_assert!(near(v.x, a[0] * vx + a[1] * vy) && near(v.y, a[2] * vx + a[3] * vy));
    }
}

#[test]
fn identity_zero_and_finiteness() {
    let i = Mat3::<f64>::identity();
    assert_eq!(i.m, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]]);
    let z = Vec3::<f64>::zero();
    assert_eq!((z.x, z.y, z.z), (0.0, 0.0, 0.0));
    // past the last column, the last (no panic path)
    let c = i.column(3);
    assert_eq!((c.x, c.y, c.z), (0.0, 0.0, 1.0));
    assert!(Vec3::new(1.0f64, 2.0, 3.0).is_finite());
    for k in 0..3 {
        let mut a = [1.0f64, 2.0, 3.0];
        a[k] = f64::NAN;
        assert!(!Vec3::new(a[0], a[1], a[2]).is_finite(), "component {k}");
    }
    assert!(Vec2::new(1.0f64, 2.0).is_finite());
    assert!(!Vec2::new(f64::INFINITY, 2.0).is_finite());
    assert!(!Vec2::new(1.0, f64::NAN).is_finite());
    // every element of a matrix counts, NaN and both infinities alike
    assert!(i.is_finite());
    for k in 0..9 {
        for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            let mut m = i;
            m.m[k / 3][k % 3] = bad;
            assert!(!m.is_finite(), "element {k} = {bad}");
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
    let points = [Vec3::zero(); 4];
    let mut r = Mat3::identity();
    assert!(g.leg_vectors_rotated(posture, &r, &points).is_ok());
    r.m[1][2] = f64::NAN;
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
