//! What a run leaves behind besides the logs: a compact trace for plots and metrics, the
//! events (saturation, lift-off), the CSV row layout, and the metrics of summary.json.

use crate::scenario::MetricsWindow;
use serde::Serialize;
use wlv_ctrl::Setpoint;
use wlv_kin::LegId;
use wlv_sim::{Ground, Sample, SimConfig};

/// Hip, knee and wheel of four legs.
pub const JOINTS: usize = 12;

/// A wheel is on the ground when the normal force exceeds this, N.
pub const CONTACT_N: f64 = 1.0;

/// `fl_hip`, `fl_knee`, `fl_wheel`, ... in `motor_index` order.
pub fn joint_name(k: usize) -> String {
    let leg = LegId::ALL.get(k / 3).copied().unwrap_or(LegId::FrontLeft);
    let joint = ["hip", "knee", "wheel"]
        .get(k % 3)
        .copied()
        .unwrap_or("hip");
    format!("{}_{joint}", crate::mcap_log::leg_name(leg))
}

/// Something worth a line in the log panel.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// When, s.
    pub t_s: f64,
    /// foxglove.Log level: 2 INFO, 3 WARNING, 4 ERROR.
    pub level: u8,
    /// What happened.
    pub message: String,
}

/// One logged instant, reduced to what plots and metrics need.
#[derive(Clone, Debug, Default)]
pub struct TraceRow {
    /// s
    pub t_s: f64,
    /// Centre of mass x, m.
    pub x_m: f64,
    /// Centre of mass z, m.
    pub z_m: f64,
    /// deg
    pub roll_deg: f64,
    /// deg
    pub pitch_deg: f64,
    /// Centre of mass above the mean of the wheel centres, m (the stand height on flat
    /// ground with the body level).
    pub stand_height_m: f64,
    /// Set-point roll, deg.
    pub desired_roll_deg: f64,
    /// Set-point pitch, deg.
    pub desired_pitch_deg: f64,
    /// Wheel centres' x, m.
    pub wheel_x_m: [f64; 4],
    /// Wheel centres' z, m.
    pub wheel_z_m: [f64; 4],
    /// Applied joint torques, N m.
    pub torque_nm: [f64; JOINTS],
    /// The controller's torques before the motors, N m.
    pub commanded_nm: [f64; JOINTS],
    /// Joint speeds, rad/s.
    pub speed_rad_s: [f64; JOINTS],
    /// Set-point height, m.
    pub desired_height_m: f64,
    /// Joint angles, deg.
    pub angle_deg: [f64; JOINTS],
}

impl TraceRow {
    /// The row of a sample.
    pub fn of(s: &Sample, sp: &Setpoint<f32>) -> Self {
        let mut r = TraceRow {
            t_s: s.t_s,
            x_m: s.position_m.x,
            z_m: s.position_m.z,
            roll_deg: s.attitude.roll_rad.to_degrees(),
            pitch_deg: s.attitude.pitch_rad.to_degrees(),
            desired_roll_deg: f64::from(sp.roll_rad).to_degrees(),
            desired_pitch_deg: f64::from(sp.pitch_rad).to_degrees(),
            ..TraceRow::default()
        };
        for (i, w) in s.wheel_centre_m.iter().enumerate() {
            r.wheel_x_m[i] = w.x;
            r.wheel_z_m[i] = w.z;
        }
        for (k, j) in s.joints.iter().enumerate() {
            r.torque_nm[k] = j.applied_nm;
            r.commanded_nm[k] = j.commanded_nm;
            r.speed_rad_s[k] = j.speed_rad_s;
            r.angle_deg[k] = j.angle_rad.to_degrees();
        }
        r.desired_height_m = f64::from(sp.height_m);
        r.stand_height_m = r.z_m - r.wheel_z_m.iter().sum::<f64>() / 4.0;
        r
    }
}

/// Turns the samples into events: motors entering saturation, wheels leaving and regaining the
/// ground. Also counts lift-offs and time in the air.
#[derive(Clone, Debug, Default)]
pub struct EventTracker {
    started: bool,
    in_contact: [bool; 4],
    torque_limited: u16,
    /// Lift-offs per wheel.
    pub liftoffs: [u32; 4],
    /// Time each wheel spent off the ground, s.
    pub airborne_s: [f64; 4],
    /// The current and the longest single time off the ground, per wheel, s.
    pub episode_s: [(f64, f64); 4],
    /// Saturation episodes.
    pub saturations: u32,
}

