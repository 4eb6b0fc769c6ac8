//! Each experiment's checks and plots, from the finished runs' traces.

use super::{check, Check, Experiment, Panel, Series, Traces};
use crate::experiment::run::RunResult;
use crate::record::plots::{self, color, Line};
use crate::record::TraceRow;
use crate::scenario::Scenario;
use anyhow::{anyhow, Result};
use std::collections::BTreeMap;
use std::path::Path;

fn col(rows: &[TraceRow], f: impl Fn(&TraceRow) -> f64) -> Vec<(f64, f64)> {
    rows.iter().map(|r| (r.t_s, f(r))).collect()
}

/// Time derivative by central differences.
fn rate(rows: &[TraceRow], f: impl Fn(&TraceRow) -> f64) -> Vec<(f64, f64)> {
    rows.windows(3)
        .map(|w| (w[1].t_s, (f(&w[2]) - f(&w[0])) / (w[2].t_s - w[0].t_s)))
        .collect()
}

fn mean_over(rows: &[TraceRow], from: f64, to: f64, f: impl Fn(&TraceRow) -> f64) -> f64 {
    let v: Vec<f64> = rows
        .iter()
        .filter(|r| r.t_s >= from && r.t_s <= to)
        .map(f)
        .collect();
    v.iter().sum::<f64>() / v.len().max(1) as f64
}

/// Largest |error| outside `settle` seconds after each corner of the set-point signal.
fn tracking_error(
    rows: &[TraceRow],
    corners: &[f64],
    settle: f64,
    err: impl Fn(&TraceRow) -> f64,
) -> f64 {
    rows.iter()
        .filter(|r| r.t_s > 0.5 && !corners.iter().any(|&c| r.t_s >= c && r.t_s < c + settle))
        .map(|r| err(r).abs())
        .fold(0.0, f64::max)
}

pub(super) fn get<'a>(t: &'a Traces, v: &str) -> Result<&'a (RunResult, Vec<TraceRow>)> {
    t.get(v)
        .ok_or_else(|| anyhow!("variant `{v}` missing from the bundled scenario"))
}

/// The ramp's tracking error of a row: pitch (or roll) minus its set point, deg.
fn ramp_error(r: &TraceRow, roll: bool) -> f64 {
    if roll {
        r.roll_deg - r.desired_roll_deg
    } else {
        r.pitch_deg - r.desired_pitch_deg
    }
}

pub(super) fn ramp_experiment(
    t: &Traces,
    roll: bool,
    e: &mut Experiment,
    dir: &Path,
) -> Result<()> {
    let (_, rows) = get(t, "default")?;
    ramp_tracking_checks(rows, roll, e);
    if !roll {
        table_5_2_check(rows, e);
    }
    ramp_plot(rows, roll, e, dir)
}

/// The ramp's tracking error checks: after the transients, soon after each corner, and over
/// the corners.
fn ramp_tracking_checks(rows: &[TraceRow], roll: bool, e: &mut Experiment) {
    let corners = [2.0, 4.0, 8.0, 10.0];
    let err = |r: &TraceRow| ramp_error(r, roll);
    let track = tracking_error(rows, &corners, 1.0, err);
    let axis = if roll { "roll" } else { "pitch" };
    e.checks.push(check(
        &format!("{axis} tracking error once the transient has passed (1 s after each corner of the ramp on)"),
        track,
        "deg",
        "< 0.1",
        Some(track < 0.1),
        "no visible error",
    ));
    let early = tracking_error(rows, &corners, 0.3, err);
    e.checks.push(check(
        &format!("{axis} tracking error 0.3 s after each corner on"),
        early,
        "deg",
        "",
        None,
        "",
    ));
    let with_corners = tracking_error(rows, &[], 0.0, err);
    e.checks.push(check(
        &format!("{axis} tracking error including the corners"),
        with_corners,
        "deg",
        "",
        None,
        "",
    ));
}

