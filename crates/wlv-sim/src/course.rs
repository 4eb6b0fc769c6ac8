//! A course to drive: the `[course]` table. Guidance (`wlv_ctrl::guidance`) follows it from a
//! pose estimate, as it would on the robot, and sets the controller's speed and yaw rate.

use crate::SimError;
use std::borrow::Cow;
use wlv_ctrl::guidance::{
    FollowLaw, Guidance, GuidanceParams, OdometryTuning, Path, Pose2, MAX_WAYPOINTS,
};

/// Where guidance's pose comes from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Localization {
    /// Dead reckoning from the wheel encoders, the gyro and the accelerometer
    /// (`wlv_ctrl::guidance::Odometry`), as the robot has it.
    #[default]
    Odometry,
    /// Dead reckoning from the wheel encoders and the gyro only (wlv 0.1's: no accelerometer,
    /// no sideways speed, the wheels' rolling taken as level).
    WheelOdometry,
    /// The simulation's true pose (the robot would need motion capture or a GNSS/RTK fix).
    Truth,
}

/// A polyline course and how to drive it.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Course {
    /// The waypoints, m (2 to 64). The vehicle starts at the first, facing the second.
    pub waypoints_m: Vec<[f64; 2]>,
    /// Whether the last waypoint joins the first.
    pub closed: bool,
    /// Instead of waypoints: a closed circle of this radius, m (0: none), from the origin
    /// heading +x and turning left, as [`CIRCLE_POINTS`] waypoints.
    pub circle_radius_m: f64,
    /// Round the corners sharper than 20 deg (`SHARP_CORNER_DEG`) into arcs of radius `speed_m_s^2 /
    /// max_lateral_accel_m_s2` (smaller where the segments are too short for it), so that pure
    /// pursuit does not cut them at several times the lateral limit. Not the first waypoint of
    /// a closed course (the start). Default true.
    pub round_corners: bool,
    /// Passes of a closed course. Default 1.
    pub laps: u32,
    /// Cruising speed, m/s. Default 1.
    pub speed_m_s: f64,
    /// Largest lateral acceleration in curves, m/s^2. Default 1.
    pub max_lateral_accel_m_s2: f64,
    /// Largest change of the speed set point, m/s^2. Default 0.5.
    pub max_accel_m_s2: f64,
    /// Shortest pure-pursuit lookahead, m. Default 0.4.
    pub lookahead_min_m: f64,
    /// Lookahead per speed, s. Default 0.5.
    pub lookahead_s: f64,
    /// Largest |yaw rate| guidance asks, deg/s. Default 86 (1.5 rad/s).
    pub max_yaw_rate_deg_s: f64,
    /// Where the pose comes from. Default odometry.
    pub localization: Localization,
    /// The steering law: `"pure-pursuit"` (default) or `"stanley"`.
    pub law: FollowLaw,
    /// Stanley's cross-track gain, 1/s. Default 4.
    pub stanley_gain_per_s: f64,
    /// Stanley's softening speed, m/s. Default 0.2.
    pub stanley_softening_m_s: f64,
    /// Stanley's heading time constant, s. Default 0.3.
    pub stanley_heading_time_s: f64,
    /// Stanley's reference point ahead of the body's centre, m. Default 0.3.
    pub stanley_offset_m: f64,
    /// The vehicle stands this long before guidance drives it, s (0 to 600). Default 0. A
    /// robot with an uncalibrated accelerometer learns its bias standing (docs/steering.md).
    pub start_s: f64,
    /// The dead reckoning's noise figures (`localization = "odometry"`).
    pub odometry: OdometryNoise,
}

/// The dead reckoning's noise figures, `[course.odometry]`: those of
/// `wlv_ctrl::guidance::OdometryTuning` (each field's meaning and default are there), for the
/// IMU and wheels of your robot.
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct OdometryNoise {
    /// The accelerometer's white noise, (m/s^2)/sqrt(Hz).
    pub accel_noise: f64,
    /// How fast the accelerometer's bias wanders, (m/s^2)/sqrt(s).
    pub bias_walk: f64,
    /// The bias expected at start, m/s^2.
    pub initial_bias_m_s2: f64,
    /// The wheels' speed error driving straight, m/s.
    pub wheel_error_m_s: f64,
    /// Its growth with the lateral acceleration, s.
    pub wheel_error_per_lateral_s: f64,
    /// The sideways speed's error driving straight, m/s.
    pub lateral_error_m_s: f64,
    /// Its growth with the lateral acceleration, s.
    pub lateral_error_per_lateral_s: f64,
    /// How long those errors stay alike, s.
    pub error_time_s: f64,
    /// The lateral acceleration at which the bias learns at half its rate, m/s^2.
    pub bias_learning_lateral_m_s2: f64,
    /// The wheels' disagreement at which they are left out, m/s.
    pub slip_gate_m_s: f64,
    /// Standing still, the speed's error, m/s.
    pub standstill_error_m_s: f64,
}

