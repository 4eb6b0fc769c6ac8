//! Guidance: follow a polyline path (pure pursuit or Stanley) at a speed that slows for
//! curvature, and the pose it needs from dead reckoning (wheel speeds, the gyro and the
//! accelerometer), as the robot would have.
//!
//! Fixed capacity ([`MAX_WAYPOINTS`]), no allocation, no panics, f32 and f64.

use crate::steering::world_yaw_rate_tilted;
use crate::Sensors;
use wlv_kin::{JointAngles, LegId, Real, Tilt, Vec2, Vec3, VectorExt, VehicleGeometry};

/// The most waypoints a [`Path`] holds.
pub const MAX_WAYPOINTS: usize = 64;

/// Within this of the course's end, it is done, m.
const END_TOLERANCE_M: f64 = 0.02;

/// A position and heading in the ground plane: x, y in m, yaw in rad (from +x, left positive).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Pose2<T> {
    /// x, m.
    pub x_m: T,
    /// y, m.
    pub y_m: T,
    /// Heading, rad.
    pub yaw_rad: T,
}

/// Why a path or guidance parameters were refused.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GuidanceError {
    /// Fewer than two waypoints, or more than [`MAX_WAYPOINTS`].
    WaypointCount(usize),
    /// Waypoint `i` is not finite.
    NotFinite(usize),
    /// Waypoint `i` is within 1 mm of the one before it.
    Repeated(usize),
    /// A parameter is out of its range (the field's name, the allowed range).
    Invalid(&'static str, &'static str),
}

impl core::fmt::Display for GuidanceError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            GuidanceError::WaypointCount(n) => {
                write!(f, "{n} waypoints: a path has 2 to {MAX_WAYPOINTS}")
            }
            GuidanceError::NotFinite(i) => write!(f, "waypoint {i} is not finite"),
            GuidanceError::Repeated(i) => {
                write!(f, "waypoint {i} is within 1 mm of the one before it")
            }
            GuidanceError::Invalid(field, allowed) => write!(f, "{field}: allowed {allowed}"),
        }
    }
}

/// A polyline, open or closed (the last point joins the first), with each vertex's curvature.
#[derive(Clone, Copy, Debug)]
pub struct Path<T> {
    points: [Vec2<T>; MAX_WAYPOINTS],
    /// The curvature of the circle through each vertex and its neighbours, 1/m, positive where
    /// the path turns left (0 at an open path's ends).
    curvature: [T; MAX_WAYPOINTS],
    len: usize,
    closed: bool,
}

impl<T: Real> Path<T> {
    /// A path through `waypoints` (m). A closed path must not repeat its first point at the end.
    pub fn new(waypoints: &[[T; 2]], closed: bool) -> Result<Self, GuidanceError> {
        let n = waypoints.len();
        if !(2..=MAX_WAYPOINTS).contains(&n) || (closed && n < 3) {
            return Err(GuidanceError::WaypointCount(n));
        }
        let mut path = Self {
            points: [Vec2::default(); MAX_WAYPOINTS],
            curvature: [T::ZERO; MAX_WAYPOINTS],
            len: n,
            closed,
        };
        let tol = T::from_f64(1e-3);
        for (i, (slot, w)) in path.points.iter_mut().zip(waypoints).enumerate() {
            let p = Vec2::new(w[0], w[1]);
            if !p.is_finite() {
                return Err(GuidanceError::NotFinite(i));
            }
            *slot = p;
        }
        for i in 0..n {
            let before = if i == 0 { n - 1 } else { i - 1 };
            if (i > 0 || closed) && (path.point(i) - path.point(before)).norm() < tol {
                return Err(GuidanceError::Repeated(i));
            }
        }
        for i in 0..n {
            let k = if !closed && (i == 0 || i == n - 1) {
                T::ZERO
            } else {
                let (a, b, c) = (path.point(i + n - 1), path.point(i), path.point(i + 1));
                menger_curvature(a, b, c)
            };
            if let Some(slot) = path.curvature.get_mut(i) {
                *slot = k;
            }
        }
        Ok(path)
    }

    /// Number of waypoints.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Always false: a path has at least two waypoints.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Whether the last point joins the first.
    pub fn is_closed(&self) -> bool {
        self.closed
    }

    /// Number of segments (one more than an open path's when closed).
    pub fn segments(&self) -> usize {
        if self.closed {
            self.len
        } else {
            self.len.saturating_sub(1)
        }
    }

    /// Waypoint `i` (modulo the count).
    pub fn point(&self, i: usize) -> Vec2<T> {
        let n = self.len.max(1);
        self.points.get(i % n).copied().unwrap_or_default()
    }

    /// The curvature at waypoint `i` (modulo the count), 1/m.
    pub fn curvature_at(&self, i: usize) -> T {
        self.turn_at(i).abs()
    }

    /// The signed curvature at waypoint `i` (modulo the count), 1/m: positive where the path
    /// turns left.
    pub fn turn_at(&self, i: usize) -> T {
        let n = self.len.max(1);
        self.curvature.get(i % n).copied().unwrap_or(T::ZERO)
    }

    /// Segment `i`'s start and end.
    pub fn segment(&self, i: usize) -> (Vec2<T>, Vec2<T>) {
        (self.point(i), self.point(i + 1))
    }