impl EventTracker {
    /// The events since the last sample (`dt_s` since it).
    pub fn update(&mut self, s: &Sample, dt_s: f64) -> Vec<Event> {
        let mut out = Vec::new();
        let contact: Vec<bool> = s.contact_force_n.iter().map(|f| f.z > CONTACT_N).collect();
        let limited = s.command.status.torque_limited;
        if self.started {
            for (i, leg) in LegId::ALL.iter().enumerate() {
                let name = crate::mcap_log::leg_name(*leg);
                match (self.in_contact[i], contact[i]) {
                    (true, false) => {
                        self.liftoffs[i] += 1;
                        out.push(Event {
                            t_s: s.t_s,
                            level: 3,
                            message: format!(
                                "lift-off: {name} wheel left the ground at x = {:.3} m",
                                s.wheel_centre_m[i].x
                            ),
                        });
                    }
                    (false, true) => out.push(Event {
                        t_s: s.t_s,
                        level: 2,
                        message: format!(
                            "touch-down: {name} wheel back on the ground after {:.3} s in the air",
                            self.airborne_s[i]
                        ),
                    }),
                    _ => {}
                }
                if !contact[i] {
                    self.airborne_s[i] += dt_s;
                    let e = &mut self.episode_s[i];
                    e.0 += dt_s;
                    e.1 = e.1.max(e.0);
                } else {
                    self.episode_s[i].0 = 0.0;
                }
            }
            let rising = limited & !self.torque_limited;
            if rising != 0 {
                self.saturations += 1;
                let names: Vec<String> = (0..JOINTS)
                    .filter(|k| rising & (1 << k) != 0)
                    .map(joint_name)
                    .collect();
                out.push(Event {
                    t_s: s.t_s,
                    level: 3,
                    message: format!("torque limit reached: {}", names.join(", ")),
                });
            }
        }
        self.started = true;
        for (slot, c) in self.in_contact.iter_mut().zip(contact) {
            *slot = c;
        }
        self.torque_limited = limited;
        out
    }
}

/// The CSV header: one column per number, units in the names.
pub fn csv_header() -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "z_m",
        "roll_deg",
        "pitch_deg",
        "yaw_deg",
        "speed_m_s",
        "desired_roll_deg",
        "desired_pitch_deg",
        "desired_height_m",
        "virtual_roll_deg",
        "virtual_pitch_deg",
        "virtual_stand_height_m",
        "stand_height_m",
        "imu_roll_deg",
        "imu_pitch_deg",
        "vertical_speed_m_s",
        "estimated_height_m",
        "estimated_vertical_speed_m_s",
    ]
    .iter()
    .map(|s| (*s).to_string())
    .collect();
    for k in 0..JOINTS {
        let n = joint_name(k);
        for suffix in [
            "angle_deg",
            "speed_deg_s",
            "commanded_torque_nm",
            "torque_nm",
        ] {
            h.push(format!("{n}_{suffix}"));
        }
    }
    for leg in LegId::ALL {
        let n = crate::mcap_log::leg_name(leg);
        for suffix in [
            "contact_fx_n",
            "contact_fy_n",
            "contact_fz_n",
            "vmc_fx_n",
            "vmc_fz_n",
            "desired_x_m",
            "desired_down_m",
        ] {
            h.push(format!("{n}_{suffix}"));
        }
    }
    h
}

/// The CSV row of a sample, in [`csv_header`]'s order.
pub fn csv_row(s: &Sample, sp: &Setpoint<f32>) -> Vec<f64> {
    let d = &s.diagnostics;
    let deg = |r: f32| f64::from(r).to_degrees();
    let mut r = vec![
        s.t_s,
        s.position_m.x,
        s.position_m.y,
        s.position_m.z,
        s.attitude.roll_rad.to_degrees(),
        s.attitude.pitch_rad.to_degrees(),
        s.attitude.yaw_rad.to_degrees(),
        s.velocity_m_s.x,
        deg(sp.roll_rad),
        deg(sp.pitch_rad),
        f64::from(sp.height_m),
        deg(d.virtual_posture.roll_rad),
        deg(d.virtual_posture.pitch_rad),
        f64::from(d.virtual_posture.stand_height_m),
        f64::from(d.measured_stand_height_m),
        deg(s.sensors.imu.attitude.roll_rad),
        deg(s.sensors.imu.attitude.pitch_rad),
        s.velocity_m_s.z,
        f64::from(d.world_height_estimate_m),
        f64::from(d.vertical_velocity_estimate_m_s),
    ];
    for j in &s.joints {
        r.extend([
            j.angle_rad.to_degrees(),
            j.speed_rad_s.to_degrees(),
            j.commanded_nm,
            j.applied_nm,
        ]);
    }
    for (i, l) in d.legs.iter().enumerate() {
        let f = s.contact_force_n[i];
        r.extend([
            f.x,
            f.y,
            f.z,
            f64::from(l.virtual_force_n.x),
            f64::from(l.virtual_force_n.y),
            f64::from(l.desired_m.x),
            f64::from(l.desired_m.y),
        ]);
    }
    r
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
    /// Time during which at least one motor gave more than its continuous torque, s.
    pub time_over_continuous_torque_s: f64,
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
    let (mut from, mut to) = match ground.feature_x_range() {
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
    if last.t_s > first.t_s {
        m.mean_speed_mps = (last.x_m - first.x_m) / (last.t_s - first.t_s);
    }
    m
}