impl Default for OdometryNoise {
    fn default() -> Self {
        let t = OdometryTuning::<f64>::default();
        Self {
            accel_noise: t.accel_noise,
            bias_walk: t.bias_walk,
            initial_bias_m_s2: t.initial_bias_m_s2,
            wheel_error_m_s: t.wheel_error_m_s,
            wheel_error_per_lateral_s: t.wheel_error_per_lateral_s,
            lateral_error_m_s: t.lateral_error_m_s,
            lateral_error_per_lateral_s: t.lateral_error_per_lateral_s,
            error_time_s: t.error_time_s,
            bias_learning_lateral_m_s2: t.bias_learning_lateral_m_s2,
            slip_gate_m_s: t.slip_gate_m_s,
            standstill_error_m_s: t.standstill_error_m_s,
        }
    }
}

impl OdometryNoise {
    /// Checks every figure: finite, within a physical range (the time and the learning
    /// threshold above zero).
    pub fn validate(&self) -> Result<(), SimError> {
        let positive = [
            ("course.odometry.error_time_s", self.error_time_s, 100.0),
            (
                "course.odometry.bias_learning_lateral_m_s2",
                self.bias_learning_lateral_m_s2,
                100.0,
            ),
            ("course.odometry.slip_gate_m_s", self.slip_gate_m_s, 1e3),
        ];
        for (field, v, max) in positive {
            if !(v > 0.0 && v <= max) {
                return Err(SimError::invalid(field, v, format!("above 0, up to {max}")));
            }
        }
        let non_negative = [
            ("course.odometry.accel_noise", self.accel_noise, 100.0),
            ("course.odometry.bias_walk", self.bias_walk, 100.0),
            (
                "course.odometry.initial_bias_m_s2",
                self.initial_bias_m_s2,
                100.0,
            ),
            (
                "course.odometry.wheel_error_m_s",
                self.wheel_error_m_s,
                100.0,
            ),
            (
                "course.odometry.wheel_error_per_lateral_s",
                self.wheel_error_per_lateral_s,
                100.0,
            ),
            (
                "course.odometry.lateral_error_m_s",
                self.lateral_error_m_s,
                100.0,
            ),
            (
                "course.odometry.lateral_error_per_lateral_s",
                self.lateral_error_per_lateral_s,
                100.0,
            ),
            (
                "course.odometry.standstill_error_m_s",
                self.standstill_error_m_s,
                100.0,
            ),
        ];
        for (field, v, max) in non_negative {
            if !(0.0..=max).contains(&v) {
                return Err(SimError::invalid(field, v, format!("0 up to {max}")));
            }
        }
        Ok(())
    }

    /// The controller's tuning (f32), with the accelerometer or without.
    pub fn tuning(&self, inertial: bool) -> OdometryTuning<f32> {
        OdometryTuning {
            inertial,
            accel_noise: self.accel_noise as f32,
            bias_walk: self.bias_walk as f32,
            initial_bias_m_s2: self.initial_bias_m_s2 as f32,
            wheel_error_m_s: self.wheel_error_m_s as f32,
            wheel_error_per_lateral_s: self.wheel_error_per_lateral_s as f32,
            lateral_error_m_s: self.lateral_error_m_s as f32,
            lateral_error_per_lateral_s: self.lateral_error_per_lateral_s as f32,
            error_time_s: self.error_time_s as f32,
            bias_learning_lateral_m_s2: self.bias_learning_lateral_m_s2 as f32,
            slip_gate_m_s: self.slip_gate_m_s as f32,
            standstill_error_m_s: self.standstill_error_m_s as f32,
        }
    }
}

impl Default for Course {
    fn default() -> Self {
        let g = GuidanceParams::<f64>::default();
        Self {
            waypoints_m: Vec::new(),
            closed: false,
            circle_radius_m: 0.0,
            round_corners: true,
            laps: g.laps,
            speed_m_s: g.speed_m_s,
            max_lateral_accel_m_s2: g.max_lateral_accel_m_s2,
            max_accel_m_s2: g.max_accel_m_s2,
            lookahead_min_m: g.lookahead_min_m,
            lookahead_s: g.lookahead_s,
            max_yaw_rate_deg_s: g.max_yaw_rate_rad_s.to_degrees(),
            localization: Localization::Odometry,
            law: g.law,
            stanley_gain_per_s: g.stanley_gain_per_s,
            stanley_softening_m_s: g.stanley_softening_m_s,
            stanley_heading_time_s: g.stanley_heading_time_s,
            stanley_offset_m: g.stanley_offset_m,
            start_s: 0.0,
            odometry: OdometryNoise::default(),
        }
    }
}