    /// The path's direction at waypoint `i` (modulo the count), a unit vector: the bisector of
    /// the segments before and after it (an open path's ends: their segment's).
    pub fn tangent_at(&self, i: usize) -> Vec2<T> {
        let n = self.len.max(1);
        let i = i % n;
        let unit = |d: Vec2<T>| {
            let l = d.norm();
            if l > T::ZERO {
                d * (T::ONE / l)
            } else {
                d
            }
        };
        let after = unit(self.point(i + 1) - self.point(i));
        let before = unit(self.point(i) - self.point(i + n - 1));
        if !self.closed && i == 0 {
            after
        } else if !self.closed && i + 1 >= n {
            before
        } else {
            unit(before + after)
        }
    }

    /// Total length of one pass, m.
    pub fn length_m(&self) -> T {
        let mut l = T::ZERO;
        for i in 0..self.segments() {
            let (a, b) = self.segment(i);
            l += (b - a).norm();
        }
        l
    }

    /// The point of segment `i` nearest `p`: its parameter along the segment (0..1), the point,
    /// and the signed distance from the segment (positive: `p` is left of it).
    pub fn project(&self, i: usize, p: Vec2<T>) -> (T, Vec2<T>, T) {
        let (a, b) = self.segment(i);
        let d = b - a;
        let l2 = d.dot(&d);
        let t = if l2 > T::ZERO {
            ((p - a).dot(&d) / l2).clamp_to(T::ZERO, T::ONE)
        } else {
            T::ZERO
        };
        let q = a + d * t;
        let l = l2.sqrt();
        let side = if l > T::ZERO {
            (d.x * (p.y - a.y) - d.y * (p.x - a.x)) / l
        } else {
            T::ZERO
        };
        (t, q, side)
    }

    /// The smallest distance from `p` to the path, m, signed positive left of it.
    pub fn cross_track_m(&self, p: Vec2<T>) -> T {
        let mut best = T::ZERO;
        let mut best_abs = T::from_f64(f64::MAX);
        for i in 0..self.segments() {
            let (_, q, side) = self.project(i, p);
            let d = (p - q).norm();
            if d < best_abs {
                best_abs = d;
                best = if side < T::ZERO { -d } else { d };
            }
        }
        best
    }
}

/// The curvature of the circle through three points, 1/m: `4 area / (|ab| |bc| |ca|)`
/// (0 on a line), positive when `a, b, c` turn left.
fn menger_curvature<T: Real>(a: Vec2<T>, b: Vec2<T>, c: Vec2<T>) -> T {
    let (ab, bc, ca) = (b - a, c - b, a - c);
    let cross = ab.x * bc.y - ab.y * bc.x;
    let denom = ab.norm() * bc.norm() * ca.norm();
    if denom > T::ZERO {
        T::TWO * cross / denom
    } else {
        T::ZERO
    }
}

/// How guidance turns the vehicle toward its path.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum FollowLaw {
    /// Pure pursuit: the arc from the pose through the point a lookahead ahead on the path,
    /// yaw rate `v 2 sin(alpha) / L`.
    #[default]
    PurePursuit,
    /// Stanley (Thrun et al. 2006, for a skid-steered body): at a reference point ahead of the
    /// body, the heading error to the path's direction (blended between its vertices') plus `atan(k e / (v + v0))` of the
    /// cross-track error `e`, turned into a yaw rate over a time constant, plus the path's own
    /// curvature (interpolated between its vertices) times the speed as a feed-forward.
    Stanley,
}

/// How guidance drives a path.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct GuidanceParams<T> {
    /// Cruising speed, m/s. Default 1.
    pub speed_m_s: T,
    /// Largest lateral acceleration `v^2 kappa`: the speed drops to hold it in curves, m/s^2.
    /// Default 1.
    pub max_lateral_accel_m_s2: T,
    /// Largest change of the speed set point, m/s^2 (starting, braking for a curve or the end).
    /// Default 0.5.
    pub max_accel_m_s2: T,
    /// Shortest pure-pursuit lookahead, m. Default 0.4.
    pub lookahead_min_m: T,
    /// Lookahead per speed, s (the lookahead is the larger of the two). Default 0.5.
    pub lookahead_s: T,
    /// Largest |yaw rate| asked, rad/s. Default 1.5.
    pub max_yaw_rate_rad_s: T,
    /// Passes of a closed path before stopping (an open path is driven once). Default 1.
    pub laps: u32,
    /// The steering law. Default pure pursuit.
    pub law: FollowLaw,
    /// Stanley's cross-track gain `k`, 1/s: the heading asked toward the path is
    /// `atan(k e / (v + v0))`. Default 4.
    pub stanley_gain_per_s: T,
    /// Stanley's softening speed `v0`, m/s (keeps the gain finite at rest). Default 0.2.
    pub stanley_softening_m_s: T,
    /// Stanley's heading time constant, s: the yaw rate asked is the steering angle over it.
    /// Default 0.3.
    pub stanley_heading_time_s: T,
    /// Stanley's reference point, this far ahead of the body's centre, m (the front axle of a
    /// car). Default 0 (a skid-steered body is best referenced at its centre: docs/steering.md).
    pub stanley_offset_m: T,
}

impl<T: Real> Default for GuidanceParams<T> {
    fn default() -> Self {
        let f = T::from_f64;
        Self {
            speed_m_s: f(1.0),
            max_lateral_accel_m_s2: f(1.0),
            max_accel_m_s2: f(0.5),
            lookahead_min_m: f(0.4),
            lookahead_s: f(0.5),
            max_yaw_rate_rad_s: f(1.5),
            laps: 1,
            law: FollowLaw::PurePursuit,
            stanley_gain_per_s: f(4.0),
            stanley_softening_m_s: f(0.2),
            stanley_heading_time_s: f(0.3),
            stanley_offset_m: f(0.0),
        }
    }
}

