//! The plant against answers known without it (`wlv validate`, docs/validation/REPORT.md):
//! each case a short simulation, a formula, a tolerance, the figure obtained.
//!
//! The cases:
//! - `free-fall`: a body dropped in the air falls as `z0 - g t^2 / 2`, to within the
//!   integrator's own step (`g dt t / 2`, the semi-implicit Euler's lag).
//! - `spring-sag`: dropped on its legs under VMC, the body settles by `m g / (4 kpz)`.
//! - `weight`: standing, the ground carries the vehicle's weight.
//! - `rolling`: on flat ground the body drives at the wheels' speed times their radius.
//! - `static-torques-*`: standing at a stand height, each hip's and knee's torque is the moment
//!   about it of the ground's force on its wheel and of the gravity of the links beyond it.
//! - `slope-holds`, `slope-slides`: its wheels held on a slope, it stays where `tan(slope) <
//!   mu` and slides at `g (sin - mu cos)` where not.
//! - `turn-in-place`: skid steering on the spot, the wheels' pushes against their sideways
//!   sliding friction (Coulomb's friction circle).

use crate::Error;
use anyhow::anyhow;
use serde::Serialize;
use std::fmt::Write as _;
use wlv_ctrl::{HeightReference, Mode, Params};
use wlv_kin::LegId;
use wlv_sim::{run, Outcome, Sample, Signal, SimConfig, VecRecorder};

/// Standard gravity, m/s^2 (the simulation's).
const G: f64 = 9.80665;

/// One case's outcome.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// Its name (`wlv validate --only NAME`).
    pub name: String,
    /// What is checked, in words.
    pub what: String,
    /// The formula the answer comes from.
    pub formula: String,
    /// The answer the formula gives.
    pub expected: f64,
    /// What the simulation gave.
    pub measured: f64,
    /// Their unit.
    pub unit: &'static str,
    /// How far apart they may be, in the unit.
    pub tolerance: f64,
    /// Why that tolerance.
    pub why_tolerance: String,
    /// Whether they are within it.
    pub pass: bool,
}

impl Case {
    #[allow(clippy::too_many_arguments)]
    fn new(
        name: &str,
        what: &str,
        formula: &str,
        expected: f64,
        measured: f64,
        unit: &'static str,
        tolerance: f64,
        why_tolerance: &str,
    ) -> Self {
        Self {
            name: name.into(),
            what: what.into(),
            formula: formula.into(),
            expected,
            measured,
            unit,
            tolerance,
            why_tolerance: why_tolerance.into(),
            pass: (measured - expected).abs() <= tolerance,
        }
    }
}

/// The thesis vehicle in `mode`, for `duration_s`.
fn vehicle(mode: Mode, duration_s: f64) -> SimConfig {
    SimConfig {
        controller: Params {
            mode,
            ..Params::default()
        },
        duration_s,
        log_rate_hz: 1000.0,
        ..SimConfig::default()
    }
}

/// The bundled `attitude-tuned` loops: pitch and roll PID 16 / 10 / 20.
fn tune_attitude(cfg: &mut SimConfig) {
    let tuned = |c: wlv_ctrl::PidConfig<f32>| wlv_ctrl::PidConfig {
        kp: 16.0,
        ki: 10.0,
        kd: 20.0,
        ..c
    };
    cfg.controller.attitude.pitch = tuned(cfg.controller.attitude.pitch);
    cfg.controller.attitude.roll = tuned(cfg.controller.attitude.roll);
}

fn simulate(cfg: SimConfig) -> Result<Vec<Sample>, Error> {
    let mut rec = VecRecorder::default();
    let summary = run(cfg, &mut rec).map_err(|e| Error::run(anyhow!("{e}")))?;
    if let Outcome::Failed { reason, .. } = summary.outcome {
        return Err(Error::run(anyhow!("a validation run failed: {reason}")));
    }
    Ok(rec.samples)
}

fn mean(it: impl Iterator<Item = f64>) -> f64 {
    let (sum, n) = it.fold((0.0, 0usize), |(s, n), x| (s + x, n + 1));
    sum / n.max(1) as f64
}

