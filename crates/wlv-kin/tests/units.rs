//! wlv-kin's small parts one by one, each against a value computed here by hand or by another
//! route: what a mutation trial found untested (`cargo mutants -p wlv-kin`).

#![allow(clippy::unwrap_used, clippy::expect_used)]

use proptest::prelude::*;
use wlv_kin::{
    Attitude, Branch, JointAngles, KinError, LegId, LegLinks, Mat3, Vec2, Vec3, VehicleGeometry,
};

const LINKS: LegLinks<f64> = LegLinks {
    thigh_m: 0.29,
    calf_m: 0.28,
};

#[test]
fn an_attitude_is_finite_only_when_all_three_angles_are() {
    assert!(Attitude::new(0.1, -0.2, 3.0).is_finite());
    for bad in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
        assert!(!Attitude::new(bad, 0.0, 0.0).is_finite());
        assert!(!Attitude::new(0.0, bad, 0.0).is_finite());
        assert!(!Attitude::new(0.0, 0.0, bad).is_finite());
    }
}

fn rx(a: f64) -> Mat3<f64> {
    Mat3::new(1.0, 0.0, 0.0, 0.0, a.cos(), -a.sin(), 0.0, a.sin(), a.cos())
}
fn ry(a: f64) -> Mat3<f64> {
    Mat3::new(a.cos(), 0.0, a.sin(), 0.0, 1.0, 0.0, -a.sin(), 0.0, a.cos())
}
fn rz(a: f64) -> Mat3<f64> {
    Mat3::new(a.cos(), -a.sin(), 0.0, a.sin(), a.cos(), 0.0, 0.0, 0.0, 1.0)
}

proptest! {
    /// Eq 2-6 as the product of the three elementary rotations, yaw included.
    #[test]
    fn world_from_body_is_rz_ry_rx(r in -3.0f64..3.0, p in -1.5f64..1.5, y in -3.0f64..3.0) {
        let m = Attitude::new(r, p, y).world_from_body();
        let want = rz(y) * ry(p) * rx(r);
        for (a, b) in m.iter().zip(want.iter()) {
            prop_assert!((a - b).abs() < 1e-12, "{m:?} vs {want:?}");
        }
        let back = Attitude::from_world_from_body(m);
        prop_assert!((back.roll_rad - r).abs() < 1e-9 && (back.pitch_rad - p).abs() < 1e-9 && (back.yaw_rad - y).abs() < 1e-9);
    }

    /// The wheel's velocity `J q'` is the time derivative of its position (central
    /// differences).
    #[test]
    fn wheel_velocity_is_the_derivative_of_the_position(h in 0.2f64..3.0, k in -3.0f64..3.0, hd in -5.0f64..5.0, kd in -5.0f64..5.0) {
        let q = JointAngles::new(h, k);
        let v = LINKS.wheel_velocity_in_hip(q, JointAngles::new(hd, kd));
        let dt = 1e-6;
        let a = LINKS.wheel_in_hip(JointAngles::new(h - hd * dt, k - kd * dt));
        let b = LINKS.wheel_in_hip(JointAngles::new(h + hd * dt, k + kd * dt));
        let fd = Vec2::new((b.x - a.x) / (2.0 * dt), (b.y - a.y) / (2.0 * dt));
        prop_assert!((v.x - fd.x).abs() < 1e-6 && (v.y - fd.y).abs() < 1e-6, "{v:?} vs {fd:?}");
    }

    /// The knee is the thigh's length from the hip along the hip angle.
    #[test]
    fn the_knee_is_a_thigh_away_along_the_hip_angle(h in -3.0f64..3.0, k in -3.0f64..3.0) {
        let p = LINKS.knee_in_hip(JointAngles::new(h, k));
        prop_assert!((p.x - 0.29 * h.cos()).abs() < 1e-12 && (p.y - 0.29 * h.sin()).abs() < 1e-12);
        // and the wheel a calf further along the calf's angle
        let w = LINKS.wheel_in_hip(JointAngles::new(h, k));
        prop_assert!(((w.x - p.x) - 0.28 * (h + k).cos()).abs() < 1e-12);
    }

    /// Out of reach, the clamped IK moves the target onto the reachable circle its clamped
    /// knee allows, in the target's direction, and says so.
    #[test]
    fn a_clamped_target_lands_on_the_margin_circle(angle in 0.7f64..1.2, far in 0.6f64..2.0, margin in 0.01f64..0.3) {
        let target = Vec2::new(far * angle.cos(), far * angle.sin());
        let c = LINKS.ik_clamped(Branch::Knee, target, margin).unwrap();
        prop_assert!(c.clamped);
        // the knee `margin` from straight: |p|^2 = l1^2 + l2^2 + 2 l1 l2 cos(margin)
        let reach = (0.29f64 * 0.29 + 0.28 * 0.28 + 2.0 * 0.29 * 0.28 * margin.cos()).sqrt();
        prop_assert!((c.reached_m.norm() - reach).abs() < 1e-9, "{} vs {reach}", c.reached_m.norm());
        prop_assert!((c.angles.knee_rad.abs() - margin).abs() < 1e-9);
        prop_assert!((c.miss_m - (c.reached_m - target).norm()).abs() < 1e-12);
        // the hip is not clamped at these directions: the reached point is on the target's ray
        prop_assert!((c.miss_m - (far - reach)).abs() < 1e-9);
        prop_assert!((c.reached_m.y.atan2(c.reached_m.x) - angle).abs() < 1e-9);
    }

    /// Inside the reach and away from the edges nothing is clamped and the target is hit.
    #[test]
    fn an_inner_target_is_reached_unclamped(h in 0.3f64..1.2, k in 0.4f64..2.5) {
        let target = LINKS.wheel_in_hip(JointAngles::new(h, k));
        let c = LINKS.ik_clamped(Branch::Knee, target, 0.02).unwrap();
        prop_assert!(!c.clamped);
        prop_assert!(c.miss_m < 1e-9);
        prop_assert!((c.angles.hip_rad - h).abs() < 1e-9 && (c.angles.knee_rad - k).abs() < 1e-9);
    }
}

