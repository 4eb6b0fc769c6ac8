//! Skid steering and courses on fresh runs: the turn's sense and rate, a course followed and
//! finished, the start pose turned.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_ctrl::guidance::FollowLaw;
use wlv_ctrl::{Mode, Params};
use wlv_sim::{run, Course, Localization, Outcome, Signal, SimConfig, Simulation, VecRecorder};

/// `skyhook-robust` of the bundled scenarios (stiff legs, on-board vertical estimator).
fn skyhook_robust() -> SimConfig {
    let mut c = SimConfig {
        controller: Params {
            mode: Mode::Skyhook,
            ..Params::default()
        },
        ..SimConfig::default()
    };
    c.controller.skyhook.kpz = 30000.0;
    c.controller.skyhook.kdz = 2000.0;
    c.controller.estimator.source = wlv_ctrl::VerticalSource::Inertial;
    c.setpoint.height_reference = wlv_ctrl::HeightReference::World;
    c.setpoint.height_m = Signal::constant(0.435);
    c
}

/// The true yaw rate's mean over `from..to`, deg/s (from the heading's change).
fn mean_yaw_rate(r: &VecRecorder, from: f64, to: f64) -> f64 {
    let at = |t: f64| {
        r.samples
            .iter()
            .find(|s| s.t_s >= t - 1e-9)
            .map(|s| s.attitude.yaw_rad.to_degrees())
            .unwrap()
    };
    let mut d = at(to) - at(from);
    d = (d + 180.0).rem_euclid(360.0) - 180.0;
    d / (to - from)
}

/// Turning on the spot at 45 deg/s, left and right, asked from 0.3 s and ramped to 0.6 s (as
/// `turn-in-place`): from 1 s (the target) every half second's mean rate is within 10 %,
/// and the wheel torques are what the skid-steer
/// resistance asks (docs/steering.md: `mu N cos(atan(b / a)) r`, with the wheels where the legs
/// hold them: pulled in by the turn's inset) within 20 %.
#[test]
fn turning_on_the_spot_turns_at_the_asked_rate_either_way() {
    for sign in [1.0, -1.0] {
        let mut c = skyhook_robust();
        c.duration_s = 4.0;
        c.setpoint.yaw_rate_deg_s = Signal(vec![[0.3, 0.0], [0.6, 45.0 * sign]]);
        let mut r = VecRecorder::default();
        let summary = run(c, &mut r).unwrap();
        assert_eq!(summary.outcome, Outcome::Completed);
        // every window that starts on a tenth of a second, 1.0 - 1.5 s to 3.5 - 4.0 s
        for k in 0..=25 {
            let from = 1.0 + 0.1 * f64::from(k);
            let rate = mean_yaw_rate(&r, from, from + 0.5);
            assert!(
                (rate - 45.0 * sign).abs() < 4.5,
                "asked {} deg/s, turned at {rate:.1} from {from} s",
                45.0 * sign
            );
        }
        let steady: Vec<&wlv_sim::Sample> = r
            .samples
            .iter()
            .filter(|s| s.t_s >= 1.5 && s.t_s <= 4.0)
            .collect();
        // the contact patch positions in the body's heading frame, mean over the legs
        let (mut a, mut b) = (0.0, 0.0);
        for s in &steady {
            let (sy, cy) = s.attitude.yaw_rad.sin_cos();
            for w in &s.wheel_centre_m {
                let (dx, dy) = (w.x - s.position_m.x, w.y - s.position_m.y);
                a += (cy * dx + sy * dy).abs();
                b += (-sy * dx + cy * dy).abs();
            }
        }
        let n = (4 * steady.len()) as f64;
        let (a, b) = (a / n, b / n);
        assert!(a < 0.25, "the wheels were not pulled in: a = {a:.3} m");
        let g = wlv_kin::VehicleGeometry::<f64>::default();
        let load = wlv_sim::Plant::default().total_mass_kg() * 9.80665 / 4.0;
        let expect = 0.9 * load * (b / a).atan().cos() * g.wheel_radius_m;
        let mean_torque = steady
            .iter()
            .flat_map(|s| [2, 5, 8, 11].map(|k| s.joints[k].applied_nm.abs()))
            .sum::<f64>()
            / n;
        assert!(
            (mean_torque - expect).abs() < 0.2 * expect,
            "wheel torque {mean_torque:.2} N m, derived {expect:.2} (a {a:.3}, b {b:.3} m)"
        );
        // on the spot: the centre of mass wanders about a decimetre in 3 s of turning, within
        // the wheels' footprint (measured 0.117 and 0.112 m, 0.076 m before the yaw loop's
        // gains were raised; the loads are not equal, so neither are the slips)
        let last = r.samples.last().unwrap();
        let moved = last.position_m.x.hypot(last.position_m.y);
        assert!(moved < 0.15, "the centre of mass moved {moved:.3} m");
    }
}