/// Dropped from 0.3 m with its joints held, until just before the wheels touch.
fn free_fall() -> Result<Case, Error> {
    let mut cfg = vehicle(Mode::Position, 0.2);
    cfg.drop_height_m = 0.3;
    let dt = cfg.physics_dt_s;
    let samples = simulate(cfg)?;
    let z0 = samples.first().map_or(0.0, |s| s.position_m.z);
    // the worst departure from the exact fall, less the integrator's own lag g dt t / 2
    let worst = samples
        .iter()
        .map(|s| {
            let t = s.t_s;
            let exact = z0 - 0.5 * G * t * t;
            (s.position_m.z - (exact - 0.5 * G * dt * t)).abs()
        })
        .fold(0.0, f64::max);
    Ok(Case::new(
        "free-fall",
        "the body dropped from 0.3 m, its joints held, over the 0.2 s before the wheels touch",
        "z(t) = z0 - g t^2 / 2 - g dt t / 2 (the semi-implicit Euler step's lag, dt = 1 ms)",
        0.0,
        worst * 1e3,
        "mm (worst departure)",
        0.01,
        "10 um: the legs' joints are held by a stiff servo, not welded, and sway",
    ))
}

/// Dropped on its legs under VMC: the springs' static sag.
fn spring_sag() -> Result<Case, Error> {
    let cfg = vehicle(Mode::Vmc, 3.0);
    let kpz = f64::from(cfg.controller.vmc.kpz);
    let (body, links) = (
        cfg.plant.body_mass_kg,
        4.0 * (cfg.plant.thigh_mass_kg + cfg.plant.calf_mass_kg),
    );
    let set = 0.335;
    let samples = simulate(cfg.clone())?;
    let wheel_r = cfg.plant.geometry.wheel_radius_m;
    let z = mean(
        samples
            .iter()
            .filter(|s| s.t_s >= 2.5)
            .map(|s| s.position_m.z),
    );
    let sag = set - (z - wheel_r);
    // the springs carry the body, and some share of the thighs and calves
    let (lo, hi) = (body * G / (4.0 * kpz), (body + links) * G / (4.0 * kpz));
    Ok(Case::new(
        "spring-sag",
        "dropped on its legs, VMC only (kpz 5000 N/m a leg): how far the body settles below \
         its 0.335 m stand height",
        "sag = m g / (4 kpz), m between the body's 60 kg and the body's with its thighs and \
         calves, 62.4 kg",
        0.5 * (lo + hi) * 1e3,
        sag * 1e3,
        "mm",
        0.5 * (hi - lo) * 1e3 + 0.01 * hi * 1e3,
        "the share of the links' weight the springs carry is between none and all; 1 % more",
    ))
}

/// The largest sag of a mass `m` on the legs' springs (total stiffness `k`, damping `c`)
/// landing at `v0`: `m x'' + c x' + k x = m g`, `x(0) = 0`, `x'(0) = v0`, integrated by RK4 at
/// 10 us over 1 s.
fn damped_landing_max(m: f64, k: f64, c: f64, v0: f64) -> f64 {
    let accel = |x: f64, v: f64| G - (c * v + k * x) / m;
    let (mut x, mut v, mut max) = (0.0f64, v0, 0.0f64);
    let h = 1e-5;
    for _ in 0..100_000 {
        let (k1x, k1v) = (v, accel(x, v));
        let (k2x, k2v) = (
            v + 0.5 * h * k1v,
            accel(x + 0.5 * h * k1x, v + 0.5 * h * k1v),
        );
        let (k3x, k3v) = (
            v + 0.5 * h * k2v,
            accel(x + 0.5 * h * k2x, v + 0.5 * h * k2v),
        );
        let (k4x, k4v) = (v + h * k3v, accel(x + h * k3x, v + h * k3v));
        x += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        v += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
        max = max.max(x);
    }
    max
}

