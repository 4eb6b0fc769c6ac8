//! wlv-kin against the thesis and against itself: round trips, Jacobians, posed bodies,
//! Table 5-2, and bad input. Property tests run in f64 and f32.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use wlv_kin::{
    Attitude, Branch, JointAngles, KinError, LegId, LegLinks, Posture, Real, Vec2, Vec3,
    VehicleGeometry,
};

fn links<T: Real>() -> LegLinks<T> {
    VehicleGeometry::<T>::default().links()
}

/// A joint configuration strictly inside the branch's domain, `margin` rad from its edges.
fn angles_in(branch: Branch, margin: f64) -> impl Strategy<Value = JointAngles<f64>> {
    let (h0, h1) = branch.hip_domain::<f64>();
    let (k0, k1) = branch.knee_domain::<f64>();
    ((h0 + margin)..(h1 - margin), (k0 + margin)..(k1 - margin))
        .prop_map(|(h, k)| JointAngles::new(h, k))
}

fn branch() -> impl Strategy<Value = Branch> {
    prop_oneof![Just(Branch::Elbow), Just(Branch::Knee)]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// The wheel position and Jacobian from one set of sines and cosines are the two
    /// separate calls' bit for bit, in f64 and f32, anywhere in the joints' plane.
    #[test]
    fn wheel_and_jacobian_is_the_two_calls_bit_for_bit(h in -7.0f64..7.0, k in -7.0f64..7.0) {
        let q = JointAngles::new(h, k);
        let l = links::<f64>();
        let (w, j) = l.wheel_and_jacobian(q);
        prop_assert_eq!((w.x.to_bits(), w.y.to_bits()), {
            let v = l.wheel_in_hip(q);
            (v.x.to_bits(), v.y.to_bits())
        });
        prop_assert_eq!(j.data.0.map(|r| r.map(f64::to_bits)), l.jacobian(q).data.0.map(|r| r.map(f64::to_bits)));
        let q32 = JointAngles::new(h as f32, k as f32);
        let l32 = links::<f32>();
        let (w, j) = l32.wheel_and_jacobian(q32);
        let v = l32.wheel_in_hip(q32);
        prop_assert_eq!((w.x.to_bits(), w.y.to_bits()), (v.x.to_bits(), v.y.to_bits()));
        prop_assert_eq!(j.data.0.map(|r| r.map(f32::to_bits)), l32.jacobian(q32).data.0.map(|r| r.map(f32::to_bits)));
    }

    /// FK(IK(p)) = p over the reachable workspace (reachable = the image of the joint domain).
    #[test]
    fn fk_of_ik_is_identity_f64(b in branch(), q in angles_in(Branch::Elbow, 1e-3), qr in angles_in(Branch::Knee, 1e-3)) {
        let q = if b == Branch::Elbow { q } else { qr };
        let l = links::<f64>();
        let p = l.wheel_in_hip(q);
        let back = l.ik_geometric(b, p).expect("a point from the domain is reachable");
        let p2 = l.wheel_in_hip(back);
        prop_assert!((p2 - p).norm() < 1e-9, "p {p:?} -> {p2:?}");
    }

    #[test]
    fn fk_of_ik_is_identity_f32(b in branch(), q in angles_in(Branch::Elbow, 1e-2), qr in angles_in(Branch::Knee, 1e-2)) {
        let q = if b == Branch::Elbow { q } else { qr };
        let l = links::<f32>();
        let q32 = JointAngles::new(q.hip_rad as f32, q.knee_rad as f32);
        let p = l.wheel_in_hip(q32);
        // A margin of 1e-2 rad from the straight leg keeps f32 rounding inside the domain.
        match l.ik_geometric(b, p) {
            Ok(back) => {
                let p2 = l.wheel_in_hip(back);
                prop_assert!((p2 - p).norm() < 1e-4, "p {p:?} -> {p2:?}");
            }
            Err(e) => prop_assert!(false, "{e} for {q32:?}"),
        }
    }

    /// IK(FK(q)) = q over the joint domain (away from the singular straight and folded legs,
    /// where the angles are ill-determined by the point).
    #[test]
    fn ik_of_fk_is_identity(b in branch(), q in angles_in(Branch::Elbow, 1e-3), qr in angles_in(Branch::Knee, 1e-3)) {
        let q = if b == Branch::Elbow { q } else { qr };
        let l = links::<f64>();
        let back = l.ik_geometric(b, l.wheel_in_hip(q)).expect("reachable");
        // sin(t2) >= 1e-3 here: the knee is recovered from acos to ~eps/sin(t2).
        prop_assert!((back.hip_rad - q.hip_rad).abs() < 1e-9, "{q:?} -> {back:?}");
        prop_assert!((back.knee_rad - q.knee_rad).abs() < 1e-9, "{q:?} -> {back:?}");
    }

    /// The geometric and the algebraic method agree, on success and on failure.
    #[test]
    fn geometric_and_algebraic_ik_agree(b in branch(), x in -0.6..0.6f64, y in -0.6..0.6f64) {
        let l = links::<f64>();
        let t = Vec2::new(x, y);
        match (l.ik_geometric(b, t), l.ik_algebraic(b, t)) {
            (Ok(g), Ok(a)) => {
                prop_assert!((g.hip_rad - a.hip_rad).abs() < 1e-12);
                prop_assert!((g.knee_rad - a.knee_rad).abs() < 1e-12);
            }
            (Err(_), Err(_)) => {}
            (g, a) => prop_assert!(false, "disagree at {t:?}: {g:?} vs {a:?}"),
        }
    }

    /// The analytic Jacobian (Eq 4-9) matches central finite differences of the FK.
    #[test]
    fn jacobian_matches_finite_differences(h in 0.0..std::f64::consts::PI, k in -3.1..3.1f64) {
        let l = links::<f64>();
        let q = JointAngles::new(h, k);
        let j = l.jacobian(q);
        let d = 1e-6;
        let dh = (l.wheel_in_hip(JointAngles::new(h + d, k)) - l.wheel_in_hip(JointAngles::new(h - d, k))).scale(0.5 / d);
        let dk = (l.wheel_in_hip(JointAngles::new(h, k + d)) - l.wheel_in_hip(JointAngles::new(h, k - d))).scale(0.5 / d);
        // Truncation error of central differences ~ l d^2 / 6, rounding ~ eps / d.
        let tol = 1e-8;
        prop_assert!((j.m11 - dh.x).abs() < tol && (j.m21 - dh.y).abs() < tol, "{j:?} vs {dh:?}");
        prop_assert!((j.m12 - dk.x).abs() < tol && (j.m22 - dk.y).abs() < tol, "{j:?} vs {dk:?}");
    }

    /// J^T F does the virtual work: tau . dq = F . dp for a small joint motion.
    #[test]
    fn joint_torques_do_the_virtual_work(q in angles_in(Branch::Elbow, 1e-2), fx in -500.0..500.0f64, fy in -500.0..500.0f64) {
        let l = links::<f64>();
        let f = Vec2::new(fx, fy);
        let tau = l.joint_torques(q, f);
        let dq = JointAngles::new(1e-7, -2e-7);
        let dp = l.wheel_in_hip(JointAngles::new(q.hip_rad + dq.hip_rad, q.knee_rad + dq.knee_rad)) - l.wheel_in_hip(q);
        let work_joint = tau.hip_nm * dq.hip_rad + tau.knee_nm * dq.knee_rad;
        prop_assert!((work_joint - f.dot(&dp)).abs() < 1e-9 * (1.0 + f.norm()));
    }

    /// Placing the body at (pitch, height) with the joint angles from IK puts every wheel
    /// centre back on its nominal point of the construction plane.
    #[test]
    fn posed_body_puts_wheels_on_nominal_points(pitch_deg in -15.0..15.0f64, h in 0.22..0.50f64) {
        let g = VehicleGeometry::<f64>::default();
        let posture = Posture { roll_rad: 0.0, pitch_rad: pitch_deg.to_radians(), stand_height_m: h };
        let Ok(q) = g.joint_angles_for(posture) else { return Ok(()); };
        let r = Attitude::new(0.0, posture.pitch_rad, 0.0).world_from_body();
        let com = Vec3::new(0.0, 0.0, h);
        for (leg, nominal) in LegId::ALL.into_iter().zip(g.nominal_wheel_points()) {
            let wheel = com + r * g.wheel_in_body(leg, q[leg.index()]);
            prop_assert!((wheel - nominal).norm() < 1e-9, "{leg}: {wheel:?} vs {nominal:?}");
        }
    }

    /// With roll the two-joint leg cannot reach the nominal point (it is off the leg's plane):
    /// the wheel lands at the nominal point's height and x, and misses only along the world's y,
    /// by exactly the `sideways_m` the calculator reports; so the posed body's roll and pitch
    /// are exactly the ones asked (the wheels still span the construction plane).
    #[test]
    fn with_roll_wheels_miss_only_sideways(roll_deg in -12.0..12.0f64, pitch_deg in -10.0..10.0f64, h in 0.25..0.45f64) {
        let g = VehicleGeometry::<f64>::default();
        let posture = Posture { roll_rad: roll_deg.to_radians(), pitch_rad: pitch_deg.to_radians(), stand_height_m: h };
        let Ok(q) = g.joint_angles_for(posture) else { return Ok(()); };
        let vectors = g.leg_vectors(posture).expect("finite");
        let r = Attitude::new(posture.roll_rad, posture.pitch_rad, 0.0).world_from_body();
        let com = Vec3::new(0.0, 0.0, h);
        for (leg, nominal) in LegId::ALL.into_iter().zip(g.nominal_wheel_points()) {
            let wheel = com + r * g.wheel_in_body(leg, q[leg.index()]);
            let miss = wheel - nominal;
            let sideways = vectors[leg.index()].sideways_m;
            prop_assert!((miss - Vec3::new(0.0, sideways, 0.0)).norm() < 1e-9, "{leg}: miss {miss:?}, sideways {sideways}");
            // about h sin(roll): a few centimetres at most here
            prop_assert!(sideways.abs() <= 1.2 * (h + 0.1) * posture.roll_rad.sin().abs() + 1e-9, "{leg}: {sideways}");
        }
    }

    /// rpy -> matrix -> rpy is the identity away from the gimbal lock, and the matrix is
    /// reproduced exactly at it.
    #[test]
    fn attitude_round_trip(r in -3.1..3.1f64, p in -1.5..1.5f64, y in -3.1..3.1f64) {
        let a = Attitude::new(r, p, y);
        let back = Attitude::from_world_from_body(a.world_from_body());
        prop_assert!((back.roll_rad - r).abs() < 1e-9 && (back.pitch_rad - p).abs() < 1e-9 && (back.yaw_rad - y).abs() < 1e-9, "{a:?} -> {back:?}");
    }

    #[test]
    fn attitude_gimbal_lock_keeps_the_rotation(r in -3.1..3.1f64, y in -3.1..3.1f64, up in any::<bool>()) {
        let p = if up { std::f64::consts::FRAC_PI_2 } else { -std::f64::consts::FRAC_PI_2 };
        let m = Attitude::new(r, p, y).world_from_body();
        let back = Attitude::from_world_from_body(m);
        prop_assert_eq!(back.yaw_rad, 0.0);
        let m2 = back.world_from_body();
        for i in 0..3 { for k in 0..3 {
            prop_assert!((m[(i, k)] - m2[(i, k)]).abs() < 1e-7, "{m:?} vs {m2:?}");
        }}
    }

    /// The clamping IK always returns angles in the domain, and returns the exact answer
    /// without clamping for reachable targets.
    #[test]
    fn clamped_ik_stays_in_domain(b in branch(), x in -0.8..0.8f64, y in -0.8..0.8f64) {
        let l = links::<f64>();
        let t = Vec2::new(x, y);
        let c = l.ik_clamped(b, t, 1e-3).expect("finite");
        prop_assert!(b.contains(c.angles));
        prop_assert!((l.wheel_in_hip(c.angles) - c.reached_m).norm() < 1e-12);
        if let Ok(q) = l.ik_geometric(b, t) {
            if b.contains(JointAngles::new(q.hip_rad, q.knee_rad)) && l.singularity_margin(q) > 2e-3 && !c.clamped {
                prop_assert!((c.angles.hip_rad - q.hip_rad).abs() < 1e-12);
            }
        } else {
            prop_assert!(c.clamped && c.miss_m > 0.0);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// The reach-only clamped IK gives the full one's reached point and clamp flag bit for
    /// bit (in f32, as the controller runs it), anywhere: inside, out of reach, and at hip
    /// angles within a few thousandths of a radian of the clamp bounds, where it must fall
    /// back to the atan2.
    #[test]
    fn reach_only_ik_is_the_full_ik_bit_for_bit(
        b in branch(),
        margin in prop_oneof![Just(0.0f32), Just(0.02f32), 0.0f32..0.8],
        anywhere in any::<bool>(),
        x in -0.8f32..0.8, y in -0.8f32..0.8,
        near_upper in any::<bool>(), off in -4e-3f32..4e-3, knee in 0.05f32..3.0, scale in 0.98f32..1.02,
    ) {
        let l = links::<f32>();
        let limits = wlv_kin::IkLimits::new(margin);
        let target = if anywhere {
            Vec2::new(x, y)
        } else {
            // a target whose hip angle sits `off` from a clamp bound
            let (h0, h1) = b.hip_domain::<f32>();
            let m = limits.margin_rad();
            let hip = if near_upper { h1 - m + off } else { h0 + m + off };
            let k = b.knee_domain::<f32>();
            let knee = if k.0 < 0.0 { -knee } else { knee };
            let w = l.wheel_in_hip(JointAngles::new(hip, knee));
            Vec2::new(w.x * scale, w.y * scale)
        };
        let full = l.ik_clamped_within(b, target, &limits).unwrap();
        let reach = l.reach_clamped_within(b, target, &limits).unwrap();
        prop_assert_eq!(reach.reached_m.x.to_bits(), full.reached_m.x.to_bits());
        prop_assert_eq!(reach.reached_m.y.to_bits(), full.reached_m.y.to_bits());
        prop_assert_eq!(reach.clamped, full.clamped);
    }
}

/// The reach-only IK refuses what the full one refuses, and clamps at the hip bounds.
#[test]
fn reach_only_ik_refuses_non_finite_targets_and_clamps() {
    let l = links::<f64>();
    let limits = wlv_kin::IkLimits::new(0.05);
    assert!(l
        .reach_clamped_within(Branch::Knee, Vec2::new(f64::NAN, 0.3), &limits)
        .is_err());
    // straight ahead of the hip: hip angle 0, below the knee branch's lower bound 0.05
    let ahead = Vec2::new(0.4, 0.0);
    let r = l
        .reach_clamped_within(Branch::Knee, ahead, &limits)
        .unwrap();
    let f = l.ik_clamped_within(Branch::Knee, ahead, &limits).unwrap();
    assert!(r.clamped && r.reached_m == f.reached_m, "{r:?} {f:?}");
    // a reachable target well inside: nothing moved
    let inside = l.wheel_in_hip(JointAngles::new(0.8, 1.2));
    let r = l
        .reach_clamped_within(Branch::Knee, inside, &limits)
        .unwrap();
    assert!(!r.clamped && (r.reached_m - inside).norm() < 1e-12, "{r:?}");
}

/// Table 5-2: pitch 10 deg, roll 0, height 0.335 m, every leg within 0.01 deg.
#[test]
fn table_5_2_joint_angles_at_10_deg_pitch() {
    let table = [
        (LegId::FrontLeft, 142.7027, -132.39),
        (LegId::FrontRight, 142.7027, -132.39),
        (LegId::RearLeft, 26.0514, 106.3955),
        (LegId::RearRight, 26.0514, 106.3955),
    ];
    let p = |g: &VehicleGeometry<f64>| {
        g.joint_angles_for(Posture {
            roll_rad: 0.0,
            pitch_rad: 10f64.to_radians(),
            stand_height_m: 0.335,
        })
    };
    let q = p(&VehicleGeometry::default()).expect("the thesis's posture is reachable");
    let q32 = VehicleGeometry::<f32>::default()
        .joint_angles_for(Posture {
            roll_rad: 10f32.to_radians() * 0.0,
            pitch_rad: 10f32.to_radians(),
            stand_height_m: 0.335,
        })
        .expect("reachable in f32");
    for (leg, hip, knee) in table {
        let a = q[leg.index()];
        assert!(
            (a.hip_rad.to_degrees() - hip).abs() < 0.01,
            "{leg} hip {}",
            a.hip_rad.to_degrees()
        );
        assert!(
            (a.knee_rad.to_degrees() - knee).abs() < 0.01,
            "{leg} knee {}",
            a.knee_rad.to_degrees()
        );
        let b = q32[leg.index()];
        assert!(
            (b.hip_rad.to_degrees() as f64 - hip).abs() < 0.01,
            "{leg} f32 hip"
        );
        assert!(
            (b.knee_rad.to_degrees() as f64 - knee).abs() < 0.01,
            "{leg} f32 knee"
        );
    }
}

/// The default posture: wheels 0.285 m below the hips and 8.66 mm toward the body centre.
#[test]
fn default_posture_matches_spec() {
    let g = VehicleGeometry::<f64>::default();
    g.validate().expect("the thesis's geometry is valid");
    for leg in LegId::ALL {
        let p = g.links().wheel_in_hip(g.default_angles(leg));
        let toward_centre = if leg.is_front() { -p.x } else { p.x };
        assert!(
            (p.y - 0.285).abs() < 1e-12 && (toward_centre - 0.0086603).abs() < 1e-6,
            "{leg} {p:?}"
        );
    }
    let q = g
        .joint_angles_for(Posture::level(0.335))
        .expect("reachable");
    for leg in LegId::ALL {
        let d = g.default_angles(leg);
        assert!((q[leg.index()].hip_rad - d.hip_rad).abs() < 1e-12);
        assert!((q[leg.index()].knee_rad - d.knee_rad).abs() < 1e-12);
    }
}

#[test]
fn nan_and_infinite_inputs_are_errors() {
    let g = VehicleGeometry::<f64>::default();
    let l = g.links();
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(matches!(
            l.ik_geometric(Branch::Elbow, Vec2::new(bad, 0.2)),
            Err(KinError::NonFinite { .. })
        ));
        assert!(matches!(
            l.ik_algebraic(Branch::Knee, Vec2::new(0.0, bad)),
            Err(KinError::NonFinite { .. })
        ));
        assert!(matches!(
            l.ik_clamped(Branch::Knee, Vec2::new(0.0, bad), 1e-3),
            Err(KinError::NonFinite { .. })
        ));
        let p = Posture {
            roll_rad: 0.0,
            pitch_rad: bad,
            stand_height_m: 0.3,
        };
        assert!(matches!(
            g.joint_angles_for(p),
            Err(KinError::NonFinite {
                input: "posture",
                ..
            })
        ));
        let p = Posture {
            roll_rad: 0.0,
            pitch_rad: 0.0,
            stand_height_m: bad,
        };
        assert!(matches!(g.leg_vectors(p), Err(KinError::NonFinite { .. })));
    }
}

#[test]
fn out_of_reach_postures_name_the_leg_and_the_excess() {
    let g = VehicleGeometry::<f64>::default();
    // Too high: the straight leg is 0.57 m, the hip sits 0.05 m below the centre of mass.
    let e = g.joint_angles_for(Posture::level(0.70)).unwrap_err();
    match e {
        KinError::TooFar {
            leg: Some(LegId::FrontLeft),
            distance_m,
            reach_m,
        } => {
            assert!((reach_m - 0.57).abs() < 1e-12);
            assert!((distance_m - (0.65f64.powi(2) + 0.0086603f64.powi(2)).sqrt()).abs() < 1e-6);
        }
        other => panic!("expected TooFar on FL, got {other:?}"),
    }
    let msg = e.to_string();
    assert!(msg.contains("leg FL") && msg.contains("beyond"), "{msg}");
    // Too low for the joint domain: the body under the hips needs hip angles past 180 deg.
    let e = g.joint_angles_for(Posture::level(0.02)).unwrap_err();
    assert!(
        matches!(
            e,
            KinError::OutsideJointDomain { leg: Some(_), .. }
                | KinError::TooNear { leg: Some(_), .. }
        ),
        "{e:?}"
    );
    assert!(e.excess() > 0.0);
    // Pitched so far that the rear legs cannot follow.
    let e = g
        .joint_angles_for(Posture {
            roll_rad: 0.0,
            pitch_rad: 40f64.to_radians(),
            stand_height_m: 0.335,
        })
        .unwrap_err();
    assert!(e.leg().is_some() && e.excess() > 0.0, "{e:?}");
    // A point behind a front leg's hip needs a hip angle beyond 180 deg.
    let e = g
        .links()
        .ik_geometric(Branch::Elbow, Vec2::new(-0.4, -0.05))
        .unwrap_err();
    assert!(matches!(e, KinError::OutsideJointDomain { .. }), "{e:?}");
}

#[test]
fn invalid_geometry_names_the_field() {
    let d = VehicleGeometry::<f64>::default();
    let cases: [(VehicleGeometry<f64>, &str); 8] = [
        (
            VehicleGeometry {
                thigh_length_m: -0.29,
                ..d
            },
            "thigh_length_m",
        ),
        (
            VehicleGeometry {
                calf_length_m: f64::NAN,
                ..d
            },
            "calf_length_m",
        ),
        (
            VehicleGeometry {
                wheel_radius_m: 0.0,
                ..d
            },
            "wheel_radius_m",
        ),
        (
            VehicleGeometry {
                hip_front_x_m: -0.1,
                ..d
            },
            "hip_front_x_m",
        ),
        (
            VehicleGeometry {
                hip_rear_x_m: 0.1,
                ..d
            },
            "hip_rear_x_m",
        ),
        (VehicleGeometry { hip_y_m: 0.0, ..d }, "hip_y_m"),
        (
            VehicleGeometry {
                front_default: JointAngles::from_deg(80.0, -120.0),
                ..d
            },
            "front_default.hip_rad",
        ),
        (
            VehicleGeometry {
                stand_height_m: 0.9,
                ..d
            },
            "stand_height_m",
        ),
    ];
    for (g, field) in cases {
        match g.validate() {
            Err(KinError::InvalidGeometry { field: f, .. }) => assert_eq!(f, field),
            other => panic!("{field}: expected InvalidGeometry, got {other:?}"),
        }
    }
    let e = VehicleGeometry {
        rear_default: JointAngles::from_deg(30.0, -10.0),
        ..d
    }
    .validate()
    .unwrap_err();
    assert!(
        e.to_string().contains("rear_default.knee_rad") && e.to_string().contains("0 < knee < 180"),
        "{e}"
    );
}

#[test]
fn singularity_margin_is_zero_straight_and_one_at_right_angle() {
    let l = links::<f64>();
    assert!(l.singularity_margin(JointAngles::new(1.5, 0.0)) < 1e-15);
    assert!(
        (l.singularity_margin(JointAngles::new(2.0, -std::f64::consts::FRAC_PI_2)) - 1.0).abs()
            < 1e-15
    );
    // det J = l1 l2 sin t2.
    let q = JointAngles::new(2.6, -2.1);
    assert!(
        (wlv_kin::MatrixExt::determinant(&l.jacobian(q)) - 0.29 * 0.28 * (-2.1f64).sin()).abs()
            < 1e-15
    );
}

/// Signed zeros: the f32 sine keeps the zero's sign as libm's does, and the rotation's shortcut
/// for zero angles gives the bits of the general path (a roll, a pitch or a yaw of +-0).
#[test]
fn zero_angles_keep_their_sign_and_the_rotation_its_bits() {
    use wlv_kin::Real;
    for z in [0.0f32, -0.0] {
        let (s, c) = <f32 as Real>::sin_cos(z);
        assert_eq!((s.to_bits(), c), (libm::sinf(z).to_bits(), 1.0), "{z}");
    }
    fn general<T: Real>(a: Attitude<T>) -> [[T; 3]; 3] {
        // Eq 2-6 written out with every sine and cosine taken
        let (sr, cr) = a.roll_rad.sin_cos();
        let (sp, cp) = a.pitch_rad.sin_cos();
        let (sy, cy) = a.yaw_rad.sin_cos();
        [
            [cy * cp, -sy * cr + cy * sp * sr, sy * sr + cy * sp * cr],
            [sy * cp, cy * cr + sy * sp * sr, -cy * sr + sy * sp * cr],
            [-sp, cp * sr, cp * cr],
        ]
    }
    let bits32 = |m: [[f32; 3]; 3]| m.map(|r| r.map(f32::to_bits));
    let bits64 = |m: [[f64; 3]; 3]| m.map(|r| r.map(f64::to_bits));
    for r in [0.0, -0.0, 0.1] {
        for p in [0.0, -0.0, -0.2] {
            for y in [0.0, -0.0, 0.3] {
                let a32 = Attitude::new(r as f32, p as f32, y as f32);
                assert_eq!(
                    bits32(a32.world_from_body().transpose().data.0),
                    bits32(general(a32)),
                    "{a32:?}"
                );
                let a64 = Attitude::new(r, p, y);
                assert_eq!(
                    bits64(a64.world_from_body().transpose().data.0),
                    bits64(general(a64)),
                    "{a64:?}"
                );
            }
        }
    }
}

/// The f32 sine and cosine (f32 arithmetic only, for the MCU) stay within their stated bound,
/// 2.5e-7, of the true values, on a dense grid over the joint-angle range and on random
/// arguments up to the 8192 rad where the fast path ends.
#[test]
fn fast_f32_sine_and_cosine_are_within_their_bound() {
    use wlv_kin::Real;
    let check = |x: f32| {
        let (s, c) = <f32 as Real>::sin_cos(x);
        let (ts, tc) = f64::from(x).sin_cos();
        let e = (f64::from(s) - ts).abs().max((f64::from(c) - tc).abs());
        assert!(
            e <= 2.5e-7,
            "x = {x}: sin {s} vs {ts}, cos {c} vs {tc}, error {e:e}"
        );
        assert_eq!(<f32 as Real>::sin(x).to_bits(), s.to_bits());
        assert_eq!(<f32 as Real>::cos(x).to_bits(), c.to_bits());
        e
    };
    let mut worst: f64 = 0.0;
    for i in -200_000..=200_000 {
        worst = worst.max(check(i as f32 * 5e-5));
    }
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    for _ in 0..200_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let x = ((seed >> 40) as f32 / (1u64 << 24) as f32 * 2.0 - 1.0) * 8192.0;
        worst = worst.max(check(x));
    }
    println!("worst error {worst:e}");
    // beyond the fast range, libm's sincosf bit for bit up to 2^28 pi/2; NaN for NaN and
    // infinities
    for _ in 0..20_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        // log-uniform magnitudes from 8192 to 4.2e8, either sign
        let t = (seed >> 40) as f64 / (1u64 << 24) as f64;
        let x = (8192.0 * (4.2e8f64 / 8192.0).powf(t)) as f32;
        let x = if seed & 1 == 0 { x } else { -x };
        let (s, c) = <f32 as Real>::sin_cos(x);
        let (ls, lc) = libm::sincosf(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (ls.to_bits(), lc.to_bits()),
            "x = {x}"
        );
    }
    assert_eq!(<f32 as Real>::sin(1e6).to_bits(), libm::sinf(1e6).to_bits());
    for x in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        let (s, c) = <f32 as Real>::sin_cos(x);
        assert!(s.is_nan() && c.is_nan(), "{x}: {s}, {c}");
    }
    // beyond 2^28 pi/2 (f32 angles 32 rad or more apart), the sine and cosine of x modulo
    // the f64 nearest 2 pi (fmod is exact), within 1e-7
    let mut huge: Vec<f32> = vec![4.3e8, -1e9, 3.0e12, 1e30, f32::MAX, -f32::MAX];
    for _ in 0..2_000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        // every exponent from 2^29 to the largest, any mantissa
        let bits = (((seed >> 11) as u32) & 0x807f_ffff) | ((157 + (seed % 97) as u32) << 23);
        huge.push(f32::from_bits(bits));
    }
    for x in huge {
        let (s, c) = <f32 as Real>::sin_cos(x);
        let r = libm::fmod(f64::from(x), std::f64::consts::TAU);
        let e = (f64::from(s) - r.sin())
            .abs()
            .max((f64::from(c) - r.cos()).abs());
        assert!(
            e < 1e-7,
            "{x}: ({s}, {c}) against ({}, {}): {e:e}",
            r.sin(),
            r.cos()
        );
        // odd and even as the true functions are
        let (sn, cn) = <f32 as Real>::sin_cos(-x);
        assert_eq!(
            (sn.to_bits(), cn.to_bits()),
            ((-s).to_bits(), c.to_bits()),
            "{x}"
        );
    }
    // and it is not libm's f64-based routine (which would make this test vacuous)
    let differs = (0..10_000).any(|i| {
        let x = i as f32 * 1e-3;
        <f32 as Real>::sin(x).to_bits() != libm::sinf(x).to_bits()
    });
    assert!(differs);
}

