//! `wlv scenarios`: the bundled scenarios and what each is for.

use crate::Failure;
use clap::Args;
use std::path::Path;
use wlv_cli::scenario::{self, bundled};

/// Arguments of `wlv scenarios`.
#[derive(Args, Debug)]
pub struct ScenariosArgs {
    /// Print the defaults every scenario writes over, as TOML (every field and its value).
    #[arg(long)]
    defaults: bool,
}

/// Runs `wlv scenarios`.
pub fn run(args: &ScenariosArgs) -> Result<(), Failure> {
    if args.defaults {
        print!("{}", scenario::defaults_toml());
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
