//! `wlv study`: the design study the thesis asked for (its item 2.(3)): the bundled sweeps of
//! `scenarios/sweeps/study/`, run and written up as `docs/design-study/REPORT.md`.

use crate::cmd::sweep::{execute, SweepOutcome};
use crate::{output, Failure};
use anyhow::anyhow;
use clap::Args;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `wlv study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Output directory.
    #[arg(long, default_value = "docs/design-study")]
    out: PathBuf,
    /// Parallel runs. Default: all cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Only these parts (e.g. `speed-terrain-2`).
    #[arg(long = "only")]
    only: Vec<String>,
    /// No progress bars.
    #[arg(long, short)]
    quiet: bool,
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
        }
    };
}

/// The parts, in report order. Terrain 2 is judged on pitch (the thesis's 0.5 deg), terrain 3 on
/// pitch and roll (0.5 deg each, issue 7's bound).
fn parts() -> Vec<Part> {
    vec![
        part!("speed-terrain-2", 0.5, 90.0),
        part!("speed-terrain-3", 0.5, 0.5),
        part!("speed-best-platform", 0.5, 90.0),
        part!("terrain-shape", 0.5, 90.0),
        part!("legs", 0.5, 90.0),
        part!("wheel", 0.5, 90.0),
        part!("wheelbase", 0.5, 90.0),
        part!("mass", 0.5, 90.0),
        part!("payload", 0.5, 0.5),
        part!("pitch-pid", 0.5, 90.0),
        part!("vmc", 0.5, 0.5),
        part!("skyhook", 0.5, 90.0),
        part!("skyhook-noise", 0.5, 0.5),
    ]
}

/// Why a run does not pass, or `None`.
fn verdict(r: &crate::cmd::run::RunResult, part: &Part) -> Option<String> {
    let m = &r.metrics;
    if let Some(f) = &r.failure {
        return Some(f.clone());
    }
    let mut why = Vec::new();
    if m.max_abs_pitch_deg > part.pitch_limit {
        why.push(format!("pitch {:.2} deg", m.max_abs_pitch_deg));
    }
    if m.max_abs_roll_deg > part.roll_limit {
        why.push(format!("roll {:.2} deg", m.max_abs_roll_deg));
    }
    (!why.is_empty()).then(|| why.join(", "))
}

/// What limits a run besides pass/fail: motors at their peak, wheels leaving the ground.
fn limits(r: &crate::cmd::run::RunResult) -> String {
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

/// Per variant of a speed sweep: the highest speed passed with every lower speed passed too.
fn fastest(o: &SweepOutcome, part: &Part) -> BTreeMap<String, Option<f64>> {
    let mut by_variant: BTreeMap<String, Vec<(f64, bool)>> = BTreeMap::new();
    for (p, v, r) in &o.rows {
        if let Some(speed) = p.values.first().and_then(|(_, x)| as_number(x)) {
            by_variant
                .entry(v.clone())
                .or_default()
                .push((speed, verdict(r, part).is_none()));
        }
    }
    by_variant
        .into_iter()
        .map(|(v, mut pts)| {
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut best = None;
            for (s, ok) in pts {
                if !ok {
                    break;
                }
                best = Some(s);
            }
            (v, best)
        })
        .collect()
}

/// Runs `wlv study`.
pub fn run(args: &StudyArgs) -> Result<(), Failure> {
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
        // the first part also measures how a sweep scales with threads (1, then all)
        if scaling.is_none() && args.jobs.is_none() {
            let one = execute(&label, part.text, &dir, Some(1), None, true, PLOTS)?;
            scaling = Some((one.rows.len() as f64 / one.wall_s, one.rows.clone()));
        }
        let o = execute(&label, part.text, &dir, args.jobs, None, args.quiet, PLOTS)?;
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
        let _ = writeln!(sections, "Sweep file: `scenarios/sweeps/study/{}.toml`; {} runs in {:.1} s; data: [{}/runs.csv]({}/runs.csv). Pass: completed, max |pitch| <= {} deg{}.\n", part.name, o.rows.len(), o.wall_s, part.name, part.name, part.pitch_limit, if part.roll_limit < 90.0 { format!(", max |roll| <= {} deg", part.roll_limit) } else { String::new() });
        let _ = write!(sections, "| variant |");
        for f in &o.fields {
            let _ = write!(sections, " `{f}` |");
        }
        let _ = writeln!(sections, " max \\|pitch\\| deg | max \\|roll\\| deg | rise mm | knee N m | time over continuous s | result | limits |");
        let _ = writeln!(sections, "|{}", "---|".repeat(o.fields.len() + 8));
        for (p, v, r) in &o.rows {
            let m = &r.metrics;
            let _ = write!(sections, "| {v} |");
            for (_, x) in &p.values {
                let _ = write!(sections, " {} |", value_text(x));
            }
            let result = verdict(r, &part).map_or("pass".to_string(), |w| format!("**no**: {w}"));
            let _ = writeln!(
                sections,
                " {:.3} | {:.3} | {:.1} | {:.0} | {:.2} | {result} | {} |",
                m.max_abs_pitch_deg,
                m.max_abs_roll_deg,
                m.height_rise_m * 1e3,
                m.peak_knee_torque_nm,
                m.time_over_continuous_torque_s,
                limits(r)
            );
        }
        for (field, dp, dr) in effects(&o) {
            let _ = writeln!(sections, "\nEffect of `{field}` over its range: max |pitch| changes by {dp:.3} deg, max |roll| by {dr:.3} deg (range of the means over the other fields).");
            all_effects.push((part.name.to_string(), field, dp, dr));
        }
        // one swept quantity: where each variant stops passing, and why
        if o.rows.first().is_some_and(|(p, _, _)| p.values.len() <= 2) {
            let mut variants: Vec<&String> = o.rows.iter().map(|(_, v, _)| v).collect();
            variants.sort();
            variants.dedup();
            for v in variants {
                let rows: Vec<_> = o.rows.iter().filter(|(_, vv, _)| vv == v).collect();
                let describe = |p: &crate::cmd::sweep::Point| {
                    p.values
                        .iter()
                        .map(|(k, x)| format!("`{k}` = {}", value_text(x)))
                        .collect::<Vec<_>>()
                        .join(", ")
                };
                match rows.iter().find(|(_, _, r)| verdict(r, &part).is_some()) {
                    Some((p, _, r)) => {
                        let why = verdict(r, &part).unwrap_or_default();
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
        if part.name.starts_with("speed-") {
            for (v, best) in fastest(&o, &part) {
                let text = match best {
                    Some(s) => format!("up to **{s:.0} deg/s ({:.2} m/s)**", s.to_radians() * 0.1),
                    None => "not even at the lowest speed".to_string(),
                };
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
    }
    all_effects.sort_by(|a, b| b.2.total_cmp(&a.2));
    let mut report = String::new();
    let _ = writeln!(report, "# Design study: how the platform's parameters decide how fast and how steadily it passes sinusoidal roads\n");
    let _ = writeln!(report, "Generated by `cargo run --release -p wlv-cli -- study` (wlv {}; {runs} runs in {:.0} s). Every number comes from the sweeps in `scenarios/sweeps/study/`; rerun the command to regenerate this page, its CSVs and plots. Speeds are wheel speeds; 100 deg/s on the 0.1 m wheel is 0.17 m/s.\n", env!("CARGO_PKG_VERSION"), started.elapsed().as_secs_f64());
    let _ = writeln!(report, "## Summary\n\n{summary}");
    let _ = writeln!(report, "Parameters by their effect on max |pitch| (largest first):\n\n| part | parameter | effect on max \\|pitch\\| deg | on max \\|roll\\| deg |\n|---|---|---|---|");
    for (part, field, dp, dr) in &all_effects {
        let _ = writeln!(report, "| {part} | `{field}` | {dp:.3} | {dr:.3} |");
    }
    report.push_str(&sections);
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::input(anyhow!("cannot create {}: {e}", args.out.display())))?;
    output::write_atomic(&args.out.join("REPORT.md"), report.as_bytes())
        .map_err(|e| Failure { code: 1, error: e })?;
    println!(
        "wrote {} ({runs} runs in {:.0} s)",
        args.out.join("REPORT.md").display(),
        started.elapsed().as_secs_f64()
    );
    Ok(())
}