/// Dropped onto its legs under lightly damped VMC: the springs' overshoot.
fn drop_overshoot() -> Result<Case, Error> {
    let drop = 0.01;
    let mut cfg = vehicle(Mode::Vmc, 2.0);
    cfg.drop_height_m = drop;
    cfg.controller.vmc.kdz = 150.0;
    let (kpz, kdz) = (
        f64::from(cfg.controller.vmc.kpz),
        f64::from(cfg.controller.vmc.kdz),
    );
    let (body, links) = (
        cfg.plant.body_mass_kg,
        4.0 * (cfg.plant.thigh_mass_kg + cfg.plant.calf_mass_kg),
    );
    let set = 0.335;
    let wheel_r = cfg.plant.geometry.wheel_radius_m;
    let samples = simulate(cfg)?;
    let sag = samples
        .iter()
        .map(|s| set - (s.position_m.z - wheel_r))
        .fold(f64::MIN, f64::max);
    // the body lands at the speed of its fall; the wheels stop, the springs and dampers take it
    let v0 = (2.0 * G * drop).sqrt();
    let (lo, hi) = (
        damped_landing_max(body, 4.0 * kpz, 4.0 * kdz, v0),
        damped_landing_max(body + links, 4.0 * kpz, 4.0 * kdz, v0),
    );
    Ok(Case::new(
        "drop-overshoot",
        "dropped 10 mm onto its legs, VMC with kpz 5000 N/m and kdz 150 N s/m a leg (damping \
         ratio 0.27): the body's lowest point below its 0.335 m stand height",
        "the largest x of m x'' + 4 kdz x' + 4 kpz x = m g, x(0) = 0, x'(0) = sqrt(2 g h) (the \
         body lands at its fall's speed), m between 60 and 62.4 kg as in `spring-sag`",
        0.5 * (lo + hi) * 1e3,
        sag * 1e3,
        "mm",
        0.5 * (hi - lo) * 1e3 + 0.02 * hi * 1e3,
        "the share of the links' mass on the springs is between none and all; 2 % more for the \
         wheels' impact and the contacts' compliance",
    ))
}

/// Standing: the ground's forces against the weight.
fn weight() -> Result<Case, Error> {
    let cfg = vehicle(Mode::Attitude, 2.0);
    let w = cfg.plant.total_mass_kg() * G;
    let samples = simulate(cfg)?;
    let total = mean(
        samples
            .iter()
            .filter(|s| s.t_s >= 1.5)
            .map(|s| s.contact_force_n.iter().map(|f| f.z).sum::<f64>()),
    );
    Ok(Case::new(
        "weight",
        "standing still under the attitude controller: the four wheels' vertical contact \
         forces",
        "sum Fz = (body + 4 (thigh + calf + wheel)) g = 72.4 kg x g",
        w,
        total,
        "N",
        0.005 * w,
        "the contacts' compliance settles within 0.5 % in 1.5 s",
    ))
}

/// Driving: speed against the wheels'.
fn rolling() -> Result<Case, Error> {
    let mut cfg = vehicle(Mode::Attitude, 6.0);
    cfg.setpoint.wheel_speed_deg_s = Signal(vec![[0.5, 0.0], [1.5, 100.0]]);
    let r = cfg.plant.geometry.wheel_radius_m;
    let samples = simulate(cfg)?;
    let pts: Vec<&Sample> = samples.iter().filter(|s| s.t_s >= 4.0).collect();
    let (Some(a), Some(b)) = (pts.first(), pts.last()) else {
        return Err(Error::run(anyhow!("the rolling run kept no samples")));
    };
    let v = (b.position_m.x - a.position_m.x) / (b.t_s - a.t_s);
    let expected = 100f64.to_radians() * r;
    Ok(Case::new(
        "rolling",
        "driving on flat ground at 100 deg/s of wheel speed",
        "v = omega r = 1.745 rad/s x 0.1 m",
        expected,
        v,
        "m/s",
        0.01 * expected,
        "a rigid wheel rolls without slip at 1 % (the tyre's contact patch and the legs' sway)",
    ))
}

