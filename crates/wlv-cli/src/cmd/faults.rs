//! `wlv faults`: faults and disturbances x controllers, each an outcome, as `REPORT.md` +
//! `results.json`.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::faults::{self, FaultsOptions, Verdict};

/// Arguments of `wlv faults`.
#[derive(Args, Debug)]
pub struct FaultsArgs {
    /// Output directory.
    #[arg(long, default_value = "docs/faults")]
    out: PathBuf,
    /// Parallel runs. Default: all cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs `wlv faults`.
pub fn run(args: &FaultsArgs) -> Result<(), Failure> {
    let report = faults::run(&FaultsOptions {
        out: args.out.clone(),
        jobs: args.jobs,
        quiet: args.quiet,
    })?;
    let cells = &report.cells;
    let count = |v: Verdict| cells.iter().filter(|c| c.verdict == v).count();
    println!(
        "wrote {}: {} cells, {} survived, {} safe stops, {} fell; {} push limits",
        args.out.join("REPORT.md").display(),
        cells.len(),
        count(Verdict::Survived),
        count(Verdict::SafeStop),
        count(Verdict::Fell),
        report.pushes.len()
    );
    Ok(())
}
