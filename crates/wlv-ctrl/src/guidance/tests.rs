//! Guidance's and dead reckoning's tests.

use super::*;
use wlv_kin::JointAngles;

fn square(closed: bool) -> Path<f64> {
    Path::new(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]], closed).unwrap()
}

#[test]
fn a_path_refuses_too_few_or_too_many_points_and_repeats() {
    assert_eq!(
        Path::<f64>::new(&[[0.0, 0.0]], false).err(),
        Some(GuidanceError::WaypointCount(1))
    );
    let many = [[0.0, 0.0]; MAX_WAYPOINTS + 1];
    assert_eq!(
        Path::<f64>::new(&many, false).err(),
        Some(GuidanceError::WaypointCount(65))
    );
    assert_eq!(
        Path::new(&[[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]], false).err(),
        Some(GuidanceError::Repeated(2))
    );
    assert_eq!(
        Path::new(&[[0.0, 0.0], [f64::NAN, 0.0]], false).err(),
        Some(GuidanceError::NotFinite(1))
    );
    // a closed path's last point joining its first is a repeat too
    assert_eq!(
        Path::new(&[[0.0, 0.0], [1.0, 0.0], [0.0, 0.0]], true).err(),
        Some(GuidanceError::Repeated(0))
    );
}

#[test]
fn lengths_curvatures_and_cross_track() {
    assert_eq!(square(false).length_m(), 12.0);
    assert_eq!(square(true).length_m(), 16.0);
    // a right-angle corner with 4 m legs: the circle through the three has radius 2 sqrt 2
    let k = square(true).curvature_at(1);
    assert!((k - 1.0 / (2.0 * 2f64.sqrt())).abs() < 1e-12, "{k}");
    assert_eq!(square(false).curvature_at(0), 0.0);
    // points on a circle of radius 3 give 1/3
    let circle: [[f64; 2]; 12] = core::array::from_fn(|i| {
        let a = i as f64 * core::f64::consts::TAU / 12.0;
        [3.0 * a.cos(), 3.0 * a.sin()]
    });
    let c = Path::new(&circle, true).unwrap();
    assert!((c.curvature_at(5) - 1.0 / 3.0).abs() < 1e-12);
    let p = square(true);
    assert!((p.cross_track_m(Vec2::new(2.0, 0.5)) - 0.5).abs() < 1e-12);
    assert!((p.cross_track_m(Vec2::new(2.0, -0.25)) + 0.25).abs() < 1e-12);
}

/// The accessors, and the direction at every vertex: an open path's ends take their one
/// segment's, the others (and every vertex of a closed path) bisect their two segments.
#[test]
fn counts_and_directions_at_the_vertices() {
    let (open, closed) = (square(false), square(true));
    assert_eq!(
        (open.len(), open.is_empty(), open.is_closed()),
        (4, false, false)
    );
    assert_eq!(
        (closed.len(), closed.is_closed(), closed.segments()),
        (4, true, 4)
    );
    assert_eq!(open.segments(), 3);
    let h = core::f64::consts::FRAC_1_SQRT_2;
    for (path, i, want) in [
        (&open, 0, [1.0, 0.0]),
        (&open, 1, [h, h]),
        (&open, 2, [-h, h]),
        (&open, 3, [-1.0, 0.0]),
        (&closed, 0, [h, -h]),
        (&closed, 3, [-h, -h]),
        // modulo the count
        (&closed, 5, [h, h]),
    ] {
        let t = path.tangent_at(i);
        assert!(
            (t.x - want[0]).abs() < 1e-12 && (t.y - want[1]).abs() < 1e-12,
            "closed {}: vertex {i}: {t:?}",
            path.is_closed()
        );
    }
    // a path that doubles back has no direction at the reversal: zero, not NaN
    let back = Path::new(&[[0.0, 0.0], [2.0, 0.0], [1.0, 0.0]], false).unwrap();
    assert_eq!(back.tangent_at(1), Vec2::new(0.0, 0.0));
}

/// The sensor readings of a body moving forward at `v` while pitching at `pitch_rate`, its
/// legs flexing at `rates`, every wheel rolling on flat ground without slipping: each
/// wheel's spin over the ground is its centre's forward speed in the world over the radius,
/// the centre's speed found by differencing the forward kinematics of the posed body.
fn rolling(
    g: &VehicleGeometry<f64>,
    v: f64,
    pitch_rate: f64,
    rates: JointAngles<f64>,
) -> Sensors<f64> {
    let q0 = LegId::ALL.map(|leg| g.default_angles(leg));
    let centre_x = |leg: LegId, q: JointAngles<f64>, t: f64| {
        let r = wlv_kin::Attitude::new(0.0, pitch_rate * t, 0.0).world_from_body();
        let q = JointAngles::new(
            q.hip_rad + rates.hip_rad * t,
            q.knee_rad + rates.knee_rad * t,
        );
        v * t + (r * g.wheel_in_body(leg, q)).x
    };
    let h = 1e-6;
    let mut s = Sensors::<f64> {
        dt_s: 0.001,
        ..Sensors::default()
    };
    s.imu.angular_velocity_rad_s.y = pitch_rate;
    for ((l, leg), q) in s.legs.iter_mut().zip(LegId::ALL).zip(q0) {
        let speed = (centre_x(leg, q, h) - centre_x(leg, q, -h)) / (2.0 * h);
        // the spin over the ground is the sum of the rates down the chain (all about y)
        let spin = speed / g.wheel_radius_m;
        *l = crate::LegSensors {
            hip_rad: q.hip_rad,
            hip_rad_s: rates.hip_rad,
            knee_rad: q.knee_rad,
            knee_rad_s: rates.knee_rad,
            wheel_rad_s: spin - rates.hip_rad - rates.knee_rad - pitch_rate,
        };
    }
    s
}

#[test]
fn odometry_reads_the_body_speed_from_rolling_wheels() {
    let g = VehicleGeometry::<f64>::default();
    for (v, pitch_rate, rates) in [
        (0.8, 0.0, JointAngles::new(0.0, 0.0)),
        (0.8, 0.0, JointAngles::new(0.4, -0.7)),
        (-0.5, 0.3, JointAngles::new(0.0, 0.0)),
        (1.2, -0.6, JointAngles::new(-0.3, 0.5)),
    ] {
        let s = rolling(&g, v, pitch_rate, rates);
        let got = Odometry::forward_speed(&g, &s);
        assert!(
            (got - v).abs() < 1e-6,
            "v {v}, pitch rate {pitch_rate}: {got}"
        );
    }
}