impl<T: Real> GuidanceParams<T> {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), GuidanceError> {
        let ok =
            |v: T, lo: f64, hi: f64| v.is_finite() && v > T::from_f64(lo) && v <= T::from_f64(hi);
        let rules = [
            (
                self.speed_m_s,
                0.0,
                20.0,
                "speed_m_s",
                "0 < speed <= 20 m/s",
            ),
            (
                self.max_lateral_accel_m_s2,
                0.0,
                20.0,
                "max_lateral_accel_m_s2",
                "0 < limit <= 20 m/s^2",
            ),
            (
                self.max_accel_m_s2,
                0.0,
                20.0,
                "max_accel_m_s2",
                "0 < limit <= 20 m/s^2",
            ),
            (
                self.lookahead_min_m,
                0.0,
                10.0,
                "lookahead_min_m",
                "0 < lookahead <= 10 m",
            ),
            (self.lookahead_s, -1e-12, 10.0, "lookahead_s", "0..10 s"),
            (
                self.max_yaw_rate_rad_s,
                0.0,
                10.0,
                "max_yaw_rate_rad_s",
                "0 < limit <= 10 rad/s",
            ),
            (
                self.stanley_gain_per_s,
                0.0,
                100.0,
                "stanley_gain_per_s",
                "0 < k <= 100 1/s",
            ),
            (
                self.stanley_softening_m_s,
                0.0,
                10.0,
                "stanley_softening_m_s",
                "0 < v0 <= 10 m/s",
            ),
            (
                self.stanley_heading_time_s,
                0.0,
                10.0,
                "stanley_heading_time_s",
                "0 < time <= 10 s",
            ),
            (
                self.stanley_offset_m,
                -1e-12,
                5.0,
                "stanley_offset_m",
                "0..5 m",
            ),
        ];
        for (v, lo, hi, field, allowed) in rules {
            if !ok(v, lo, hi) {
                return Err(GuidanceError::Invalid(field, allowed));
            }
        }
        if !(1..=1000).contains(&self.laps) {
            return Err(GuidanceError::Invalid("laps", "1..1000"));
        }
        Ok(())
    }
}

/// What guidance asks for in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct GuidanceOutput<T: Real> {
    /// Forward speed, m/s.
    pub speed_m_s: T,
    /// Yaw rate, rad/s.
    pub yaw_rate_rad_s: T,
    /// The lookahead point pursued, m.
    pub target_m: Vec2<T>,
    /// Distance from the path at the tracked segment, m, positive left of it (from the pose
    /// guidance was given, so odometry's error is not in it).
    pub cross_track_m: T,
    /// The segment being tracked.
    pub segment: usize,
    /// Passes completed.
    pub lap: u32,
    /// The course is finished: speed and yaw rate zero from now on.
    pub done: bool,
}

/// Path following by pure pursuit or Stanley ([`FollowLaw`]; measured against each other in
/// docs/steering.md).
#[derive(Clone, Copy, Debug)]
pub struct Guidance<T> {
    path: Path<T>,
    params: GuidanceParams<T>,
    segment: usize,
    lap: u32,
    speed_m_s: T,
    done: bool,
}

impl<T: Real> Guidance<T> {
    /// Guidance along `path`, starting on its first segment at rest.
    pub fn new(path: Path<T>, params: GuidanceParams<T>) -> Result<Self, GuidanceError> {
        params.validate()?;
        Ok(Self {
            path,
            params,
            segment: 0,
            lap: 0,
            speed_m_s: T::ZERO,
            done: false,
        })
    }

    /// The path.
    pub fn path(&self) -> &Path<T> {
        &self.path
    }

    /// The parameters.
    pub fn params(&self) -> &GuidanceParams<T> {
        &self.params
    }

    /// The pose at the path's start: its first point, facing along its first segment.
    pub fn start_pose(&self) -> Pose2<T> {
        let (a, b) = self.path.segment(0);
        let d = b - a;
        Pose2 {
            x_m: a.x,
            y_m: a.y,
            yaw_rad: d.y.atan2(d.x),
        }
    }

    /// Moves the tracked segment forward to the nearest one within a short window ahead (so a
    /// path that crosses itself is followed in order), counting laps.
    fn track(&mut self, p: Vec2<T>) -> (T, Vec2<T>, T) {
        let n = self.path.segments();
        let mut best = self.path.project(self.segment, p);
        let mut best_d = (p - best.1).norm();
        let mut best_k = 0;
        // how far along the path segment `i` starts, from the projection on the current one
        let (a, b) = self.path.segment(self.segment);
        let mut ahead = (T::ONE - best.0) * (b - a).norm();
        let window = self.lookahead() + T::ONE;
        for k in 1..n.min(8) {
            let i = self.segment + k;
            if (!self.path.closed && i >= n) || ahead > window {
                break;
            }
            let c = self.path.project(i % n, p);
            let d = (p - c.1).norm();
            if d < best_d {
                best = c;
                best_d = d;
                best_k = k;
            }
            let (a, b) = self.path.segment(i);
            ahead += (b - a).norm();
        }
        // moving on past the last segment of a pass starts the next lap
        let next = self.segment + best_k;
        if self.path.closed && next >= n {
            self.lap = self.lap.saturating_add(1);
        }
        self.segment = next % n.max(1);
        best
    }

    fn lookahead(&self) -> T {
        (self.speed_m_s * self.params.lookahead_s).max_of(self.params.lookahead_min_m)
    }

