//! `wlv study`: the design study, written up as `REPORT.md` (the committed one:
//! docs/design-study).

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::study::{self, StudyOptions};

/// Arguments of `wlv study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// Output directory (docs/design-study has the committed study: `--out docs/design-study`
    /// regenerates it).
    #[arg(long, default_value = "out/design-study")]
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

/// Runs `wlv study`.
pub fn run(args: &StudyArgs) -> Result<(), Failure> {
    let out = study::run(&StudyOptions {
        out: args.out.clone(),
        jobs: args.jobs,
        only: args.only.clone(),
        quiet: args.quiet,
    })?;
    println!(
        "wrote {} ({} runs in {:.0} s)",
        out.report.display(),
        out.runs,
        out.wall_s
    );
    Ok(())
}
