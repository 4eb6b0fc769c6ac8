//! `wlv sweep`: a grid or a seeded random sample over any scenario fields, run in parallel,
//! one CSV row of metrics per run, plots of each metric against each swept field; shards for
//! cluster array jobs and `wlv sweep merge` to join them.

use crate::Failure;
use anyhow::{anyhow, Context};
use clap::{Args, Subcommand};
use std::path::PathBuf;
use wlv_cli::experiment::sweep::{execute, merge_shards, parse_shard, PLOTTED};

/// Arguments of `wlv sweep`.
#[derive(Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    command: Option<SweepCommand>,
    #[command(flatten)]
    run: SweepRunArgs,
}

#[derive(Subcommand, Debug)]
enum SweepCommand {
    /// Join the CSVs of a sharded sweep into one, in run order.
    Merge(MergeArgs),
}

/// Arguments of `wlv sweep merge`.
#[derive(Args, Debug)]
pub struct MergeArgs {
    /// The merged CSV to write.
    #[arg(long, short)]
    out: PathBuf,
    /// The shards' CSVs.
    #[arg(required = true)]
    inputs: Vec<PathBuf>,
}

/// Arguments of `wlv sweep SWEEP.toml`.
#[derive(Args, Debug)]
pub struct SweepRunArgs {
    /// The sweep file.
    sweep: Option<PathBuf>,
    /// Output directory. Default `out/sweeps/<sweep>/`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Parallel runs. Default: all cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// Run only the K-th of N slices (K = 1..N), e.g. `--shard $SLURM_ARRAY_TASK_ID/8`.
    #[arg(long, value_name = "K/N")]
    shard: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs `wlv sweep`.
pub fn run(args: &SweepArgs) -> Result<(), Failure> {
    if let Some(SweepCommand::Merge(m)) = &args.command {
        let rows = merge_shards(&m.inputs, &m.out).map_err(Failure::input)?;
        println!(
            "merged {rows} runs from {} shards into {}",
            m.inputs.len(),
            m.out.display()
        );
        return Ok(());
    }
    let a = &args.run;
    let path = a
        .sweep
        .as_ref()
        .ok_or_else(|| Failure::input(anyhow!("give a sweep file (or `wlv sweep merge`)")))?;
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the sweep file {}", path.display()))
        .map_err(Failure::input)?;
    let shard = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()
        .map_err(Failure::input)?;
    let stem = path
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    let dir = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/sweeps").join(&stem));
    let o = execute(path, &text, &dir, a.jobs, shard, a.quiet, &PLOTTED)?;
    let failed = o
        .rows
        .iter()
        .filter(|(_, _, r)| r.outcome == "failed")
        .count();
    println!(
        "{}: {} runs ({} failed) in {:.1} s on {} jobs: {:.2} runs/s{}\nwrote {} and {} plots{}",
        o.stem,
        o.rows.len(),
        failed,
        o.wall_s,
        o.threads,
        o.rows.len() as f64 / o.wall_s.max(1e-9),
        if o.description.is_empty() {
            String::new()
        } else {
            format!("\n{}", o.description)
        },
        o.csv_path.display(),
        o.plots.len(),
        if shard.is_some() {
            " (merge the shards with `wlv sweep merge`)"
        } else {
            ""
        }
    );
    Ok(())
}