#[test]
fn the_clamped_hip_stays_a_margin_inside_its_domain() {
    // straight ahead at x > 0 asks a rear (knee) leg for a hip near 0, its domain's edge
    let c = LINKS
        .ik_clamped(Branch::Knee, Vec2::new(0.4, -0.05), 0.1)
        .unwrap();
    assert!(c.clamped);
    assert!(
        (c.angles.hip_rad - 0.1).abs() < 1e-12,
        "{}",
        c.angles.hip_rad
    );
    // a target behind the hip asks a front (elbow) leg for a hip past pi
    let c = LINKS
        .ik_clamped(Branch::Elbow, Vec2::new(-0.4, -0.05), 0.1)
        .unwrap();
    assert!(
        (c.angles.hip_rad - (std::f64::consts::PI - 0.1)).abs() < 1e-12,
        "{}",
        c.angles.hip_rad
    );
    // a target at the hip itself: the hip at mid-domain
    let c = LINKS
        .ik_clamped(Branch::Knee, Vec2::new(0.0f64, 0.0), 0.1)
        .unwrap();
    assert!(c.clamped);
    assert!((c.angles.hip_rad - std::f64::consts::FRAC_PI_4).abs() < 0.6);
    assert!(LINKS
        .ik_clamped(Branch::Knee, Vec2::new(f64::NAN, 0.0), 0.1)
        .is_err());
    assert!(LINKS
        .ik_clamped(Branch::Knee, Vec2::new(0.3, 0.1), f64::NAN)
        .is_err());
}

#[test]
fn reach_limits_are_the_sum_and_the_difference_of_the_links() {
    assert!((LINKS.max_reach_m() - 0.57).abs() < 1e-15);
    assert!((LINKS.min_reach_m() - 0.01).abs() < 1e-15);
    let short_thigh = LegLinks {
        thigh_m: 0.2f64,
        calf_m: 0.3,
    };
    assert!((short_thigh.min_reach_m() - 0.1).abs() < 1e-15);
    // exactly at the reach limits the IK still answers; a hair beyond it does not
    let at = |r: f64| Vec2::new(r * 0.6f64.cos(), r * 0.6f64.sin());
    assert!(!matches!(
        LINKS.ik_geometric(Branch::Knee, at(0.57)),
        Err(KinError::TooFar { .. })
    ));
    assert!(matches!(
        LINKS.ik_geometric(Branch::Knee, at(0.5701)),
        Err(KinError::TooFar { .. })
    ));
    assert!(!matches!(
        LINKS.ik_geometric(Branch::Knee, at(0.01)),
        Err(KinError::TooNear { .. })
    ));
    assert!(matches!(
        LINKS.ik_geometric(Branch::Knee, at(0.0099)),
        Err(KinError::TooNear { .. })
    ));
}

