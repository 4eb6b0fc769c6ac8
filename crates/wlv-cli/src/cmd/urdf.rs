//! `wlv urdf`: the vehicle of a scenario as URDF.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::{output, scenario};

/// Arguments of `wlv urdf`.
#[derive(Args, Debug)]
pub struct UrdfArgs {
    /// The scenario (a file or a bundled name; default: the thesis's vehicle).
    #[arg(default_value = "terrain-2")]
    scenario: PathBuf,
    /// Override a field, e.g. `--set plant.geometry.thigh_length_m=0.35` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Write to this file instead of standard output.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs `wlv urdf`.
pub fn run(args: &UrdfArgs) -> Result<(), Failure> {
    let s = scenario::load(&args.scenario, &args.sets, None).map_err(Failure::input)?;
    let Some(run) = s.runs.first() else {
        return Err(Failure::input(anyhow::anyhow!("no run in {}", s.name)));
    };
    let text = wlv_cli::urdf::urdf(&run.config.plant, "wlv");
    match &args.out {
        Some(path) => {
            output::write_atomic(path, text.as_bytes()).map_err(Failure::check)?;
            println!("wrote {}", path.display());
        }
        None => print!("{text}"),
    }
    Ok(())
}
