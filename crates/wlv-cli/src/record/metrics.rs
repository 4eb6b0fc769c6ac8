//! The metrics of summary.json, taken over a window of the trace.

use super::events::EventTracker;
use super::trace::{Rows, TraceRow, JOINTS};
use serde::{Deserialize, Serialize};
use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::io;
use wlv_ctrl::guidance::Path;
use wlv_sim::{Ground, SimConfig};

/// When the metrics are taken.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MetricsWindow {
    /// Start, s. Default: when the first wheel reaches the terrain feature; on flat ground,
    /// `settle_s`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from_s: Option<f64>,
    /// End, s. Default: when the last wheel leaves the feature; else the end of the run.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_s: Option<f64>,
    /// Settling time skipped on flat ground, s. Default 1 (in `Default`, 0: see `settle`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub settle_s: Option<f64>,
    /// The health rules' thresholds over the window (`[metrics.health]`).
    #[serde(skip_serializing_if = "is_default")]
    pub health: super::HealthLimits,
}

fn is_default<T: Default + PartialEq>(v: &T) -> bool {
    *v == T::default()
}

impl MetricsWindow {
    /// The settling time, s.
    pub fn settle(&self) -> f64 {
        self.settle_s.unwrap_or(1.0)
    }
}

/// The metrics of summary.json (names are an interface: keep them).
#[derive(Clone, Debug, Default, Serialize, PartialEq)]
pub struct Metrics {
    /// Window start, s.
    pub window_from_s: f64,
    /// Window end, s.
    pub window_to_s: f64,
    /// deg
    pub max_abs_pitch_deg: f64,
    /// deg
    pub pitch_ptp_deg: f64,
    /// deg
    pub max_abs_roll_deg: f64,
    /// deg
    pub roll_ptp_deg: f64,
    /// Largest pitch tracking error |pitch - set point|, deg.
    pub max_pitch_error_deg: f64,
    /// Largest roll tracking error, deg.
    pub max_roll_error_deg: f64,
    /// Range of the centre of mass's world height, m.
    pub height_range_m: f64,
    /// Largest rise of the centre of mass above its height at the window's start, m.
    pub height_rise_m: f64,
    /// Mean centre-of-mass height, m.
    pub mean_height_m: f64,
    /// Lowest and highest stand height (centre of mass above the mean of the wheel centres),
    /// m: how far the legs folded and stretched.
    pub min_stand_height_m: f64,
    /// See `min_stand_height_m`.
    pub max_stand_height_m: f64,
    /// Largest |applied torque| of any hip, N m.
    pub peak_hip_torque_nm: f64,
    /// Of any knee, N m.
    pub peak_knee_torque_nm: f64,
    /// Of any wheel, N m.
    pub peak_wheel_torque_nm: f64,
    /// The 99.9th percentile of |applied torque| over the hips' samples, N m: the load without
    /// one-sample contact spikes (compare with the peak).
    pub p999_hip_torque_nm: f64,
    /// Of the knees, N m.
    pub p999_knee_torque_nm: f64,
    /// Of the wheels, N m.
    pub p999_wheel_torque_nm: f64,
    /// Time during which at least one motor gave more than its continuous torque, s.
    pub time_over_continuous_torque_s: f64,
    /// Time during which at least one motor was at its peak torque (cut by its limit), s.
    pub time_at_peak_torque_s: f64,
    /// Whether every wheel left the terrain's feature before the run ended (true on flat
    /// ground); a run that ended earlier did not measure the whole terrain.
    pub terrain_crossed: bool,
    /// Mean speed of the centre of mass, m/s: forward (along x), or on a course the length of
    /// its track in the plane over the time.
    pub mean_speed_mps: f64,
    /// Wheel lift-offs in the whole run.
    pub liftoffs: u32,
    /// Total time off the ground of the wheel that spent the most, over the whole run, s.
    pub max_airborne_s: f64,
    /// The longest single lift-off of any wheel, s.
    pub longest_liftoff_s: f64,
    /// Simulated time, s.
    pub sim_time_s: f64,
    /// Wall-clock time of the simulation, s.
    pub wall_time_s: f64,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
    /// With a course: the RMS of the true centre of mass's distance from the course, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_rms_error_m: Option<f64>,
    /// With a course: the largest such distance, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub path_max_error_m: Option<f64>,
    /// While steering: the RMS of the true yaw rate's error against its set point, deg/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub yaw_rate_rms_error_deg_s: Option<f64>,
    /// With a course: the pose estimate's heading minus the true heading at the end, deg.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub heading_drift_deg: Option<f64>,
    /// With a course: the pose estimate's distance from the true position at the end, m.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub position_drift_m: Option<f64>,
    /// With a course: when guidance finished it, s (absent: it did not).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub course_time_s: Option<f64>,
    /// While steering: the largest lateral acceleration (horizontal speed times yaw rate),
    /// m/s^2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_lateral_accel_m_s2: Option<f64>,
}

