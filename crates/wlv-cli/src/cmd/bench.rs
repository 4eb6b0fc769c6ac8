//! `wlv bench`: steps per second of the whole loop on terrain 2, bare and with logging, in one
//! process so the figures are ratios measured in the same run.

use crate::cmd::run::{progress, run_one};
use crate::{scenario, Failure};
use anyhow::anyhow;
use clap::Args;
use serde::Serialize;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;
use wlv_sim::{Recorder, Sample};

/// Arguments of `wlv bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scenario to time (default: the bundled terrain-2).
    #[arg(long, default_value = "terrain-2")]
    scenario: PathBuf,
    /// Variant to time.
    #[arg(long, default_value = "attitude")]
    variant: String,
    /// Repetitions of each case (the best is reported).
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

struct Null;
impl Recorder for Null {
    fn record(&mut self, _: &Sample) {}
}

#[derive(Serialize)]
struct Case {
    name: &'static str,
    steps_per_s: f64,
    real_time_factor: f64,
}

/// Runs `wlv bench`.
pub fn run(args: &BenchArgs) -> Result<(), Failure> {
    let s = scenario::load(&args.scenario, &[], Some(&args.variant)).map_err(Failure::input)?;
    let run = s
        .runs
        .first()
        .ok_or_else(|| Failure::input(anyhow!("no run")))?;
    let dt = run.config.physics_dt_s;
    let mut cases = Vec::new();
    let fail = |e: anyhow::Error| Failure { code: 1, error: e };
    let mut best =
        |name: &'static str, f: &dyn Fn() -> Result<f64, Failure>| -> Result<(), Failure> {
            let mut rtf: f64 = 0.0;
            for _ in 0..args.repeat.max(1) {
                rtf = rtf.max(f()?);
            }
            cases.push(Case {
                name,
                steps_per_s: rtf / dt,
                real_time_factor: rtf,
            });
            Ok(())
        };
    let dir = tempfile_dir().map_err(fail)?;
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
            let r = wlv_sim::run(this.config.clone(), &mut Null).map_err(|e| fail(e.into()))?;
            Ok(r.real_time_factor)
        })?;
        best(logged_name, &|| {
            let (r, _) = run_one(
                &s,
                &this,
                Some(&dir),
                Arc::new(AtomicBool::new(false)),
                progress(true, ""),
            )
            .map_err(fail)?;
            Ok(r.metrics.real_time_factor)
        })?;
    }
    let _ = std::fs::remove_dir_all(&dir);
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&cases).map_err(|e| fail(e.into()))?
        );
    } else {
        println!(
            "{} / {} ({} s simulated, dt {} ms, best of {}):",
            s.name,
            run.variant,
            run.config.duration_s,
            dt * 1e3,
            args.repeat
        );
        let base = cases.first().map_or(1.0, |c| c.steps_per_s);
        for c in &cases {
            println!(
                "  {:<42} {:>9.0} steps/s  RTF {:>6.1}  ({:.2} of the first)",
                c.name,
                c.steps_per_s,
                c.real_time_factor,
                c.steps_per_s / base
            );
        }
    }
    Ok(())
}

fn tempfile_dir() -> anyhow::Result<PathBuf> {
    let d = std::env::temp_dir().join(format!("wlv-bench-{}", std::process::id()));
    std::fs::create_dir_all(&d)?;
    Ok(d)
}
