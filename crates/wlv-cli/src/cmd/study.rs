//! `wlv study`: the design study, written up as `REPORT.md` (the committed one:
//! docs/design-study).

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::study::{self, StudyOptions};

/// Arguments of `wlv study`.
#[derive(Args, Debug)]
pub struct StudyArgs {
    /// A robot of your own (a scenario file, or a bundled scenario's name): its plant, its
    /// controller and its variants take the thesis vehicle's place in every part. Default: the
    /// thesis vehicle.
    robot: Option<PathBuf>,
    /// Output directory (default `out/design-study`, or `out/design-study/<robot>`;
    /// docs/design-study has the committed study: `--out docs/design-study` regenerates it).
    #[arg(long)]
    out: Option<PathBuf>,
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
    let robot = args.robot.as_deref().map(study::Robot::load).transpose()?;
    let out = args.out.clone().unwrap_or_else(|| {
        let dir = PathBuf::from("out/design-study");
        match &robot {
            Some(r) => dir.join(&r.name),
            None => dir,
        }
    });
    let out = study::run(&StudyOptions {
        out,
        jobs: args.jobs,
        only: args.only.clone(),
        quiet: args.quiet,
        robot,
    })?;
    println!(
        "wrote {} ({} runs in {:.0} s)",
        out.report.display(),
        out.runs,
        out.wall_s
    );
    Ok(())
}
