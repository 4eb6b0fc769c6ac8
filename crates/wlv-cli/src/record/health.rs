//! The health of a run: whether what ran to its end did what a vehicle should (carried its
//! body, kept its wheels on the ground, its motors within their limits, its course), judged
//! over the metrics window by rules whose defaults follow from the vehicle itself.

use super::events::EventTracker;
use super::metrics::{continuous_torque, peak_torque, Metrics};
use super::trace::{Rows, TraceRow, JOINTS};
// the rules look at the rows and the time while the legs drive the body (no supervisor, or
// one driving): standing up, sitting down and a safe stop are not judged
use serde::{Deserialize, Serialize};
use std::io;
use wlv_sim::SimConfig;

/// The health rules' thresholds (`[metrics.health]` in a scenario); each absent one takes its
/// default.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct HealthLimits {
    /// Judge the run's health at all. Default true.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<bool>,
    /// The largest share of the window a group of motors (hips, knees, wheels) may spend with
    /// one of them at its peak torque, 0..1. Default 0.25.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_saturated_share: Option<f64>,
    /// The longest a wheel may stay off the ground at once, s. Default 0.5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_liftoff_s: Option<f64>,
    /// The most lift-offs a metre driven (of all four wheels, each at least 20 ms off the
    /// ground; the distance at least 1 m, so hopping on the spot counts; ten at least):
    /// hopping. Default 2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_liftoffs_per_m: Option<f64>,
    /// The most torque reversals a second any motor may make (its torque swinging from beyond
    /// +20 % of its continuous rating to beyond -20 %, or back): chatter. Default: a fifth of
    /// the log rate.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_torque_reversals_hz: Option<f64>,
    /// The largest distance of the centre of mass from the course, m. Default: the track
    /// width (left to right wheel centre).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_cross_track_m: Option<f64>,
    /// The lowest stand height, as a share of the set one, the body may sink to for more than
    /// 0.2 s, 0..1. Default 0.5.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_stand_fraction: Option<f64>,
    /// The longest the body or a link (not a wheel) may be on the ground while the legs carry
    /// it, s. Default 0.2.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_ground_touch_s: Option<f64>,
    /// The lowest mean speed, as a share of the speed the wheels are asked (off a course),
    /// 0..1. Default 0.25.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub min_speed_fraction: Option<f64>,
}

impl HealthLimits {
    /// `min_stand_fraction` or its default, 0.5 (0 when the check is off).
    pub fn min_stand(&self) -> f64 {
        if self.check == Some(false) {
            return 0.0;
        }
        self.min_stand_fraction.unwrap_or(0.5)
    }

    /// Each threshold with its allowed range, for the scenario's checks: (field, value, lo, hi).
    pub fn ranges(&self) -> [(&'static str, Option<f64>, f64, f64); 8] {
        [
            ("max_saturated_share", self.max_saturated_share, 0.0, 1.0),
            ("max_liftoff_s", self.max_liftoff_s, 0.0, f64::MAX),
            ("max_liftoffs_per_m", self.max_liftoffs_per_m, 0.0, f64::MAX),
            (
                "max_torque_reversals_hz",
                self.max_torque_reversals_hz,
                0.0,
                f64::MAX,
            ),
            ("max_cross_track_m", self.max_cross_track_m, 0.0, f64::MAX),
            ("min_stand_fraction", self.min_stand_fraction, 0.0, 1.0),
            ("max_ground_touch_s", self.max_ground_touch_s, 0.0, f64::MAX),
            ("min_speed_fraction", self.min_speed_fraction, 0.0, 1.0),
        ]
    }
}

/// One rule a run broke.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Finding {
    /// The rule: "collapse", "saturation", "lift-off", "chatter", "course", "crawl".
    pub rule: &'static str,
    /// Why, in words, with the figure and the limit.
    pub reason: String,
}

/// A run's health: healthy when no rule was broken.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct Health {
    /// Whether the rules were applied (`check = false` skips them; a failed run is not judged).
    pub judged: bool,
    /// No rule broken.
    pub healthy: bool,
    /// The rules broken.
    pub findings: Vec<Finding>,
}

impl Health {
    /// The findings' reasons in one line.
    pub fn reasons(&self) -> String {
        let r: Vec<&str> = self.findings.iter().map(|f| f.reason.as_str()).collect();
        r.join("; ")
    }
}

/// Fewer lift-offs than this are never hopping, whatever the distance.
const MIN_HOPS: u32 = 10;

/// Motor groups: hips, knees, wheels (motor `k` is joint `k % 3` of leg `k / 3`).
const GROUPS: [&str; 3] = ["hips", "knees", "wheels"];

/// What a pass over the window's rows finds for the rules.
struct Pass {
    rows: usize,
    at_peak: [usize; 3],
    /// Per motor: the side (+1, -1, 0 none yet) its torque was last beyond the band, and the
    /// reversals counted.
    side: [i8; JOINTS],
    reversals: [u32; JOINTS],
    speed_sum: f64,
    asked_sum: f64,
}

impl Pass {
    fn add(&mut self, r: &TraceRow, cfg: &SimConfig) {
        self.rows += 1;
        let mut group_at_peak = [false; 3];
        for (k, &tau) in r.torque_nm.iter().enumerate() {
            let (peak, continuous) = (peak_torque(cfg, k), continuous_torque(cfg, k));
            group_at_peak[k % 3] |= tau.abs() >= peak * (1.0 - 1e-6);
            let band = 0.2 * continuous;
            let side = if tau > band {
                1
            } else if tau < -band {
                -1
            } else {
                0
            };
            if side != 0 {
                if self.side[k] == -side {
                    self.reversals[k] += 1;
                }
                self.side[k] = side;
            }
        }
        for (n, at) in self.at_peak.iter_mut().zip(group_at_peak) {
            *n += usize::from(at);
        }
        let radius = cfg.plant.geometry.wheel_radius_m;
        self.speed_sum += r.horizontal_speed_m_s;
        self.asked_sum += (cfg.setpoint.wheel_speed_deg_s.at(r.t_s).to_radians() * radius).abs();
    }
}

