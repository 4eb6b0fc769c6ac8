//! `wlv validate`: the plant against answers known without it, written up as `REPORT.md`
//! (the committed one: docs/validation).

use crate::Failure;
use anyhow::anyhow;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::experiment::validate::{report, run_cases};

/// Arguments of `wlv validate`.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// Output directory (docs/validation has the committed report: `--out docs/validation`
    /// regenerates it).
    #[arg(long, default_value = "out/validation")]
    out: PathBuf,
    /// Only these cases (e.g. `free-fall`).
    #[arg(long = "only")]
    only: Vec<String>,
}

/// Runs `wlv validate`.
pub fn run(args: &ValidateArgs) -> Result<(), Failure> {
    let cases = run_cases(&args.only)?;
    std::fs::create_dir_all(&args.out)
        .map_err(|e| Failure::input(anyhow!("cannot create {}: {e}", args.out.display())))?;
    let command = if args.only.is_empty() {
        "cargo run --release -p wlv-cli -- validate".to_string()
    } else {
        format!("wlv validate --only {}", args.only.join(" --only "))
    };
    let md = report(&cases, &command);
    let json = serde_json::to_vec_pretty(&cases).map_err(|e| Failure::check(anyhow!("{e}")))?;
    for (name, bytes) in [
        ("REPORT.md", md.as_bytes()),
        ("cases.json", json.as_slice()),
    ] {
        wlv_cli::output::write_atomic(&args.out.join(name), bytes).map_err(Failure::check)?;
    }
    for c in &cases {
        println!(
            "{:<24} {:>12.4} {:>12.4} +-{:<10.4} {:<22} {}",
            c.name,
            c.expected,
            c.measured,
            c.tolerance,
            c.unit,
            if c.pass { "pass" } else { "FAIL" }
        );
    }
    println!("wrote {}/REPORT.md and cases.json", args.out.display());
    if cases.iter().any(|c| !c.pass) {
        return Err(Failure::check(anyhow!(
            "a validation case failed (see the table)"
        )));
    }
    Ok(())
}