/// The joint angles at t = 6 s (pitch 10 deg) against Table 5-2's.
fn table_5_2_check(rows: &[TraceRow], e: &mut Experiment) {
    // Table 5-2 at 10 deg, mid-hold
    let at = rows
        .iter()
        .min_by(|a, b| (a.t_s - 6.0).abs().total_cmp(&(b.t_s - 6.0).abs()));
    if let Some(r) = at {
        let table = [
            (0, 142.7027),
            (1, -132.3909),
            (3, 142.7027),
            (4, -132.3909),
            (6, 26.0514),
            (7, 106.3955),
            (9, 26.0514),
            (10, 106.3955),
        ];
        let worst = table
            .iter()
            .map(|&(k, want)| (r.angle_deg[k] - want).abs())
            .fold(0.0, f64::max);
        e.checks.push(check(
            "largest joint-angle difference from Table 5-2 at t = 6 s (pitch 10 deg)",
            worst,
            "deg",
            "< 0.05",
            Some(worst < 0.05),
            "front 142.7027 / -132.3909, rear 26.0514 / 106.3955 deg",
        ));
    }
}

/// The ramp's plot: the angle with its set point, and the error.
fn ramp_plot(rows: &[TraceRow], roll: bool, e: &mut Experiment, dir: &Path) -> Result<()> {
    let axis = if roll { "roll" } else { "pitch" };
    let desired: Vec<(f64, f64)> = col(rows, |r| {
        if roll {
            r.desired_roll_deg
        } else {
            r.desired_pitch_deg
        }
    });
    let actual = col(rows, |r| if roll { r.roll_deg } else { r.pitch_deg });
    let error = col(rows, |r| ramp_error(r, roll));
    let file = format!("{}.png", e.id);
    plots::stacked(
        &dir.join(&file),
        &[
            (
                format!("{}: {axis}", e.id),
                "deg".into(),
                vec![
                    Line {
                        label: axis.to_string(),
                        color: color(0),
                        points: &actual,
                    },
                    Line {
                        label: "set point".into(),
                        color: color(1),
                        points: &desired,
                    },
                ],
            ),
            (
                format!("{}: {axis} - set point", e.id),
                "deg".into(),
                vec![Line {
                    label: "error".into(),
                    color: color(0),
                    points: &error,
                }],
            ),
        ],
        "time (s)",
    )?;
    e.plot = file;
    Ok(())
}

/// Each drop variant's sag below the 0.335 m stand height and overshoot below where it
/// settled, m.
fn drop_stats(t: &Traces) -> BTreeMap<String, (f64, f64)> {
    let mut stats = BTreeMap::new();
    for (v, (_, rows)) in t {
        let end = rows.last().map_or(0.0, |r| r.t_s);
        let settled = mean_over(rows, end - 0.5, end, |r| r.stand_height_m);
        let lowest = rows
            .iter()
            .filter(|r| r.t_s > 0.05)
            .map(|r| r.stand_height_m)
            .fold(f64::MAX, f64::min);
        stats.insert(v.clone(), (0.335 - settled, settled - lowest));
    }
    stats
}

pub(super) fn drop_experiment(
    t: &Traces,
    e: &mut Experiment,
    dir: &Path,
    sprung_kg: f64,
) -> Result<()> {
    let stats = drop_stats(t);
    drop_variant_checks(&stats, e, sprung_kg);
    drop_order_checks(&stats, e);
    overlay(
        t,
        e,
        dir,
        &[("stand height (COM above the wheel centres)", "m", |r| {
            r.stand_height_m
        })],
    )
}