/// What one pass over the whole run finds: its end, the terrain feature's crossing, the
/// course's end and the last row.
struct Scan {
    end_s: f64,
    /// When the first wheel reached the feature, s.
    feature_in_s: Option<f64>,
    /// When the last wheel left it, s.
    feature_out_s: Option<f64>,
    /// Whether every wheel's centre got past the feature's end at some sample.
    crossed: bool,
    /// When guidance finished the course, s.
    course_done_s: Option<f64>,
    last: Option<TraceRow>,
}

fn scan(rows: &(impl Rows + ?Sized), cfg: &SimConfig, ground: &Ground) -> io::Result<Scan> {
    let r = cfg.plant.geometry.wheel_radius_m;
    let feature = ground.feature_x_range();
    let mut s = Scan {
        end_s: 0.0,
        feature_in_s: None,
        feature_out_s: None,
        crossed: feature.is_none(),
        course_done_s: None,
        last: None,
    };
    rows.each(&mut |row| {
        if let Some((lo, hi)) = feature {
            if s.feature_in_s.is_none() && row.wheel_x_m.iter().any(|&x| x + r >= lo) {
                s.feature_in_s = Some(row.t_s);
            }
            if s.feature_out_s.is_none() && row.wheel_x_m.iter().all(|&x| x - r > hi) {
                s.feature_out_s = Some(row.t_s);
            }
            s.crossed |= row.wheel_x_m.iter().all(|&x| x > hi);
        }
        if s.course_done_s.is_none() && row.course_done {
            s.course_done_s = Some(row.t_s);
        }
        s.end_s = row.t_s;
        s.last = Some(row.clone());
    })?;
    Ok(s)
}

/// The window of a scan: explicit bounds, else the terrain feature crossing, else after
/// settling.
fn window_of(s: &Scan, cfg: &SimConfig, ground: &Ground, w: &MetricsWindow) -> (f64, f64) {
    let end = s.end_s;
    // a course goes everywhere: from settling to the end
    let feature = cfg.course.is_none() && ground.feature_x_range().is_some();
    let (mut from, mut to) = if feature {
        (
            s.feature_in_s.unwrap_or(0.0),
            s.feature_out_s.unwrap_or(end),
        )
    } else {
        (w.settle().min(end), end)
    };
    if let Some(f) = w.from_s {
        from = f;
    }
    if let Some(t) = w.to_s {
        to = t;
    }
    (from, to.max(from))
}

/// The window: explicit bounds, else the terrain feature crossing, else after settling.
pub fn window(
    rows: &(impl Rows + ?Sized),
    cfg: &SimConfig,
    ground: &Ground,
    w: &MetricsWindow,
) -> io::Result<(f64, f64)> {
    Ok(window_of(&scan(rows, cfg, ground)?, cfg, ground, w))
}

/// The smallest and largest of what it was given.
#[derive(Clone, Copy)]
struct Range {
    lo: f64,
    hi: f64,
}

