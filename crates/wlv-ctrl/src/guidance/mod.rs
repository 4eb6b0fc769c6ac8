//! Guidance: follow a polyline path (pure pursuit or Stanley) at a speed that slows for
//! curvature, and the pose it needs from dead reckoning (wheel speeds, the gyro and the
//! accelerometer), as the robot would have.
//!
//! Fixed capacity ([`MAX_WAYPOINTS`]), no allocation, no panics, f32 and f64.

use crate::steering::world_yaw_rate_tilted;
use crate::{LegKinematics, Sensors};
use wlv_kin::{LegId, Real, Tilt, Vec2, Vec3, VectorExt, VehicleGeometry};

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
    /// Each segment's length, m (computed once: guidance reads them several times a step).
    lengths: [T; MAX_WAYPOINTS],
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
            lengths: [T::ZERO; MAX_WAYPOINTS],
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
            let (a, b) = path.segment(i);
            if let Some(slot) = path.lengths.get_mut(i) {
                *slot = (b - a).norm();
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

    /// Segment `i`'s length (modulo the count), m.
    pub fn segment_length(&self, i: usize) -> T {
        let n = self.len.max(1);
        self.lengths.get(i % n).copied().unwrap_or(T::ZERO)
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
        let mut ahead = (T::ONE - best.0) * self.path.segment_length(self.segment);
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
            ahead += self.path.segment_length(i);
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
            let l = self.path.segment_length(i);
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
        let mut dist = (T::ONE - t) * self.path.segment_length(self.segment);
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
            dist += self.path.segment_length(i);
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
        let remaining = (T::ONE - t) * self.path.segment_length(self.segment);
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
        Self::wheel_speed(g, s, &LegKinematics::of(g.links(), s), None)
    }

    /// As [`Odometry::forward_speed`], with each wheel's rolling speed `s` taken along the
    /// slope its centre climbs: its horizontal part `sqrt(s^2 - w^2)`, where `w` is the
    /// centre's vertical speed relative to the body (the legs' flexing and the body's rates,
    /// levelled with the attitude; the body's own vertical speed is small beside it under an
    /// attitude loop). Over terrain 2's waves (slopes up to 32 deg) the plain sum overstates the
    /// distance by about 9 %.
    pub fn ground_speed(g: &VehicleGeometry<T>, s: &Sensors<T>) -> T {
        let legs = LegKinematics::of(g.links(), s);
        Self::wheel_speed(g, s, &legs, Some(&s.imu.attitude.tilt()))
    }

    /// The speed along the slope with the attitude's `tilt`, on the level without.
    fn wheel_speed(
        g: &VehicleGeometry<T>,
        s: &Sensors<T>,
        legs: &LegKinematics<T>,
        tilt: Option<&Tilt<T>>,
    ) -> T {
        let w = s.imu.angular_velocity_rad_s;
        let mut sum = T::ZERO;
        for (((leg, l), wheel), jacobian) in LegId::ALL
            .iter()
            .zip(s.legs.iter())
            .zip(legs.wheel_m.iter())
            .zip(legs.jacobian.iter())
        {
            // a rotation about the body's +y turns the hip frame's x toward its y (down): the
            // wheel's spin over the ground is the sum of the rates down the chain
            let spin = l.wheel_rad_s + l.hip_rad_s + l.knee_rad_s + w.y;
            let rel = *jacobian * Vec2::new(l.hip_rad_s, l.knee_rad_s);
            // the wheel centre's height below the body origin turns the pitch rate into speed:
            // pitching nose down (+y) swings a centre below the body (z < 0) backwards at
            // w_y z, which the wheel's spin sees and the body does not
            let centre = g.hip_to_body(*leg, *wheel);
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
        self.update_with_legs(g, s, &LegKinematics::of(g.links(), s))
    }

    /// [`Odometry::update`] with the legs' kinematics of these sensors (and `g`'s links)
    /// computed already.
    pub fn update_with_legs(
        &mut self,
        g: &VehicleGeometry<T>,
        s: &Sensors<T>,
        legs: &LegKinematics<T>,
    ) -> Pose2<T> {
        let inertial = self.tuning.inertial;
        // the attitude's sines and cosines once for the step's rotations and rates
        let tilt = s.imu.attitude.tilt();
        let v = Self::wheel_speed(g, s, legs, inertial.then_some(&tilt));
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
mod tests;