/// Each drop variant's sag against m g / (4 kPZ), and its overshoot.
fn drop_variant_checks(stats: &BTreeMap<String, (f64, f64)>, e: &mut Experiment, sprung_kg: f64) {
    let kpz = |v: &str| match v {
        "kpz-2500" => 2500.0,
        "kpz-10000" => 10000.0,
        _ => 5000.0,
    };
    for (v, (sag, over)) in stats {
        let predicted = sprung_kg * 9.80665 / (4.0 * kpz(v));
        e.checks.push(check(
            &format!("{v}: sag against m g / (4 kPZ) = {:.1} mm", predicted * 1e3),
            sag * 1e3,
            "mm",
            "within 10 %",
            Some((sag - predicted).abs() < 0.1 * predicted),
            "0.1905 m of 0.335 m with the thesis's soft spring",
        ));
        e.checks.push(check(
            &format!("{v}: overshoot (lowest below settled)"),
            over * 1e3,
            "mm",
            "",
            None,
            "",
        ));
    }
}

/// The drop variants in order: overshoot falls as kDZ rises, sag as kPZ rises.
fn drop_order_checks(stats: &BTreeMap<String, (f64, f64)>, e: &mut Experiment) {
    let o = |v: &str| stats.get(v).map_or(f64::NAN, |s| s.1);
    let s = |v: &str| stats.get(v).map_or(f64::NAN, |s| s.0);
    // an overdamped leg has no overshoot to lose: the order is checked where there is one
    let kdz_order =
        o("kdz-150") > o("kdz-300") && o("kdz-300") > o("kdz-500") && o("kdz-500") >= o("kdz-1500");
    e.checks.push(check(
        "overshoot falls as kDZ rises (150 > 300 > 500 >= 1500 N s/m)",
        o("kdz-150") * 1e3,
        "mm at kDZ 150",
        "monotone",
        Some(kdz_order),
        "more kDZ, less overshoot",
    ));
    let kpz_order = s("kpz-2500") > s("kdz-1500") && s("kdz-1500") > s("kpz-10000");
    e.checks.push(check(
        "sag falls as kPZ rises (2500 > 5000 > 10000 N/m)",
        s("kpz-2500") * 1e3,
        "mm at kPZ 2500",
        "monotone",
        Some(kpz_order),
        "more kPZ, less sag",
    ));
}

pub(super) fn accel_experiment(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
    let mut speeds = Vec::new();
    let mut wheel_speed = Vec::new();
    let mut stats = BTreeMap::new();
    for (v, (_, rows)) in t {
        let (body, wheels, lag, rms) = accel_stats(rows);
        stats.insert(v.clone(), (lag, rms));
        e.checks.push(check(
            &format!("{v}: largest lag of the body's speed behind the wheels'"),
            lag,
            "m/s",
            "",
            None,
            "",
        ));
        e.checks.push(check(
            &format!("{v}: rms of body minus wheel speed after 2.5 s (oscillation)"),
            rms,
            "m/s",
            "",
            None,
            "",
        ));
        speeds.push((v.clone(), body));
        if wheel_speed.is_empty() {
            wheel_speed = wheels;
        }
    }
    accel_comparison_checks(&stats, e);
    speed_plot(&wheel_speed, &speeds, e, dir)
}

/// An acceleration run's body speed and wheel-centre speed, the body's largest lag behind the
/// wheels and the rms of body minus wheel speed after 2.5 s.
#[allow(clippy::type_complexity)]
fn accel_stats(rows: &[TraceRow]) -> (Vec<(f64, f64)>, Vec<(f64, f64)>, f64, f64) {
    let body = rate(rows, |r| r.x_m);
    let wheels = rate(rows, |r| r.wheel_x_m.iter().sum::<f64>() / 4.0);
    let lag = body
        .iter()
        .zip(&wheels)
        .map(|(b, w)| w.1 - b.1)
        .fold(0.0, f64::max);
    let after: Vec<f64> = body
        .iter()
        .zip(&wheels)
        .filter(|(b, _)| b.0 > 2.5)
        .map(|(b, w)| b.1 - w.1)
        .collect();
    let rms = (after.iter().map(|x| x * x).sum::<f64>() / after.len().max(1) as f64).sqrt();
    (body, wheels, lag, rms)
}