/// Standing at a stand height: each joint's torque from statics.
fn static_torques(stand_m: f64) -> Result<Case, Error> {
    let mut cfg = vehicle(Mode::Position, 2.0);
    cfg.setpoint.height_m = Signal::constant(stand_m);
    cfg.setpoint.height_reference = HeightReference::Ground;
    let p = cfg.plant.clone();
    let g = p.geometry;
    let samples = simulate(cfg)?;
    let tail: Vec<&Sample> = samples.iter().filter(|s| s.t_s >= 1.5).collect();
    // per joint: the mean applied torque and the mean torque statics asks
    let (mut worst, mut scale) = (0.0f64, 0.0f64);
    for leg in LegId::ALL {
        let i = leg.index();
        let mut applied = [0.0f64; 2];
        let mut statics = [0.0f64; 2];
        for s in &tail {
            let (hip, knee) = (s.joints[3 * i].angle_rad, s.joints[3 * i + 1].angle_rad);
            // in the leg's plane (x forward, z up), from the body's pose; the body level
            let hb = g.hip_in_body(leg);
            let hip_at = (s.position_m.x + hb.x, s.position_m.z + hb.z);
            // a rotation about +y turns x toward -z: down the leg at positive angles
            let along = |from: (f64, f64), len: f64, a: f64| {
                (from.0 + len * a.cos(), from.1 - len * a.sin())
            };
            let knee_at = along(hip_at, g.thigh_length_m, hip);
            let wheel_at = along(knee_at, g.calf_length_m, hip + knee);
            let mid = |a: (f64, f64), b: (f64, f64)| ((a.0 + b.0) / 2.0, (a.1 + b.1) / 2.0);
            let f = s.contact_force_n[i];
            let c = s.contact_point_m[i];
            // the moment about +y of a force (fx, fz) at a point, about a joint
            let moment = |at: (f64, f64), point: (f64, f64), fx: f64, fz: f64| {
                let (rx, rz) = (point.0 - at.0, point.1 - at.1);
                rz * fx - rx * fz
            };
            let ground = |at| moment(at, (c.x, c.z), f.x, f.z);
            let weight = |at, point, m: f64| moment(at, point, 0.0, -m * G);
            let thigh = mid(hip_at, knee_at);
            let calf = mid(knee_at, wheel_at);
            let hip_ext = ground(hip_at)
                + weight(hip_at, thigh, p.thigh_mass_kg)
                + weight(hip_at, calf, p.calf_mass_kg)
                + weight(hip_at, wheel_at, p.wheel_mass_kg);
            let knee_ext = ground(knee_at)
                + weight(knee_at, calf, p.calf_mass_kg)
                + weight(knee_at, wheel_at, p.wheel_mass_kg);
            // the motor holds the joint against the outside's moment
            statics[0] -= hip_ext;
            statics[1] -= knee_ext;
            applied[0] += s.joints[3 * i].applied_nm;
            applied[1] += s.joints[3 * i + 1].applied_nm;
        }
        let n = tail.len().max(1) as f64;
        for k in 0..2 {
            let (a, e) = (applied[k] / n, statics[k] / n);
            worst = worst.max((a - e).abs());
            scale = scale.max(e.abs());
        }
    }
    Ok(Case::new(
        &format!("static-torques-{:.0}mm", stand_m * 1e3),
        &format!(
            "standing at a {:.0} mm stand height, joints held: each hip's and knee's torque \
             against statics (the worst of the eight joints; the largest torque {scale:.2} N m)",
            stand_m * 1e3
        ),
        "tau = -(sum of the moments about the joint of the ground's force at the wheel's \
         contact and the gravity of the links beyond it)",
        0.0,
        worst,
        "N m (worst difference)",
        0.005 * scale,
        "0.5 % of the largest torque: the joints' servo and the contacts settle, the body is \
         not exactly level",
    ))
}

/// On a slope of `angle_deg` with friction `mu`, the wheels held still, under the tuned
/// attitude loop (PID 16/10/20), for `duration_s`: its samples.
fn on_a_slope(angle_deg: f64, mu: f64, duration_s: f64) -> Result<Vec<Sample>, Error> {
    let mut cfg = vehicle(Mode::Attitude, duration_s);
    cfg.terrain = wlv_sim::Terrain::Slope {
        start_x_m: -3.0,
        angle_deg,
        length_m: 6.0,
    };
    cfg.plant.friction = mu;
    tune_attitude(&mut cfg);
    simulate(cfg)
}