impl Range {
    const EMPTY: Range = Range {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    fn add(&mut self, v: f64) {
        self.lo = self.lo.min(v);
        self.hi = self.hi.max(v);
    }
}

/// The `k`-th largest value of a stream, kept in a heap of `k` values: the exact nearest-rank
/// percentile of [`percentile`] without holding every value.
struct KthLargest {
    k: usize,
    heap: BinaryHeap<Reverse<Total>>,
}

/// An `f64` ordered by `total_cmp`.
struct Total(f64);

impl PartialEq for Total {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}

impl Eq for Total {}

impl PartialOrd for Total {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Total {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0)
    }
}

impl KthLargest {
    /// For the `q` quantile of `n` values.
    fn quantile(q: f64, n: usize) -> Self {
        let rank = ((q * n as f64).ceil().max(1.0) as usize).min(n.max(1));
        let k = n + 1 - rank.min(n);
        Self {
            k,
            heap: BinaryHeap::with_capacity(k + 1),
        }
    }

    fn push(&mut self, v: f64) {
        self.heap.push(Reverse(Total(v)));
        if self.heap.len() > self.k {
            self.heap.pop();
        }
    }

    /// The `k`-th largest, 0 for none.
    fn value(&self) -> f64 {
        self.heap.peek().map_or(0.0, |v| v.0 .0)
    }
}

/// Motor `k`'s continuous torque (every third joint a wheel), N m.
pub(super) fn continuous_torque(cfg: &SimConfig, k: usize) -> f64 {
    if k % 3 == 2 {
        cfg.plant.wheel_motor.continuous_torque_nm
    } else {
        cfg.plant.joint_motor.continuous_torque_nm
    }
}

/// Motor `k`'s peak torque (every third joint a wheel), N m.
pub(super) fn peak_torque(cfg: &SimConfig, k: usize) -> f64 {
    if k % 3 == 2 {
        cfg.plant.wheel_motor.peak_torque_nm
    } else {
        cfg.plant.joint_motor.peak_torque_nm
    }
}

/// What the pass over the window's rows gathers.
struct WindowPass {
    pitch: Range,
    roll: Range,
    z: Range,
    stand: Range,
    pitch_error: Range,
    roll_error: Range,
    first: Option<TraceRow>,
    last: Option<TraceRow>,
    n: usize,
    z_sum: f64,
    peaks: [f64; 3],
    over_continuous: usize,
    at_peak: usize,
    yaw_sq: f64,
    yaw_n: usize,
    lateral: f64,
    path_sq: f64,
    path_max: f64,
    /// The centre of mass's track in the plane, m, and its last point.
    travelled_m: f64,
    last_xy: Option<(f64, f64)>,
}

impl WindowPass {
    /// Nothing gathered yet.
    fn new() -> Self {
        Self {
            pitch: Range::EMPTY,
            roll: Range::EMPTY,
            z: Range::EMPTY,
            stand: Range::EMPTY,
            pitch_error: Range::EMPTY,
            roll_error: Range::EMPTY,
            first: None,
            last: None,
            n: 0,
            z_sum: 0.0,
            peaks: [0.0; 3],
            over_continuous: 0,
            at_peak: 0,
            yaw_sq: 0.0,
            yaw_n: 0,
            lateral: 0.0,
            path_sq: 0.0,
            path_max: 0.0,
            travelled_m: 0.0,
            last_xy: None,
        }
    }