/// Without a yaw-rate set point nothing steers: the four wheels get one target, as in the
/// thesis, and a straight run stays straight.
#[test]
fn without_a_yaw_rate_nothing_steers() {
    let mut c = SimConfig {
        duration_s: 3.0,
        ..SimConfig::default()
    };
    c.setpoint.wheel_speed_deg_s = Signal(vec![[0.3, 0.0], [0.8, 100.0]]);
    let mut r = VecRecorder::default();
    run(c, &mut r).unwrap();
    let last = r.samples.last().unwrap();
    assert!(!last.setpoint.yaw_control);
    assert!(last.attitude.yaw_rad.abs() < 1e-3 && last.position_m.y.abs() < 1e-3);
}

/// A short open course with a 90 deg corner, on the true pose: guidance drives it and stops at
/// its end, by either law. Both cut or overshoot the corner (measured 0.27 m off it at worst by
/// pure pursuit, 0.47 m by Stanley: the yaw rate lags what they ask, see docs/steering.md); the
/// bound is a gross one, 2.5 lookaheads.
#[test]
fn a_course_is_followed_to_its_end() {
    for law in [FollowLaw::PurePursuit, FollowLaw::Stanley] {
        let mut c = skyhook_robust();
        c.duration_s = 16.0;
        c.course = Some(Course {
            waypoints_m: vec![[0.0, 0.0], [3.0, 0.0], [3.0, 3.0]],
            speed_m_s: 0.6,
            localization: Localization::Truth,
            law,
            ..Course::default()
        });
        let path = c.course.as_ref().unwrap().path().unwrap();
        let mut r = VecRecorder::default();
        let summary = run(c, &mut r).unwrap();
        assert_eq!(summary.outcome, Outcome::Completed, "{law:?}");
        let done = r
            .samples
            .iter()
            .find(|s| s.guidance.is_some_and(|g| g.done))
            .expect("the course was not finished");
        assert!(done.t_s < 15.0, "{law:?} finished at {}", done.t_s);
        // the run ends a second after the course, not at its duration
        assert!(
            (summary.sim_time_s - (done.t_s + 1.0)).abs() < 0.02,
            "ended at {} s, the course at {} s",
            summary.sim_time_s,
            done.t_s
        );
        let end = r.samples.last().unwrap().position_m;
        assert!(
            (end.x - 3.0).hypot(end.y - 3.0) < 0.3,
            "{law:?} ended at {end:?}"
        );
        let worst = r
            .samples
            .iter()
            .map(|s| {
                path.cross_track_m(wlv_kin::Vec2::new(s.position_m.x, s.position_m.y))
                    .abs()
            })
            .fold(0.0, f64::max);
        assert!(worst < 1.0, "{law:?}: {worst} m off the course");
    }
}

/// The start pose turns the whole vehicle: its legs are where wlv-kin puts them, turned.
#[test]
fn a_turned_start_places_every_wheel_turned() {
    let c = SimConfig {
        start_x_m: 1.0,
        start_y_m: -2.0,
        start_yaw_deg: 90.0,
        ..SimConfig::default()
    };
    let sim = Simulation::new(c).unwrap();
    let s = sim.sample();
    assert!((s.attitude.yaw_rad.to_degrees() - 90.0).abs() < 1e-3);
    let g = wlv_kin::VehicleGeometry::<f64>::default();
    for leg in wlv_kin::LegId::ALL {
        let w = g.wheel_in_body(leg, g.default_angles(leg));
        // turned 90 deg: body x is world y, body y is world -x
        let expect = s.position_m + wlv_kin::Vec3::new(-w.y, w.x, w.z);
        let got = s.wheel_centre_m[leg.index()];
        assert!((got - expect).norm() < 1e-4, "{leg}: {got:?} vs {expect:?}");
    }
    assert!((s.position_m.x - 1.0).abs() < 1e-6 && (s.position_m.y + 2.0).abs() < 1e-6);
}

