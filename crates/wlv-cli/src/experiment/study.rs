//! The design study the thesis asked for (its item 2.(3)): the bundled sweeps of
//! `scenarios/sweeps/study/`, run and written up as `docs/design-study/REPORT.md`.

use crate::experiment::run::RunResult;
use crate::experiment::sweep::{execute_on, Point, SweepOutcome};
use crate::scenario;
use crate::{output, Error};
use anyhow::anyhow;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to run and where.
#[derive(Clone, Debug, Default)]
pub struct StudyOptions {
    /// Output directory (the report, and a folder per part).
    pub out: PathBuf,
    /// Parallel runs; `None`: all cores (and the first part also measures the scaling).
    pub jobs: Option<usize>,
    /// Only these parts (empty: all).
    pub only: Vec<String>,
    /// No progress bars.
    pub quiet: bool,
    /// A robot of one's own in place of the thesis vehicle ([`Robot`]).
    pub robot: Option<Robot>,
}

/// A robot of one's own, studied the way the thesis vehicle is: in every part its scenario's
/// `[plant]`, its top-level `[controller]` and its variants (by name: a part runs those of its
/// controllers the robot has, with the robot's gains) replace the thesis vehicle's; the part's
/// terrain, speeds, sensors and sweep stay as written. Speeds are the parts' wheel speeds, on
/// the robot's wheels. A level calibration in the robot's `[controller]` is left out: most parts
/// drive from the start (the sensor parts set their own).
#[derive(Clone, Debug)]
pub struct Robot {
    /// The scenario's path (or bundled name).
    pub path: PathBuf,
    /// Its name.
    pub name: String,
    /// Its variants' names.
    pub variants: Vec<String>,
    /// Its wheels' radius, m.
    pub wheel_radius_m: f64,
    plant: Option<toml::Value>,
    controller: Option<toml::Value>,
    variant_blocks: Option<toml::Value>,
}

impl Robot {
    /// The robot of a scenario file (or a bundled scenario's name), checked as `wlv run` would.
    pub fn load(path: &Path) -> Result<Self, Error> {
        let (path, text) = scenario::read_named(path).map_err(Error::input)?;
        let s = scenario::from_text(&path, text.clone(), &[], None).map_err(Error::input)?;
        let mut table: toml::Table =
            toml::from_str(&text).map_err(|e| Error::input(anyhow!("{}: {e}", path.display())))?;
        let mut controller = table.remove("controller");
        if let Some(ahrs) = controller
            .as_mut()
            .and_then(|c| c.get_mut("ahrs"))
            .and_then(toml::Value::as_table_mut)
        {
            ahrs.remove("level_calibration_s");
        }
        let wheel_radius_m = s
            .runs
            .first()
            .map_or(0.1, |r| r.config.plant.geometry.wheel_radius_m);
        Ok(Self {
            name: s.name.clone(),
            variants: s.runs.iter().map(|r| r.variant.clone()).collect(),
            wheel_radius_m,
            plant: table.remove("plant"),
            controller,
            variant_blocks: table.remove("variant"),
            path,
        })
    }

    /// The part's sweep and its base scenario for this robot: the sweep's `variants` cut to
    /// those the robot has, and the scenario the sweep names with the robot in place of the
    /// thesis vehicle. `Err(names)`: the robot has none of the part's controllers.
    fn part(&self, sweep: &str) -> Result<Result<(String, String), Vec<String>>, Error> {
        let bad = |e: &dyn std::fmt::Display| Error::input(anyhow!("a study part: {e}"));
        let mut sweep: toml::Table = toml::from_str(sweep).map_err(|e| bad(&e))?;
        let base_name = sweep
            .get("scenario")
            .and_then(toml::Value::as_str)
            .unwrap_or_default()
            .to_string();
        let asked: Vec<String> = sweep
            .get("variants")
            .and_then(toml::Value::as_array)
            .map(|a| {
                a.iter()
                    .filter_map(|v| v.as_str().map(str::to_string))
                    .collect()
            })
            .unwrap_or_default();
        let kept: Vec<String> = if asked.is_empty() {
            self.variants.clone()
        } else {
            asked
                .iter()
                .filter(|v| self.variants.contains(v))
                .cloned()
                .collect()
        };
        if kept.is_empty() {
            return Ok(Err(asked));
        }
        sweep.insert(
            "variants".into(),
            toml::Value::Array(kept.into_iter().map(toml::Value::String).collect()),
        );
        let (_, base_text) = scenario::read_named(Path::new(&base_name)).map_err(Error::input)?;
        let mut base: toml::Table = toml::from_str(&base_text).map_err(|e| bad(&e))?;
        for (key, value) in [
            ("plant", &self.plant),
            ("controller", &self.controller),
            ("variant", &self.variant_blocks),
        ] {
            base.remove(key);
            if let Some(v) = value {
                base.insert(key.into(), v.clone());
            }
        }
        let text = |t: &toml::Table| toml::to_string(t).map_err(|e| bad(&e));
        Ok(Ok((text(&sweep)?, text(&base)?)))
    }
}

/// What the study wrote.
#[derive(Clone, Debug)]
pub struct StudyOutput {
    /// The report.
    pub report: PathBuf,
    /// Runs done.
    pub runs: usize,
    /// Wall-clock time, s.
    pub wall_s: f64,
}