    /// Adds one row of the window.
    fn add(&mut self, r: &TraceRow, cfg: &SimConfig, path: Option<&Path<f64>>) {
        if self.first.is_none() {
            self.first = Some(r.clone());
        }
        self.n += 1;
        self.pitch.add(r.pitch_deg);
        self.roll.add(r.roll_deg);
        self.z.add(r.z_m);
        self.stand.add(r.stand_height_m);
        self.pitch_error
            .add((r.pitch_deg - r.desired_pitch_deg).abs());
        self.roll_error.add((r.roll_deg - r.desired_roll_deg).abs());
        self.z_sum += r.z_m;
        for (j, p) in self.peaks.iter_mut().enumerate() {
            *p = (0..4).fold(*p, |p, l| p.max(r.torque_nm[3 * l + j].abs()));
        }
        self.over_continuous +=
            usize::from((0..JOINTS).any(|k| r.torque_nm[k].abs() > continuous_torque(cfg, k)));
        self.at_peak += usize::from(
            (0..JOINTS).any(|k| r.torque_nm[k].abs() >= peak_torque(cfg, k) * (1.0 - 1e-6)),
        );
        if r.yaw_control {
            let e = r.yaw_rate_deg_s - r.yaw_rate_set_deg_s;
            self.yaw_sq += e * e;
            self.yaw_n += 1;
            self.lateral = self
                .lateral
                .max((r.horizontal_speed_m_s * r.yaw_rate_deg_s.to_radians()).abs());
        }
        if let Some((x, y)) = self.last_xy {
            self.travelled_m += (r.x_m - x).hypot(r.y_m - y);
        }
        self.last_xy = Some((r.x_m, r.y_m));
        if let Some(path) = path {
            let e = path
                .cross_track_m(wlv_ctrl::wlv_kin::Vec2::new(r.x_m, r.y_m))
                .abs();
            self.path_sq += e * e;
            self.path_max = self.path_max.max(e);
        }
        self.last = Some(r.clone());
    }

    /// Writes the attitude, height and peak torque metrics; `first` is the window's first row.
    fn fill_extremes(&self, m: &mut Metrics, first: &TraceRow) {
        let (pitch, roll, z, stand) = (self.pitch, self.roll, self.z, self.stand);
        m.max_abs_pitch_deg = pitch.lo.abs().max(pitch.hi.abs());
        m.pitch_ptp_deg = pitch.hi - pitch.lo;
        m.max_abs_roll_deg = roll.lo.abs().max(roll.hi.abs());
        m.roll_ptp_deg = roll.hi - roll.lo;
        (m.min_stand_height_m, m.max_stand_height_m) = (stand.lo, stand.hi);
        m.max_pitch_error_deg = self.pitch_error.hi;
        m.max_roll_error_deg = self.roll_error.hi;
        m.height_range_m = z.hi - z.lo;
        m.height_rise_m = (z.hi - first.z_m).max(0.0);
        m.mean_height_m = self.z_sum / self.n as f64;
        [
            m.peak_hip_torque_nm,
            m.peak_knee_torque_nm,
            m.peak_wheel_torque_nm,
        ] = self.peaks;
    }

    /// Writes the course and yaw-rate metrics (absent where the run did not steer).
    fn fill_steering(&self, m: &mut Metrics, scan: &Scan, has_path: bool) {
        if self.yaw_n > 0 {
            m.yaw_rate_rms_error_deg_s = Some((self.yaw_sq / self.yaw_n as f64).sqrt());
            m.max_lateral_accel_m_s2 = Some(self.lateral);
        }
        if has_path {
            m.path_rms_error_m = Some((self.path_sq / self.n as f64).sqrt());
            m.path_max_error_m = Some(self.path_max);
            m.course_time_s = scan.course_done_s;
            if let Some((end, est)) = scan
                .last
                .as_ref()
                .and_then(|r| r.pose_estimate.map(|e| (r, e)))
            {
                let d = (est[2] - end.yaw_deg + 180.0).rem_euclid(360.0) - 180.0;
                m.heading_drift_deg = Some(d);
                m.position_drift_m = Some((est[0] - end.x_m).hypot(est[1] - end.y_m));
            }
        }
    }
}

