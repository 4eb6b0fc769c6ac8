//! `wlv faults`: faults and disturbances x controllers, each an outcome, as `REPORT.md` +
//! `results.json`.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::faults::{self, FaultsOptions, Verdict};

/// Arguments of `wlv faults`.
#[derive(Args, Debug)]
pub struct FaultsArgs {
    /// The scenario (a file or a bundled name): its vehicle, terrain and speed, the pushes and
    /// the payload scaled to its weight. Default: terrain 2 at 1.0 m/s with the thesis's vehicle
    /// (what docs/faults has, `--out docs/faults`).
    scenario: Option<PathBuf>,
    /// Its variants (repeatable). Default: every variant (terrain 2: `attitude-tuned` and
    /// `skyhook-robust`).
    #[arg(long)]
    variant: Vec<String>,
    /// Output directory. Default `out/faults/<scenario>`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Parallel runs. Default: all cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs `wlv faults`.
pub fn run(args: &FaultsArgs) -> Result<(), Failure> {
    let name = args
        .scenario
        .as_deref()
        .and_then(|p| p.file_stem())
        .map_or("terrain-2".into(), |s| s.to_string_lossy().into_owned());
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join("faults").join(name));
    let report = faults::run(&FaultsOptions {
        out: out.clone(),
        scenario: args.scenario.clone(),
        variants: args.variant.clone(),
        jobs: args.jobs,
        quiet: args.quiet,
    })?;
    let cells = &report.cells;
    let count = |v: Verdict| cells.iter().filter(|c| c.verdict == v).count();
    println!(
        "wrote {}: {} cells, {} survived, {} safe stops, {} fell; {} push limits",
        out.join("REPORT.md").display(),
        cells.len(),
        count(Verdict::Survived),
        count(Verdict::SafeStop),
        count(Verdict::Fell),
        report.pushes.len()
    );
    Ok(())
}
