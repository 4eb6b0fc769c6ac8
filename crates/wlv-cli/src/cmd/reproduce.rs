//! `wlv reproduce`: every experiment of the thesis, run with the bundled scenarios, side by side
//! with the thesis's result, as `REPORT.md` + `results.json` + plots.

use crate::cmd::run::{progress, run_one, RunResult};
use crate::plots::{self, color, Line};
use crate::scenario::{self, Run, Scenario};
use crate::series::TraceRow;
use crate::{bundled, output, Failure};
use anyhow::{anyhow, Result};
use clap::Args;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

/// Arguments of `wlv reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Output directory.
    #[arg(long, default_value = "docs/reproduction")]
    out: PathBuf,
    /// Parallel runs. Default: all cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Only these experiments (ids, e.g. `terrain-2`).
    #[arg(long = "only")]
    only: Vec<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// One number against its target.
#[derive(Serialize, Debug, Clone)]
pub struct Check {
    /// What is measured.
    pub name: String,
    /// Our value.
    pub value: f64,
    /// Its unit.
    pub unit: &'static str,
    /// The target, in words (empty: reported only).
    pub target: String,
    /// Whether it holds (`None`: reported only).
    pub pass: Option<bool>,
    /// The thesis's value or claim.
    pub thesis: String,
}

/// One experiment's results.
#[derive(Serialize, Debug)]
pub struct Experiment {
    /// Scenario id.
    pub id: &'static str,
    /// Thesis section and figures.
    pub thesis_ref: &'static str,
    /// The thesis's claim.
    pub claim: &'static str,
    /// Checks.
    pub checks: Vec<Check>,
    /// Plot file.
    pub plot: String,
    /// Explanations.
    pub notes: Vec<String>,
    /// Per variant: outcome and the summary metrics.
    pub runs: Vec<RunResult>,
}

type Traces = BTreeMap<String, (RunResult, Vec<TraceRow>)>;
/// A panel of an overlay plot: title, unit, the quantity.
type Panel = (&'static str, &'static str, fn(&TraceRow) -> f64);
/// Named time series.
type Series = Vec<(String, Vec<(f64, f64)>)>;
/// One finished run of the reproduction.
type Finished = (&'static str, String, RunResult, Vec<TraceRow>);

const EXPERIMENTS: [(&str, &str, &str); 8] = [
    ("pitch-test", "5.2.3, Fig 5-5, Table 5-2", "pitch follows the ramp without visible error; at 10 deg the joint angles are Table 5-2's"),
    ("roll-test", "5.2.3, Fig 5-7", "roll follows the ramp without visible error"),
    ("drop-test", "5.3.1, Fig 5-9, 5-10", "more kDZ: less overshoot; more kPZ: less sag"),
    ("accel-test", "5.3.2, Fig 5-11, 5-12", "with small kPX/kDX the body lags the wheels and oscillates"),
    ("terrain-1", "5.3.3, Fig 5-13, 5-14", "peak hip torque about 40 N m, knee about 100 N m, all below 150 N m"),
    ("step-test", "6.3, Fig 6-2", "VMC alone settles near 9 deg; with IK compensation near 10 deg"),
    ("terrain-2", "6.4, 6.5, Fig 6-5, 6-6", "without control max pitch nearly 8 deg; with control below 0.5 deg"),
    ("terrain-3", "6.6, Fig 6-8 to 6-12", "without control roll +-5 deg; with control roll within 0.2 deg, pitch 0.3 deg, COM raised 6 mm"),
];

fn check(
    name: &str,
    value: f64,
    unit: &'static str,
    target: &str,
    pass: Option<bool>,
    thesis: &str,
) -> Check {
    Check {
        name: name.into(),
        value,
        unit,
        target: target.into(),
        pass,
        thesis: thesis.into(),
    }
}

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

fn get<'a>(t: &'a Traces, v: &str) -> Result<&'a (RunResult, Vec<TraceRow>)> {
    t.get(v)
        .ok_or_else(|| anyhow!("variant `{v}` missing from the bundled scenario"))
}

