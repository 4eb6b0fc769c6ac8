//! The metrics of summary.json, taken over a window of the trace.

use super::events::EventTracker;
use super::trace::{TraceRow, JOINTS};
use serde::{Deserialize, Serialize};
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
    /// Mean forward speed of the centre of mass, m/s.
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

/// The window: explicit bounds, else the terrain feature crossing, else after settling.
pub fn window(
    rows: &[TraceRow],
    cfg: &SimConfig,
    ground: &Ground,
    w: &MetricsWindow,
) -> (f64, f64) {
    let end = rows.last().map_or(0.0, |r| r.t_s);
    let r = cfg.plant.geometry.wheel_radius_m;
    let feature = if cfg.course.is_some() {
        // a course goes everywhere: from settling to the end
        None
    } else {
        ground.feature_x_range()
    };
    let (mut from, mut to) = match feature {
        Some((lo, hi)) => {
            let first = rows
                .iter()
                .find(|row| row.wheel_x_m.iter().any(|&x| x + r >= lo))
                .map_or(0.0, |row| row.t_s);
            let last = rows
                .iter()
                .find(|row| row.wheel_x_m.iter().all(|&x| x - r > hi))
                .map_or(end, |row| row.t_s);
            (first, last)
        }
        None => (w.settle().min(end), end),
    };
    if let Some(f) = w.from_s {
        from = f;
    }
    if let Some(t) = w.to_s {
        to = t;
    }
    (from, to.max(from))
}

/// The metrics over the window.
pub fn metrics(
    rows: &[TraceRow],
    cfg: &SimConfig,
    ground: &Ground,
    w: &MetricsWindow,
    events: &EventTracker,
) -> Metrics {
    let (from, to) = window(rows, cfg, ground, w);
    let inside: Vec<&TraceRow> = rows
        .iter()
        .filter(|r| r.t_s >= from - 1e-9 && r.t_s <= to + 1e-9)
        .collect();
    let mut m = Metrics {
        window_from_s: from,
        window_to_s: to,
        // a course's terrain is crossed when the course is finished
        terrain_crossed: if cfg.course.is_some() {
            rows.iter().any(|r| r.course_done)
        } else {
            terrain_crossed(rows, ground)
        },
        liftoffs: events.liftoffs.iter().sum(),
        max_airborne_s: events.airborne_s.iter().copied().fold(0.0, f64::max),
        longest_liftoff_s: events.episode_s.iter().map(|e| e.1).fold(0.0, f64::max),
        ..Metrics::default()
    };
    let (Some(first), Some(last)) = (inside.first(), inside.last()) else {
        return m;
    };
    let fold = |f: &dyn Fn(&TraceRow) -> f64| {
        inside
            .iter()
            .map(|r| f(r))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            })
    };
    let (p_lo, p_hi) = fold(&|r| r.pitch_deg);
    let (r_lo, r_hi) = fold(&|r| r.roll_deg);
    let (z_lo, z_hi) = fold(&|r| r.z_m);
    (m.min_stand_height_m, m.max_stand_height_m) = fold(&|r| r.stand_height_m);
    m.max_abs_pitch_deg = p_lo.abs().max(p_hi.abs());
    m.pitch_ptp_deg = p_hi - p_lo;
    m.max_abs_roll_deg = r_lo.abs().max(r_hi.abs());
    m.roll_ptp_deg = r_hi - r_lo;
    m.max_pitch_error_deg = fold(&|r| (r.pitch_deg - r.desired_pitch_deg).abs()).1;
    m.max_roll_error_deg = fold(&|r| (r.roll_deg - r.desired_roll_deg).abs()).1;
    m.height_range_m = z_hi - z_lo;
    m.height_rise_m = (z_hi - first.z_m).max(0.0);
    m.mean_height_m = inside.iter().map(|r| r.z_m).sum::<f64>() / inside.len() as f64;
    let peak = |j: usize| {
        inside
            .iter()
            .flat_map(|r| (0..4).map(move |l| r.torque_nm[3 * l + j].abs()))
            .fold(0.0, f64::max)
    };
    m.peak_hip_torque_nm = peak(0);
    m.peak_knee_torque_nm = peak(1);
    m.peak_wheel_torque_nm = peak(2);
    let p999 = |j: usize| {
        let mut v: Vec<f64> = inside
            .iter()
            .flat_map(|r| (0..4).map(move |l| r.torque_nm[3 * l + j].abs()))
            .collect();
        percentile(&mut v, 0.999)
    };
    m.p999_hip_torque_nm = p999(0);
    m.p999_knee_torque_nm = p999(1);
    m.p999_wheel_torque_nm = p999(2);
    let cont = |k: usize| {
        if k % 3 == 2 {
            cfg.plant.wheel_motor.continuous_torque_nm
        } else {
            cfg.plant.joint_motor.continuous_torque_nm
        }
    };
    let dt = 1.0 / cfg.log_rate_hz;
    m.time_over_continuous_torque_s = inside
        .iter()
        .filter(|r| (0..JOINTS).any(|k| r.torque_nm[k].abs() > cont(k)))
        .count() as f64
        * dt;
    let peak_of = |k: usize| {
        if k % 3 == 2 {
            cfg.plant.wheel_motor.peak_torque_nm
        } else {
            cfg.plant.joint_motor.peak_torque_nm
        }
    };
    m.time_at_peak_torque_s = inside
        .iter()
        .filter(|r| (0..JOINTS).any(|k| r.torque_nm[k].abs() >= peak_of(k) * (1.0 - 1e-6)))
        .count() as f64
        * dt;
    if last.t_s > first.t_s {
        m.mean_speed_mps = (last.x_m - first.x_m) / (last.t_s - first.t_s);
    }
    steering_metrics(&mut m, rows, &inside, cfg);
    m
}