/// The metrics the study plots against each swept field.
const PLOTS: &[&str] = &["max_abs_pitch_deg", "max_abs_roll_deg"];

/// One part of the study: a bundled sweep and what passing means for it.
struct Part {
    name: &'static str,
    text: &'static str,
    /// Largest |pitch| and |roll| that pass, deg.
    pitch_limit: f64,
    roll_limit: f64,
    /// Largest path RMS error that passes, m (courses only).
    path_limit_m: f64,
}

macro_rules! part {
    ($name:literal, $pitch:expr, $roll:expr) => {
        Part {
            name: $name,
            text: include_str!(concat!(
                "../../../../scenarios/sweeps/study/",
                $name,
                ".toml"
            )),
            pitch_limit: $pitch,
            roll_limit: $roll,
            path_limit_m: f64::INFINITY,
        }
    };
    ($name:literal, $pitch:expr, $roll:expr, $path:expr) => {
        Part {
            path_limit_m: $path,
            ..part!($name, $pitch, $roll)
        }
    };
}

/// The parts, in report order. Terrain 2 is judged on pitch (the thesis's 0.5 deg), terrain 3 on
/// pitch and roll (0.5 deg each, the design study's bound).
fn parts() -> Vec<Part> {
    vec![
        part!("speed-terrain-2", 0.5, 90.0),
        part!("speed-terrain-3", 0.5, 0.5),
        part!("speed-top-terrain-2", 0.5, 90.0),
        part!("speed-top-terrain-3", 0.5, 0.5),
        part!("speed-map", 0.5, 90.0),
        part!("terrain-shape", 0.5, 90.0),
        part!("legs", 0.5, 90.0),
        part!("wheel", 0.5, 90.0),
        part!("wheelbase", 0.5, 90.0),
        part!("track", 0.5, 0.5),
        part!("mass", 0.5, 90.0),
        part!("mass-scaled", 0.5, 90.0),
        part!("payload", 0.5, 0.5),
        part!("pitch-pid", 0.5, 90.0),
        part!("vmc", 0.5, 0.5),
        part!("skyhook", 0.5, 90.0),
        part!("skyhook-estimator", 0.5, 0.5),
        part!("skyhook-slope", 0.5, 90.0),
        part!("skyhook-payload", 0.5, 0.5),
        part!("turning-flat", 1.0, 1.0, 0.1),
        part!("turning-terrain-2", 1.0, 1.0, 0.1),
    ]
}

/// Why a run does not pass, or `None`.
fn verdict(r: &RunResult, part: &Part) -> Option<String> {
    let m = &r.metrics;
    if let Some(f) = &r.failure {
        return Some(f.clone());
    }
    let mut why = Vec::new();
    if !m.terrain_crossed {
        why.push(if m.path_rms_error_m.is_some() {
            "the lap not finished".to_string()
        } else {
            "ended before every wheel left the terrain".to_string()
        });
    }
    if let Some(e) = m.path_rms_error_m.filter(|&e| e > part.path_limit_m) {
        why.push(format!("path RMS error {e:.2} m"));
    }
    if m.max_abs_pitch_deg > part.pitch_limit {
        why.push(format!("pitch {:.2} deg", m.max_abs_pitch_deg));
    }
    if m.max_abs_roll_deg > part.roll_limit {
        why.push(format!("roll {:.2} deg", m.max_abs_roll_deg));
    }
    // the legs folded or stretched past what the controller may ask of them
    let lim = wlv_ctrl::Params::<f64>::default().posture_limits;
    if m.min_stand_height_m < lim.min_stand_height_m {
        why.push(format!(
            "legs folded to a {:.0} mm stand height",
            m.min_stand_height_m * 1e3
        ));
    }
    if m.max_stand_height_m > lim.max_stand_height_m {
        why.push(format!(
            "legs stretched to a {:.0} mm stand height",
            m.max_stand_height_m * 1e3
        ));
    }
    // the run's own health (collapse, saturation, lift-off, chatter, the course, a crawl)
    if r.health.judged && !r.health.healthy {
        why.push(format!("unhealthy: {}", r.health.reasons()));
    }
    (!why.is_empty()).then(|| why.join(", "))
}

/// What limits a run besides pass/fail: motors at their peak, wheels leaving the ground.
fn limits(r: &RunResult) -> String {
    let m = &r.metrics;
    let mut v = Vec::new();
    for (name, peak, limit) in [
        ("hip", m.peak_hip_torque_nm, 150.0),
        ("knee", m.peak_knee_torque_nm, 150.0),
        ("wheel", m.peak_wheel_torque_nm, 27.0),
    ] {
        if peak >= 0.999 * limit {
            v.push(format!("{name} at peak"));
        }
    }
    if m.time_at_peak_torque_s > 0.0 {
        v.push(format!("{:.2} s at peak", m.time_at_peak_torque_s));
    }
    if m.liftoffs > 0 {
        v.push(format!(
            "{} lift-offs (longest {:.2} s)",
            m.liftoffs, m.longest_liftoff_s
        ));
    }
    v.join(", ")
}