    /// The point `dist` along the path from the point at parameter `t` of the tracked segment
    /// (an open path's last point at most).
    fn walk(&self, t: T, dist: T) -> Vec2<T> {
        let n = self.path.segments();
        let mut left = dist;
        let mut i = self.segment;
        let mut t = t;
        for _ in 0..n.saturating_mul(2).max(1) {
            let (a, b) = self.path.segment(i);
            let l = (b - a).norm();
            let rest = (T::ONE - t) * l;
            if rest >= left || (!self.path.closed && i + 1 >= n) {
                let u = if l > T::ZERO {
                    (t + left / l).min_of(T::ONE)
                } else {
                    T::ONE
                };
                return a + (b - a) * u;
            }
            left -= rest;
            t = T::ZERO;
            i = (i + 1) % n.max(1);
        }
        self.path.point(i)
    }

    /// The fastest speed from which the vehicle can brake, at `max_accel_m_s2`, to what the
    /// vertices within reach allow (`v^2 kappa <= max_lateral_accel`), and to a stop at the end.
    fn preview_speed(&self, t: T) -> T {
        let p = &self.params;
        let n = self.path.segments();
        let a = p.max_accel_m_s2;
        let mut limit = p.speed_m_s;
        let (s0, e0) = self.path.segment(self.segment);
        let mut dist = (T::ONE - t) * (e0 - s0).norm();
        let reach = p.speed_m_s * p.speed_m_s / (T::TWO * a) + self.lookahead();
        let last_pass = !self.path.closed || self.lap + 1 >= p.laps;
        for k in 0..n.min(MAX_WAYPOINTS) {
            let i = self.segment + k + 1;
            // the end of the course: an open path's last point, a closed path's start
            let at_end = if self.path.closed {
                last_pass && i >= n
            } else {
                i >= n
            };
            let vertex_speed = if at_end {
                T::ZERO
            } else {
                let kappa = self.path.curvature_at(i);
                if kappa > T::ZERO {
                    (p.max_lateral_accel_m_s2 / kappa).sqrt()
                } else {
                    p.speed_m_s
                }
            };
            // the pursuit turns once its target passes a vertex; it stops at the end itself
            let d = if at_end {
                dist
            } else {
                (dist - self.lookahead()).max_of(T::ZERO)
            };
            limit = limit.min_of((vertex_speed * vertex_speed + T::TWO * a * d).sqrt());
            if at_end || dist > reach {
                break;
            }
            let (s, e) = self.path.segment(i);
            dist += (e - s).norm();
        }
        limit
    }

    /// One step from the pose estimate; `dt_s` is the time since the last step.
    pub fn step(&mut self, pose: &Pose2<T>, dt_s: T) -> GuidanceOutput<T> {
        let p = self.params;
        let here = Vec2::new(pose.x_m, pose.y_m);
        if !(here.is_finite() && pose.yaw_rad.is_finite() && dt_s.is_finite() && dt_s > T::ZERO) {
            self.speed_m_s = T::ZERO;
            return self.output(T::ZERO, here, T::ZERO);
        }
        let (t, _, side) = self.track(here);
        let n = self.path.segments();
        let last_pass = !self.path.closed || self.lap + 1 >= p.laps;
        let (a, b) = self.path.segment(self.segment);
        let remaining = (T::ONE - t) * (b - a).norm();
        if (self.path.closed && self.lap >= p.laps)
            || (last_pass && self.segment + 1 >= n && remaining < T::from_f64(END_TOLERANCE_M))
        {
            self.done = true;
            if self.path.closed {
                self.lap = p.laps;
            }
        }
        if self.done {
            self.speed_m_s = T::ZERO;
            let target = match p.law {
                FollowLaw::PurePursuit => self.walk(t, self.lookahead()),
                FollowLaw::Stanley => self.stanley_reference(pose).1,
            };
            return self.output(T::ZERO, target, side);
        }
        let (yaw_rate, target) = match p.law {
            FollowLaw::PurePursuit => self.pure_pursuit(pose, t, dt_s),
            FollowLaw::Stanley => self.stanley(pose, t, dt_s),
        };
        self.output(yaw_rate, target, side)
    }

    /// Moves the speed set point toward `wanted` (and what the curves ahead allow) within
    /// `max_accel_m_s2`.
    fn accelerate(&mut self, wanted: T, t: T, dt_s: T) {
        let p = self.params;
        let wanted = wanted.min_of(p.speed_m_s).min_of(self.preview_speed(t));
        let step = p.max_accel_m_s2 * dt_s;
        self.speed_m_s += (wanted - self.speed_m_s).clamp_to(-step, step);
    }

    /// Turning on the spot toward a target behind the vehicle (`left`: its side).
    fn turn_around(&mut self, left: T) -> T {
        let sign = if left < T::ZERO { -T::ONE } else { T::ONE };
        self.speed_m_s = T::ZERO;
        sign * self.params.max_yaw_rate_rad_s * T::HALF
    }

    /// The speed for a curvature: `v^2 |kappa| <= max_lateral_accel`.
    fn curve_speed(&self, kappa: T) -> T {
        let p = &self.params;
        if kappa.abs() > T::ZERO {
            (p.max_lateral_accel_m_s2 / kappa.abs()).sqrt()
        } else {
            p.speed_m_s
        }
    }