/// Held on a slope whose tangent is under the friction coefficient: it stays.
fn slope_holds() -> Result<Case, Error> {
    let (angle, mu) = (8.0f64, 0.2);
    let s = on_a_slope(angle, mu, 4.0)?;
    let at = |t: f64| {
        s.iter()
            .find(|x| x.t_s >= t)
            .map_or(0.0, |x| x.position_m.x)
    };
    let moved = (at(4.0) - at(2.0)).abs();
    Ok(Case::new(
        "slope-holds",
        "on an 8 deg slope with friction 0.2, its wheels held: how far it moves from 2 s to 4 s          (after it settles from its drop)",
        "tan 8 deg = 0.14 < mu = 0.2: static friction holds it (0 mm)",
        0.0,
        moved * 1e3,
        "mm",
        1.0,
        "the contacts' compliance creeps a little under a tangential load",
    ))
}

/// On a slope steeper than friction allows: it slides at Coulomb's rate.
fn slope_slides() -> Result<Case, Error> {
    let (angle, mu) = (16.0f64, 0.2);
    let s = on_a_slope(angle, mu, 1.7)?;
    // the speed along the slope, fitted linearly over 0.8 to 1.6 s
    let pts: Vec<(f64, f64)> = s
        .iter()
        .filter(|x| x.t_s >= 0.8 && x.t_s <= 1.6)
        .map(|x| (x.t_s, x.velocity_m_s.x.hypot(x.velocity_m_s.z)))
        .collect();
    let n = pts.len().max(1) as f64;
    let (mt, mv) = (
        pts.iter().map(|p| p.0).sum::<f64>() / n,
        pts.iter().map(|p| p.1).sum::<f64>() / n,
    );
    let (num, den) = pts.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mt) * (p.1 - mv), b + (p.0 - mt) * (p.0 - mt))
    });
    let accel = num / den.max(f64::MIN_POSITIVE);
    let th = angle.to_radians();
    let expected = G * (th.sin() - mu * th.cos());
    Ok(Case::new(
        "slope-slides",
        "on a 16 deg slope with friction 0.2, its wheels held: its acceleration down the slope",
        "a = g (sin 16 deg - mu cos 16 deg) = 0.817 m/s^2 (Coulomb friction, tan 16 deg = 0.29 >          mu)",
        expected,
        accel,
        "m/s^2",
        0.05 * expected,
        "5 %: the legs sway as it slides, and the speed is fitted over 0.8 s",
    ))
}

/// Turning on the spot by skid steering: the wheels slide sideways, and the wheel motors' push
/// turns the body against that sliding friction.
fn turn_in_place() -> Result<Case, Error> {
    let mu = 0.3;
    let mut cfg = vehicle(Mode::Attitude, 4.0);
    cfg.plant.friction = mu;
    cfg.setpoint.yaw_rate_deg_s = Signal(vec![[0.3, 0.0], [0.6, 45.0]]);
    tune_attitude(&mut cfg);
    let r = cfg.plant.geometry.wheel_radius_m;
    let rolling = cfg.plant.wheel.rolling_resistance;
    let samples = simulate(cfg)?;
    let (mut drive, mut resist) = (Vec::new(), Vec::new());
    for s in samples.iter().filter(|s| s.t_s >= 2.0) {
        let (c, p) = (s.position_m, &s.contact_point_m);
        // the wheels' pushes' moment about the body's centre (their torques over the radius,
        // less rolling resistance, at each contact's distance across)
        let mut m_drive = 0.0;
        let mut m_friction = 0.0;
        for (i, f) in s.contact_force_n.iter().enumerate() {
            let torque = s.joints[3 * i + 2].applied_nm;
            let push = torque / r - rolling * f.z * torque.signum();
            let (dx, dy) = (p[i].x - c.x, p[i].y - c.y);
            // a push forward (the body's x, the body turned by its yaw) at (dx, dy)
            let (sy, cy) = s.attitude.yaw_rad.sin_cos();
            let (fx, fy) = (push * cy, push * sy);
            m_drive += dx * fy - dy * fx;
            // sliding, Coulomb with its friction circle: what of mu N the push leaves acts
            // sideways, at the contact's distance along the body
            let along = dx * cy + dy * sy;
            let sideways = ((mu * f.z).powi(2) - push * push).max(0.0).sqrt();
            m_friction += sideways * along.abs();
        }
        drive.push(m_drive);
        resist.push(m_friction);
    }
    let (drive, resist) = (mean(drive.into_iter()), mean(resist.into_iter()));
    Ok(Case::new(
        "turn-in-place",
        "turning on the spot at 45 deg/s by skid steering, friction 0.3: the moment of the \
         wheels' pushes about the centre against that of their sideways sliding",
        "sum F y = sum sqrt((mu N)^2 - F^2) |x|, F = tau / r - c_rr N each wheel's push: each \
         contact slides, Coulomb's friction circle (mu N in all) split between the push along \
         the wheel and the sideways friction, at the distances x along the body and y across",
        resist,
        drive,
        "N m",
        0.02 * resist,
        "2 %: the loads move as the body turns, and the wheels' inertia",
    ))
}