/// `circle_radius_m`: a closed circle from the origin heading +x, turning left; it excludes
/// waypoints and has a range, each error naming the field.
#[test]
fn a_circle_course_is_a_circle_through_the_origin() {
    let c = Course {
        circle_radius_m: 2.5,
        ..Course::default()
    };
    let w = c.waypoints();
    assert_eq!(w.len(), wlv_sim::CIRCLE_POINTS);
    for p in w.iter() {
        let r = p[0].hypot(p[1] - 2.5);
        assert!((r - 2.5).abs() < 1e-12, "{p:?} is {r} m from the centre");
    }
    assert!(c.is_closed());
    let start = c.start_pose();
    assert_eq!((start.x_m, start.y_m), (0.0, 0.0));
    assert!(
        start.yaw_rad > 0.0 && start.yaw_rad < 0.1,
        "{}",
        start.yaw_rad
    );
    // the second waypoint is to the left: the circle turns left
    assert!(w[1][1] > 0.0);
    assert!(c.guidance().is_ok());
    let outline = c.outline();
    assert_eq!(outline.first(), outline.last());
    for bad in [
        Course {
            circle_radius_m: 0.1,
            ..Course::default()
        },
        Course {
            circle_radius_m: 2.0,
            waypoints_m: vec![[0.0, 0.0], [1.0, 0.0]],
            ..Course::default()
        },
    ] {
        let e = bad.guidance().unwrap_err().to_string();
        assert!(e.contains("course.circle_radius_m"), "{e}");
    }
}

/// `course.start_s`: the vehicle stands until then (guidance asks nothing), and its dead
/// reckoning learns the accelerometer's bias standing (the filter's bias is in the heading's
/// level frame, the body's at yaw 0); out of range is an error naming the field.
#[test]
fn a_course_waits_for_its_start_and_the_standing_robot_learns_its_bias() {
    let mut c = skyhook_robust();
    c.duration_s = 5.0;
    c.sensors.accel_bias_m_s2 = [0.05, -0.05, 0.0];
    c.course = Some(Course {
        waypoints_m: vec![[0.0, 0.0], [5.0, 0.0]],
        start_s: 3.0,
        ..Course::default()
    });
    let mut sim = Simulation::new(c.clone()).unwrap();
    while sim.time_s() < 2.99 {
        assert!(sim.step());
    }
    let s = sim.sample();
    assert!(s.guidance.is_none(), "guidance ran before its start");
    assert!(s.position_m.x.abs() < 0.01, "{:?}", s.position_m);
    let b = sim
        .odometry()
        .expect("a course runs dead reckoning")
        .accel_bias_m_s2;
    assert!(
        (b[0] - 0.05).abs() < 0.01 && (b[1] + 0.05).abs() < 0.01,
        "bias learnt {b:?}"
    );
    while sim.time_s() < 5.0 {
        assert!(sim.step());
    }
    assert!(
        sim.sample().position_m.x > 0.2,
        "{:?}",
        sim.sample().position_m
    );
    for bad in [-1.0, 601.0, f64::NAN] {
        let mut c = c.clone();
        c.course.as_mut().unwrap().start_s = bad;
        let e = Simulation::new(c).err().expect("accepted").to_string();
        assert!(e.contains("course.start_s"), "{e}");
    }
}

/// The step target: at 0.5 m/s on flat ground, yaw-rate steps 0 -> 30 -> -30 -> 0 deg/s
/// (and mirrored), each held 3 s: from 0.5 s after each step on, the rate (over 0.1 s, from the
/// heading) stays within 10 % of 30 deg/s of the step's value. It failed (49 deg/s at 0.45 s)
/// before the yaw loop's integral was scaled with the wheelbase.
#[test]
fn yaw_rate_steps_settle_within_ten_percent_in_half_a_second() {
    for sign in [1.0, -1.0] {
        let mut c = skyhook_robust();
        c.duration_s = 12.0;
        c.setpoint.speed_m_s = Signal(vec![[0.0, 0.0], [1.0, 0.5]]);
        let steps = [(3.0, 30.0 * sign), (6.0, -30.0 * sign), (9.0, 0.0)];
        let mut rate = vec![[0.0, 0.0]];
        let mut before = 0.0;
        for (t, to) in steps {
            rate.push([t, before]);
            rate.push([t + 0.001, to]);
            before = to;
        }
        c.setpoint.yaw_rate_deg_s = Signal(rate);
        let mut r = VecRecorder::default();
        assert_eq!(run(c, &mut r).unwrap().outcome, Outcome::Completed);
        for (t, want) in steps {
            for k in 0..50 {
                let at = t + 0.5 + 0.05 * f64::from(k);
                let got = mean_yaw_rate(&r, at - 0.05, at + 0.05);
                assert!(
                    (got - want).abs() <= 3.0,
                    "stepped to {want} deg/s at {t} s: {got:.1} at {at:.2} s"
                );
            }
        }
    }
}