/// The 99.9th percentiles of |torque| of the hips, knees and wheels over the four legs'
/// samples in the window (`n` rows).
fn torque_p999(
    rows: &(impl Rows + ?Sized),
    inside: impl Fn(&TraceRow) -> bool,
    n: usize,
) -> io::Result<[f64; 3]> {
    let mut p999: [KthLargest; 3] = std::array::from_fn(|_| KthLargest::quantile(0.999, 4 * n));
    rows.each(&mut |r| {
        if inside(r) {
            for (j, p) in p999.iter_mut().enumerate() {
                (0..4).for_each(|l| p.push(r.torque_nm[3 * l + j].abs()));
            }
        }
    })?;
    Ok(p999.map(|p| p.value()))
}

/// The metrics over the window, in three passes over the rows (the whole run, the window, the
/// torques' percentiles), so that a trace on file is never all in memory.
pub fn metrics(
    rows: &(impl Rows + ?Sized),
    cfg: &SimConfig,
    ground: &Ground,
    w: &MetricsWindow,
    events: &EventTracker,
) -> io::Result<Metrics> {
    let scan = scan(rows, cfg, ground)?;
    let (from, to) = window_of(&scan, cfg, ground, w);
    let inside = |r: &TraceRow| r.t_s >= from - 1e-9 && r.t_s <= to + 1e-9;
    let mut m = Metrics {
        window_from_s: from,
        window_to_s: to,
        // a course's terrain is crossed when the course is finished
        terrain_crossed: if cfg.course.is_some() {
            scan.course_done_s.is_some()
        } else {
            scan.crossed
        },
        liftoffs: events.liftoffs.iter().sum(),
        max_airborne_s: events.airborne_s.iter().copied().fold(0.0, f64::max),
        longest_liftoff_s: events.episode_s.iter().map(|e| e.1).fold(0.0, f64::max),
        ..Metrics::default()
    };
    let path = cfg.course.as_ref().and_then(|c| c.path().ok());
    let mut pass = WindowPass::new();
    rows.each(&mut |r| {
        if inside(r) {
            pass.add(r, cfg, path.as_ref());
        }
    })?;
    let (Some(first), Some(last)) = (pass.first.clone(), pass.last.clone()) else {
        return Ok(m);
    };
    pass.fill_extremes(&mut m, &first);
    // the 99.9th percentiles over the four legs' samples: a third pass, now that n is known
    [
        m.p999_hip_torque_nm,
        m.p999_knee_torque_nm,
        m.p999_wheel_torque_nm,
    ] = torque_p999(rows, inside, pass.n)?;
    let dt = 1.0 / cfg.log_rate_hz;
    m.time_over_continuous_torque_s = pass.over_continuous as f64 * dt;
    m.time_at_peak_torque_s = pass.at_peak as f64 * dt;
    if last.t_s > first.t_s {
        // a closed course ends where it began: its speed is its track's length over the time
        let distance = if path.is_some() {
            pass.travelled_m
        } else {
            last.x_m - first.x_m
        };
        m.mean_speed_mps = distance / (last.t_s - first.t_s);
    }
    pass.fill_steering(&mut m, &scan, path.is_some());
    Ok(m)
}

/// Whether every wheel's contact got past the terrain's feature (its centre, under which it
/// touches, beyond the feature's end) at some sample; true when the ground has no feature.
pub fn terrain_crossed(rows: &(impl Rows + ?Sized), ground: &Ground) -> io::Result<bool> {
    let mut crossed = ground.feature_x_range().is_none();
    if let Some((_, hi)) = ground.feature_x_range() {
        rows.each(&mut |row| crossed |= row.wheel_x_m.iter().all(|&x| x > hi))?;
    }
    Ok(crossed)
}

/// The `q` quantile of `values` (nearest rank: the smallest value with at least a fraction `q`
/// of the values at or below it); 0 for none.
pub fn percentile(values: &mut [f64], q: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let rank = (q * values.len() as f64).ceil().max(1.0) as usize;
    values[rank.min(values.len()) - 1]
}

#[cfg(test)]
mod tests {
    use super::*;
    use wlv_sim::Terrain;