/// The cases' names, in report order.
pub const NAMES: [&str; 11] = [
    "free-fall",
    "spring-sag",
    "drop-overshoot",
    "weight",
    "rolling",
    "static-torques-300mm",
    "static-torques-335mm",
    "static-torques-380mm",
    "slope-holds",
    "slope-slides",
    "turn-in-place",
];

/// Runs the cases named (all of them when `only` is empty).
pub fn run_cases(only: &[String]) -> Result<Vec<Case>, Error> {
    if let Some(bad) = only.iter().find(|o| !NAMES.contains(&o.as_str())) {
        return Err(Error::input(anyhow!(
            "--only {bad}: no such case (the cases: {})",
            NAMES.join(", ")
        )));
    }
    let wanted = |n: &str| only.is_empty() || only.iter().any(|o| o == n);
    let mut out = Vec::new();
    for name in NAMES.iter().copied().filter(|n| wanted(n)) {
        out.push(match name {
            "free-fall" => free_fall()?,
            "spring-sag" => spring_sag()?,
            "drop-overshoot" => drop_overshoot()?,
            "weight" => weight()?,
            "rolling" => rolling()?,
            "static-torques-300mm" => static_torques(0.30)?,
            "static-torques-335mm" => static_torques(0.335)?,
            "static-torques-380mm" => static_torques(0.38)?,
            "slope-holds" => slope_holds()?,
            "slope-slides" => slope_slides()?,
            _ => turn_in_place()?,
        });
    }
    Ok(out)
}

/// The report of the cases, as Markdown.
pub fn report(cases: &[Case], command: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "# Validation: the plant against answers known without it\n\nGenerated by `{command}` \
         (wlv {}). Each case is a short simulation of the thesis vehicle whose answer a formula \
         gives; the tolerance says why it is what it is. {} of {} pass.\n",
        env!("CARGO_PKG_VERSION"),
        cases.iter().filter(|c| c.pass).count(),
        cases.len()
    );
    let _ = writeln!(
        s,
        "| case | expected | measured | tolerance | unit | result |\n|---|---|---|---|---|---|"
    );
    for c in cases {
        let _ = writeln!(
            s,
            "| `{}` | {:.4} | {:.4} | +-{:.4} | {} | {} |",
            c.name,
            c.expected,
            c.measured,
            c.tolerance,
            c.unit,
            if c.pass { "pass" } else { "**FAIL**" }
        );
    }
    let sentence = |t: &str| {
        let mut c = t.chars();
        c.next()
            .map(|f| f.to_uppercase().chain(c).collect::<String>())
            .unwrap_or_default()
    };
    for c in cases {
        let _ = writeln!(
            s,
            "\n## `{}`\n\n{}.\n\n- Formula: {}.\n- Expected {:.4}, measured {:.4} {}; tolerance \
             +-{:.4}: {}.",
            c.name,
            sentence(&c.what),
            c.formula,
            c.expected,
            c.measured,
            c.unit,
            c.tolerance,
            c.why_tolerance
        );
    }
    s
}