/// The soft legs against Table 5-3's: more lag, more oscillation.
fn accel_comparison_checks(stats: &BTreeMap<String, (f64, f64)>, e: &mut Experiment) {
    let g = |v: &str, i: usize| {
        stats
            .get(v)
            .map_or(f64::NAN, |s| if i == 0 { s.0 } else { s.1 })
    };
    let soft = "soft-kpx-500-kdx-20";
    e.checks.push(check(
        "the soft legs lag more than Table 5-3's",
        g(soft, 0) / g("table-5-3", 0),
        "x",
        "> 1",
        Some(g(soft, 0) > g("table-5-3", 0)),
        "small kPX/kDX: the body lags",
    ));
    e.checks.push(check(
        "the soft legs oscillate more than Table 5-3's",
        g(soft, 1) / g("table-5-3", 1),
        "x",
        "> 1",
        Some(g(soft, 1) > g("table-5-3", 1)),
        "small kDX: severe oscillation",
    ));
}

/// The forward speed plot: the wheel centres' and each variant's body's.
fn speed_plot(
    wheel_speed: &[(f64, f64)],
    speeds: &[(String, Vec<(f64, f64)>)],
    e: &mut Experiment,
    dir: &Path,
) -> Result<()> {
    let mut lines: Vec<Line<'_>> = vec![Line {
        label: "wheel centres".into(),
        color: color(7),
        points: wheel_speed,
    }];
    lines.extend(speeds.iter().enumerate().map(|(i, (n, p))| Line {
        label: format!("body, {n}"),
        color: color(i),
        points: p,
    }));
    let file = format!("{}.png", e.id);
    plots::stacked(
        &dir.join(&file),
        &[(format!("{}: forward speed", e.id), "m/s".into(), lines)],
        "time (s)",
    )?;
    e.plot = file;
    Ok(())
}

pub(super) fn torque_plot(rows: &[TraceRow], e: &mut Experiment, dir: &Path) -> Result<()> {
    let hips: Vec<Vec<(f64, f64)>> = [0, 3, 6, 9]
        .iter()
        .map(|&k| col(rows, |r| r.torque_nm[k]))
        .collect();
    let knees: Vec<Vec<(f64, f64)>> = [1, 4, 7, 10]
        .iter()
        .map(|&k| col(rows, |r| r.torque_nm[k]))
        .collect();
    let legs = ["fl", "fr", "rl", "rr"];
    let mk = |d: &'_ [Vec<(f64, f64)>]| -> Vec<(String, usize)> {
        (0..d.len()).map(|i| (legs[i].to_string(), i)).collect()
    };
    let hl: Vec<Line<'_>> = mk(&hips)
        .into_iter()
        .map(|(n, i)| Line {
            label: n,
            color: color(i),
            points: &hips[i],
        })
        .collect();
    let kl: Vec<Line<'_>> = mk(&knees)
        .into_iter()
        .map(|(n, i)| Line {
            label: n,
            color: color(i),
            points: &knees[i],
        })
        .collect();
    let file = format!("{}.png", e.id);
    plots::stacked(
        &dir.join(&file),
        &[
            (format!("{}: hip torques", e.id), "N m".into(), hl),
            (format!("{}: knee torques", e.id), "N m".into(), kl),
        ],
        "time (s)",
    )?;
    e.plot = file;
    Ok(())
}

fn overlay(t: &Traces, e: &mut Experiment, dir: &Path, panels: &[Panel]) -> Result<()> {
    let data: Vec<Series> = panels
        .iter()
        .map(|(_, _, f)| {
            t.iter()
                .map(|(v, (_, rows))| (v.clone(), col(rows, f)))
                .collect()
        })
        .collect();
    let mut spec = Vec::new();
    for ((title, unit, _), series) in panels.iter().zip(&data) {
        let lines: Vec<Line<'_>> = series
            .iter()
            .enumerate()
            .map(|(i, (n, p))| Line {
                label: n.clone(),
                color: color(i),
                points: p,
            })
            .collect();
        spec.push((format!("{}: {title}", e.id), (*unit).to_string(), lines));
    }
    let file = format!("{}.png", e.id);
    plots::stacked(&dir.join(&file), &spec, "time (s)")?;
    e.plot = file;
    Ok(())
}