/// Dead reckoning along a circle: a forward speed and a yaw rate held give the arc, the
/// midpoint rule exact for it; the distance is the arc's length. With the wheels alone and
/// with the filter, given an accelerometer reading the arc's centripetal acceleration.
#[test]
fn odometry_integrates_an_arc() {
    let g = VehicleGeometry::<f64>::default();
    let (v, yaw_rate) = (0.8, 0.4);
    let mut s = rolling(&g, v, 0.0, JointAngles::new(0.0, 0.0));
    s.imu.angular_velocity_rad_s.z = yaw_rate;
    s.imu.linear_acceleration_m_s2 = Vec3::new(0.0, yaw_rate * v, 9.81);
    let start = Pose2 {
        x_m: 1.0,
        y_m: -2.0,
        yaw_rad: 0.3,
    };
    for inertial in [false, true] {
        let tuning = OdometryTuning {
            inertial,
            ..OdometryTuning::default()
        };
        let mut odo = Odometry::with_tuning(start, tuning);
        // at speed from the start (the filter starts standing still)
        odo.speed_m_s = v;
        let n = 2000;
        for _ in 0..n {
            odo.update(&g, &s);
        }
        let t = f64::from(n) * s.dt_s;
        let radius = v / yaw_rate;
        let yaw = start.yaw_rad + yaw_rate * t;
        let want_x = start.x_m + radius * (yaw.sin() - start.yaw_rad.sin());
        let want_y = start.y_m - radius * (yaw.cos() - start.yaw_rad.cos());
        let p = odo.pose;
        assert!((p.yaw_rad - yaw).abs() < 1e-9, "{inertial}: {p:?}");
        assert!(
            (p.x_m - want_x).abs() < 1e-6 && (p.y_m - want_y).abs() < 1e-6,
            "{inertial}: {p:?}"
        );
        assert!((odo.distance_m - v * t).abs() < 1e-6 && (odo.speed_m_s - v).abs() < 1e-6);
        assert!(odo.lateral_speed_m_s.abs() < 1e-9, "{odo:?}");
        // a reading it cannot use leaves the pose where it was
        let mut stopped = s;
        stopped.dt_s = 0.0;
        let before = odo.pose;
        assert_eq!(odo.update(&g, &stopped), before);
        if !inertial {
            // nose down by 0.2 rad: the horizontal part of the speed
            s.imu.attitude.pitch_rad = 0.2;
            let before = odo.pose;
            odo.update(&g, &s);
            let step = (odo.pose.x_m - before.x_m).hypot(odo.pose.y_m - before.y_m);
            assert!((step - v * 0.2f64.cos() * s.dt_s).abs() < 1e-9, "{step}");
            s.imu.attitude.pitch_rad = 0.0;
        }
    }
}

/// Sensors of a level body driving forward at `v` while its wheel centres climb (or drop)
/// at `climb` m/s relative to it: the legs flex so that each centre keeps the body's pace
/// along x, and each wheel rolls its centre's whole path `hypot(v, climb)`.
fn climbing(g: &VehicleGeometry<f64>, v: f64, climb: f64) -> Sensors<f64> {
    let mut s = Sensors::<f64> {
        dt_s: 0.001,
        ..Sensors::default()
    };
    s.imu.linear_acceleration_m_s2.z = 9.81;
    let links = g.links();
    for (l, leg) in s.legs.iter_mut().zip(LegId::ALL) {
        let q = g.default_angles(leg);
        // in the hip frame (x forward, y down): no x motion, up at `climb`
        let rates = links.jacobian(q).try_inverse().unwrap() * Vec2::new(0.0, -climb);
        let spin = v.hypot(climb) / g.wheel_radius_m;
        *l = crate::LegSensors {
            hip_rad: q.hip_rad,
            hip_rad_s: rates.x,
            knee_rad: q.knee_rad,
            knee_rad_s: rates.y,
            wheel_rad_s: spin - rates.x - rates.y,
        };
    }
    s
}

/// Over a bump each wheel rolls a longer path than the body drives: the plain sum reads
/// `hypot(v, climb)`, the slope-aware one `v`, climbing or dropping.
#[test]
fn the_ground_speed_takes_each_wheel_along_its_slope() {
    let g = VehicleGeometry::<f64>::default();
    for (v, climb) in [(1.0, 0.0), (1.0, 0.5), (1.0, -0.6), (0.4, 0.2)] {
        let s = climbing(&g, v, climb);
        let plain = Odometry::forward_speed(&g, &s);
        let along = Odometry::ground_speed(&g, &s);
        assert!(
            (plain - v.hypot(climb)).abs() < 1e-9,
            "{v} {climb}: {plain}"
        );
        assert!((along - v).abs() < 1e-9, "{v} {climb}: {along}");
    }
    // pitching as well (the centres' velocity then has the body's rate in it): each wheel
    // rolls its centre's whole path, the body's speed is the same
    for (w_y, attitude) in [
        (0.3, wlv_kin::Attitude::new(0.0, 0.0, 0.0)),
        (-0.4, wlv_kin::Attitude::new(0.0, 0.0, 1.0)),
    ] {
        let mut s = climbing(&g, 1.0, 0.5);
        s.imu.attitude = attitude;
        s.imu.angular_velocity_rad_s.y = w_y;
        let w = s.imu.angular_velocity_rad_s;
        for (l, leg) in s.legs.iter_mut().zip(LegId::ALL) {
            let q = JointAngles::new(l.hip_rad, l.knee_rad);
            let rel = g
                .links()
                .wheel_velocity_in_hip(q, JointAngles::new(l.hip_rad_s, l.knee_rad_s));
            let c = Vec3::new(rel.x, 0.0, -rel.y) + w.cross(&g.wheel_in_body(leg, q));
            let spin = (1.0 + c.x).hypot(c.z) / g.wheel_radius_m;
            l.wheel_rad_s = spin - l.hip_rad_s - l.knee_rad_s - w_y;
        }
        let along = Odometry::ground_speed(&g, &s);
        assert!((along - 1.0).abs() < 1e-9, "{w_y}: {along}");
    }
    // a tilted body: the centres' vertical speed is the world's, not the body's z
    let mut s = climbing(&g, 1.0, 0.0);
    s.imu.attitude = wlv_kin::Attitude::new(0.2, -0.3, 0.0);
    for (l, leg) in s.legs.iter_mut().zip(LegId::ALL) {
        let q = JointAngles::new(l.hip_rad, l.knee_rad);
        // the centre moves along the body's z at 0.5 m/s (the legs shorten)
        let rates = g.links().jacobian(q).try_inverse().unwrap() * Vec2::new(0.0, -0.5);
        let up = (s.imu.attitude.world_from_body() * Vec3::new(0.0, 0.0, 0.5)).z;
        let spin = 1.2f64.hypot(up) / g.wheel_radius_m;
        l.hip_rad_s = rates.x;
        l.knee_rad_s = rates.y;
        l.wheel_rad_s = spin - rates.x - rates.y;
        let _ = leg;
    }
    let along = Odometry::ground_speed(&g, &s);
    assert!((along - 1.2).abs() < 1e-9, "tilted: {along}");
    // a wheel whose centre climbs faster than it rolls (lifted, the leg folding): no speed,
    // and not a NaN
    let mut s = climbing(&g, 0.0, 0.5);
    for l in &mut s.legs {
        l.wheel_rad_s = -l.hip_rad_s - l.knee_rad_s;
    }
    assert_eq!(Odometry::ground_speed(&g, &s), 0.0);
    // rolling backwards over the same slope
    let mut s = climbing(&g, 1.0, 0.5);
    for l in &mut s.legs {
        l.wheel_rad_s = -(1.0f64.hypot(0.5) / g.wheel_radius_m) - l.hip_rad_s - l.knee_rad_s;
    }
    assert!((Odometry::ground_speed(&g, &s) + 1.0).abs() < 1e-9);
}

