//! `wlv reproduce`: every experiment of the thesis, side by side with the thesis's result, as
//! `REPORT.md` + `results.json` + plots.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::reproduce::{self, ReproduceOptions};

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

/// Runs `wlv reproduce`.
pub fn run(args: &ReproduceArgs) -> Result<(), Failure> {
    let out = reproduce::run(&ReproduceOptions {
        out: args.out.clone(),
        jobs: args.jobs,
        only: args.only.clone(),
        quiet: args.quiet,
    })?;
    println!(
        "wrote {} ({} runs in {:.0} s); {} target(s) missed{}",
        out.report.display(),
        out.runs,
        out.wall_s,
        out.missed.len(),
        if out.missed.is_empty() {
            String::new()
        } else {
            format!(":\n  {}", out.missed.join("\n  "))
        }
    );
    Ok(())
}