fn value_text(v: &toml::Value) -> String {
    match v {
        toml::Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

fn as_number(v: &toml::Value) -> Option<f64> {
    match v {
        toml::Value::Float(f) => Some(*f),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

/// Per field: the range of the mean max |pitch| and |roll| over its values (its effect).
fn effects(o: &SweepOutcome) -> Vec<(String, f64, f64)> {
    let mut out = Vec::new();
    for (fi, field) in o.fields.iter().enumerate() {
        let mut groups: BTreeMap<String, (f64, f64, usize)> = BTreeMap::new();
        for (p, _, r) in &o.rows {
            let Some((_, v)) = p.values.get(fi) else {
                continue;
            };
            let g = groups.entry(value_text(v)).or_default();
            g.0 += r.metrics.max_abs_pitch_deg;
            g.1 += r.metrics.max_abs_roll_deg;
            g.2 += 1;
        }
        let means: Vec<(f64, f64)> = groups
            .values()
            .map(|g| (g.0 / g.2 as f64, g.1 / g.2 as f64))
            .collect();
        let span = |f: &dyn Fn(&(f64, f64)) -> f64| {
            let lo = means.iter().map(f).fold(f64::INFINITY, f64::min);
            let hi = means.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
            hi - lo
        };
        out.push((field.clone(), span(&|m| m.0), span(&|m| m.1)));
    }
    out
}

/// The swept field that is the wheel speed.
const SPEED: &str = "setpoint.wheel_speed_deg_s";

/// One run of a speed sweep: the wheel speed asked (deg/s), whether it passed, the body's mean
/// speed measured over the terrain (m/s).
#[derive(Clone, Copy)]
struct SpeedPoint {
    asked_deg_s: f64,
    passed: bool,
    measured_m_s: f64,
}

/// The fastest run passed with every slower run passed too.
fn fastest_of(mut pts: Vec<SpeedPoint>) -> Option<SpeedPoint> {
    pts.sort_by(|a, b| a.asked_deg_s.total_cmp(&b.asked_deg_s));
    pts.into_iter().take_while(|p| p.passed).last()
}

/// A sweep over the wheel speed (and maybe other fields), grouped: per variant and value of
/// the other fields (in run order), its points.
type SpeedGroups = Vec<(String, String, Vec<SpeedPoint>)>;

/// The values of a point's fields other than the speed, as text.
fn others_text(p: &Point) -> String {
    p.values
        .iter()
        .filter(|(k, _)| k != SPEED)
        .map(|(_, x)| value_text(x))
        .collect::<Vec<_>>()
        .join(", ")
}

fn by_speed(o: &SweepOutcome, part: &Part) -> SpeedGroups {
    let mut groups: SpeedGroups = Vec::new();
    for (p, v, r) in &o.rows {
        let Some(speed) = p
            .values
            .iter()
            .find(|(k, _)| k == SPEED)
            .and_then(|(_, x)| as_number(x))
        else {
            continue;
        };
        let others = others_text(p);
        let point = SpeedPoint {
            asked_deg_s: speed,
            passed: verdict(r, part).is_none(),
            measured_m_s: r.metrics.mean_speed_mps,
        };
        match groups.iter_mut().find(|g| g.0 == *v && g.1 == others) {
            Some(g) => g.2.push(point),
            None => groups.push((v.clone(), others, vec![point])),
        }
    }
    groups
}

fn speed_text(best: Option<SpeedPoint>) -> String {
    match best {
        Some(p) => format!(
            "up to **{:.0} deg/s ({:.2} m/s measured over the waves)**",
            p.asked_deg_s, p.measured_m_s
        ),
        None => "not even at the lowest speed".to_string(),
    }
}

/// Whether a sweep is a map: the speed and one other field, several speeds per value of it.
/// The swept fields of a turning part.
const RADIUS: &str = "course.circle_radius_m";
const COURSE_SPEED: &str = "course.speed_m_s";

/// A point's value of `field`.
fn value_of(p: &Point, field: &str) -> Option<f64> {
    p.values
        .iter()
        .find(|(k, _)| k == field)
        .and_then(|(_, x)| as_number(x))
}

/// The turning map: per variant, radius (rows) by speed (columns), each cell `ok` with its max
/// |roll| or what failed, and the smallest radius passed at each speed (every larger radius
/// passing too).
fn turning_map(o: &SweepOutcome, part: &Part, summary: &mut String) -> String {
    let mut out = String::new();
    let values = |field: &str| {
        let mut v: Vec<f64> = o
            .rows
            .iter()
            .filter_map(|(p, _, _)| value_of(p, field))
            .collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (radii, speeds) = (values(RADIUS), values(COURSE_SPEED));
    let mut variants: Vec<&String> = Vec::new();
    for (_, v, _) in &o.rows {
        if !variants.contains(&v) {
            variants.push(v);
        }
    }
    for v in variants {
        let cell = |r: f64, s: f64| {
            o.rows.iter().find(|(p, vv, _)| {
                vv == v
                    && value_of(p, RADIUS).is_some_and(|x| x.to_bits() == r.to_bits())
                    && value_of(p, COURSE_SPEED).is_some_and(|x| x.to_bits() == s.to_bits())
            })
        };
        let _ = writeln!(out, "\nMap, `{v}`: radius (rows) by speed (columns); `ok` with max |roll|, or what failed.\n");
        let _ = write!(out, "| radius m |");
        for s in &speeds {
            let _ = write!(out, " {s} m/s |");
        }
        let _ = writeln!(out, "\n|{}", "---|".repeat(speeds.len() + 1));
        for &r in &radii {
            let _ = write!(out, "| {r} |");
            for &s in &speeds {
                let text = match cell(r, s) {
                    Some((_, _, run)) => match verdict(run, part) {
                        None => format!("ok {:.2} deg", run.metrics.max_abs_roll_deg),
                        Some(why) => format!("**{why}**"),
                    },
                    None => String::new(),
                };
                let _ = write!(out, " {text} |");
            }
            let _ = writeln!(out);
        }
        let mut smallest = Vec::new();
        for &s in &speeds {
            // the smallest radius with it and every larger radius passing
            let mut best = None;
            for &r in radii.iter().rev() {
                match cell(r, s) {
                    Some((_, _, run)) if verdict(run, part).is_none() => best = Some(r),
                    _ => break,
                }
            }
            smallest.push(match best {
                Some(r) => format!("{s} m/s: {r} m"),
                None => format!("{s} m/s: none"),
            });
        }
        let text = smallest.join(", ");
        let _ = writeln!(out, "\nSmallest radius passed, `{v}`: {text}.");
        let _ = writeln!(
            summary,
            "- `{}`, `{v}`: smallest radius passed at each speed: {text}.",
            part.name
        );
    }
    out
}

fn is_map(o: &SweepOutcome, part: &Part) -> bool {
    o.fields.len() == 2
        && o.fields.iter().any(|f| f == SPEED)
        && by_speed(o, part).iter().all(|g| g.2.len() >= 3)
}

/// The wheel speeds of a sweep's points, sorted, each once.
fn swept_speeds(o: &SweepOutcome) -> Vec<f64> {
    let mut speeds: Vec<f64> = o
        .rows
        .iter()
        .flat_map(|(p, _, _)| p.values.iter())
        .filter(|(k, _)| k == SPEED)
        .filter_map(|(_, x)| as_number(x))
        .collect();
    speeds.sort_by(f64::total_cmp);
    speeds.dedup();
    speeds
}

/// The map of a sweep over the speed and one other field: per variant, a table of max |pitch|
/// (bold where it fails) with the fastest pass per row, and a plot of the fastest pass.
fn speed_map(o: &SweepOutcome, part: &Part, dir: &Path, summary: &mut String) -> String {
    let mut out = String::new();
    let Some(other) = o.fields.iter().find(|f| *f != SPEED) else {
        return out;
    };
    let speeds = swept_speeds(o);
    let groups = by_speed(o, part);
    let mut variants: Vec<&String> = Vec::new();
    for g in &groups {
        if !variants.contains(&&g.0) {
            variants.push(&g.0);
        }
    }
    let mut series = Vec::new();
    for v in variants {
        let _ = writeln!(out, "
Map, `{v}`: max |pitch| in deg by `{other}` (rows) and wheel speed in deg/s (columns); **bold** fails.
");
        let _ = write!(out, "| `{other}` |");
        for s in &speeds {
            let _ = write!(out, " {s:.0} |");
        }
        let _ = writeln!(out, " fastest pass |\n|{}", "---|".repeat(speeds.len() + 2));
        let (points, best, best_rows) = map_rows(o, part, v, &speeds, &groups, &mut out);
        if let Some(b) = best {
            let top = speeds
                .last()
                .is_some_and(|t| t.to_bits() == b.asked_deg_s.to_bits());
            let _ = writeln!(
                summary,
                "- `{}`, `{v}`: the best `{other}` is {}, passing {}{}.",
                part.name,
                best_rows.join(", "),
                speed_text(Some(b)),
                if top { ", the top of the map" } else { "" }
            );
        }
        series.push((v.clone(), points));
    }
    map_plot(dir, part, other, &series, &mut out);
    out
}

/// One variant's rows of the map, written into `out`: each row's fastest pass as a plot point
/// (the row's value, the speed), the fastest of them all, and the rows that pass that fast
/// (ties kept).
fn map_rows(
    o: &SweepOutcome,
    part: &Part,
    v: &str,
    speeds: &[f64],
    groups: &SpeedGroups,
    out: &mut String,
) -> (Vec<(f64, f64)>, Option<SpeedPoint>, Vec<String>) {
    let mut points = Vec::new();
    // the rows that pass fastest (ties kept), and that speed
    let mut best_rows: Vec<String> = Vec::new();
    let mut best: Option<SpeedPoint> = None;
    for (_, row, pts) in groups.iter().filter(|g| g.0 == *v) {
        let _ = write!(out, "| {row} |");
        for s in speeds {
            let _ = write!(out, " {} |", map_cell(o, part, v, *s, row));
        }
        let row_best = fastest_of(pts.clone());
        let _ = writeln!(
            out,
            " {} |",
            row_best.map_or("none".into(), |b| format!(
                "{:.0} ({:.2} m/s)",
                b.asked_deg_s, b.measured_m_s
            ))
        );
        if let (Ok(x), Some(b)) = (row.parse::<f64>(), row_best) {
            points.push((x, b.asked_deg_s));
            match best {
                Some(bb) if b.asked_deg_s < bb.asked_deg_s => {}
                Some(bb) if b.asked_deg_s == bb.asked_deg_s => best_rows.push(row.clone()),
                _ => {
                    best = Some(b);
                    best_rows = vec![row.clone()];
                }
            }
        }
    }
    (points, best, best_rows)
}

/// A cell of the map: the max |pitch| of variant `v`'s run at speed `s` and the other field's
/// value `row`, bold where it fails; empty where there is no such run.
fn map_cell(o: &SweepOutcome, part: &Part, v: &str, s: f64, row: &str) -> String {
    let cell = o.rows.iter().find(|(p, vv, _)| {
        vv == v
            && p.values.iter().any(|(k, x)| {
                k == SPEED && as_number(x).is_some_and(|x| x.to_bits() == s.to_bits())
            })
            && others_text(p) == *row
    });
    match cell {
        Some((_, _, r)) if verdict(r, part).is_none() => {
            format!("{:.2}", r.metrics.max_abs_pitch_deg)
        }
        Some((_, _, r)) if r.failure.is_some() => "**failed**".to_string(),
        Some((_, _, r)) => format!("**{:.2}**", r.metrics.max_abs_pitch_deg),
        None => String::new(),
    }
}

/// The plot of the fastest pass by the other field, per variant; its link written into `out`
/// (a plot that cannot be drawn is a warning).
fn map_plot(
    dir: &Path,
    part: &Part,
    other: &str,
    series: &[(String, Vec<(f64, f64)>)],
    out: &mut String,
) {
    let name = "fastest_pass_map.png";
    match crate::record::plots::scatter(
        &dir.join(name),
        &format!(
            "{}: fastest pass (max |pitch| <= {} deg)",
            part.name, part.pitch_limit
        ),
        other,
        "fastest wheel speed passed, deg/s",
        series,
    ) {
        Ok(()) => {
            let _ = writeln!(out, "\n![{name}]({}/{name})", part.name);
        }
        Err(e) => eprintln!("wlv: warning: {e}"),
    }
}

/// A part's section of the report after its heading: every run, each field's effect, where
/// each variant stops passing, the fastest pass, the plots.
fn part_section(
    o: &SweepOutcome,
    part: &Part,
    map: bool,
    summary: &mut String,
    all_effects: &mut Vec<(String, String, f64, f64)>,
) -> String {
    let mut sections = runs_table(o, part);
    for (field, dp, dr) in effects(o) {
        let _ = writeln!(sections, "\nEffect of `{field}` over its range: max |pitch| changes by {dp:.3} deg, max |roll| by {dr:.3} deg (range of the means over the other fields).");
        all_effects.push((part.name.to_string(), field, dp, dr));
    }
    // one swept quantity: where each variant stops passing, and why
    if !map && o.rows.first().is_some_and(|(p, _, _)| p.values.len() <= 2) {
        first_failures(o, part, &mut sections);
    }
    if o.fields.len() == 1 && o.fields.iter().any(|f| f == SPEED) {
        for (v, _, pts) in by_speed(o, part) {
            let text = speed_text(fastest_of(pts));
            let _ = writeln!(sections, "\nFastest pass, `{v}`: {text}.");
            let _ = writeln!(summary, "- `{}`, `{v}`: passes {text}.", part.name);
        }
    }
    for plot in o
        .plots
        .iter()
        .filter(|p| p.starts_with("max_abs_pitch") || p.starts_with("max_abs_roll"))
    {
        let _ = writeln!(sections, "\n![{plot}]({}/{plot})", part.name);
    }
    sections
}

/// The table of a part's runs: each one's values, metrics, verdict and limits.
fn runs_table(o: &SweepOutcome, part: &Part) -> String {
    let mut sections = String::new();
    let _ = write!(sections, "| variant |");
    for f in &o.fields {
        let _ = write!(sections, " `{f}` |");
    }
    let _ = writeln!(sections, " speed m/s | max \\|pitch\\| deg | max \\|roll\\| deg | rise mm | stand height mm | hip / knee / wheel N m | time over continuous s | result | limits |");
    let _ = writeln!(sections, "|{}", "---|".repeat(o.fields.len() + 10));
    for (p, v, r) in &o.rows {
        let m = &r.metrics;
        let _ = write!(sections, "| {v} |");
        for (_, x) in &p.values {
            let _ = write!(sections, " {} |", value_text(x));
        }
        let result = verdict(r, part).map_or("pass".to_string(), |w| format!("**no**: {w}"));
        let _ = writeln!(
            sections,
            " {:.2} | {:.3} | {:.3} | {:.1} | {:.0}..{:.0} | {:.0} / {:.0} / {:.0} | {:.2} | {result} | {} |",
            m.mean_speed_mps,
            m.max_abs_pitch_deg,
            m.max_abs_roll_deg,
            m.height_rise_m * 1e3,
            m.min_stand_height_m * 1e3,
            m.max_stand_height_m * 1e3,
            m.peak_hip_torque_nm,
            m.peak_knee_torque_nm,
            m.peak_wheel_torque_nm,
            m.time_over_continuous_torque_s,
            limits(r)
        );
    }
    sections
}

/// Where each variant first stops passing, and why (or that it passes everywhere), written
/// into `sections`.
fn first_failures(o: &SweepOutcome, part: &Part, sections: &mut String) {
    let mut variants: Vec<&String> = o.rows.iter().map(|(_, v, _)| v).collect();
    variants.sort();
    variants.dedup();
    for v in variants {
        let rows: Vec<_> = o.rows.iter().filter(|(_, vv, _)| vv == v).collect();
        let describe = |p: &Point| {
            p.values
                .iter()
                .map(|(k, x)| format!("`{k}` = {}", value_text(x)))
                .collect::<Vec<_>>()
                .join(", ")
        };
        match rows.iter().find(|(_, _, r)| verdict(r, part).is_some()) {
            Some((p, _, r)) => {
                let why = verdict(r, part).unwrap_or_default();
                let lim = limits(r);
                let _ = writeln!(
                    sections,
                    "\n`{v}` first stops passing at {}: {why}{}.",
                    describe(p),
                    if lim.is_empty() {
                        String::new()
                    } else {
                        format!(" ({lim})")
                    }
                );
            }
            None => {
                let _ = writeln!(sections, "\n`{v}` passes at every point of this part.");
            }
        }
    }
}

/// Runs the study's parts and writes `REPORT.md` into `opts.out`.
pub fn run(args: &StudyOptions) -> Result<StudyOutput, Error> {
    let names: Vec<&str> = parts().iter().map(|p| p.name).collect();
    check_only(&args.only, &names)?;
    let started = std::time::Instant::now();
    let mut sections = String::new();
    let mut summary = String::new();
    let mut all_effects: Vec<(String, String, f64, f64)> = Vec::new();
    let mut runs = 0usize;
    let mut scaling = None;
    for part in parts() {
        if !args.only.is_empty() && !args.only.iter().any(|o| o == part.name) {
            continue;
        }
        let dir = args.out.join(part.name);
        let label = Path::new("scenarios/sweeps/study").join(format!("{}.toml", part.name));
        let (sweep, base) = match &args.robot {
            None => (part.text.to_string(), None),
            Some(robot) => match robot.part(part.text)? {
                Ok((sweep, base)) => (sweep, Some((robot.path.clone(), base))),
                Err(asked) => {
                    let _ = writeln!(
                        sections,
                        "\n## {}\n\nNot run: `{}` has none of this part's controllers ({}).\n",
                        part.name,
                        robot.name,
                        asked.join(", ")
                    );
                    continue;
                }
            },
        };
        let base = base.as_ref().map(|(p, t)| (p.as_path(), t.as_str()));
        // the first part also measures how a sweep scales with threads (1, then all)
        if scaling.is_none() && args.jobs.is_none() {
            let one = execute_on(&label, &sweep, base, &dir, Some(1), None, true, PLOTS)?;
            scaling = Some((one.rows.len() as f64 / one.wall_s, one.rows.clone()));
        }
        let o = execute_on(
            &label, &sweep, base, &dir, args.jobs, None, args.quiet, PLOTS,
        )?;
        if let Some((one_rate, one_rows)) = &scaling {
            if one_rows.len() == o.rows.len() {
                let same = one_rows.iter().zip(&o.rows).all(|(a, b)| {
                    a.2.metrics.max_abs_pitch_deg.to_bits()
                        == b.2.metrics.max_abs_pitch_deg.to_bits()
                });
                let rate = o.rows.len() as f64 / o.wall_s;
                let _ = writeln!(
                    summary,
                    "- Speed: `{}` ({} runs) at {one_rate:.2} runs/s on 1 thread and {rate:.2} runs/s on {} threads ({:.2}x); the results are {} between the two.",
                    part.name,
                    o.rows.len(),
                    o.threads,
                    rate / one_rate,
                    if same { "bit-identical" } else { "NOT identical" }
                );
                scaling = Some((f64::NAN, Vec::new()));
            }
        }
        runs += o.rows.len();
        let _ = writeln!(sections, "\n## {}\n\n{}\n", part.name, o.description);
        let _ = writeln!(sections, "Sweep file: `scenarios/sweeps/study/{}.toml`; {} runs in {:.1} s; data: [{}/runs.csv]({}/runs.csv). Pass: completed, max |pitch| <= {} deg{}{}.\n", part.name, o.rows.len(), o.wall_s, part.name, part.name, part.pitch_limit, if part.roll_limit < 90.0 { format!(", max |roll| <= {} deg", part.roll_limit) } else { String::new() }, if part.path_limit_m.is_finite() { format!(", the lap finished with path RMS error <= {} m", part.path_limit_m) } else { String::new() });
        let map = is_map(&o, &part);
        if o.fields.iter().any(|f| f == RADIUS) && o.fields.iter().any(|f| f == COURSE_SPEED) {
            sections.push_str(&turning_map(&o, &part, &mut summary));
            let _ = writeln!(sections, "\nEvery run:\n");
        } else if map {
            sections.push_str(&speed_map(&o, &part, &dir, &mut summary));
            let _ = writeln!(sections, "\nEvery run:\n");
        }
        sections.push_str(&part_section(
            &o,
            &part,
            map,
            &mut summary,
            &mut all_effects,
        ));
    }
    all_effects.sort_by(|a, b| b.2.total_cmp(&a.2));
    let mut report = String::new();
    let _ = writeln!(report, "# Design study: how the platform's parameters decide how fast and how steadily it passes sinusoidal roads\n");
    match &args.robot {
        None => {
            let _ = writeln!(report, "Generated by `cargo run --release -p wlv-cli -- study` (wlv {}; {runs} runs in {:.0} s). Every number comes from the sweeps in `scenarios/sweeps/study/`; rerun the command to regenerate this page, its CSVs and plots. Speeds are wheel speeds; 100 deg/s on the 0.1 m wheel is 0.17 m/s.\n", env!("CARGO_PKG_VERSION"), started.elapsed().as_secs_f64());
        }
        Some(r) => {
            let _ = writeln!(report, "The robot of `{}` (`{}`), not the thesis vehicle: generated by `wlv study {}` (wlv {}; {runs} runs in {:.0} s). In every part its plant, its controller and its variants of the part's names (with its gains) replace the thesis vehicle's; the terrain, speeds, sensors and sweeps are the parts' own, from `scenarios/sweeps/study/`. Speeds are wheel speeds on its {:.3} m wheels: 100 deg/s is {:.2} m/s.\n", r.path.display(), r.name, r.path.display(), env!("CARGO_PKG_VERSION"), started.elapsed().as_secs_f64(), r.wheel_radius_m, 100f64.to_radians() * r.wheel_radius_m);
        }
    }
    let _ = writeln!(report, "## Summary\n\n{summary}");
    let _ = writeln!(report, "Parameters by their effect on max |pitch| (largest first):\n\n| part | parameter | effect on max \\|pitch\\| deg | on max \\|roll\\| deg |\n|---|---|---|---|");
    for (part, field, dp, dr) in &all_effects {
        let _ = writeln!(report, "| {part} | `{field}` | {dp:.3} | {dr:.3} |");
    }
    report.push_str(&sections);
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Error::input(anyhow!("cannot create {}: {e}", args.out.display())))?;
    let path = args.out.join("REPORT.md");
    output::write_atomic(&path, report.as_bytes()).map_err(Error::run)?;
    Ok(StudyOutput {
        report: path,
        runs,
        wall_s: started.elapsed().as_secs_f64(),
    })
}

/// Every `--only` name one of `known`, or an input error that lists them.
pub(crate) fn check_only(only: &[String], known: &[&str]) -> Result<(), Error> {
    match only.iter().find(|o| !known.contains(&o.as_str())) {
        Some(o) => Err(Error::input(anyhow!(
            "--only {o}: allowed {}",
            known.join(", ")
        ))),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pts(v: &[(f64, bool)]) -> Vec<SpeedPoint> {
        v.iter()
            .map(|&(asked_deg_s, passed)| SpeedPoint {
                asked_deg_s,
                passed,
                measured_m_s: asked_deg_s.to_radians() * 0.1,
            })
            .collect()
    }

    /// A sweep over the rear hips and the speed for two variants, with made-up max |pitch|.
    fn map_sweep() -> SweepOutcome {
        let mut rows = Vec::new();
        // (variant, hip x, speed, pitch)
        let cases = [
            ("a", -0.3, 100.0, 0.1),
            ("a", -0.3, 200.0, 0.2),
            ("a", -0.3, 300.0, 0.7),
            ("a", -0.4, 100.0, 0.1),
            ("a", -0.4, 200.0, 0.3),
            ("a", -0.4, 300.0, 0.4),
            ("b", -0.3, 100.0, 0.2),
            ("b", -0.3, 200.0, 0.1),
            ("b", -0.3, 300.0, 0.9),
            ("b", -0.4, 100.0, 0.2),
            ("b", -0.4, 200.0, 0.2),
            ("b", -0.4, 300.0, 0.6),
        ];
        for (i, (v, x, speed, pitch)) in cases.into_iter().enumerate() {
            let point = Point {
                index: i,
                values: vec![
                    ("plant.geometry.hip_rear_x_m".into(), toml::Value::Float(x)),
                    (SPEED.into(), toml::Value::Float(speed)),
                ],
            };
            let result = completed(
                v,
                crate::record::Metrics {
                    max_abs_pitch_deg: pitch,
                    mean_speed_mps: speed / 1000.0,
                    min_stand_height_m: 0.3,
                    max_stand_height_m: 0.35,
                    terrain_crossed: true,
                    ..Default::default()
                },
            );
            rows.push((point, v.to_string(), result));
        }
        SweepOutcome {
            stem: "map".into(),
            description: String::new(),
            fields: vec!["plant.geometry.hip_rear_x_m".into(), SPEED.into()],
            rows,
            wall_s: 1.0,
            threads: 1,
            csv_path: PathBuf::new(),
            plots: Vec::new(),
        }
    }

    /// A completed run of `variant` with these metrics, for the maps' fixtures.
    fn completed(variant: &str, metrics: crate::record::Metrics) -> RunResult {
        RunResult {
            variant: variant.into(),
            outcome: "completed",
            failure: None,
            failure_time_s: None,
            uses_ground_truth: false,
            ground_truth_read: Vec::new(),
            supervisor: None,
            peak_body_ground_force_n: 0.0,
            events: Vec::new(),
            health: Default::default(),
            metrics,
            files: Vec::new(),
            pil: None,
        }
    }

    /// The turning map: a cell fails on the path error or the roll; the smallest radius at a
    /// speed needs every larger radius to pass too.
    #[test]
    fn the_turning_map_names_what_failed_and_the_smallest_radius() {
        let mut rows = Vec::new();
        // (radius, speed, path RMS error, roll)
        let cases = [
            (1.0, 0.5, 0.5, 0.2),
            (2.0, 0.5, 0.05, 0.2),
            (3.0, 0.5, 0.05, 0.3),
            (1.0, 1.0, 0.05, 0.3),
            (2.0, 1.0, 0.05, 1.5),
            (3.0, 1.0, 0.05, 0.4),
        ];
        for (i, (r, s, e, roll)) in cases.into_iter().enumerate() {
            let point = Point {
                index: i,
                values: vec![
                    (RADIUS.into(), toml::Value::Float(r)),
                    (COURSE_SPEED.into(), toml::Value::Float(s)),
                ],
            };
            let result = completed(
                "v",
                crate::record::Metrics {
                    max_abs_roll_deg: roll,
                    path_rms_error_m: Some(e),
                    min_stand_height_m: 0.3,
                    max_stand_height_m: 0.35,
                    terrain_crossed: true,
                    ..Default::default()
                },
            );
            rows.push((point, "v".to_string(), result));
        }
        let o = SweepOutcome {
            stem: "turning".into(),
            description: String::new(),
            fields: vec![RADIUS.into(), COURSE_SPEED.into()],
            rows,
            wall_s: 1.0,
            threads: 1,
            csv_path: PathBuf::new(),
            plots: Vec::new(),
        };
        let part = Part {
            name: "turning",
            text: "",
            pitch_limit: 1.0,
            roll_limit: 1.0,
            path_limit_m: 0.1,
        };
        let mut summary = String::new();
        let text = turning_map(&o, &part, &mut summary);
        let row = |r: &str| {
            text.lines()
                .find(|l| l.starts_with(&format!("| {r} |")))
                .unwrap_or_default()
                .to_string()
        };
        assert!(row("1").contains("**path RMS error 0.50 m**"), "{text}");
        assert!(row("1").contains("ok 0.30 deg"), "{text}");
        assert!(row("2").contains("**roll 1.50 deg**"), "{text}");
        // at 1 m/s radius 1 passes but 2 does not: the smallest radius is 3
        assert!(text.contains("0.5 m/s: 2 m, 1 m/s: 3 m"), "{text}");
        assert!(summary.contains("`turning`, `v`"), "{summary}");
    }

    /// The map's tables: one row per hip position, bold where it fails, and the fastest pass
    /// per row; the summary names each variant's best row.
    #[test]
    fn the_map_marks_failures_and_finds_the_best_row() {
        let o = map_sweep();
        let part = Part {
            name: "map",
            text: "",
            pitch_limit: 0.5,
            roll_limit: 90.0,
            path_limit_m: f64::INFINITY,
        };
        assert!(is_map(&o, &part));
        let dir = tempfile::tempdir().unwrap();
        let mut summary = String::new();
        let text = speed_map(&o, &part, dir.path(), &mut summary);
        let rows: Vec<&str> = text.lines().filter(|l| l.starts_with("| -0.")).collect();
        assert_eq!(
            rows,
            [
                "| -0.3 | 0.10 | 0.20 | **0.70** | 200 (0.20 m/s) |",
                "| -0.4 | 0.10 | 0.30 | 0.40 | 300 (0.30 m/s) |",
                "| -0.3 | 0.20 | 0.10 | **0.90** | 200 (0.20 m/s) |",
                "| -0.4 | 0.20 | 0.20 | **0.60** | 200 (0.20 m/s) |",
            ],
            "{text}"
        );
        let a = "`a`: the best `plant.geometry.hip_rear_x_m` is -0.4, passing up to \
                 **300 deg/s (0.30 m/s measured over the waves)**, the top of the map.";
        assert!(summary.contains(a), "{summary}");
        // a tie: both rows pass up to 200 deg/s, below the top
        let b = "`b`: the best `plant.geometry.hip_rear_x_m` is -0.3, -0.4, passing up to \
                 **200 deg/s (0.20 m/s measured over the waves)**.";
        assert!(summary.contains(b), "{summary}");
        assert!(dir.path().join("fastest_pass_map.png").exists());
    }

    /// The fastest pass needs every slower run passed: a pass above a failure does not count.
    #[test]
    fn fastest_pass_stops_at_the_first_failure() {
        let best = |v: &[(f64, bool)]| fastest_of(pts(v)).map(|p| p.asked_deg_s);
        assert_eq!(
            best(&[(300.0, true), (100.0, true), (200.0, true)]),
            Some(300.0)
        );
        assert_eq!(
            best(&[(100.0, true), (200.0, false), (300.0, true)]),
            Some(100.0)
        );
        assert_eq!(best(&[(100.0, false), (200.0, true)]), None);
        assert_eq!(best(&[]), None);
    }
}