/// The f32 atan2 (f32 arithmetic only, for the MCU) stays within 4e-7 rad of the true angle
/// over every direction and a wide range of lengths, and hands zeros, infinities and NaN to
/// libm.
#[test]
fn fast_f32_atan2_is_within_its_bound() {
    use wlv_kin::Real;
    let mut worst: f64 = 0.0;
    let mut seed = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 40) as f64 / (1u64 << 24) as f64
    };
    for i in 0..400_000 {
        // every direction, lengths from 1e-6 to 1e6 (and a dense sweep of the unit circle)
        let (y, x) = if i < 100_000 {
            let a = (i as f64 / 100_000.0 * 2.0 - 1.0) * std::f64::consts::PI;
            (a.sin() as f32, a.cos() as f32)
        } else {
            let a = (next() * 2.0 - 1.0) * std::f64::consts::PI;
            let r = 10f64.powf(next() * 12.0 - 6.0);
            ((r * a.sin()) as f32, (r * a.cos()) as f32)
        };
        let got = f64::from(<f32 as Real>::atan2(y, x));
        let want = f64::from(y).atan2(f64::from(x));
        // atan2 jumps by 2 pi across the negative x axis: compare on the circle
        let mut e = (got - want).abs();
        e = e.min((e - 2.0 * std::f64::consts::PI).abs());
        assert!(
            e <= 4e-7,
            "atan2({y}, {x}) = {got}, true {want}, error {e:e}"
        );
        worst = worst.max(e);
    }
    println!("worst error {worst:e}");
    for (y, x) in [
        (0.0f32, 1.0f32),
        (-0.0, -1.0),
        (0.0, -1.0),
        (1.0, 0.0),
        (f32::INFINITY, 1.0),
        (1.0, f32::NEG_INFINITY),
    ] {
        assert_eq!(
            <f32 as Real>::atan2(y, x).to_bits(),
            libm::atan2f(y, x).to_bits(),
            "atan2({y}, {x})"
        );
    }
    assert!(<f32 as Real>::atan2(f32::NAN, 1.0).is_nan());
    // not libm's (which would make the bound vacuous)
    assert!((0..1000).any(|i| {
        let x = 1.0 + i as f32 * 1e-3;
        <f32 as Real>::atan2(0.7, x).to_bits() != libm::atan2f(0.7, x).to_bits()
    }));
}
