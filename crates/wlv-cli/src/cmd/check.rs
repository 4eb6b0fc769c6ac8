//! `wlv check`: validate a scenario, run nothing, write nothing.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::scenario;

/// Arguments of `wlv check`.
#[derive(Args, Debug)]
pub struct CheckArgs {
    /// The scenario file.
    scenario: PathBuf,
    /// Override a field, e.g. `--set controller.vmc.kpz=6000` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Also print each variant's resolved configuration (defaults, file, variant and sets
    /// merged, the controller's model following the plant), as TOML.
    #[arg(long)]
    print_resolved: bool,
}

/// Runs `wlv check`.
pub fn run(args: &CheckArgs) -> Result<(), Failure> {
    let s = scenario::load(&args.scenario, &args.sets, None).map_err(Failure::input)?;
    println!(
        "{}: scenario `{}` is valid: {} run(s): {}",
        args.scenario.display(),
        s.name,
        s.runs.len(),
        s.runs
            .iter()
            .map(|r| r.variant.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    );
    // warnings, not errors: a wrong model may be what a study is about
    for r in &s.runs {
        for w in r.config.design_warnings() {
            eprintln!("warning: variant `{}`: {w}", r.variant);
        }
        for w in r.config.model_mismatches() {
            eprintln!(
                "warning: variant `{}`: the controller's model differs from the plant: {w} \
                 (set `model_mismatch_deliberate = true` if that is the point)",
                r.variant
            );
        }
    }
    if args.print_resolved {
        for r in &s.runs {
            let text = toml::to_string(&r.config).map_err(Failure::check)?;
            println!("\n# variant `{}`\n{text}", r.variant);
        }
    }
    Ok(())
}