pub(super) fn step_experiment(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
    let mut errs = BTreeMap::new();
    for (v, (_, rows)) in t {
        errs.insert(v.clone(), step_variant_checks(v, rows, e));
    }
    step_comparison_checks(&errs, e);
    overlay(
        t,
        e,
        dir,
        &[
            ("pitch", "deg", |r| r.pitch_deg),
            ("stand height", "m", |r| r.stand_height_m),
        ],
    )
}

/// A step variant's steady pitch, stand-height error and settling time checks; its steady
/// pitch error (deg) and stand-height error (m).
fn step_variant_checks(v: &str, rows: &[TraceRow], e: &mut Experiment) -> (f64, f64) {
    let end = rows.last().map_or(0.0, |r| r.t_s);
    let pitch = mean_over(rows, end - 2.0, end, |r| r.pitch_deg);
    let height = mean_over(rows, end - 2.0, end, |r| {
        r.stand_height_m - r.desired_height_m
    });
    let settle = rows
        .iter()
        .filter(|r| r.t_s > 1.0 && (r.pitch_deg - 10.0).abs() > 0.2)
        .map(|r| r.t_s - 1.0)
        .fold(0.0, f64::max);
    e.checks.push(check(
        &format!("{v}: steady pitch (last 2 s)"),
        pitch,
        "deg",
        "",
        None,
        if v == "vmc" {
            "near 9"
        } else if v == "vmc-ik" {
            "near 10"
        } else {
            ""
        },
    ));
    e.checks.push(check(
        &format!("{v}: steady stand-height error"),
        height * 1e3,
        "mm",
        "",
        None,
        "",
    ));
    e.checks.push(check(
        &format!("{v}: settling time into 10 +- 0.2 deg"),
        settle,
        "s",
        "",
        None,
        "",
    ));
    (pitch - 10.0, height)
}

/// The compensated variants against vmc, and the attitude controller's steady errors.
fn step_comparison_checks(errs: &BTreeMap<String, (f64, f64)>, e: &mut Experiment) {
    let g = |v: &str| errs.get(v).copied().unwrap_or((f64::NAN, f64::NAN));
    for v in ["vmc-ik", "vmc-ik-tuned"] {
        let gain = if v == "vmc-ik" {
            "Table 6-1's 2 N m/deg"
        } else {
            "40 N m/deg"
        };
        e.checks.push(check(
            &format!("{v} ({gain}) settles closer to 10 deg than vmc"),
            g(v).0.abs(),
            "deg off",
            &format!("< {:.4} (vmc)", g("vmc").0.abs()),
            Some(g(v).0.abs() < g("vmc").0.abs()),
            "with compensation nearer 10 deg",
        ));
    }
    let (ap, ah) = g("attitude");
    e.checks.push(check(
        "attitude: steady pitch error",
        ap.abs(),
        "deg",
        "< 0.1",
        Some(ap.abs() < 0.1),
        "",
    ));
    e.checks.push(check(
        "attitude: steady height error",
        ah.abs() * 1e3,
        "mm",
        "< 2",
        Some(ah.abs() < 0.002),
        "",
    ));
}

/// Which gains an attitude variant uses, for check names (the test keys on "Table 6-1").
fn gains_label(variant: &str) -> &'static str {
    if variant == "attitude" {
        " (Table 6-1 gains)"
    } else {
        " (tuned gains)"
    }
}