/// Runs the filter for `seconds` on one reading, the body truly at `(u, 0)` with yaw rate
/// `r`; the accelerometer reads the true centripetal acceleration plus `bias`, the wheels
/// `wheels` m/s.
fn dead_reckon(odo: &mut Odometry<f64>, u: f64, r: f64, wheels: f64, bias: [f64; 2], seconds: f64) {
    let g = VehicleGeometry::<f64>::default();
    let mut s = rolling(&g, wheels, 0.0, JointAngles::new(0.0, 0.0));
    s.imu.angular_velocity_rad_s.z = r;
    s.imu.linear_acceleration_m_s2 = Vec3::new(bias[0], r * u + bias[1], 9.81);
    let n = (seconds / s.dt_s).round() as usize;
    for _ in 0..n {
        odo.update(&g, &s);
    }
}

/// A skid-steered turn slips the wheels (here they read 20 % slow): the accelerometer's
/// centripetal reading, 0.5 m/s^2 at 1 m/s and 0.5 rad/s, gives the speed instead. The
/// wheels alone keep the error.
#[test]
fn in_a_turn_the_centripetal_acceleration_gives_the_speed() {
    let mut odo = Odometry::new(at(0.0, 0.0, 0.0));
    odo.speed_m_s = 1.0;
    dead_reckon(&mut odo, 1.0, 0.5, 0.8, [0.0; 2], 10.0);
    assert!((odo.speed_m_s - 1.0).abs() < 0.03, "{odo:?}");
    assert!(odo.lateral_speed_m_s.abs() < 0.03, "{odo:?}");
    let mut wheels = Odometry::with_tuning(
        at(0.0, 0.0, 0.0),
        OdometryTuning {
            inertial: false,
            ..OdometryTuning::default()
        },
    );
    dead_reckon(&mut wheels, 1.0, 0.5, 0.8, [0.0; 2], 1.0);
    assert!((wheels.speed_m_s - 0.8).abs() < 1e-9, "{wheels:?}");
}

/// Driving straight on true wheels, the filter learns the accelerometer's bias (within 10 %
/// in 30 s), and the pose keeps within 1 % of the 30 m driven (what it drifts while
/// learning); with the bias's learning off, the same bias carries the pose sideways.
#[test]
fn driving_straight_the_accelerometer_bias_is_learnt() {
    let bias = [0.05, -0.05];
    let mut odo = Odometry::new(at(0.0, 0.0, 0.0));
    odo.speed_m_s = 1.0;
    dead_reckon(&mut odo, 1.0, 0.0, 1.0, bias, 30.0);
    let b = odo.accel_bias_m_s2;
    assert!(
        (b[0] - bias[0]).abs() < 0.005 && (b[1] - bias[1]).abs() < 0.005,
        "{odo:?}"
    );
    assert!(
        (odo.pose.x_m - 30.0).abs() < 0.2 && odo.pose.y_m.abs() < 0.1,
        "{odo:?}"
    );
    let mut blind = Odometry::with_tuning(
        at(0.0, 0.0, 0.0),
        OdometryTuning {
            initial_bias_m_s2: 0.0,
            bias_walk: 0.0,
            ..OdometryTuning::default()
        },
    );
    blind.speed_m_s = 1.0;
    dead_reckon(&mut blind, 1.0, 0.0, 1.0, bias, 30.0);
    assert!(blind.pose.y_m < -0.3, "{blind:?}");
}

/// Standing still, the accelerometer reads its bias alone: learnt within 10 % in 3 s, and
/// the pose stays put; with the standstill's measurement off, the bias is not learnt.
#[test]
fn standing_still_the_bias_is_learnt() {
    let bias = [0.05, -0.05];
    let mut odo = Odometry::new(at(1.0, 2.0, 0.0));
    dead_reckon(&mut odo, 0.0, 0.0, 0.0, bias, 3.0);
    let b = odo.accel_bias_m_s2;
    assert!(
        (b[0] - bias[0]).abs() < 0.005 && (b[1] - bias[1]).abs() < 0.005,
        "{odo:?}"
    );
    assert!(
        (odo.pose.x_m - 1.0).hypot(odo.pose.y_m - 2.0) < 0.01,
        "{odo:?}"
    );
    let mut blind = Odometry::with_tuning(
        at(1.0, 2.0, 0.0),
        OdometryTuning {
            standstill_error_m_s: 1e3,
            ..OdometryTuning::default()
        },
    );
    dead_reckon(&mut blind, 0.0, 0.0, 0.0, bias, 3.0);
    assert!(blind.accel_bias_m_s2[0].abs() < 0.01, "{blind:?}");
}

/// The noise model: straight, the figures as given and the whole bias gain; in a turn at
/// 0.8 m/s and 0.5 rad/s (0.4 m/s^2) the errors grow by `per_lateral * 0.4` and the bias
/// takes `1 / (1 + (0.4 / 0.05)^2)` of its gain.
#[test]
fn the_noise_grows_with_the_lateral_acceleration() {
    let t = OdometryTuning::<f64>::default();
    assert_eq!(t.in_a_turn(0.0, 1.0), (0.05, 0.02, 1.0));
    let (wheel, side, learn) = t.in_a_turn(-0.5, 0.8);
    assert!((wheel - (0.05 + 2.0 * 0.4)).abs() < 1e-12, "{wheel}");
    assert!((side - (0.02 + 0.2 * 0.4)).abs() < 1e-12, "{side}");
    assert!((learn - 1.0 / 65.0).abs() < 1e-12, "{learn}");
}

/// A tilted body (a cross slope and a grade) driving straight: the accelerometer reads
/// gravity in the body's frame, and the filter, levelling it with the attitude, sees no
/// horizontal acceleration: no bias learnt, the speed held.
#[test]
fn gravity_is_levelled_out_of_the_accelerometer() {
    let g = VehicleGeometry::<f64>::default();
    let attitude = wlv_kin::Attitude::new(0.2, -0.15, 0.4);
    let mut s = rolling(&g, 1.0 / 0.15f64.cos(), 0.0, JointAngles::new(0.0, 0.0));
    s.imu.attitude = attitude;
    s.imu.linear_acceleration_m_s2 =
        attitude.world_from_body().transpose() * Vec3::new(0.0, 0.0, 9.81);
    let mut odo = Odometry::new(at(0.0, 0.0, 0.4));
    odo.speed_m_s = 1.0;
    for _ in 0..5000 {
        odo.update(&g, &s);
    }
    let b = odo.accel_bias_m_s2;
    assert!(b[0].abs() < 1e-6 && b[1].abs() < 1e-6, "{odo:?}");
    assert!((odo.speed_m_s - 1.0).abs() < 1e-6, "{odo:?}");
    assert!(odo.lateral_speed_m_s.abs() < 1e-6, "{odo:?}");
}