    /// Rows 0.1 s apart, every wheel at `x0 + 0.1 i` m.
    fn driving(x0: f64, n: usize) -> Vec<TraceRow> {
        (0..n)
            .map(|i| TraceRow {
                t_s: i as f64 * 0.1,
                wheel_x_m: [x0 + i as f64 * 0.1; 4],
                ..TraceRow::default()
            })
            .collect()
    }

    #[test]
    fn the_window_spans_the_wheels_crossing_of_the_feature() {
        // terrain 2 from x = 1: the feature 1.0..3.0 m; wheels of radius 0.1 m
        let ground = Terrain::terrain_2(1.0).build().unwrap();
        assert_eq!(ground.feature_x_range(), Some((1.0, 3.0)));
        let cfg = SimConfig::default();
        assert_eq!(cfg.plant.geometry.wheel_radius_m, 0.1);
        let rows = driving(0.05, 60);
        let (from, to) = window(&rows, &cfg, &ground, &MetricsWindow::default()).unwrap();
        // from the first wheel's front touching 1.0 (its centre at 0.95 m, 0.9 s) to the last
        // wheel's back leaving 3.0 (its centre at 3.15 m, 3.1 s)
        assert!(
            (from - 0.9).abs() < 1e-9 && (to - 3.1).abs() < 1e-9,
            "{from} {to}"
        );
        // explicit bounds win; the end never before the start
        let w = MetricsWindow {
            from_s: Some(2.0),
            to_s: Some(1.0),
            ..MetricsWindow::default()
        };
        assert_eq!(window(&rows, &cfg, &ground, &w).unwrap(), (2.0, 2.0));
        // never past the feature: to the end of the run
        let short = driving(0.05, 20);
        assert!(
            (window(&short, &cfg, &ground, &MetricsWindow::default())
                .unwrap()
                .1
                - 1.9)
                .abs()
                < 1e-9
        );
        assert!(
            !terrain_crossed(&short, &ground).unwrap() && terrain_crossed(&rows, &ground).unwrap()
        );
    }

    #[test]
    fn on_flat_ground_the_window_starts_after_settling() {
        let flat = Terrain::Flat {}.build().unwrap();
        let cfg = SimConfig::default();
        let rows = driving(0.0, 50);
        let default = MetricsWindow::default();
        assert_eq!(default.settle(), 1.0);
        let (from, to) = window(&rows, &cfg, &flat, &default).unwrap();
        assert!(from == 1.0 && (to - 4.9).abs() < 1e-9, "{from} {to}");
        let quick = MetricsWindow {
            settle_s: Some(0.25),
            ..MetricsWindow::default()
        };
        assert_eq!(quick.settle(), 0.25);
        assert_eq!(window(&rows, &cfg, &flat, &quick).unwrap().0, 0.25);
        // a run shorter than the settling: the window is its end
        let (from, to) = window(&driving(0.0, 5), &cfg, &flat, &default).unwrap();
        assert!((from - 0.4).abs() < 1e-9 && from == to);
    }

    #[test]
    fn the_lift_offs_and_times_off_the_ground_come_from_the_events() {
        let ground = Terrain::terrain_2(1.0).build().unwrap();
        let mut events = EventTracker::default();
        events.liftoffs = [1, 2, 0, 3];
        events.airborne_s = [0.1, 0.5, 0.0, 0.2];
        events.episode_s = [(0.0, 0.05), (0.01, 0.3), (0.0, 0.0), (0.0, 0.1)];
        let m = metrics(
            &driving(0.05, 60),
            &SimConfig::default(),
            &ground,
            &MetricsWindow::default(),
            &events,
        )
        .unwrap();
        assert_eq!(m.liftoffs, 6);
        assert_eq!(m.max_airborne_s, 0.5);
        assert_eq!(m.longest_liftoff_s, 0.3);
        assert!(m.terrain_crossed);
        let m = metrics(
            &driving(0.05, 20),
            &SimConfig::default(),
            &ground,
            &MetricsWindow::default(),
            &events,
        )
        .unwrap();
        assert!(!m.terrain_crossed);
    }

