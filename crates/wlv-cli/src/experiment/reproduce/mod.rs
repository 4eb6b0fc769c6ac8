//! The reproduction: every experiment of the thesis run from the bundled scenarios, each
//! number beside the thesis's, written up as `docs/reproduction/REPORT.md` and `results.json`.

mod analysis;
mod report;

use crate::experiment::run::{progress, run_variant, RunOptions, RunResult};
use crate::record::TraceRow;
use crate::scenario::{self, bundled, Run, Scenario};
use crate::{output, Error};
use analysis::{
    accel_experiment, drop_experiment, motor_checks, ramp_experiment, step_experiment, terrain1,
    terrain2, terrain3,
};
use anyhow::{anyhow, Result};
use rayon::prelude::*;
use report::{notes, render, strip_timings};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// What to run and where.
#[derive(Clone, Debug, Default)]
pub struct ReproduceOptions {
    /// Output directory.
    pub out: PathBuf,
    /// Parallel runs; `None`: all cores.
    pub jobs: Option<usize>,
    /// Only these experiments (ids, e.g. `terrain-2`; empty: all).
    pub only: Vec<String>,
    /// No progress bar.
    pub quiet: bool,
}

/// What the reproduction wrote and found.
#[derive(Debug)]
pub struct ReproduceOutput {
    /// The report.
    pub report: PathBuf,
    /// Runs done.
    pub runs: usize,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// The targets missed, `experiment: check`.
    pub missed: Vec<String>,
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

pub(crate) type Traces = BTreeMap<String, (RunResult, Vec<TraceRow>)>;
/// A panel of an overlay plot: title, unit, the quantity.
pub(crate) type Panel = (&'static str, &'static str, fn(&TraceRow) -> f64);
/// Named time series.
pub(crate) type Series = Vec<(String, Vec<(f64, f64)>)>;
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

pub(crate) fn check(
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
/// The bundled scenario of each experiment asked for.
fn load_scenarios(only: &[String]) -> Result<BTreeMap<&'static str, Scenario>, Error> {
    let ids: Vec<&str> = EXPERIMENTS.iter().map(|(id, _, _)| *id).collect();
    crate::experiment::study::check_only(only, &ids)?;
    let mut scenarios = BTreeMap::new();
    for (id, _, _) in EXPERIMENTS {
        if !only.is_empty() && !only.iter().any(|o| o == id) {
            continue;
        }
        let text =
            bundled::find(id).ok_or_else(|| Error::input(anyhow!("no bundled scenario {id}")))?;
        let s = scenario::from_text(
            Path::new(&format!("scenarios/{id}.toml")),
            text.to_string(),
            &[],
            None,
        )
        .map_err(Error::input)?;
        scenarios.insert(id, s);
    }
    Ok(scenarios)
}

/// Every run of every scenario, in parallel; the traces by experiment and variant.
fn run_all(
    jobs: &[(&'static str, &Scenario, &Run)],
    pool: &rayon::ThreadPool,
    quiet: bool,
) -> Result<BTreeMap<&'static str, Traces>> {
    let bar = progress(quiet, "reproduce");
    bar.set_length(jobs.len() as u64);
    let results: Vec<Result<Finished>> = pool.install(|| {
        jobs.par_iter()
            .map(|(id, s, r)| {
                let out = run_variant(s, r, &RunOptions::default())?;
                bar.inc(1);
                Ok((*id, r.variant.clone(), out.result, out.trace))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut all: BTreeMap<&'static str, Traces> = BTreeMap::new();
    for r in results {
        let (id, v, res, trace) = r?;
        all.entry(id).or_default().insert(v, (res, trace));
    }
    Ok(all)
}

/// One experiment's checks and plot from its runs.
fn analyse(
    (id, thesis_ref, claim): (&'static str, &'static str, &'static str),
    t: &Traces,
    scenario: Option<&Scenario>,
    dir: &Path,
) -> Result<Experiment> {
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
    let sprung = {
        let p = wlv_sim::Plant::default();
        p.body_mass_kg + 4.0 * (p.thigh_mass_kg + p.calf_mass_kg)
    };
    match id {
        "pitch-test" => ramp_experiment(t, false, &mut e, dir),
        "roll-test" => ramp_experiment(t, true, &mut e, dir),
        "drop-test" => drop_experiment(t, &mut e, dir, sprung),
        "accel-test" => accel_experiment(t, &mut e, dir),
        "terrain-1" => terrain1(t, scenario, &mut e, dir),
        "step-test" => step_experiment(t, &mut e, dir),
        "terrain-2" => terrain2(t, &mut e, dir),
        "terrain-3" => terrain3(t, &mut e, dir),
        _ => Ok(()),
    }?;
    Ok(e)
}

/// The targets missed, `experiment: check`.
fn missed(experiments: &[Experiment], motors: &[Check]) -> Vec<String> {
    experiments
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
        .collect()
}

/// Runs the experiments and writes `REPORT.md`, `results.json` and the plots into `opts.out`.
pub fn run(opts: &ReproduceOptions) -> Result<ReproduceOutput, Error> {
    let scenarios = load_scenarios(&opts.only)?;
    std::fs::create_dir_all(&opts.out)
        .map_err(|e| Error::input(anyhow!("cannot create {}: {e}", opts.out.display())))?;
    let jobs: Vec<(&'static str, &Scenario, &Run)> = scenarios
        .iter()
        .flat_map(|(id, s)| s.runs.iter().map(move |r| (*id, s, r)))
        .collect();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Error::input(anyhow!("--jobs: {e}")))?;
    let started = std::time::Instant::now();
    let all = run_all(&jobs, &pool, opts.quiet).map_err(Error::run)?;
    let wall = started.elapsed().as_secs_f64();
    let mut experiments = Vec::new();
    for experiment in EXPERIMENTS {
        let Some(t) = all.get(experiment.0) else {
            continue;
        };
        let e =
            analyse(experiment, t, scenarios.get(experiment.0), &opts.out).map_err(Error::run)?;
        experiments.push(e);
    }
    let motors = motor_checks(&all, &scenarios);
    let report = render(&experiments, &motors, wall, pool.current_num_threads());
    let path = opts.out.join("REPORT.md");
    output::write_atomic(&path, report.as_bytes()).map_err(Error::run)?;
    // without the wall-clock figures, so that the file changes only when a result does
    let mut results = serde_json::json!({"experiments": experiments, "motor_limits": motors});
    strip_timings(&mut results);
    let json = serde_json::to_vec_pretty(&results).map_err(Error::run)?;
    output::write_atomic(&opts.out.join("results.json"), &json).map_err(Error::run)?;
    Ok(ReproduceOutput {
        report: path,
        runs: jobs.len(),
        wall_s: wall,
        missed: missed(&experiments, &motors),
    })
}