pub(super) fn terrain2(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
    let m = |v: &str| get(t, v).map(|x| x.0.metrics.clone());
    let gr = m("ground-relative")?;
    e.checks.push(check(
        "ground-relative: max |pitch|",
        gr.max_abs_pitch_deg,
        "deg",
        "6 .. 9",
        Some((6.0..=9.0).contains(&gr.max_abs_pitch_deg)),
        "nearly 8",
    ));
    e.checks.push(check(
        "ground-relative: pitch peak to peak",
        gr.pitch_ptp_deg,
        "deg",
        "",
        None,
        "almost 15",
    ));
    for v in ["attitude", "attitude-tuned"] {
        let a = m(v)?;
        let gains = gains_label(v);
        e.checks.push(check(
            &format!("{v}: max |pitch|{gains}"),
            a.max_abs_pitch_deg,
            "deg",
            "<= 0.5",
            Some(a.max_abs_pitch_deg <= 0.5),
            "below 0.5",
        ));
    }
    overlay(
        t,
        e,
        dir,
        &[
            ("pitch", "deg", |r| r.pitch_deg),
            ("centre of mass height", "m", |r| r.z_m),
        ],
    )
}

pub(super) fn terrain3(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
    let m = |v: &str| get(t, v).map(|x| x.0.metrics.clone());
    let gr = m("ground-relative")?;
    e.checks.push(check(
        "ground-relative: max |roll|",
        gr.max_abs_roll_deg,
        "deg",
        ">= 3",
        Some(gr.max_abs_roll_deg >= 3.0),
        "+-5",
    ));
    // the world height the attitude variants hold: the simulation's truth, or on board
    let onboard = m("attitude-tuned-onboard")?;
    e.checks.push(check(
        "attitude-tuned-onboard: rise of the centre of mass (the world height estimated on board, no ground truth)",
        onboard.height_rise_m * 1e3,
        "mm",
        "",
        None,
        "6 (with its height from the truth)",
    ));
    e.checks.push(check(
        "attitude-tuned-onboard: max |roll|",
        onboard.max_abs_roll_deg,
        "deg",
        "",
        None,
        "",
    ));
    for v in ["attitude", "attitude-tuned"] {
        let a = m(v)?;
        let gains = gains_label(v);
        e.checks.push(check(
            &format!("{v}: max |roll|{gains}"),
            a.max_abs_roll_deg,
            "deg",
            "<= 0.2",
            Some(a.max_abs_roll_deg <= 0.2),
            "within 0.2",
        ));
        e.checks.push(check(
            &format!("{v}: max |pitch|{gains}"),
            a.max_abs_pitch_deg,
            "deg",
            "<= 0.3",
            Some(a.max_abs_pitch_deg <= 0.3),
            "within 0.3",
        ));
        e.checks.push(check(
            &format!("{v}: rise of the centre of mass{gains}"),
            a.height_rise_m * 1e3,
            "mm",
            "<= 6",
            Some(a.height_rise_m <= 0.006),
            "6",
        ));
        e.checks.push(check(
            &format!("{v}: wheel lift-offs, longest in the air"),
            f64::from(a.liftoffs),
            "lift-offs",
            "",
            None,
            &format!(
                "longest {:.3} s, {:.2} s in all for the wheel most in the air",
                a.longest_liftoff_s, a.max_airborne_s
            ),
        ));
    }
    overlay(
        t,
        e,
        dir,
        &[
            ("roll", "deg", |r| r.roll_deg),
            ("pitch", "deg", |r| r.pitch_deg),
            ("centre of mass height", "m", |r| r.z_m),
        ],
    )
}