/// A sideways push (2 m/s^2 to the left for 0.1 s) while driving at heading 0.3 rad: the
/// pose moves to the heading's left, not along it.
#[test]
fn a_sideways_speed_moves_the_pose_to_the_heading_s_side() {
    let heading = 0.3f64;
    let mut pushed = Odometry::new(at(0.0, 0.0, heading));
    let mut calm = pushed;
    pushed.speed_m_s = 1.0;
    calm.speed_m_s = 1.0;
    dead_reckon(&mut pushed, 1.0, 0.0, 1.0, [0.0, 2.0], 0.1);
    dead_reckon(&mut calm, 1.0, 0.0, 1.0, [0.0, 0.0], 0.1);
    dead_reckon(&mut pushed, 1.0, 0.0, 1.0, [0.0; 2], 1.0);
    dead_reckon(&mut calm, 1.0, 0.0, 1.0, [0.0; 2], 1.0);
    let (dx, dy) = (
        pushed.pose.x_m - calm.pose.x_m,
        pushed.pose.y_m - calm.pose.y_m,
    );
    let side = -heading.sin() * dx + heading.cos() * dy;
    let along = heading.cos() * dx + heading.sin() * dy;
    assert!(side > 0.01, "{dx} {dy}");
    assert!(
        along.abs() < 1e-3 * side,
        "{along} along, {side} to the side"
    );
}

fn mul4(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut c = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            for k in 0..4 {
                c[i][j] += a[i][k] * b[k][j];
            }
        }
    }
    c
}

fn transpose4(a: &[[f64; 4]; 4]) -> [[f64; 4]; 4] {
    let mut t = [[0.0; 4]; 4];
    for i in 0..4 {
        for j in 0..4 {
            t[j][i] = a[i][j];
        }
    }
    t
}

fn close4(a: &[[f64; 4]; 4], b: &[[f64; 4]; 4]) -> bool {
    (0..4).all(|i| (0..4).all(|j| (a[i][j] - b[i][j]).abs() < 1e-12))
}

/// The filter's covariance algebra against the textbook's, written out with full 4 x 4
/// products: the prediction `F P F^T + Q` and each scalar update in Joseph form
/// `(I - K H) P (I - K H)^T + K r K^T`, with the biases' gain scaled by `learn`.
#[test]
fn the_covariance_is_the_kalman_filter_s() {
    let tuning = OdometryTuning {
        accel_noise: 0.3,
        bias_walk: 0.2,
        ..OdometryTuning::default()
    };
    let mut odo = Odometry::with_tuning(at(0.0, 0.0, 0.0), tuning);
    // a full, symmetric positive-definite covariance (L L^T)
    let l = [
        [0.5, 0.0, 0.0, 0.0],
        [0.1, 0.4, 0.0, 0.0],
        [-0.2, 0.05, 0.3, 0.0],
        [0.15, -0.1, 0.02, 0.25],
    ];
    let p0 = mul4(&l, &transpose4(&l));
    odo.covariance = p0;
    let (r, dt) = (0.7, 0.1);
    let mut f = [[0.0; 4]; 4];
    for (i, row) in f.iter_mut().enumerate() {
        row[i] = 1.0;
    }
    f[0][1] = dt * r;
    f[0][2] = -dt;
    f[1][0] = -dt * r;
    f[1][3] = -dt;
    let mut want = mul4(&mul4(&f, &p0), &transpose4(&f));
    for (k, q) in [(0, 0.3), (1, 0.3), (2, 0.2), (3, 0.2)] {
        want[k][k] += q * q * dt;
    }
    odo.predict_covariance(r, dt);
    assert!(
        close4(&odo.covariance, &want),
        "{:?}\n{want:?}",
        odo.covariance
    );
    // a measurement of each speed, the biases taking 0.3 of their gain
    let mut x = [1.0, 0.2, 0.01, -0.02];
    for (k, z, var) in [(0usize, 1.3, 0.05), (1, 0.0, 0.02)] {
        let p = want;
        let s = p[k][k] + var;
        let mut gain: [f64; 4] = core::array::from_fn(|i| p[i][k] / s);
        gain[2] *= 0.3;
        gain[3] *= 0.3;
        let mut want_x = x;
        for i in 0..4 {
            want_x[i] += gain[i] * (z - x[k]);
        }
        let mut ikh = [[0.0; 4]; 4];
        for i in 0..4 {
            ikh[i][i] = 1.0;
            ikh[i][k] -= gain[i];
        }
        want = mul4(&mul4(&ikh, &p), &transpose4(&ikh));
        for i in 0..4 {
            for j in 0..4 {
                want[i][j] += gain[i] * gain[j] * var;
            }
        }
        if k == 0 {
            odo.correct::<0>(&mut x, z, var, 0.3);
        } else {
            odo.correct::<1>(&mut x, z, var, 0.3);
        }
        assert!(
            (0..4).all(|i| (x[i] - want_x[i]).abs() < 1e-12),
            "{x:?} {want_x:?}"
        );
        assert!(
            close4(&odo.covariance, &want),
            "{:?}\n{want:?}",
            odo.covariance
        );
    }
}

/// Standing, a settling jolt (1 m/s^2 for 0.2 s, the body swinging on its legs while the
/// wheels stay put) does not become the bias: the standstill's error is correlated, so
/// the jolt averages out over the seconds standing rather than into the bias at once
/// (measured 0.015 m/s^2 off after 3 s; taken as white, the jolt's 1 m/s^2 is learnt at
/// once and 0.06 is left).
#[test]
fn a_jolt_while_standing_is_not_taken_for_the_bias() {
    let bias = [0.05, -0.05];
    let mut odo = Odometry::new(at(0.0, 0.0, 0.0));
    dead_reckon(&mut odo, 0.0, 0.0, 0.0, [bias[0] + 1.0, bias[1]], 0.2);
    dead_reckon(&mut odo, 0.0, 0.0, 0.0, bias, 3.0);
    let b = odo.accel_bias_m_s2;
    assert!((b[0] - bias[0]).abs() < 0.03, "{odo:?}");
}