    /// Pure pursuit: the arc from the pose through the lookahead point, curvature
    /// `2 sin(alpha) / L`. Returns the yaw rate and the point pursued.
    fn pure_pursuit(&mut self, pose: &Pose2<T>, t: T, dt_s: T) -> (T, Vec2<T>) {
        let target = self.walk(t, self.lookahead());
        let d = target - Vec2::new(pose.x_m, pose.y_m);
        let (s, c) = pose.yaw_rad.sin_cos();
        let (fwd, left) = (c * d.x + s * d.y, -s * d.x + c * d.y);
        let l2 = fwd * fwd + left * left;
        let kappa = if l2 > T::ZERO {
            T::TWO * left / l2
        } else {
            T::ZERO
        };
        self.accelerate(self.curve_speed(kappa), t, dt_s);
        let max = self.params.max_yaw_rate_rad_s;
        // behind the vehicle: turn toward it on the spot
        let yaw_rate = if fwd < T::ZERO {
            self.turn_around(left)
        } else {
            (self.speed_m_s * kappa).clamp_to(-max, max)
        };
        (yaw_rate, target)
    }

    /// Stanley's reference point (`stanley_offset_m` ahead of the body) projected on the
    /// tracked segment or the next, whichever is nearer: the segment, its parameter, the point
    /// and the reference's signed distance from it (positive left).
    fn stanley_reference(&self, pose: &Pose2<T>) -> (usize, Vec2<T>, T, T) {
        let (s, c) = pose.yaw_rad.sin_cos();
        let reference =
            Vec2::new(pose.x_m, pose.y_m) + Vec2::new(c, s) * self.params.stanley_offset_m;
        let n = self.path.segments();
        let (mut seg, mut best) = (self.segment, self.path.project(self.segment, reference));
        let next = self.segment + 1;
        if self.path.closed || next < n {
            let other = self.path.project(next % n.max(1), reference);
            if (reference - other.1).norm() < (reference - best.1).norm() {
                seg = next % n.max(1);
                best = other;
            }
        }
        (seg, best.1, best.0, best.2)
    }

    /// Stanley: steering angle `psi + atan(-k e / (v + v0))` at the reference point, asked as
    /// the yaw rate `v kappa_path + angle / time`. Returns the yaw rate and the reference's
    /// point on the path.
    fn stanley(&mut self, pose: &Pose2<T>, t: T, dt_s: T) -> (T, Vec2<T>) {
        let p = self.params;
        let (seg, point, u, e) = self.stanley_reference(pose);
        // the path's direction there, blended between its vertices' (a polyline's own heading
        // jumps at each vertex), in the body's frame: the heading error without wrapping
        let d = self.path.tangent_at(seg) * (T::ONE - u) + self.path.tangent_at(seg + 1) * u;
        let (s, c) = pose.yaw_rad.sin_cos();
        let (fwd, left) = (c * d.x + s * d.y, -s * d.x + c * d.y);
        let psi = left.atan2(fwd);
        let kappa = self.path.turn_at(seg) * (T::ONE - u) + self.path.turn_at(seg + 1) * u;
        self.accelerate(self.curve_speed(kappa), t, dt_s);
        let max = p.max_yaw_rate_rad_s;
        let yaw_rate = if fwd < T::ZERO {
            self.turn_around(left)
        } else {
            let v = self.speed_m_s;
            let steer = psi + (-(p.stanley_gain_per_s * e)).atan2(v + p.stanley_softening_m_s);
            (v * kappa + steer / p.stanley_heading_time_s).clamp_to(-max, max)
        };
        (yaw_rate, point)
    }

    fn output(&self, yaw_rate: T, target: Vec2<T>, side: T) -> GuidanceOutput<T> {
        GuidanceOutput {
            speed_m_s: self.speed_m_s,
            yaw_rate_rad_s: yaw_rate,
            target_m: target,
            cross_track_m: side,
            segment: self.segment,
            lap: self.lap,
            done: self.done,
        }
    }
}

/// How far the dead reckoning trusts each of its sources: the noise figures of its Kalman
/// filter on the body's horizontal velocity and the accelerometer's bias. Continuous-time
/// figures, so that they hold at any control rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OdometryTuning<T> {
    /// Use the accelerometer. Off, the speed is the wheels' alone and the body is taken not to
    /// move sideways: the dead reckoning of wlv 0.1.
    pub inertial: bool,
    /// The accelerometer's white noise, with what the attitude's error leaks of gravity and
    /// the vibration the control rate aliases, (m/s^2)/sqrt(Hz). Default 0.01.
    pub accel_noise: T,
    /// How fast the accelerometer's bias wanders, (m/s^2)/sqrt(s). Default 0.001.
    pub bias_walk: T,
    /// The bias expected at start, m/s^2 (one standard deviation). Default 0.05.
    pub initial_bias_m_s2: T,
    /// The wheels' speed error driving straight, m/s (one standard deviation, correlated over
    /// `error_time_s`). Default 0.05.
    pub wheel_error_m_s: T,
    /// How much that error grows with the lateral acceleration, m/s per m/s^2 (= s): skid
    /// steering slips every wheel in a turn, by 3 - 25 % on this vehicle. Default 2.0 (in a turn
    /// the accelerometer's centripetal reading, `yaw rate x speed`, gives the speed instead).
    pub wheel_error_per_lateral_s: T,
    /// The body's sideways speed driving straight, m/s: taken as zero, within this. Default
    /// 0.02.
    pub lateral_error_m_s: T,
    /// How much that grows with the lateral acceleration, s (a skid-steered body's pivot moves
    /// off its middle in a turn). Default 0.2.
    pub lateral_error_per_lateral_s: T,
    /// How long the wheels' and the sideways errors stay alike, s. Default 1.0.
    pub error_time_s: T,
    /// The lateral acceleration at which the bias learns at half its rate, m/s^2: the bias is
    /// learnt driving straight, where the wheels and the zero sideways speed hold. Default 0.05.
    pub bias_learning_lateral_m_s2: T,
    /// Wheels whose speed differs from the filter's by more than this (mean over 0.1 s) slip
    /// and are not used, for a second at most: then they are taken back until the mean has
    /// built up again, m/s. Default 0.2.
    pub slip_gate_m_s: T,
    /// Standing still (the wheels' speed and the yaw rate both below `STANDSTILL`), the body's
    /// speed is zero within this (correlated over `error_time_s`), m/s: a robot that stands a second or two before
    /// it drives learns its accelerometer's bias there. Default 0.005.
    pub standstill_error_m_s: T,
}