/// The track width: left to right wheel centre, m.
fn track_width(cfg: &SimConfig) -> f64 {
    let g = &cfg.plant.geometry;
    2.0 * (g.hip_y_m + g.wheel_outboard_m)
}

/// Judges a completed run over its metrics window (`m.window_from_s` .. `m.window_to_s`).
pub fn assess(
    rows: &(impl Rows + ?Sized),
    cfg: &SimConfig,
    m: &Metrics,
    events: &EventTracker,
    limits: &HealthLimits,
) -> io::Result<Health> {
    if limits.check == Some(false) {
        return Ok(Health::default());
    }
    let mut pass = Pass {
        rows: 0,
        at_peak: [0; 3],
        side: [0; JOINTS],
        reversals: [0; JOINTS],
        speed_sum: 0.0,
        asked_sum: 0.0,
    };
    let (from, to) = (m.window_from_s, m.window_to_s);
    rows.each(&mut |r| {
        if r.driving && r.t_s >= from - 1e-9 && r.t_s <= to + 1e-9 {
            pass.add(r, cfg);
        }
    })?;
    let mut findings = Vec::new();
    let mut find = |rule, reason| findings.push(Finding { rule, reason });
    let span_s = (pass.rows as f64 / cfg.log_rate_hz).max(1.0 / cfg.log_rate_hz);
    let n = pass.rows.max(1) as f64;

    // collapse: the body or a link on the ground, or the body sunk far below its set height
    let touch_limit = limits.max_ground_touch_s.unwrap_or(0.2);
    if events.ground_touch_s > touch_limit {
        find(
            "collapse",
            format!(
                "the body or a link on the ground for {:.2} s (limit {touch_limit} s)",
                events.ground_touch_s
            ),
        );
    }
    if events.sunk_longest_s > 0.2 {
        find(
            "collapse",
            format!(
                "the body sank to {:.0} % of its set stand height for {:.2} s while driving (limit {:.0} % for 0.2 s)",
                events.lowest_stand_fraction.unwrap_or(0.0) * 100.0,
                events.sunk_longest_s,
                limits.min_stand() * 100.0
            ),
        );
    }
    // saturation, group by group
    let share_limit = limits.max_saturated_share.unwrap_or(0.25);
    for (g, at) in GROUPS.iter().zip(pass.at_peak) {
        let share = at as f64 / n;
        if share > share_limit {
            find(
                "saturation",
                format!(
                    "{g} at peak torque {:.0} % of the window (limit {:.0} %)",
                    share * 100.0,
                    share_limit * 100.0
                ),
            );
        }
    }
    // sustained lift-off
    let lift_limit = limits.max_liftoff_s.unwrap_or(0.5);
    if events.driving_liftoff_s > lift_limit {
        find(
            "lift-off",
            format!(
                "a wheel off the ground for {:.2} s at once while driving, {} lift-offs in the run (limit {lift_limit} s)",
                events.driving_liftoff_s, m.liftoffs
            ),
        );
    }
    let rate_limit = limits.max_liftoffs_per_m.unwrap_or(2.0);
    let rate = f64::from(events.driving_liftoffs) / events.driving_m.max(1.0);
    // (a few, as a step or a bump gives, are no hopping)
    if events.driving_liftoffs >= MIN_HOPS && rate > rate_limit {
        find(
            "lift-off",
            format!(
                "{} lift-offs of 20 ms or more in {:.1} m driven, {rate:.1} a metre (limit {rate_limit})",
                events.driving_liftoffs, events.driving_m
            ),
        );
    }
    // chatter: the motor that reverses most
    let chatter_limit = limits
        .max_torque_reversals_hz
        .unwrap_or(cfg.log_rate_hz / 5.0);
    if let Some((k, &count)) = pass.reversals.iter().enumerate().max_by_key(|(_, c)| **c) {
        let hz = f64::from(count) / span_s;
        if hz > chatter_limit {
            find(
                "chatter",
                format!(
                    "{} torque reversing {hz:.0} times a second (limit {chatter_limit:.0})",
                    super::trace::joint_name(k)
                ),
            );
        }
    }
    // a course lost
    let track_limit = limits.max_cross_track_m.unwrap_or_else(|| track_width(cfg));
    if let Some(e) = m.path_max_error_m.filter(|e| *e > track_limit) {
        find(
            "course",
            format!("{e:.2} m off the course (limit {track_limit:.2} m)"),
        );
    }
    // crawling: off a course, the body far slower than its wheels are asked
    let speed_limit = limits.min_speed_fraction.unwrap_or(0.25);
    let (speed, asked) = (pass.speed_sum / n, pass.asked_sum / n);
    if cfg.course.is_none() && asked > 0.05 && speed < speed_limit * asked {
        find(
            "crawl",
            format!(
                "a mean speed of {speed:.3} m/s against {asked:.2} m/s asked (limit {:.0} %)",
                speed_limit * 100.0
            ),
        );
    }
    Ok(Health {
        judged: true,
        healthy: findings.is_empty(),
        findings,
    })
}