/// Corners of a course sharper than this (the change of heading at a waypoint) are rounded
/// (`Course::round_corners`), deg.
pub const SHARP_CORNER_DEG: f64 = 20.0;

/// The arcs of rounded corners have a point at least every this many degrees of heading.
const ARC_STEP_DEG: f64 = 15.0;

/// `points` with each corner sharper than [`SHARP_CORNER_DEG`] (not an open path's ends nor a
/// closed one's start) replaced by an arc of `radius` tangent to both its segments (the
/// tangent points at most 0.45 of each segment from the corner: a tighter arc where they are
/// short); `None` when nothing is sharp, or the arcs would pass the path's waypoint limit.
fn rounded(points: &[[f64; 2]], closed: bool, radius: f64) -> Option<Vec<[f64; 2]>> {
    let n = points.len();
    if n < 3 || !(radius.is_finite() && radius > 0.0) {
        return None;
    }
    let at = |i: usize| points.get(i % n).copied().unwrap_or([0.0, 0.0]);
    let mut out = Vec::with_capacity(n);
    let mut any = false;
    for i in 0..n {
        let p = at(i);
        let interior = if closed { i > 0 } else { i > 0 && i + 1 < n };
        let (a, c) = (at(i + n - 1), at(i + 1));
        let (u, lu) = unit([p[0] - a[0], p[1] - a[1]]);
        let (v, lv) = unit([c[0] - p[0], c[1] - p[1]]);
        let delta = (u[0] * v[1] - u[1] * v[0]).atan2(u[0] * v[0] + u[1] * v[1]);
        // (a repeated or non-finite point is left for the path's own checks to name)
        if !interior || !delta.is_finite() || delta.abs() < SHARP_CORNER_DEG.to_radians() {
            out.push(p);
            continue;
        }
        any = true;
        let half = (delta.abs() / 2.0).tan();
        let t = (radius * half).min(0.45 * lu.min(lv));
        let r = t / half;
        let s = delta.signum();
        let start = [p[0] - u[0] * t, p[1] - u[1] * t];
        // the centre to the turn's side; a point at heading h is centre - s r (-sin h, cos h)
        let centre = [start[0] - s * r * u[1], start[1] + s * r * u[0]];
        let h0 = u[1].atan2(u[0]);
        let k = (delta.abs() / ARC_STEP_DEG.to_radians()).ceil().max(1.0) as usize;
        for j in 0..=k {
            let h = h0 + delta * j as f64 / k as f64;
            out.push([centre[0] + s * r * h.sin(), centre[1] - s * r * h.cos()]);
        }
    }
    (any && out.len() <= MAX_WAYPOINTS).then_some(out)
}

/// A vector's direction and length.
fn unit(d: [f64; 2]) -> ([f64; 2], f64) {
    let l = d[0].hypot(d[1]);
    ([d[0] / l, d[1] / l], l)
}

/// Waypoints of a `circle_radius_m` course: a chord sags 0.2 % of the radius below the arc.
pub const CIRCLE_POINTS: usize = 48;