/// Below this wheel speed (m/s) and yaw rate (rad/s) the body stands still.
const STANDSTILL: f64 = 0.005;

impl<T: Real> Default for OdometryTuning<T> {
    fn default() -> Self {
        let f = T::from_f64;
        Self {
            inertial: true,
            accel_noise: f(0.01),
            bias_walk: f(0.001),
            initial_bias_m_s2: f(0.05),
            wheel_error_m_s: f(0.05),
            wheel_error_per_lateral_s: f(2.0),
            lateral_error_m_s: f(0.02),
            lateral_error_per_lateral_s: f(0.2),
            error_time_s: f(1.0),
            bias_learning_lateral_m_s2: f(0.05),
            slip_gate_m_s: f(0.2),
            standstill_error_m_s: f(0.005),
        }
    }
}

impl<T: Real> OdometryTuning<T> {
    /// At yaw rate `r` and forward speed `u`: the wheels' and the sideways speed's errors, m/s,
    /// and the share of its gain the bias takes, all from the lateral acceleration `|r u|`.
    pub fn in_a_turn(&self, r: T, u: T) -> (T, T, T) {
        let lateral = (r * u).abs();
        let wheel = self.wheel_error_m_s + self.wheel_error_per_lateral_s * lateral;
        let side = self.lateral_error_m_s + self.lateral_error_per_lateral_s * lateral;
        let share = lateral / self.bias_learning_lateral_m_s2;
        (wheel, side, T::ONE / (T::ONE + share * share))
    }
}

/// The wheels' speed disagreeing with the filter is averaged over this, s.
const SLIP_MEAN_S: f64 = 0.1;
/// The longest the wheels are left out in a row, s.
const SLIP_MAX_S: f64 = 1.0;

/// Dead reckoning, as the robot has it: the heading from the gyro; the horizontal velocity
/// from a Kalman filter that integrates the accelerometer (gravity removed with the attitude)
/// and corrects it with the wheels' speed over the ground and a zero sideways speed, learning
/// the accelerometer's bias where those hold (driving straight). In a turn, where skid
/// steering slips the wheels, the accelerometer's centripetal reading carries the speed; on
/// rough ground each wheel's speed is taken along the slope its centre climbs, so bumps do not
/// lengthen the path. It drifts: wheels slip, the gyro and the accelerometer have biases.
///
/// The filter's state is `[forward speed, sideways speed, bias x, bias y]` in the heading's
/// frame (level, x along the heading): `u' = a_x - b_x + r v`, `v' = a_y - b_y - r u` with `r`
/// the yaw rate.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Odometry<T> {
    /// The pose estimate.
    pub pose: Pose2<T>,
    /// Distance driven, m.
    pub distance_m: T,
    /// The last forward speed estimate (over the ground, horizontal), m/s.
    pub speed_m_s: T,
    /// The last sideways speed estimate (left positive), m/s.
    pub lateral_speed_m_s: T,
    /// The accelerometer's bias estimate along the heading and to its left, m/s^2.
    pub accel_bias_m_s2: [T; 2],
    /// Whether the last step left the wheels out (their speed differed from the filter's).
    pub wheels_slipping: bool,
    /// The filter's noise figures.
    pub tuning: OdometryTuning<T>,
    covariance: [[T; 4]; 4],
    slip_mean_m_s: T,
    slip_s: T,
}

impl<T: Real> Odometry<T> {
    /// Dead reckoning from a known pose, standing still, with the default tuning.
    pub fn new(start: Pose2<T>) -> Self {
        Self::with_tuning(start, OdometryTuning::default())
    }

    /// Dead reckoning from a known pose, standing still.
    pub fn with_tuning(start: Pose2<T>, tuning: OdometryTuning<T>) -> Self {
        let mut covariance = [[T::ZERO; 4]; 4];
        // standing still, known to 0.1 m/s (the start's speed is zero)
        let speed = T::from_f64(0.01);
        let bias = tuning.initial_bias_m_s2 * tuning.initial_bias_m_s2;
        covariance[0][0] = speed;
        covariance[1][1] = speed;
        covariance[2][2] = bias;
        covariance[3][3] = bias;
        Self {
            pose: start,
            distance_m: T::ZERO,
            speed_m_s: T::ZERO,
            lateral_speed_m_s: T::ZERO,
            accel_bias_m_s2: [T::ZERO; 2],
            wheels_slipping: false,
            tuning,
            covariance,
            slip_mean_m_s: T::ZERO,
            slip_s: T::ZERO,
        }
    }

    /// The body's forward speed from the legs' encoders and the gyro, m/s: per wheel
    /// `r (wheel + hip + knee + pitch rate) - (its centre's speed relative to the body)`
    /// (the legs' flexing, and the pitch rate times the centre's height), the mean over the
    /// four (the left and right differences of a turn cancel).
    pub fn forward_speed(g: &VehicleGeometry<T>, s: &Sensors<T>) -> T {
        Self::wheel_speed(g, s, None)
    }

