//! The speed of the whole loop: steps per second on one scenario variant, bare and with every
//! log, with both joint models, in one process so the figures are ratios measured together.

use crate::experiment::run::{run_variant, RunOptions};
use crate::scenario::{self, Scenario};
use crate::Error;
use anyhow::anyhow;
use serde::Serialize;
use std::path::{Path, PathBuf};
use wlv_sim::{Recorder, Sample};

/// Drops every sample: the loop's own cost.
struct Null;

impl Recorder for Null {
    fn record(&mut self, _: &Sample) {}
}

/// One timed case.
#[derive(Serialize, Debug, Clone)]
pub struct Case {
    /// What was timed.
    pub name: &'static str,
    /// Physics steps per wall-clock second (best of the repetitions).
    pub steps_per_s: f64,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
}

/// What was timed and how fast it ran.
#[derive(Debug)]
pub struct BenchReport {
    /// The scenario.
    pub scenario: Scenario,
    /// Every case, the first being the baseline of the ratios.
    pub cases: Vec<Case>,
}

fn temp_dir() -> anyhow::Result<PathBuf> {
    let d = std::env::temp_dir().join(format!("wlv-bench-{}", std::process::id()));
    std::fs::create_dir_all(&d)?;
    Ok(d)
}

/// Times `variant` of `scenario` (a file or a bundled name), each case `repeat` times; without
/// a variant, its `attitude` variant if it has one, else its first.
pub fn bench(scenario: &Path, variant: Option<&str>, repeat: u32) -> Result<BenchReport, Error> {
    let variant = match variant {
        Some(v) => v.to_string(),
        None => {
            let all = scenario::load(scenario, &[], None).map_err(Error::input)?;
            let names: Vec<&str> = all.runs.iter().map(|r| r.variant.as_str()).collect();
            match names.iter().find(|n| **n == "attitude").or(names.first()) {
                Some(n) => n.to_string(),
                None => return Err(Error::input(anyhow!("no run"))),
            }
        }
    };
    let s = scenario::load(scenario, &[], Some(&variant)).map_err(Error::input)?;
    let run = s
        .runs
        .first()
        .ok_or_else(|| Error::input(anyhow!("no run")))?
        .clone();
    let dt = run.config.physics_dt_s;
    let mut cases = Vec::new();
    let mut best = |name: &'static str, f: &dyn Fn() -> Result<f64, Error>| -> Result<(), Error> {
        let mut rtf: f64 = 0.0;
        for _ in 0..repeat.max(1) {
            rtf = rtf.max(f()?);
        }
        cases.push(Case {
            name,
            steps_per_s: rtf / dt,
            real_time_factor: rtf,
        });
        Ok(())
    };
    let dir = temp_dir().map_err(Error::run)?;
    // both joint models (impulse joints at their default 4 solver iterations), without and with
    // the logs
    for (model, bare_name, logged_name) in [
        (
            wlv_sim::JointModel::Multibody,
            "multibody: plant + controller",
            "multibody: + MCAP, CSV, trace, plots",
        ),
        (
            wlv_sim::JointModel::Impulse,
            "impulse: plant + controller",
            "impulse: + MCAP, CSV, trace, plots",
        ),
    ] {
        let mut this = run.clone();
        this.config.joints = model;
        best(bare_name, &|| {
            let r = wlv_sim::run(this.config.clone(), &mut Null).map_err(Error::run)?;
            Ok(r.real_time_factor)
        })?;
        best(logged_name, &|| {
            let out = run_variant(&s, &this, &RunOptions::into_dir(&dir)).map_err(Error::run)?;
            Ok(out.result.metrics.real_time_factor)
        })?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(BenchReport { scenario: s, cases })
}