/// The course and yaw-rate metrics (absent where the run did not steer).
fn steering_metrics(m: &mut Metrics, rows: &[TraceRow], inside: &[&TraceRow], cfg: &SimConfig) {
    let rms = |v: &[f64]| (v.iter().map(|e| e * e).sum::<f64>() / v.len().max(1) as f64).sqrt();
    let steering: Vec<&&TraceRow> = inside.iter().filter(|r| r.yaw_control).collect();
    if !steering.is_empty() {
        let errors: Vec<f64> = steering
            .iter()
            .map(|r| r.yaw_rate_deg_s - r.yaw_rate_set_deg_s)
            .collect();
        m.yaw_rate_rms_error_deg_s = Some(rms(&errors));
        m.max_lateral_accel_m_s2 = Some(
            steering
                .iter()
                .map(|r| (r.horizontal_speed_m_s * r.yaw_rate_deg_s.to_radians()).abs())
                .fold(0.0, f64::max),
        );
    }
    let Some(path) = cfg.course.as_ref().and_then(|c| c.path().ok()) else {
        return;
    };
    let errors: Vec<f64> = inside
        .iter()
        .map(|r| {
            path.cross_track_m(wlv_ctrl::wlv_kin::Vec2::new(r.x_m, r.y_m))
                .abs()
        })
        .collect();
    m.path_rms_error_m = Some(rms(&errors));
    m.path_max_error_m = Some(errors.iter().copied().fold(0.0, f64::max));
    m.course_time_s = rows.iter().find(|r| r.course_done).map(|r| r.t_s);
    if let Some((last, est)) = rows.last().and_then(|r| r.pose_estimate.map(|e| (r, e))) {
        let d = (est[2] - last.yaw_deg + 180.0).rem_euclid(360.0) - 180.0;
        m.heading_drift_deg = Some(d);
        m.position_drift_m = Some((est[0] - last.x_m).hypot(est[1] - last.y_m));
    }
}

/// Whether every wheel's contact got past the terrain's feature (its centre, under which it
/// touches, beyond the feature's end) at some sample; true when the ground has no feature.
pub fn terrain_crossed(rows: &[TraceRow], ground: &Ground) -> bool {
    match ground.feature_x_range() {
        Some((_, hi)) => rows.iter().any(|row| row.wheel_x_m.iter().all(|&x| x > hi)),
        None => true,
    }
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
        let (from, to) = window(&rows, &cfg, &ground, &MetricsWindow::default());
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
        assert_eq!(window(&rows, &cfg, &ground, &w), (2.0, 2.0));
        // never past the feature: to the end of the run
        let short = driving(0.05, 20);
        assert!((window(&short, &cfg, &ground, &MetricsWindow::default()).1 - 1.9).abs() < 1e-9);
        assert!(!terrain_crossed(&short, &ground) && terrain_crossed(&rows, &ground));
    }

    #[test]
    fn on_flat_ground_the_window_starts_after_settling() {
        let flat = Terrain::Flat {}.build().unwrap();
        let cfg = SimConfig::default();
        let rows = driving(0.0, 50);
        let default = MetricsWindow::default();
        assert_eq!(default.settle(), 1.0);
        let (from, to) = window(&rows, &cfg, &flat, &default);
        assert!(from == 1.0 && (to - 4.9).abs() < 1e-9, "{from} {to}");
        let quick = MetricsWindow {
            settle_s: Some(0.25),
            ..MetricsWindow::default()
        };
        assert_eq!(quick.settle(), 0.25);
        assert_eq!(window(&rows, &cfg, &flat, &quick).0, 0.25);
        // a run shorter than the settling: the window is its end
        let (from, to) = window(&driving(0.0, 5), &cfg, &flat, &default);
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
        );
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
        );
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
}