/// Motor limits over every run: commanded beyond the peak (cut by the motor), speeds.
pub(super) fn motor_checks(
    all: &BTreeMap<&'static str, Traces>,
    scenarios: &BTreeMap<&'static str, Scenario>,
) -> Vec<Check> {
    let mut worst_t: f64 = 0.0;
    let mut worst_speed: f64 = 0.0;
    let mut saturated = Vec::new();
    for (id, t) in all {
        let Some(s) = scenarios.get(id) else { continue };
        for (v, (_, rows)) in t {
            let Some(run) = s.runs.iter().find(|r| &r.variant == v) else {
                continue;
            };
            let p = &run.config.plant;
            let dt = 1.0 / run.config.log_rate_hz;
            let (mut over, mut frac_speed): (f64, f64) = (0.0, 0.0);
            for r in rows {
                for k in 0..12 {
                    let m = if k % 3 == 2 {
                        &p.wheel_motor
                    } else {
                        &p.joint_motor
                    };
                    worst_t = worst_t.max(r.torque_nm[k].abs() / m.peak_torque_nm);
                    frac_speed = frac_speed.max(r.speed_rad_s[k].abs() / m.no_load_speed_rad_s);
                }
                if (0..12).any(|k| {
                    let m = if k % 3 == 2 {
                        &p.wheel_motor
                    } else {
                        &p.joint_motor
                    };
                    r.commanded_nm[k].abs() > m.peak_torque_nm
                }) {
                    over += dt;
                }
            }
            worst_speed = worst_speed.max(frac_speed);
            if over > 0.0 {
                saturated.push(format!("{id}/{v} {over:.2} s"));
            }
        }
    }
    vec![
        check(
            "largest applied torque over its motor's peak, every run",
            worst_t,
            "of peak",
            "<= 1",
            Some(worst_t <= 1.0 + 1e-9),
            "below the limits",
        ),
        check(
            "largest joint speed over its motor's no-load speed, every run",
            worst_speed,
            "of no-load",
            "<= 1",
            Some(worst_speed <= 1.0),
            "",
        ),
        check(
            "time the controller asked for more than a motor's peak (the motor gave its peak)",
            saturated.len() as f64,
            "runs",
            "",
            None,
            &if saturated.is_empty() {
                "none".to_string()
            } else {
                saturated.join("; ")
            },
        ),
    ]
}

/// Terrain 1 (the obstacle field): the torques asked, time over the continuous rating, and
/// whether every wheel crossed.
pub(super) fn terrain1(
    t: &Traces,
    scenario: Option<&Scenario>,
    e: &mut Experiment,
    dir: &Path,
) -> Result<()> {
    let (r, rows) = get(t, "default")?;
    let m = &r.metrics;
    let asked_hip = rows
        .iter()
        .flat_map(|r| [0, 3, 6, 9].map(|k| r.commanded_nm[k].abs()))
        .fold(0.0, f64::max);
    let asked_knee = rows
        .iter()
        .flat_map(|r| [1, 4, 7, 10].map(|k| r.commanded_nm[k].abs()))
        .fold(0.0, f64::max);
    e.checks.push(check(
        "peak hip torque asked",
        asked_hip,
        "N m",
        "< 150",
        Some(asked_hip < 150.0),
        "about 40",
    ));
    e.checks.push(check(
        "peak knee torque asked",
        asked_knee,
        "N m",
        "< 150",
        Some(asked_knee < 150.0),
        "about 100",
    ));
    e.checks.push(check(
        "time above the 50 N m continuous torque",
        m.time_over_continuous_torque_s,
        "s",
        "",
        None,
        "below continuous at normal state",
    ));
    let end = scenario
        .and_then(|s| s.runs.first())
        .and_then(|r| r.config.terrain.build().ok())
        .and_then(|g| g.feature_x_range())
        .map_or(f64::INFINITY, |(_, hi)| hi + 0.1);
    let crossed = rows
        .iter()
        .any(|row| row.wheel_x_m.iter().all(|&x| x > end));
    e.checks.push(check(
        "every wheel crossed the obstacle field",
        if crossed { 1.0 } else { 0.0 },
        "yes",
        "yes",
        Some(crossed),
        "",
    ));
    torque_plot(rows, e, dir)
}