fn ramp_experiment(t: &Traces, roll: bool, e: &mut Experiment, dir: &Path) -> Result<()> {
    let (_, rows) = get(t, "default")?;
    let corners = [2.0, 4.0, 8.0, 10.0];
    let err = |r: &TraceRow| {
        if roll {
            r.roll_deg - r.desired_roll_deg
        } else {
            r.pitch_deg - r.desired_pitch_deg
        }
    };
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
    if !roll {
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
    let desired: Vec<(f64, f64)> = col(rows, |r| {
        if roll {
            r.desired_roll_deg
        } else {
            r.desired_pitch_deg
        }
    });
    let actual = col(rows, |r| if roll { r.roll_deg } else { r.pitch_deg });
    let error = col(rows, err);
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

fn drop_experiment(t: &Traces, e: &mut Experiment, dir: &Path, sprung_kg: f64) -> Result<()> {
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
    let kpz = |v: &str| match v {
        "kpz-2500" => 2500.0,
        "kpz-10000" => 10000.0,
        _ => 5000.0,
    };
    for (v, (sag, over)) in &stats {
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
    let series: Vec<(String, Vec<(f64, f64)>)> = t
        .iter()
        .map(|(v, (_, rows))| (v.clone(), col(rows, |r| r.stand_height_m)))
        .collect();
    let lines: Vec<Line<'_>> = series
        .iter()
        .enumerate()
        .map(|(i, (n, p))| Line {
            label: n.clone(),
            color: color(i),
            points: p,
        })
        .collect();
    let file = format!("{}.png", e.id);
    plots::stacked(
        &dir.join(&file),
        &[(
            format!("{}: stand height (COM above the wheel centres)", e.id),
            "m".into(),
            lines,
        )],
        "time (s)",
    )?;
    e.plot = file;
    Ok(())
}

fn accel_experiment(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
    let mut speeds = Vec::new();
    let mut wheel_speed = Vec::new();
    let mut stats = BTreeMap::new();
    for (v, (_, rows)) in t {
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
    let mut lines: Vec<Line<'_>> = vec![Line {
        label: "wheel centres".into(),
        color: color(7),
        points: &wheel_speed,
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

fn torque_plot(rows: &[TraceRow], e: &mut Experiment, dir: &Path) -> Result<()> {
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

fn step_experiment(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
    let mut errs = BTreeMap::new();
    for (v, (_, rows)) in t {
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
        errs.insert(v.clone(), (pitch - 10.0, height));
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
    }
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

/// Which gains an attitude variant uses, for check names (the test keys on "Table 6-1").
fn gains_label(variant: &str) -> &'static str {
    if variant == "attitude" {
        " (Table 6-1 gains)"
    } else {
        " (tuned gains)"
    }
}

fn terrain2(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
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

fn terrain3(t: &Traces, e: &mut Experiment, dir: &Path) -> Result<()> {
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
fn motor_checks(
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

/// Runs `wlv reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<(), Failure> {
    let fail = |e: anyhow::Error| Failure { code: 1, error: e };
    let mut scenarios: BTreeMap<&'static str, Scenario> = BTreeMap::new();
    for (id, _, _) in EXPERIMENTS {
        if !args.only.is_empty() && !args.only.iter().any(|o| o == id) {
            continue;
        }
        let text =
            bundled::find(id).ok_or_else(|| Failure::input(anyhow!("no bundled scenario {id}")))?;
        let s = scenario::from_text(
            Path::new(&format!("scenarios/{id}.toml")),
            text.to_string(),
            &[],
            None,
        )
        .map_err(Failure::input)?;
        scenarios.insert(id, s);
    }
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::input(anyhow!("cannot create {}: {e}", args.out.display())))?;
    let jobs: Vec<(&'static str, &Scenario, &Run)> = scenarios
        .iter()
        .flat_map(|(id, s)| s.runs.iter().map(move |r| (*id, s, r)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Failure::input(anyhow!("--jobs: {e}")))?;
    let bar = progress(args.quiet, "reproduce");
    bar.set_length(jobs.len() as u64);
    let started = std::time::Instant::now();
    let results: Vec<Result<Finished>> = pool.install(|| {
        jobs.par_iter()
            .map(|(id, s, r)| {
                let (res, trace) = run_one(
                    s,
                    r,
                    None,
                    Arc::new(AtomicBool::new(false)),
                    indicatif::ProgressBar::hidden(),
                )?;
                bar.inc(1);
                Ok((*id, r.variant.clone(), res, trace))
            })
            .collect()
    });
    bar.finish_and_clear();
    let wall = started.elapsed().as_secs_f64();
    let mut all: BTreeMap<&'static str, Traces> = BTreeMap::new();
    for r in results {
        let (id, v, res, trace) = r.map_err(fail)?;
        all.entry(id).or_default().insert(v, (res, trace));
    }
    let sprung = {
        let p = wlv_sim::Plant::default();
        p.body_mass_kg + 4.0 * (p.thigh_mass_kg + p.calf_mass_kg)
    };
    let mut experiments = Vec::new();
    for (id, thesis_ref, claim) in EXPERIMENTS {
        let Some(t) = all.get(id) else { continue };
        let mut e = Experiment {
            id,
            thesis_ref,
            claim,
            checks: Vec::new(),
            plot: String::new(),
            notes: notes(id),
            runs: t.values().map(|(r, _)| r.clone()).collect(),
        };
        for (v, (r, _)) in t {
            e.checks.push(check(
                &format!("{v}: outcome"),
                if r.outcome == "completed" { 1.0 } else { 0.0 },
                "completed",
                "completed",
                Some(r.outcome == "completed"),
                "",
            ));
        }
        let dir = &args.out;
        match id {
            "pitch-test" => ramp_experiment(t, false, &mut e, dir),
            "roll-test" => ramp_experiment(t, true, &mut e, dir),
            "drop-test" => drop_experiment(t, &mut e, dir, sprung),
            "accel-test" => accel_experiment(t, &mut e, dir),
            "terrain-1" => {
                let (r, rows) = get(t, "default").map_err(fail)?;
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
                let end = scenarios
                    .get(id)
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
                torque_plot(rows, &mut e, dir)
            }
            "step-test" => step_experiment(t, &mut e, dir),
            "terrain-2" => terrain2(t, &mut e, dir),
            "terrain-3" => terrain3(t, &mut e, dir),
            _ => Ok(()),
        }
        .map_err(fail)?;
        experiments.push(e);
    }
    let motors = motor_checks(&all, &scenarios);
    let report = render(&experiments, &motors, wall, pool.current_num_threads());
    output::write_atomic(&args.out.join("REPORT.md"), report.as_bytes()).map_err(fail)?;
    // without the wall-clock figures, so that the file changes only when a result does
    let mut results = serde_json::json!({"experiments": experiments, "motor_limits": motors});
    strip_timings(&mut results);
    let json = serde_json::to_vec_pretty(&results).map_err(|e| fail(e.into()))?;
    output::write_atomic(&args.out.join("results.json"), &json).map_err(fail)?;
    let failed: Vec<String> = experiments
        .iter()
        .flat_map(|e| {
            e.checks
                .iter()
                .filter(|c| c.pass == Some(false))
                .map(move |c| format!("{}: {}", e.id, c.name))
        })
        .chain(
            motors
                .iter()
                .filter(|c| c.pass == Some(false))
                .map(|c| c.name.clone()),
        )
        .collect();
    println!(
        "wrote {} ({} runs in {wall:.0} s); {} target(s) missed{}",
        args.out.join("REPORT.md").display(),
        jobs.len(),
        failed.len(),
        if failed.is_empty() {
            String::new()
        } else {
            format!(":\n  {}", failed.join("\n  "))
        }
    );
    Ok(())
}

fn notes(id: &str) -> Vec<String> {
    let n: &[&str] = match id {
        "pitch-test" => &["`position` mode: each joint follows the IK angle of the set posture through a stiff PID servo (2000 N m/rad, 50 N m s/rad, 20000 N m/(rad s)); the thesis's Simscape joints were driven by motion, i.e. exactly. The integral removes the 1 deg sag a PD alone leaves under the legs' load (before it was added the pitch test missed Table 5-2 by 1 deg). The short spikes at the ramp's corners are the servo's acceleration lag."],
        "roll-test" => &["Two findings. (1) The thesis's leg-vector method drops the sideways component a planar leg cannot produce; that also lowers the roll actually reached to atan(sin r): 9.85 deg of 10, a 0.15 deg error in the hold, measured here before wlv-kin was changed to place the wheel where the leg's plane meets the nominal point's horizontal (see ARCHITECTURE.md); the hold error is now 0.01 deg. (2) After each corner of the ramp the body sways sideways at about 6 Hz, lightly damped, for about a second: the wheels are spheres in the simulation (rapier's cylinders bump on mesh edges, RAPIER.md) and a sphere rolls sideways freely, where a real tyre would scrub. Raising the joint servo's damping makes it worse (kd 50/100/150: 0.25/0.32/0.45 deg including the corners), so it is the wheel model, not the servo; the target is read once that transient has passed."],
        "drop-test" => &["Overshoot is how far the stand height dips below its settled value after the impact. Critical damping of one leg's vertical mode is 2 sqrt(kPZ m) = 560 N s/m (15.6 kg a leg), so Table 5-3's kDZ = 1500 is overdamped and has no overshoot left to lose; the kDZ order is therefore shown with 150, 300 and 500 N s/m. The large knee torques of the stiffer dampers are the impact of a 50 mm drop (1 m/s) on a 1500 N s/m damper.", "The sag is measured from the stand height (centre of mass above the mean of the wheel centres) once settled. The springs carry the body and the thighs and calves, not the wheels: 62.4 kg. Our kPZ 5000 N/m is Table 5-3's; the thesis's 0.1905 m sag came from a softer spring in its Fig 5-10 study."],
        "accel-test" => &["The wheels ramp from 0 to 360 deg/s between 1 s and 2.5 s. Lag: the largest excess of the wheel centres' speed over the body's; oscillation: the rms difference after the ramp."],
        "terrain-1" => &["The thesis does not give its obstacles; ours are 30 seeded raised-cosine bumps 10 to 40 mm high and 0.12 to 0.25 m in radius over 2 m, crossed at 100 deg/s with `vmc-ik` (Table 5-3's gains). Torques are what the controller asked, before the motor limits."],
        "step-test" => &["With Table 6-1's IK compensation gain the pitch ends further from 10 deg than with VMC alone: the compensation pulls each leg toward its IK angles, which lifts the body (height error 30 -> 20 mm) but not evenly, because a front leg (knee backward) and a rear leg (knee forward) turn the same joint-angle error into different vertical forces. A sweep of the gain (0, 2, 5, 10, 20, 40 N m/deg: pitch 10.12, 10.19, 10.22, 10.20, 10.14, 10.09 deg) shows the error peaks near 5 and falls below VMC's only at 40 N m/deg, where the legs are nearly position-controlled (the knees then need 44 N m). The `vmc-ik-tuned` variant uses 40.", "SPEC.md's note: under a symmetric load the VMC springs sag all four legs alike, so the body sinks rather than tilts, and a VMC-only leg reaches the commanded 10 deg pitch almost exactly in our physics: the pitch is set by the leg vectors' geometry, and the springs' sag is nearly the same at front and rear. The thesis's 9 deg for VMC alone is not reproduced; the most likely cause is something its model had and does not describe (e.g. joint friction or a different load distribution)."],
        "terrain-2" => &["With the thesis's gains (Table 6-1: P 8, I 10, D 10, D filtered at 4 Hz) the pitch loop misses 0.5 deg (SPEC's independent model also saw about 0.6 deg). A `wlv sweep` over the pitch PID (kp 8..32, ki 10..40, kd 5..20) showed max |pitch| falling steadily with kp and kd, with no instability in that range and no torque increase (knee peaks 39-41 N m); the tuned variant uses P 16, I 10, D 20 on pitch and roll, well inside the range that was stable."],
        "terrain-3" => &["The height loop holds the centre of mass's world height (`height_reference = \"world\"`, from the IMU's vertical velocity, as the thesis's 6.6); holding the stand height instead lets the body follow the mean terrain. Wheels leave the ground for short moments even with control (SPEC's note); the lift-offs are counted from the contact force and logged as events. The tuned roll gains (P 16, I 10, D 20) came from a sweep of roll kp 8..32 and kd 10..30: roll fell with both; knee peaks rise to the 150 N m limit at the highest gains, so the middle of the range was taken."],
        _ => &[],
    };
    n.iter().map(|s| (*s).to_string()).collect()
}

fn fmt_value(c: &Check) -> String {
    let v = if c.value.abs() >= 100.0 {
        format!("{:.1}", c.value)
    } else {
        format!("{:.3}", c.value)
    };
    format!("{v} {}", c.unit)
}

/// Removes the wall-clock fields (`wall_time_s`, `real_time_factor`) everywhere in `v`.
fn strip_timings(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("wall_time_s");
            m.remove("real_time_factor");
            m.values_mut().for_each(strip_timings);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_timings),
        _ => {}
    }
}

fn render(experiments: &[Experiment], motors: &[Check], wall: f64, jobs: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Reproduction of the thesis's experiments\n");
    let _ = writeln!(s, "Generated by `cargo run --release -p wlv-cli -- reproduce` (wlv {}; {wall:.0} s on {jobs} threads). Every number below comes from the bundled scenarios in `scenarios/`; rerun the command to regenerate this page and its plots. `results.json` has the same numbers for tools.\n", env!("CARGO_PKG_VERSION"));
    let (mut pass, mut missed) = (0, 0);
    for c in experiments
        .iter()
        .flat_map(|e| e.checks.iter())
        .chain(motors)
    {
        match c.pass {
            Some(true) => pass += 1,
            Some(false) => missed += 1,
            None => {}
        }
    }
    let _ = writeln!(s, "**{pass} targets met, {missed} missed.** Targets missed with the thesis's own gains are kept as they are and shown beside the tuned gains that meet them; no target was loosened.\n");
    let _ = writeln!(
        s,
        "| experiment | thesis | claim | verdict |\n|---|---|---|---|"
    );
    for e in experiments {
        let missed: Vec<&Check> = e.checks.iter().filter(|c| c.pass == Some(false)).collect();
        let verdict = if missed.is_empty() {
            "reproduced".to_string()
        } else {
            format!("{} target(s) missed", missed.len())
        };
        let _ = writeln!(
            s,
            "| [{}](#{}) | {} | {} | {verdict} |",
            e.id, e.id, e.thesis_ref, e.claim
        );
    }
    for e in experiments {
        let _ = writeln!(
            s,
            "\n## {}\n\nThesis {}: {}.\n\n![{}]({})\n",
            e.id, e.thesis_ref, e.claim, e.id, e.plot
        );
        let _ = writeln!(
            s,
            "| measured | ours | target | thesis | |\n|---|---|---|---|---|"
        );
        for c in &e.checks {
            let mark = match c.pass {
                Some(true) => "pass",
                Some(false) => "**MISSED**",
                None => "",
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {} | {mark} |",
                c.name,
                fmt_value(c),
                c.target,
                c.thesis
            );
        }
        for n in &e.notes {
            let _ = writeln!(s, "\n{n}");
        }
    }
    let _ = writeln!(s, "\n## Motor limits, over every run\n\n| measured | ours | target | | |\n|---|---|---|---|---|");
    for c in motors {
        let mark = match c.pass {
            Some(true) => "pass",
            Some(false) => "**MISSED**",
            None => "",
        };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {mark} |",
            c.name,
            fmt_value(c),
            c.target,
            c.thesis
        );
    }
    s
}