    #[test]
    fn the_nearest_rank_percentile_by_hand() {
        // 1000 values 1..=1000: the 99.9th percentile is the 999th, the peak the 1000th
        let mut v: Vec<f64> = (1..=1000).rev().map(f64::from).collect();
        assert_eq!(percentile(&mut v, 0.999), 999.0);
        assert_eq!(percentile(&mut v, 1.0), 1000.0);
        let mut one = [5.0];
        assert_eq!(percentile(&mut one, 0.999), 5.0);
        assert_eq!(percentile(&mut [], 0.5), 0.0);
        // a single spike among 2000 samples does not move it
        let mut spiky: Vec<f64> = vec![10.0; 1999];
        spiky.push(150.0);
        assert_eq!(percentile(&mut spiky, 0.999), 10.0);
    }

    #[test]
    fn the_streamed_percentile_is_the_sorted_one() {
        // a deterministic scramble with ties, a spike and both ends of the ranks
        let mut x = 12345_u64;
        for n in [1_usize, 2, 7, 999, 1000, 1001, 4003] {
            let values: Vec<f64> = (0..n)
                .map(|_| {
                    x = x
                        .wrapping_mul(6364136223846793005)
                        .wrapping_add(1442695040888963407);
                    ((x >> 40) % 97) as f64 * 0.5
                })
                .collect();
            for q in [0.0, 0.5, 0.999, 1.0] {
                let mut k = KthLargest::quantile(q, n);
                values.iter().for_each(|&v| k.push(v));
                assert_eq!(k.value(), percentile(&mut values.clone(), q), "n {n} q {q}");
            }
        }
        assert_eq!(KthLargest::quantile(0.999, 0).value(), 0.0);
    }

    #[test]
    fn a_trace_on_file_gives_the_metrics_of_the_same_rows_in_memory() {
        use crate::record::trace::Trace;
        let ground = Terrain::terrain_2(1.0).build().unwrap();
        let cfg = SimConfig::default();
        // rows that vary in every metric's input: attitude, height, torques
        let rows: Vec<TraceRow> = driving(0.05, 600)
            .into_iter()
            .enumerate()
            .map(|(i, mut r)| {
                let a = i as f64 * 0.37;
                r.pitch_deg = a.sin() * 2.0;
                r.roll_deg = (a * 1.3).cos() - 0.2;
                r.z_m = 0.4 + 0.01 * (a * 0.7).sin();
                r.stand_height_m = r.z_m - 0.02;
                r.x_m = r.wheel_x_m[0];
                for k in 0..JOINTS {
                    r.torque_nm[k] =
                        30.0 * (a + k as f64).sin() + if i == 300 { 120.0 } else { 0.0 };
                }
                r
            })
            .collect();
        let mut on_file = Trace::with_capacity(16);
        rows.iter().for_each(|r| on_file.push(r.clone()).unwrap());
        on_file.flush().unwrap();
        assert!(on_file.spilled());
        let events = EventTracker::default();
        let crossing = MetricsWindow::default();
        let a = metrics(&rows, &cfg, &ground, &crossing, &events).unwrap();
        assert_eq!(
            a,
            metrics(&on_file, &cfg, &ground, &crossing, &events).unwrap()
        );
        assert!(a.window_from_s > 0.0 && a.window_to_s > a.window_from_s);
        let wide = MetricsWindow {
            from_s: Some(2.0),
            to_s: Some(55.0),
            ..MetricsWindow::default()
        };
        let a = metrics(&rows, &cfg, &ground, &wide, &events).unwrap();
        assert_eq!(a, metrics(&on_file, &cfg, &ground, &wide, &events).unwrap());
        // and the metrics are not trivial: a peak and a percentile below it
        assert!(a.max_abs_pitch_deg > 1.9 && a.peak_hip_torque_nm > 130.0);
        assert!(a.p999_hip_torque_nm < a.peak_hip_torque_nm && a.p999_hip_torque_nm > 25.0);
    }
}