/// Wheels spinning on ice (reading 2 m/s while the body keeps 1 m/s) are left out: the
/// speed holds within 5 %, the flag is up while they spin and down once they grip again.
#[test]
fn spinning_wheels_are_left_out() {
    let mut odo = Odometry::new(at(0.0, 0.0, 0.0));
    odo.speed_m_s = 1.0;
    dead_reckon(&mut odo, 1.0, 0.0, 1.0, [0.0; 2], 5.0);
    assert!(!odo.wheels_slipping);
    // the disagreement is the innovation's mean over 0.1 s: 1 - 1/e of the 1 m/s after it
    dead_reckon(&mut odo, 1.0, 0.0, 2.0, [0.0; 2], 0.1);
    assert!(
        odo.slip_mean_m_s > 0.55 && odo.slip_mean_m_s < 0.7,
        "{odo:?}"
    );
    dead_reckon(&mut odo, 1.0, 0.0, 2.0, [0.0; 2], 0.4);
    assert!(odo.wheels_slipping, "{odo:?}");
    assert!((odo.speed_m_s - 1.0).abs() < 0.05, "{odo:?}");
    dead_reckon(&mut odo, 1.0, 0.0, 1.0, [0.0; 2], 0.5);
    assert!(!odo.wheels_slipping, "{odo:?}");
    assert!((odo.speed_m_s - 1.0).abs() < 0.05, "{odo:?}");
    // spinning on, the wheels are taken back after each second left out, until their
    // disagreement has built up again
    let g = VehicleGeometry::<f64>::default();
    let mut spin = rolling(&g, 2.0, 0.0, JointAngles::new(0.0, 0.0));
    spin.imu.linear_acceleration_m_s2.z = 9.81;
    let mut taken = [0usize; 3];
    for k in 0..3000 {
        odo.update(&g, &spin);
        if !odo.wheels_slipping {
            if let Some(n) = taken.get_mut(k / 1000) {
                *n += 1;
            }
        }
    }
    // the first 0.1 s before the gate closes, then a few readings each second
    assert!(taken.iter().all(|&n| (1..=40).contains(&n)), "{taken:?}");
    // without the gate the spin pulls the speed up
    let mut open = Odometry::with_tuning(
        at(0.0, 0.0, 0.0),
        OdometryTuning {
            slip_gate_m_s: 1e9,
            ..OdometryTuning::default()
        },
    );
    open.speed_m_s = 1.0;
    dead_reckon(&mut open, 1.0, 0.0, 1.0, [0.0; 2], 5.0);
    dead_reckon(&mut open, 1.0, 0.0, 2.0, [0.0; 2], 0.5);
    assert!(open.speed_m_s > 1.1, "{open:?}");
}

/// A unicycle's step as guidance asks: turn, then move along the new heading.
fn advance(pose: &mut Pose2<f64>, out: &GuidanceOutput<f64>, dt: f64) {
    pose.yaw_rad += out.yaw_rate_rad_s * dt;
    pose.x_m += out.speed_m_s * pose.yaw_rad.cos() * dt;
    pose.y_m += out.speed_m_s * pose.yaw_rad.sin() * dt;
}

fn at(x_m: f64, y_m: f64, yaw_rad: f64) -> Pose2<f64> {
    Pose2 { x_m, y_m, yaw_rad }
}

#[test]
fn the_start_faces_along_the_first_segment() {
    let path = Path::new(&[[1.0, 1.0], [1.0, 3.0], [4.0, 3.0]], false).unwrap();
    let g = Guidance::new(path, GuidanceParams::default()).unwrap();
    let p = g.start_pose();
    assert_eq!((p.x_m, p.y_m), (1.0, 1.0));
    assert!((p.yaw_rad - core::f64::consts::FRAC_PI_2).abs() < 1e-12);
    // a lookahead of zero seconds (the minimum distance alone) is allowed
    let params = GuidanceParams {
        lookahead_s: 0.0,
        ..GuidanceParams::default()
    };
    assert!(params.validate().is_ok());
}

/// From rest the speed set point rises by `max_accel dt` a step.
#[test]
fn the_speed_ramps_at_the_acceleration_limit() {
    let path = Path::new(&[[0.0, 0.0], [50.0, 0.0]], false).unwrap();
    let mut g = Guidance::new(path, GuidanceParams::default()).unwrap();
    for k in 1..=10 {
        let out = g.step(&at(0.0, 0.0, 0.0), 0.01);
        assert!(
            (out.speed_m_s - 0.005 * f64::from(k)).abs() < 1e-12,
            "{out:?}"
        );
    }
}