impl Course {
    /// The waypoints driven: `waypoints_m`, or the circle's.
    pub fn waypoints(&self) -> Cow<'_, [[f64; 2]]> {
        if self.circle_radius_m > 0.0 {
            let r = self.circle_radius_m;
            let step = std::f64::consts::TAU / CIRCLE_POINTS as f64;
            Cow::Owned(
                (0..CIRCLE_POINTS)
                    .map(|i| {
                        let a = i as f64 * step;
                        [r * a.sin(), r * (1.0 - a.cos())]
                    })
                    .collect(),
            )
        } else if self.round_corners {
            let radius = self.speed_m_s * self.speed_m_s / self.max_lateral_accel_m_s2;
            match rounded(&self.waypoints_m, self.closed, radius) {
                Some(w) => Cow::Owned(w),
                None => Cow::Borrowed(&self.waypoints_m),
            }
        } else {
            Cow::Borrowed(&self.waypoints_m)
        }
    }

    /// Whether the course is closed (a circle always is).
    pub fn is_closed(&self) -> bool {
        self.closed || self.circle_radius_m > 0.0
    }

    /// The course as a line to draw: the waypoints, back to the first when closed.
    pub fn outline(&self) -> Vec<[f64; 2]> {
        let mut w = self.waypoints().into_owned();
        if self.is_closed() {
            w.extend(w.first().copied());
        }
        w
    }

    /// The guidance parameters (f32, as the controller runs).
    pub fn params(&self) -> GuidanceParams<f32> {
        GuidanceParams {
            speed_m_s: self.speed_m_s as f32,
            max_lateral_accel_m_s2: self.max_lateral_accel_m_s2 as f32,
            max_accel_m_s2: self.max_accel_m_s2 as f32,
            lookahead_min_m: self.lookahead_min_m as f32,
            lookahead_s: self.lookahead_s as f32,
            max_yaw_rate_rad_s: self.max_yaw_rate_deg_s.to_radians() as f32,
            laps: self.laps,
            law: self.law,
            stanley_gain_per_s: self.stanley_gain_per_s as f32,
            stanley_softening_m_s: self.stanley_softening_m_s as f32,
            stanley_heading_time_s: self.stanley_heading_time_s as f32,
            stanley_offset_m: self.stanley_offset_m as f32,
        }
    }

    /// The path in f64, for metrics against the true pose.
    pub fn path(&self) -> Result<Path<f64>, SimError> {
        Path::new(&self.waypoints(), self.is_closed()).map_err(|e| self.error(e))
    }

    fn error(&self, e: wlv_ctrl::guidance::GuidanceError) -> SimError {
        use wlv_ctrl::guidance::GuidanceError as G;
        match e {
            G::WaypointCount(n) => SimError::invalid(
                "course.waypoints_m",
                format!("{n} waypoints"),
                format!(
                    "2 to {MAX_WAYPOINTS} waypoints{}",
                    if self.is_closed() { " (3 or more when closed)" } else { "" }
                ),
            ),
            G::NotFinite(i) => SimError::invalid(
                format!("course.waypoints_m[{i}]"),
                format!("{:?}", self.waypoints_m.get(i)),
                "finite coordinates, m",
            ),
            G::Repeated(i) => SimError::invalid(
                format!("course.waypoints_m[{i}]"),
                format!("{:?}", self.waypoints_m.get(i)),
                "at least 1 mm from the waypoint before it (and a closed course's last from its first)",
            ),
            G::Invalid(field, allowed) => {
                let value = match field {
                    "speed_m_s" => self.speed_m_s,
                    "max_lateral_accel_m_s2" => self.max_lateral_accel_m_s2,
                    "max_accel_m_s2" => self.max_accel_m_s2,
                    "lookahead_min_m" => self.lookahead_min_m,
                    "lookahead_s" => self.lookahead_s,
                    "stanley_gain_per_s" => self.stanley_gain_per_s,
                    "stanley_softening_m_s" => self.stanley_softening_m_s,
                    "stanley_heading_time_s" => self.stanley_heading_time_s,
                    "stanley_offset_m" => self.stanley_offset_m,
                    "max_yaw_rate_rad_s" => {
                        return SimError::invalid(
                            "course.max_yaw_rate_deg_s",
                            self.max_yaw_rate_deg_s,
                            "0 < limit <= 573 deg/s",
                        )
                    }
                    _ => f64::from(self.laps),
                };
                SimError::invalid(format!("course.{field}"), value, allowed)
            }
        }
    }

    /// Checks the course and builds its guidance (f32).
    pub fn guidance(&self) -> Result<Guidance<f32>, SimError> {
        let r = self.circle_radius_m;
        if !(r == 0.0 || (0.2..=1000.0).contains(&r)) {
            return Err(SimError::invalid(
                "course.circle_radius_m",
                r,
                "0 (no circle) or 0.2..1000 m",
            ));
        }
        if r > 0.0 && !self.waypoints_m.is_empty() {
            return Err(SimError::invalid(
                "course.circle_radius_m",
                r,
                "0 when waypoints_m is given (one or the other: set waypoints_m = [] for a circle)",
            ));
        }
        self.odometry.validate()?;
        if !(0.0..=600.0).contains(&self.start_s) {
            return Err(SimError::invalid(
                "course.start_s",
                self.start_s,
                "0..600 s",
            ));
        }
        for (i, w) in self.waypoints_m.iter().enumerate() {
            if !(w[0].is_finite() && w[1].is_finite() && w[0].abs() <= 1e4 && w[1].abs() <= 1e4) {
                return Err(SimError::invalid(
                    format!("course.waypoints_m[{i}]"),
                    format!("{w:?}"),
                    "finite, |x|, |y| <= 10000 m",
                ));
            }
        }
        self.path()?;
        let pts: Vec<[f32; 2]> = self
            .waypoints()
            .iter()
            .map(|w| [w[0] as f32, w[1] as f32])
            .collect();
        let path = Path::new(&pts, self.is_closed()).map_err(|e| self.error(e))?;
        Guidance::new(path, self.params()).map_err(|e| self.error(e))
    }

    /// Where the vehicle starts: the first waypoint, facing the second.
    pub fn start_pose(&self) -> Pose2<f64> {
        let w = self.waypoints();
        let (a, b) = match (w.first(), w.get(1)) {
            (Some(a), Some(b)) => (*a, *b),
            _ => ([0.0, 0.0], [1.0, 0.0]),
        };
        Pose2 {
            x_m: a[0],
            y_m: a[1],
            yaw_rad: (b[1] - a[1]).atan2(b[0] - a[0]),
        }
    }

    /// The waypoints' bounding box: (x min, x max), (y min, y max).
    pub fn bounds(&self) -> ((f64, f64), (f64, f64)) {
        let mut b = ((f64::MAX, f64::MIN), (f64::MAX, f64::MIN));
        for w in self.waypoints().iter() {
            b.0 = (b.0 .0.min(w[0]), b.0 .1.max(w[0]));
            b.1 = (b.1 .0.min(w[1]), b.1 .1.max(w[1]));
        }
        b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance of `p` from the circle of `centre` and `r`.
    fn off_circle(p: [f64; 2], centre: [f64; 2], r: f64) -> f64 {
        ((p[0] - centre[0]).hypot(p[1] - centre[1]) - r).abs()
    }

    /// A right angle becomes an arc of the radius asked, tangent to both segments, its points
    /// on the circle and at most 15 deg apart; gentle bends (a 48-point circle) stay as they
    /// are; a short segment makes the arc tighter, its ends 0.45 of the segment from the
    /// corner.
    #[test]
    fn sharp_corners_become_arcs_gentle_ones_stay() {
        let w = [[0.0, 0.0], [5.0, 0.0], [5.0, 5.0]];
        let out = rounded(&w, false, 1.0).unwrap();
        assert_eq!(out.first(), Some(&[0.0, 0.0]));
        assert_eq!(out.last(), Some(&[5.0, 5.0]));
        let arc = &out[1..out.len() - 1];
        // 90 deg in 15 deg steps: seven points, from (4, 0) to (5, 1) about the centre (4, 1)
        assert_eq!(arc.len(), 7, "{arc:?}");
        for (p, q) in [(arc[0], [4.0, 0.0]), (arc[6], [5.0, 1.0])] {
            assert!(
                (p[0] - q[0]).abs() < 1e-12 && (p[1] - q[1]).abs() < 1e-12,
                "{p:?}"
            );
        }
        for p in arc {
            assert!(off_circle(*p, [4.0, 1.0], 1.0) < 1e-12, "{p:?}");
        }
        // a right turn mirrors it
        let out = rounded(&[[0.0, 0.0], [5.0, 0.0], [5.0, -5.0]], false, 1.0).unwrap();
        for p in &out[1..out.len() - 1] {
            assert!(off_circle(*p, [4.0, -1.0], 1.0) < 1e-12, "{p:?}");
        }
        // a short segment: the tangent points 0.45 m from the corner, the radius 0.45 m
        let out = rounded(&[[0.0, 0.0], [1.0, 0.0], [1.0, 5.0]], false, 1.0).unwrap();
        assert!((out[1][0] - 0.55).abs() < 1e-12, "{out:?}");
        for p in &out[1..out.len() - 1] {
            assert!(off_circle(*p, [0.55, 0.45], 0.45) < 1e-12, "{p:?}");
        }
        let circle = Course {
            circle_radius_m: 2.0,
            ..Course::default()
        };
        assert!(rounded(&circle.waypoints(), true, 1.0).is_none());
        // a closed course's start stays where it is; too many corners for the limit: as given
        let closed = rounded(&w, true, 1.0).unwrap();
        assert_eq!(closed[0], [0.0, 0.0]);
        let zigzag: Vec<[f64; 2]> = (0..40)
            .map(|i| [f64::from(i), if i % 2 == 0 { 0.0 } else { 1.0 }])
            .collect();
        assert!(rounded(&zigzag, false, 1.0).is_none());
    }
}