#[test]
fn an_error_says_how_far_out_it_is() {
    let far: KinError<f64> = KinError::TooFar {
        leg: None,
        distance_m: 0.6,
        reach_m: 0.57,
    };
    assert!((far.excess() - 0.03).abs() < 1e-12);
    let near: KinError<f64> = KinError::TooNear {
        leg: None,
        distance_m: 0.004,
        reach_m: 0.01,
    };
    assert!((near.excess() - 0.006).abs() < 1e-12);
    let below: KinError<f64> = KinError::OutsideJointDomain {
        leg: None,
        joint: wlv_kin::Joint::Hip,
        angle_rad: -0.25,
        min_rad: 0.0,
        max_rad: 1.5,
    };
    assert!((below.excess() - 0.25).abs() < 1e-12);
    let above: KinError<f64> = KinError::OutsideJointDomain {
        leg: None,
        joint: wlv_kin::Joint::Knee,
        angle_rad: 2.0,
        min_rad: 0.0,
        max_rad: 1.5,
    };
    assert!((above.excess() - 0.5).abs() < 1e-12);
}

#[test]
fn hips_sit_at_their_corners_and_hip_frames_in_the_wheel_planes() {
    let g = VehicleGeometry::<f64>::default();
    for (leg, x, y) in [
        (LegId::FrontLeft, 0.32, 0.15),
        (LegId::FrontRight, 0.32, -0.15),
        (LegId::RearLeft, -0.32, 0.15),
        (LegId::RearRight, -0.32, -0.15),
    ] {
        let h = g.hip_in_body(leg);
        assert!(
            (h.x - x).abs() < 1e-12 && (h.y - y).abs() < 1e-12 && (h.z + 0.05).abs() < 1e-12,
            "{leg}: {h:?}"
        );
        let o = g.hip_frame_origin_in_body(leg);
        let out = 0.05 * y.signum();
        assert!(
            (o.x - x).abs() < 1e-12
                && (o.y - (y + out)).abs() < 1e-12
                && (o.z + 0.05).abs() < 1e-12,
            "{leg}: {o:?}"
        );
    }
}

#[test]
fn geometry_limits_are_exclusive_where_they_say_so() {
    let g = VehicleGeometry::<f64>::default();
    let bad = |g: VehicleGeometry<f64>, field: &str| match g.validate() {
        Err(KinError::InvalidGeometry { field: f, .. }) => assert_eq!(f, field),
        other => panic!("{field}: {other:?}"),
    };
    bad(
        VehicleGeometry {
            thigh_length_m: 10.0,
            ..g
        },
        "thigh_length_m",
    );
    bad(
        VehicleGeometry {
            calf_length_m: 0.0,
            ..g
        },
        "calf_length_m",
    );
    bad(
        VehicleGeometry {
            hip_front_x_m: 0.0,
            ..g
        },
        "hip_front_x_m",
    );
    bad(
        VehicleGeometry {
            hip_rear_x_m: 0.0,
            ..g
        },
        "hip_rear_x_m",
    );
    bad(VehicleGeometry { hip_y_m: 0.0, ..g }, "hip_y_m");
    bad(
        VehicleGeometry {
            hip_z_m: f64::NAN,
            ..g
        },
        "hip_z_m",
    );
    bad(
        VehicleGeometry {
            wheel_outboard_m: -0.01,
            ..g
        },
        "wheel_outboard_m",
    );
    // a wheel in the leg's plane is allowed
    assert!(VehicleGeometry {
        wheel_outboard_m: 0.0,
        ..g
    }
    .validate()
    .is_ok());
    let edge = |hip: f64, knee: f64| JointAngles::new(hip, knee);
    use std::f64::consts::{FRAC_PI_2, PI};
    bad(
        VehicleGeometry {
            front_default: edge(FRAC_PI_2, -2.0),
            ..g
        },
        "front_default.hip_rad",
    );
    bad(
        VehicleGeometry {
            front_default: edge(PI, -2.0),
            ..g
        },
        "front_default.hip_rad",
    );
    bad(
        VehicleGeometry {
            front_default: edge(2.6, 0.0),
            ..g
        },
        "front_default.knee_rad",
    );
    bad(
        VehicleGeometry {
            front_default: edge(2.6, -PI),
            ..g
        },
        "front_default.knee_rad",
    );
    bad(
        VehicleGeometry {
            rear_default: edge(0.0, 2.0),
            ..g
        },
        "rear_default.hip_rad",
    );
    bad(
        VehicleGeometry {
            rear_default: edge(FRAC_PI_2, 2.0),
            ..g
        },
        "rear_default.hip_rad",
    );
    bad(
        VehicleGeometry {
            rear_default: edge(0.5, 0.0),
            ..g
        },
        "rear_default.knee_rad",
    );
    bad(
        VehicleGeometry {
            rear_default: edge(0.5, PI),
            ..g
        },
        "rear_default.knee_rad",
    );
    let _ = Vec3::new(0.0, 0.0, 0.0);
}

