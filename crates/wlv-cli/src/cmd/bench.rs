//! `wlv bench`: steps per second of the whole loop, bare and with logging, in one process so
//! the figures are ratios measured in the same run.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::bench::bench;

/// Arguments of `wlv bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Scenario to time (default: the bundled terrain-2).
    #[arg(long, default_value = "terrain-2")]
    scenario: PathBuf,
    /// Variant to time (default: `attitude` if the scenario has it, else its first).
    #[arg(long)]
    variant: Option<String>,
    /// Repetitions of each case (the best is reported).
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    /// Print JSON.
    #[arg(long)]
    json: bool,
}

/// Runs `wlv bench`.
pub fn run(args: &BenchArgs) -> Result<(), Failure> {
    let report = bench(&args.scenario, args.variant.as_deref(), args.repeat)?;
    let cases = &report.cases;
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(cases).map_err(Failure::check)?
        );
        return Ok(());
    }
    let s = &report.scenario;
    if let Some(run) = s.runs.first() {
        println!(
            "{} / {} ({} s simulated, dt {} ms, best of {}):",
            s.name,
            run.variant,
            run.config.duration_s,
            run.config.physics_dt_s * 1e3,
            args.repeat
        );
    }
    let base = cases.first().map_or(1.0, |c| c.steps_per_s);
    for c in cases {
        println!(
            "  {:<42} {:>9.0} steps/s  RTF {:>6.1}  ({:.2} of the first)",
            c.name,
            c.steps_per_s,
            c.real_time_factor,
            c.steps_per_s / base
        );
    }
    Ok(())
}