    /// As [`Odometry::forward_speed`], with each wheel's rolling speed `s` taken along the
    /// slope its centre climbs: its horizontal part `sqrt(s^2 - w^2)`, where `w` is the
    /// centre's vertical speed relative to the body (the legs' flexing and the body's rates,
    /// levelled with the attitude; the body's own vertical speed is small beside it under an
    /// attitude loop). Over terrain 2's waves (slopes up to 32 deg) the plain sum overstates the
    /// distance by about 9 %.
    pub fn ground_speed(g: &VehicleGeometry<T>, s: &Sensors<T>) -> T {
        Self::wheel_speed(g, s, Some(&s.imu.attitude.tilt()))
    }

    /// The speed along the slope with the attitude's `tilt`, on the level without.
    fn wheel_speed(g: &VehicleGeometry<T>, s: &Sensors<T>, tilt: Option<&Tilt<T>>) -> T {
        let links = g.links();
        let w = s.imu.angular_velocity_rad_s;
        let mut sum = T::ZERO;
        for (leg, l) in LegId::ALL.iter().zip(s.legs.iter()) {
            // a rotation about the body's +y turns the hip frame's x toward its y (down): the
            // wheel's spin over the ground is the sum of the rates down the chain
            let spin = l.wheel_rad_s + l.hip_rad_s + l.knee_rad_s + w.y;
            // the centre and the Jacobian from one set of sines and cosines
            let (wheel, jacobian) =
                links.wheel_and_jacobian(JointAngles::new(l.hip_rad, l.knee_rad));
            let rel = jacobian * Vec2::new(l.hip_rad_s, l.knee_rad_s);
            // the wheel centre's height below the body origin turns the pitch rate into speed:
            // pitching nose down (+y) swings a centre below the body (z < 0) backwards at
            // w_y z, which the wheel's spin sees and the body does not
            let centre = g.hip_to_body(*leg, wheel);
            let mut rolling = g.wheel_radius_m * spin;
            if let Some(tilt) = tilt {
                // the centre's velocity relative to the body origin, body frame (the hip
                // frame's y is down), then its vertical part in the level frame
                let c = Vec3::new(rel.x, T::ZERO, -rel.y) + w.cross(&centre);
                let up = tilt.world_z(&c);
                let level = rolling * rolling - up * up;
                // (a NaN stays one, for update to refuse)
                let level = if level < T::ZERO {
                    T::ZERO
                } else {
                    level.sqrt()
                };
                rolling = if rolling < T::ZERO { -level } else { level };
            }
            sum += rolling - rel.x - w.y * centre.z;
        }
        sum / T::from_f64(4.0)
    }

    /// One step: the velocity filter, then the pose advanced by the velocity along the heading
    /// (midpoint rule). A reading with a value that is not finite, or `dt_s <= 0`, changes
    /// nothing.
    pub fn update(&mut self, g: &VehicleGeometry<T>, s: &Sensors<T>) -> Pose2<T> {
        let inertial = self.tuning.inertial;
        // the attitude's sines and cosines once for the step's rotations and rates
        let tilt = s.imu.attitude.tilt();
        let v = Self::wheel_speed(g, s, inertial.then_some(&tilt));
        let yaw_rate = world_yaw_rate_tilted(&tilt, &s.imu.angular_velocity_rad_s);
        let dt = s.dt_s;
        let accel_ok = !inertial || s.imu.linear_acceleration_m_s2.is_finite();
        if !(v.is_finite() && yaw_rate.is_finite() && dt.is_finite() && dt > T::ZERO && accel_ok) {
            return self.pose;
        }
        let horizontal = v * tilt.cos_pitch;
        let (forward, sideways) = if inertial {
            self.filter(s, &tilt, horizontal, yaw_rate, dt)
        } else {
            (horizontal, T::ZERO)
        };
        let mid = self.pose.yaw_rad + yaw_rate * dt * T::HALF;
        let (sn, cs) = mid.sin_cos();
        self.pose.x_m += (forward * cs - sideways * sn) * dt;
        self.pose.y_m += (forward * sn + sideways * cs) * dt;
        self.pose.yaw_rad += yaw_rate * dt;
        self.distance_m += Vec2::new(forward, sideways).norm() * dt;
        self.speed_m_s = forward;
        self.lateral_speed_m_s = sideways;
        self.pose
    }

