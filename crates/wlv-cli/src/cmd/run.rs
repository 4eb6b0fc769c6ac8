//! `wlv run`: run every variant of a scenario; write MCAP, CSV, plots and summary.json.

use crate::Failure;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use wlv_cli::experiment::run::{progress, run_scenario, table};
use wlv_cli::scenario;

/// Arguments of `wlv run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Output directory. Default `out/<scenario>/`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a field, e.g. `--set controller.vmc.kpz=6000` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Run only this variant (repeatable: `--variant a --variant b`).
    #[arg(long)]
    pub variant: Vec<String>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also log the controller's exact inputs and outputs at the control rate on
    /// `/controller/io`, for `wlv replay`.
    #[arg(long)]
    pub log_controller_io: bool,
}

/// Runs `wlv run`.
pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let scenario = scenario::load_variants(&args.scenario, &args.sets, &args.variant)
        .map_err(Failure::input)?;
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create the output directory {}", dir.display()))
        .map_err(Failure::input)?;
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // a second handler cannot be set (tests call run twice in one process): ignore that
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let out = run_scenario(
        &scenario,
        &dir,
        args.log_controller_io,
        interrupted,
        &|label| progress(args.quiet, label),
    )
    .map_err(Failure::check)?;
    println!("{}: {}", scenario.name, scenario.description);
    print!("{}", table(&out.results));
    println!(
        "wrote {}: summary.json, {} (open the .mcap files in Foxglove with foxglove/wlv.json)",
        dir.display(),
        if out.overlay {
            "overlay.png, <variant>.{mcap,csv,png}"
        } else {
            "<variant>.{mcap,csv,png}"
        }
    );
    if out.interrupted {
        return Err(Failure::check(anyhow::anyhow!(
            "interrupted; the logs written so far are closed and kept"
        )));
    }
    if out.results.iter().any(|r| r.outcome == "failed") {
        return Err(Failure::check(anyhow::anyhow!(
            "a run failed (see the table)"
        )));
    }
    Ok(())
}