#[test]
fn legs_and_joints_have_their_names_sides_and_domains() {
    let names: Vec<&str> = LegId::ALL.iter().map(|l| l.frame_name()).collect();
    assert_eq!(names, ["fl", "fr", "rl", "rr"]);
    let left: Vec<bool> = LegId::ALL.iter().map(|l| l.is_left()).collect();
    assert_eq!(left, [true, false, true, false]);
    assert_eq!(wlv_kin::Joint::Hip.name(), "hip");
    assert_eq!(wlv_kin::Joint::Knee.name(), "knee");
    use std::f64::consts::{FRAC_PI_2, PI};
    // open domains: inside, each edge, and each coordinate alone outside
    let knee = Branch::Knee; // rear legs: hip (0, pi/2), knee (0, pi)
    assert!(knee.contains(JointAngles::new(0.5f64, 1.0)));
    for (h, k) in [
        (0.0, 1.0),
        (FRAC_PI_2, 1.0),
        (0.5, 0.0),
        (0.5, PI),
        (-0.1, 1.0),
        (0.5, 3.2),
    ] {
        assert!(!knee.contains(JointAngles::new(h, k)), "rear ({h}, {k})");
    }
    let elbow = Branch::Elbow; // front legs: hip (pi/2, pi), knee (-pi, 0)
    assert!(elbow.contains(JointAngles::new(2.6f64, -2.0)));
    for (h, k) in [
        (FRAC_PI_2, -2.0),
        (PI, -2.0),
        (2.6, 0.0),
        (2.6, -PI),
        (2.6, 0.1),
    ] {
        assert!(!elbow.contains(JointAngles::new(h, k)), "front ({h}, {k})");
    }
    assert!(JointAngles::new(1.0f64, 2.0).is_finite());
    assert!(!JointAngles::new(f64::NAN, 2.0).is_finite());
    assert!(!JointAngles::new(1.0, f64::INFINITY).is_finite());
}

/// A front leg asked for a point behind and above its hip needs a hip angle past pi: the
/// error reports that angle unwrapped near the front domain (pi/2, pi), not as a negative
/// angle, and names the hip.
#[test]
fn an_out_of_domain_hip_is_reported_near_its_domain() {
    match LINKS.ik_geometric(Branch::Elbow, Vec2::new(-0.3, -0.1)) {
        Err(KinError::OutsideJointDomain {
            joint: wlv_kin::Joint::Hip,
            angle_rad,
            min_rad,
            max_rad,
            ..
        }) => {
            assert!(
                angle_rad > std::f64::consts::PI && angle_rad < 1.5 * std::f64::consts::PI,
                "{angle_rad}"
            );
            assert!(
                (min_rad - std::f64::consts::FRAC_PI_2).abs() < 1e-12
                    && (max_rad - std::f64::consts::PI).abs() < 1e-12
            );
        }
        other => panic!("{other:?}"),
    }
    // a rear leg asked for a point ahead and above its hip: a hip angle just below 0
    match LINKS.ik_geometric(Branch::Knee, Vec2::new(0.4, -0.15)) {
        Err(KinError::OutsideJointDomain {
            joint: wlv_kin::Joint::Hip,
            angle_rad,
            ..
        }) => assert!(
            angle_rad < 0.0 && angle_rad > -std::f64::consts::FRAC_PI_2,
            "{angle_rad}"
        ),
        other => panic!("{other:?}"),
    }
}

/// The clamped IK's margin is held to at most 45 deg (a larger one would leave no workspace).
#[test]
fn the_ik_margin_is_at_most_a_quarter_turn() {
    let target = Vec2::new(0.3f64, 0.6);
    let big = LINKS.ik_clamped(Branch::Knee, target, 1.2).unwrap();
    let quarter = LINKS
        .ik_clamped(Branch::Knee, target, std::f64::consts::FRAC_PI_4)
        .unwrap();
    assert_eq!(big.angles, quarter.angles);
    assert!((big.angles.knee_rad - std::f64::consts::FRAC_PI_4).abs() < 1e-12);
}

/// f32's hypot is infinite when either side is, even beside a NaN (IEEE 754's hypot).
#[test]
fn hypot_of_an_infinity_is_infinite() {
    use wlv_kin::Real;
    assert_eq!(<f32 as Real>::hypot(f32::INFINITY, f32::NAN), f32::INFINITY);
    assert_eq!(
        <f32 as Real>::hypot(f32::NAN, f32::NEG_INFINITY),
        f32::INFINITY
    );
    assert_eq!(<f32 as Real>::hypot(3.0, 4.0), 5.0);
}
