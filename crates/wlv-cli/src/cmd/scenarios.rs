//! `wlv scenarios`: the bundled scenarios and what each is for.

use crate::Failure;
use clap::Args;
use std::path::Path;
use wlv_cli::scenario::{self, bundled};

/// Arguments of `wlv scenarios`.
#[derive(Args, Debug)]
pub struct ScenariosArgs {
    /// Print the defaults every scenario writes over, as TOML (every field and its value),
    /// then every terrain kind's fields.
    #[arg(long)]
    defaults: bool,
    /// Print a bundled scenario's file, e.g. `--show terrain-2` (to copy and edit).
    #[arg(long, value_name = "NAME")]
    show: Option<String>,
}

/// Runs `wlv scenarios`.
pub fn run(args: &ScenariosArgs) -> Result<(), Failure> {
    if args.defaults {
        print!("{}", scenario::defaults_toml());
        print!("{}", scenario::terrain_kinds_toml());
        print!("{}", scenario::optional_tables_toml());
        return Ok(());
    }
    if let Some(name) = &args.show {
        let text = bundled::find(name.trim_end_matches(".toml")).ok_or_else(|| {
            Failure::input(anyhow::anyhow!(
                "no bundled scenario `{name}`; the bundled scenarios are: {}",
                bundled::names().join(", ")
            ))
        })?;
        print!("{text}");
        return Ok(());
    }
    for (name, text) in bundled::BUNDLED {
        let s = scenario::from_text(Path::new(name), (*text).to_string(), &[], None)
            .map_err(Failure::input)?;
        let variants: Vec<&str> = s.runs.iter().map(|r| r.variant.as_str()).collect();
        println!(
            "{name:<12} [{}]\n    {}",
            variants.join(", "),
            s.description
        );
    }
    Ok(())
}