/// The point pursued is the lookahead along the path, round a vertex.
#[test]
fn the_pursued_point_is_the_lookahead_along_the_path() {
    let params = GuidanceParams {
        lookahead_min_m: 0.5,
        lookahead_s: 0.0,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(square(true), params).unwrap();
    let out = g.step(&at(3.8, 0.0, 0.0), 0.01);
    let t = out.target_m;
    assert!(
        (t.x - 4.0).abs() < 1e-12 && (t.y - 0.3).abs() < 1e-12,
        "{t:?}"
    );
}

/// Approaching a corner and an open path's end the speed never exceeds the braking curve
/// `sqrt(v_vertex^2 + 2 a d)` (`d` the distance to the vertex, less the lookahead for a
/// corner, which the pursuit turns at once its target passes it), and it follows it on
/// the way in (within 5 % of it, 1 to 3 m out); at the end it stops.
#[test]
fn the_speed_follows_the_braking_curves_of_a_corner_and_the_end() {
    // (the gentler braking needs a longer leg to see the corner in time: 5.9 m ahead)
    for (accel, leg) in [(1.0, 12.0), (0.5, 30.0)] {
        let params = GuidanceParams {
            speed_m_s: 3.0,
            max_lateral_accel_m_s2: 0.5,
            max_accel_m_s2: accel,
            lookahead_min_m: 0.4,
            lookahead_s: 0.0,
            ..GuidanceParams::default()
        };
        // a sharp corner (0.8 m^-1: 0.79 m/s) with a vertex on the straight 1.5 m before
        // it, so that the corner is the second vertex ahead while the braking for it
        // begins, 8.8 m before it at 0.5 m/s^2 (the preview must reach it)
        let path = Path::new(
            &[[0.0, 0.0], [leg - 1.5, 0.0], [leg, 0.0], [leg, 2.0]],
            false,
        )
        .unwrap();
        let kappa = path.curvature_at(2);
        let v_corner = (0.5 / kappa).sqrt();
        let mut g = Guidance::new(path, params).unwrap();
        let mut pose = g.start_pose();
        let dt = 0.01;
        let (mut closest_to_the_curve, mut fastest): (f64, f64) = (0.0, 0.0);
        for _ in 0..40_000 {
            let out = g.step(&pose, dt);
            let v = out.speed_m_s;
            fastest = fastest.max(v);
            // (2 cm of slack: the distance is the vehicle's, not its projection's; a step
            // is 1 cm at 1 m/s)
            if out.segment <= 1 {
                let d = (leg - pose.x_m - 0.4).max(0.0);
                let bound = (v_corner * v_corner + 2.0 * accel * (d + 0.02)).sqrt();
                assert!(
                    v <= bound,
                    "a {accel}: {v} m/s {d} m from the corner ({bound})"
                );
                // on the way in, 1 to 3 m out: braking along the curve, not before it
                if d > 1.0 && d < 3.0 {
                    closest_to_the_curve = closest_to_the_curve.max(v / bound);
                }
            } else {
                let d = (2.0 - pose.y_m).max(0.0);
                let bound = (2.0 * accel * (d + 0.02)).sqrt();
                assert!(v <= bound, "a {accel}: {v} m/s at {d} m from the end");
            }
            if out.done {
                break;
            }
            advance(&mut pose, &out, dt);
        }
        assert!(g.step(&pose, dt).done);
        assert!(fastest > 2.9, "it reached its cruising speed: {fastest}");
        assert!(
            closest_to_the_curve > 0.95,
            "a {accel}: braked early, at most {closest_to_the_curve} of the curve's speed"
        );
    }
}

/// A closed path of two laps: no stop at the start after the first, a stop after the
/// second.
#[test]
fn only_the_last_lap_ends_at_rest() {
    let params = GuidanceParams {
        laps: 2,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(square(true), params).unwrap();
    let mut pose = at(0.5, 0.0, 0.0);
    let dt = 0.01;
    let mut slowest_in_lap_one_after_start: f64 = f64::MAX;
    let mut last_lap = 0;
    let mut before_done = f64::MAX;
    for _ in 0..100_000 {
        let out = g.step(&pose, dt);
        if out.done {
            break;
        }
        before_done = out.speed_m_s;
        // the first pass over the start, between the last vertex and the first
        let near_start = pose.x_m.hypot(pose.y_m) < 0.3;
        if near_start && out.lap <= 1 && g.speed_m_s > 0.0 && last_lap == 0 && out.lap == 1 {
            slowest_in_lap_one_after_start = slowest_in_lap_one_after_start.min(out.speed_m_s);
        }
        last_lap = last_lap.max(out.lap);
        advance(&mut pose, &out, dt);
    }
    let out = g.step(&pose, dt);
    assert!(out.done && out.lap == 2, "{out:?}");
    // it braked for the end (0.3 m/s in the last step: the corner's cut ends the path
    // short of the braking curve's zero), not from its 1 m/s
    assert!(before_done < 0.5, "{before_done} m/s before it stopped");
    // at the start, but for the last corner's cut (the pursuit's 0.5 m lookahead)
    assert!(
        pose.x_m.hypot(pose.y_m) < 0.2,
        "stopped at the start: {pose:?}"
    );
    assert!(
        slowest_in_lap_one_after_start > 0.4,
        "slowed to {slowest_in_lap_one_after_start} m/s passing the start after lap 1"
    );
}

/// A path that crosses itself (two 1 m loops, a figure eight): at the crossing the other
/// branch is nearer than anything ahead, but it is a loop away along the path, so the
/// tracker keeps to its own and the vehicle drives both loops.
#[test]
fn a_path_that_crosses_itself_is_followed_in_order() {
    let mut w = [[0.0; 2]; 16];
    for (i, p) in w.iter_mut().enumerate() {
        // the right loop anticlockwise from the crossing, then the left loop clockwise
        let a = core::f64::consts::TAU * (i % 8) as f64 / 8.0;
        *p = if i < 8 {
            [1.0 - a.cos(), a.sin()]
        } else {
            [-1.0 + a.cos(), a.sin()]
        };
    }
    w[8] = [0.0, -1e-2]; // the crossing once more, not a repeat
    let params = GuidanceParams {
        speed_m_s: 0.5,
        lookahead_min_m: 0.3,
        lookahead_s: 0.0,
        max_lateral_accel_m_s2: 2.0,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(Path::new(&w, true).unwrap(), params).unwrap();
    let mut pose = at(0.0, 0.0, 0.0);
    let (mut x_min, mut x_max) = (0.0f64, 0.0f64);
    let dt = 0.01;
    for _ in 0..20_000 {
        let out = g.step(&pose, dt);
        if out.done {
            break;
        }
        advance(&mut pose, &out, dt);
        x_min = x_min.min(pose.x_m);
        x_max = x_max.max(pose.x_m);
    }
    assert!(g.step(&pose, dt).done);
    assert!(
        x_max > 1.8 && x_min < -1.8,
        "loops driven: x {x_min}..{x_max}"
    );
}

/// Stanley's reference on a closed path's last segment: the first segment once it is
/// nearer; on the path with its direction, the yaw rate asked is the speed times the
/// path's curvature there, nothing more.
#[test]
fn stanley_wraps_to_the_first_segment_and_feeds_the_curvature_forward() {
    let params = GuidanceParams {
        law: FollowLaw::Stanley,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(square(true), params).unwrap();
    g.segment = 3;
    let out = g.step(&at(0.3, 0.05, 0.0), 0.01);
    let t = out.target_m;
    assert!((t.x - 0.3).abs() < 1e-12 && t.y.abs() < 1e-12, "{t:?}");
    assert_eq!(out.segment, 0);
    // with the reference ahead of the body: the body still on the last segment, its
    // reference past the corner, nearer the first
    let mut g = Guidance::new(
        square(true),
        GuidanceParams {
            stanley_offset_m: 0.4,
            ..params
        },
    )
    .unwrap();
    g.segment = 3;
    let out = g.step(&at(0.0, 0.1, -core::f64::consts::FRAC_PI_4), 0.01);
    let t = out.target_m;
    let ahead = 0.1 + 0.4 * core::f64::consts::FRAC_1_SQRT_2 - 0.1;
    assert!((t.x - ahead).abs() < 1e-12 && t.y.abs() < 1e-12, "{t:?}");
    assert_eq!(out.segment, 3, "the body's own segment is tracked");
    // a circle's chord, a quarter along, heading along the blended direction there
    let circle: [[f64; 2]; 16] = core::array::from_fn(|i| {
        let a = i as f64 * core::f64::consts::TAU / 16.0;
        [2.0 * a.cos(), 2.0 * a.sin()]
    });
    let path = Path::new(&circle, true).unwrap();
    let (a, b) = path.segment(2);
    let u = 0.25;
    let p = a + (b - a) * u;
    let d = path.tangent_at(2) * (1.0 - u) + path.tangent_at(3) * u;
    let kappa = path.turn_at(2) * (1.0 - u) + path.turn_at(3) * u;
    let mut g = Guidance::new(path, params).unwrap();
    g.segment = 2;
    g.speed_m_s = 0.8;
    let out = g.step(&at(p.x, p.y, d.y.atan2(d.x)), 0.01);
    let want = out.speed_m_s * kappa;
    assert!(
        (out.yaw_rate_rad_s - want).abs() < 1e-9,
        "{} rad/s, {want} wanted",
        out.yaw_rate_rad_s
    );
}

/// Pure pursuit off a straight path: the arc through the pursued point has curvature
/// `2 left / (fwd^2 + left^2)` in the body's frame, and the yaw rate is the speed times it;
/// the speed is cut toward what that arc allows.
#[test]
fn pure_pursuit_flies_the_arc_through_its_target() {
    let params = GuidanceParams {
        lookahead_min_m: 0.5,
        lookahead_s: 0.0,
        max_yaw_rate_rad_s: 3.0,
        ..GuidanceParams::default()
    };
    let path = Path::new(&[[-5.0, 0.0], [20.0, 0.0]], false).unwrap();
    let mut g = Guidance::new(path, params).unwrap();
    g.speed_m_s = 1.0;
    let out = g.step(&at(0.0, 0.3, 0.0), 0.01);
    let (fwd, left) = (0.5, -0.3);
    let kappa = 2.0 * left / (fwd * fwd + left * left);
    // sqrt(1 / 1.76) = 0.75 m/s allowed on that arc: braking at 0.5 m/s^2 from 1.0
    assert!((out.speed_m_s - 0.995).abs() < 1e-12, "{out:?}");
    assert!(
        (out.yaw_rate_rad_s - out.speed_m_s * kappa).abs() < 1e-12,
        "{out:?}"
    );
}

/// The square far from the origin (the tracker's distances are lengths of segments, not of
/// points) is driven the same.
#[test]
fn a_path_far_from_the_origin_is_tracked_lap_by_lap() {
    let far: [[f64; 2]; 4] =
        [[0.0, 0.0], [4.0, 0.0], [4.0, 4.0], [0.0, 4.0]].map(|[x, y]| [x + 250.0, y - 120.0]);
    let params = GuidanceParams {
        laps: 2,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(Path::new(&far, true).unwrap(), params).unwrap();
    let mut pose = at(250.5, -120.0, 0.0);
    let dt = 0.01;
    for _ in 0..100_000 {
        let out = g.step(&pose, dt);
        if out.done {
            break;
        }
        advance(&mut pose, &out, dt);
    }
    let out = g.step(&pose, dt);
    assert!(out.done && out.lap == 2, "{out:?}");
    assert!((pose.x_m - 250.0).hypot(pose.y_m + 120.0) < 0.2, "{pose:?}");
}

/// Stanley on an open path: the reference moves on to the next segment once it is nearer.
#[test]
fn stanley_moves_on_along_an_open_path() {
    let params = GuidanceParams {
        law: FollowLaw::Stanley,
        stanley_offset_m: 0.4,
        ..GuidanceParams::default()
    };
    let path = Path::new(&[[0.0, 0.0], [4.0, 0.0], [4.0, 4.0]], false).unwrap();
    let mut g = Guidance::new(path, params).unwrap();
    // the body on the first segment, its reference 0.4 m ahead past the corner
    let out = g.step(&at(3.8, 0.05, core::f64::consts::FRAC_PI_4), 0.01);
    assert_eq!(out.segment, 0);
    let r = 0.4 * core::f64::consts::FRAC_1_SQRT_2;
    let t = out.target_m;
    assert!(
        (t.x - 4.0).abs() < 1e-12 && (t.y - (0.05 + r)).abs() < 1e-12,
        "{t:?}"
    );
    // the law on the second segment: its direction and curvature blended a twelfth along,
    // the reference 0.083 m right of it
    let p = g.params;
    let path = g.path();
    let u = (0.05 + r) / 4.0;
    let e = -(3.8 + r - 4.0);
    let d = path.tangent_at(1) * (1.0 - u) + path.tangent_at(2) * u;
    let (sn, cs) = core::f64::consts::FRAC_PI_4.sin_cos();
    let psi = (-sn * d.x + cs * d.y).atan2(cs * d.x + sn * d.y);
    let kappa = path.turn_at(1) * (1.0 - u) + path.turn_at(2) * u;
    let v = out.speed_m_s;
    let steer = psi + (-(p.stanley_gain_per_s * e)).atan2(v + p.stanley_softening_m_s);
    let want = (v * kappa + steer / p.stanley_heading_time_s)
        .clamp(-p.max_yaw_rate_rad_s, p.max_yaw_rate_rad_s);
    assert!(
        (out.yaw_rate_rad_s - want).abs() < 1e-12,
        "{out:?} vs {want}"
    );
}

#[test]
fn odometry_refuses_a_reading_it_cannot_use() {
    let g = VehicleGeometry::<f64>::default();
    let good = rolling(&g, 0.8, 0.0, JointAngles::new(0.0, 0.0));
    let mut odo = Odometry::new(at(1.0, 2.0, 0.5));
    odo.update(&g, &good);
    let before = odo;
    let mut nan_wheel = good;
    nan_wheel.legs[2].wheel_rad_s = f64::NAN;
    let mut nan_gyro = good;
    nan_gyro.imu.angular_velocity_rad_s.z = f64::INFINITY;
    let mut nan_dt = good;
    nan_dt.dt_s = f64::NAN;
    let mut zero_dt = good;
    zero_dt.dt_s = 0.0;
    let mut nan_accel = good;
    nan_accel.imu.linear_acceleration_m_s2.y = f64::NAN;
    for (name, s) in [
        ("wheel", nan_wheel),
        ("gyro", nan_gyro),
        ("dt", nan_dt),
        ("zero dt", zero_dt),
        ("accelerometer", nan_accel),
    ] {
        assert_eq!(odo.update(&g, &s), before.pose, "{name}");
        assert_eq!(odo, before, "{name}");
    }
}

/// Drives a unicycle exactly as guidance asks.
fn drive(g: &mut Guidance<f64>, mut pose: Pose2<f64>, steps: usize) -> (Pose2<f64>, f64) {
    let dt = 0.01;
    let mut worst: f64 = 0.0;
    for _ in 0..steps {
        let out = g.step(&pose, dt);
        advance(&mut pose, &out, dt);
        worst = worst.max(g.path().cross_track_m(Vec2::new(pose.x_m, pose.y_m)).abs());
        if out.done {
            break;
        }
    }
    (pose, worst)
}

#[test]
fn a_unicycle_follows_a_circle_closely_and_stops_after_its_laps() {
    let circle: [[f64; 2]; 32] = core::array::from_fn(|i| {
        let a = i as f64 * core::f64::consts::TAU / 32.0 - core::f64::consts::FRAC_PI_2;
        [3.0 * a.cos(), 3.0 + 3.0 * a.sin()]
    });
    let path = Path::new(&circle, true).unwrap();
    let params = GuidanceParams {
        laps: 2,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(path, params).unwrap();
    let start = g.start_pose();
    let (end, worst) = drive(&mut g, start, 100_000);
    assert!(g.step(&end, 0.01).done);
    assert_eq!(g.step(&end, 0.01).lap, 2);
    // two laps of 18.8 m and back at the start
    assert!(
        (end.x_m - start.x_m).hypot(end.y_m - start.y_m) < 0.3,
        "{end:?}"
    );
    // pure pursuit cuts inside a circle by about L^2 / (2 R): 0.5^2 / 6 = 0.04 m
    assert!(worst < 0.06, "{worst}");
}

#[test]
fn the_speed_drops_in_a_curve_to_hold_the_lateral_acceleration() {
    let circle: [[f64; 2]; 32] = core::array::from_fn(|i| {
        let a = i as f64 * core::f64::consts::TAU / 32.0;
        [2.0 * a.cos(), 2.0 * a.sin()]
    });
    let params = GuidanceParams {
        speed_m_s: 3.0,
        max_lateral_accel_m_s2: 0.5,
        max_accel_m_s2: 5.0,
        ..GuidanceParams::default()
    };
    let mut g = Guidance::new(Path::new(&circle, true).unwrap(), params).unwrap();
    let mut pose = Pose2 {
        x_m: 2.0,
        y_m: 0.0,
        yaw_rad: core::f64::consts::FRAC_PI_2,
    };
    let mut v = 0.0;
    for _ in 0..300 {
        let out = g.step(&pose, 0.01);
        v = out.speed_m_s;
        pose.yaw_rad += out.yaw_rate_rad_s * 0.01;
        pose.x_m += v * pose.yaw_rad.cos() * 0.01;
        pose.y_m += v * pose.yaw_rad.sin() * 0.01;
    }
    // v^2 / R <= 0.5 on R = 2: 1.0 m/s (the chord circle is a little tighter)
    assert!(v <= 1.0 + 1e-9 && v > 0.9, "{v}");
}

#[test]
fn an_open_path_ends_at_rest_at_its_last_point() {
    let path = Path::new(&[[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]], false).unwrap();
    let mut g = Guidance::new(path, GuidanceParams::default()).unwrap();
    let start = g.start_pose();
    let (end, worst) = drive(&mut g, start, 100_000);
    assert!(g.step(&end, 0.01).done, "guidance says it is done");
    assert!((end.x_m - 5.0).hypot(end.y_m - 5.0) < 0.15, "{end:?}");
    // the corner is cut, by less than the lookahead
    assert!(worst < 0.4, "{worst}");
}

fn stanley() -> GuidanceParams<f64> {
    GuidanceParams {
        law: FollowLaw::Stanley,
        ..GuidanceParams::default()
    }
}

#[test]
fn curvature_is_signed_by_the_turns_sense() {
    // the square counter-clockwise turns left at every corner
    let p = square(true);
    assert!(p.turn_at(1) > 0.0 && p.turn_at(1) == p.curvature_at(1));
    let cw = Path::new(&[[0.0, 0.0], [0.0, 4.0], [4.0, 4.0], [4.0, 0.0]], true).unwrap();
    assert!(cw.turn_at(1) < 0.0 && cw.curvature_at(1) == -cw.turn_at(1));
}

#[test]
fn stanley_follows_a_circle_to_within_its_chords() {
    let circle: [[f64; 2]; 32] = core::array::from_fn(|i| {
        let a = i as f64 * core::f64::consts::TAU / 32.0 - core::f64::consts::FRAC_PI_2;
        [3.0 * a.cos(), 3.0 + 3.0 * a.sin()]
    });
    let params = GuidanceParams {
        laps: 2,
        ..stanley()
    };
    let mut g = Guidance::new(Path::new(&circle, true).unwrap(), params).unwrap();
    let start = g.start_pose();
    let (end, worst) = drive(&mut g, start, 100_000);
    assert!(g.step(&end, 0.01).done);
    assert!(
        (end.x_m - start.x_m).hypot(end.y_m - start.y_m) < 0.3,
        "{end:?}"
    );
    // the curvature feed-forward leaves the chords' sag, 3 (1 - cos(pi / 32)) = 0.014 m,
    // and the corners between them; pure pursuit's cut is 0.04 m
    assert!(worst < 0.03, "{worst}");
}

#[test]
fn stanley_returns_to_a_straight_path_as_a_damped_loop() {
    let path = Path::new(&[[0.0, 0.0], [30.0, 0.0]], false).unwrap();
    let mut g = Guidance::new(path, stanley()).unwrap();
    let mut pose = Pose2 {
        x_m: 0.0,
        y_m: 0.5,
        yaw_rad: 0.0,
    };
    let (dt, mut lowest, mut e) = (0.01, f64::MAX, 0.5);
    for i in 0..1500 {
        let out = g.step(&pose, dt);
        // positive: left of the path, where the vehicle started
        e = out.cross_track_m;
        advance(&mut pose, &out, dt);
        if i > 0 {
            lowest = lowest.min(pose.y_m);
        }
    }
    assert!(e.abs() < 0.01, "{e} m off after 15 s");
    // linearised, `tau e'' + e' + k e = 0`: damping 1 / (2 sqrt(k tau)) = 0.46 with the
    // defaults, an overshoot of exp(-pi 0.46 / sqrt(1 - 0.46^2)) = 20 % of the 0.5 m
    assert!(lowest > -0.1, "overshot to {lowest} m");
    assert!(lowest < 0.01, "never reached the path: {lowest} m");
}

#[test]
fn stanley_turns_on_the_spot_toward_a_path_behind() {
    let path = Path::new(&[[0.0, 0.0], [10.0, 0.0]], false).unwrap();
    let mut g = Guidance::new(path, stanley()).unwrap();
    // facing away from the path's direction, a little to its left: turn right (clockwise)
    // toward it... or left: either way on the spot, at half the largest yaw rate
    let out = g.step(
        &Pose2 {
            x_m: 1.0,
            y_m: 0.0,
            yaw_rad: 3.0,
        },
        0.01,
    );
    assert_eq!(out.speed_m_s, 0.0);
    assert_eq!(
        out.yaw_rate_rad_s, -0.75,
        "the segment is to the right of the heading"
    );
}

#[test]
fn stanley_parameters_are_checked() {
    for (bad, field) in [
        (
            GuidanceParams {
                stanley_gain_per_s: 0.0,
                ..stanley()
            },
            "stanley_gain_per_s",
        ),
        (
            GuidanceParams {
                stanley_softening_m_s: f64::NAN,
                ..stanley()
            },
            "stanley_softening_m_s",
        ),
        (
            GuidanceParams {
                stanley_heading_time_s: 11.0,
                ..stanley()
            },
            "stanley_heading_time_s",
        ),
        (
            GuidanceParams {
                stanley_offset_m: -0.1,
                ..stanley()
            },
            "stanley_offset_m",
        ),
    ] {
        match bad.validate() {
            Err(GuidanceError::Invalid(f, _)) => assert_eq!(f, field),
            other => panic!("{field}: {other:?}"),
        }
    }
    assert!(stanley().validate().is_ok());
}

#[test]
fn a_bad_pose_stops_the_vehicle() {
    let mut g = Guidance::new(square(true), GuidanceParams::default()).unwrap();
    let mut pose = g.start_pose();
    for _ in 0..100 {
        g.step(&pose, 0.01);
    }
    pose.x_m = f64::NAN;
    let out = g.step(&pose, 0.01);
    assert_eq!((out.speed_m_s, out.yaw_rate_rad_s), (0.0, 0.0));
}