    /// The Kalman filter's step: predict with the accelerometer, correct with the wheels'
    /// horizontal speed and a zero sideways speed. Returns the forward and sideways speed.
    fn filter(
        &mut self,
        s: &Sensors<T>,
        tilt: &Tilt<T>,
        wheels_m_s: T,
        yaw_rate: T,
        dt: T,
    ) -> (T, T) {
        let t = self.tuning;
        // the specific force in the level frame (Ry(pitch) Rx(roll) f): gravity is all on z
        let f = s.imu.linear_acceleration_m_s2;
        let (sr, cr) = (tilt.sin_roll, tilt.cos_roll);
        let (sp, cp) = (tilt.sin_pitch, tilt.cos_pitch);
        let ay = cr * f.y - sr * f.z;
        let ax = cp * f.x + sp * (sr * f.y + cr * f.z);
        let (u, v) = (self.speed_m_s, self.lateral_speed_m_s);
        let [bx, by] = self.accel_bias_m_s2;
        let mut x = [
            u + (ax - bx + yaw_rate * v) * dt,
            v + (ay - by - yaw_rate * u) * dt,
            bx,
            by,
        ];
        self.predict_covariance(yaw_rate, dt);
        let (wheel_sigma, side_sigma, learn) = t.in_a_turn(yaw_rate, u);
        // the errors are correlated over error_time_s: per reading their variance is
        // sigma^2 tau / dt
        let per_reading = t.error_time_s / dt;
        let still = T::from_f64(STANDSTILL);
        if wheels_m_s.abs() < still && yaw_rate.abs() < still {
            // standing: both speeds are zero, and what the accelerometer reads is its bias
            // (correlated as the other errors are, so that a settling body's swings average
            // out of the bias rather than into it)
            let r = t.standstill_error_m_s * t.standstill_error_m_s * per_reading;
            self.slip_mean_m_s = T::ZERO;
            self.slip_s = T::ZERO;
            self.wheels_slipping = false;
            self.correct::<0>(&mut x, T::ZERO, r, T::ONE);
            self.correct::<1>(&mut x, T::ZERO, r, T::ONE);
            self.accel_bias_m_s2 = [x[2], x[3]];
            return (x[0], x[1]);
        }
        // the wheels, unless they have been disagreeing with the filter
        let innovation = wheels_m_s - x[0];
        let mean_rate = (dt / T::from_f64(SLIP_MEAN_S)).clamp_to(T::ZERO, T::ONE);
        self.slip_mean_m_s += (innovation - self.slip_mean_m_s) * mean_rate;
        self.wheels_slipping = self.slip_mean_m_s.abs() > t.slip_gate_m_s;
        if self.wheels_slipping && self.slip_s >= T::from_f64(SLIP_MAX_S) {
            // a second out: take them back, until the disagreement builds up again (if it is
            // the filter that is wrong, the wheels pull it back meanwhile)
            self.slip_mean_m_s = T::ZERO;
            self.wheels_slipping = false;
        }
        if self.wheels_slipping {
            self.slip_s += dt;
        } else {
            self.slip_s = T::ZERO;
            self.correct::<0>(
                &mut x,
                wheels_m_s,
                wheel_sigma * wheel_sigma * per_reading,
                learn,
            );
        }
        self.correct::<1>(
            &mut x,
            T::ZERO,
            side_sigma * side_sigma * per_reading,
            learn,
        );
        self.accel_bias_m_s2 = [x[2], x[3]];
        (x[0], x[1])
    }

    /// `P = F P F^T + Q` for `F = I + dt A`, `A` the state's rates' Jacobian.
    fn predict_covariance(&mut self, yaw_rate: T, dt: T) {
        let p = &self.covariance;
        let (a, b) = (dt * yaw_rate, dt);
        // F's rows: [1, a, -b, 0], [-a, 1, 0, -b], [0, 0, 1, 0], [0, 0, 0, 1]
        let mut fp = [[T::ZERO; 4]; 4];
        for j in 0..4 {
            fp[0][j] = p[0][j] + a * p[1][j] - b * p[2][j];
            fp[1][j] = -a * p[0][j] + p[1][j] - b * p[3][j];
            fp[2][j] = p[2][j];
            fp[3][j] = p[3][j];
        }
        let mut next = [[T::ZERO; 4]; 4];
        for (row, out) in fp.iter().zip(next.iter_mut()) {
            out[0] = row[0] + a * row[1] - b * row[2];
            out[1] = -a * row[0] + row[1] - b * row[3];
            out[2] = row[2];
            out[3] = row[3];
        }
        let t = &self.tuning;
        let q_accel = t.accel_noise * t.accel_noise * dt;
        let q_bias = t.bias_walk * t.bias_walk * dt;
        next[0][0] += q_accel;
        next[1][1] += q_accel;
        next[2][2] += q_bias;
        next[3][3] += q_bias;
        self.covariance = next;
    }

    /// A scalar measurement `z` of state `K` with variance `r`; the biases take `learn` of
    /// their gain (Joseph form, which stays right for a gain that is not the optimal one).
    fn correct<const K: usize>(&mut self, x: &mut [T; 4], z: T, r: T, learn: T) {
        let p = self.covariance;
        let s = p[K][K] + r;
        if s.partial_cmp(&T::ZERO) != Some(core::cmp::Ordering::Greater) {
            return;
        }
        let mut gain = [p[0][K] / s, p[1][K] / s, p[2][K] / s, p[3][K] / s];
        gain[2] *= learn;
        gain[3] *= learn;
        let innovation = z - x[K];
        for (xi, g) in x.iter_mut().zip(gain) {
            *xi += g * innovation;
        }
        // (I - K H) P (I - K H)^T + K r K^T, H picking state K: with M = (I - K H) P,
        // the product is M - M[., K] K^T + K K^T r (symmetric: taken from the upper triangle)
        let mut m = p;
        for (row, g) in m.iter_mut().zip(gain) {
            for (e, pk) in row.iter_mut().zip(p[K]) {
                *e -= g * pk;
            }
        }
        let mut next = m;
        for i in 0..4 {
            for j in i..4 {
                let e = m[i][j] - m[i][K] * gain[j] + gain[i] * gain[j] * r;
                next[i][j] = e;
                next[j][i] = e;
            }
        }
        self.covariance = next;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
    fn dead_reckon(
        odo: &mut Odometry<f64>,
        u: f64,
        r: f64,
        wheels: f64,
        bias: [f64; 2],
        seconds: f64,
    ) {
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
}
