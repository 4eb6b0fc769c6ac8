//! `wlv compare`: runs side by side, from their output folders or summary.json files.

use crate::Failure;
use clap::Args;
use serde_json::Value;
use std::path::PathBuf;
use wlv_cli::experiment::compare::{config_differences, load, overlay, METRICS};

/// Arguments of `wlv compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Output folders of `wlv run` (or their summary.json files): every variant of each.
    #[arg(required = true, num_args = 1..)]
    runs: Vec<PathBuf>,
    /// Also draw every run's pitch, roll and height into this PNG (from their CSVs).
    #[arg(long, value_name = "FILE.png")]
    plot: Option<PathBuf>,
}

fn cell(v: &Value) -> String {
    match v {
        Value::Number(n) => match n.as_f64() {
            Some(x) if x.fract() == 0.0 && x.abs() < 1e9 => format!("{x:.0}"),
            Some(x) => format!("{x:.4}"),
            None => n.to_string(),
        },
        Value::Null => "-".into(),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Runs `wlv compare`.
pub fn run(args: &CompareArgs) -> Result<(), Failure> {
    let runs = load(&args.runs)?;
    let w = runs
        .iter()
        .map(|r| r.label.len())
        .max()
        .unwrap_or(8)
        .max(10);
    print!("{:<30}", "");
    for r in &runs {
        print!(" {:>w$}", r.label);
    }
    println!();
    let row = |name: &str, f: &dyn Fn(&Value) -> Value| {
        print!("{name:<30}");
        for r in &runs {
            print!(" {:>w$}", cell(&f(&r.result)));
        }
        println!();
    };
    row("outcome", &|r| r["outcome"].clone());
    for m in METRICS {
        row(m, &|r| r["metrics"][m].clone());
    }
    let diffs = config_differences(&runs);
    if runs.iter().all(|r| r.config.is_empty()) {
        println!("\n(no configurations recorded: summaries written before wlv 0.1 kept them)");
    } else if diffs.is_empty() {
        println!("\nthe configurations are the same");
    } else {
        println!("\nwhere the configurations differ:");
        for (key, values) in &diffs {
            print!("{key:<30}");
            for v in values {
                print!(" {:>w$}", v.as_ref().map_or("(none)".into(), cell));
            }
            println!();
        }
    }
    if let Some(png) = &args.plot {
        overlay(&runs, png)?;
        println!("\nwrote {}", png.display());
    }
    Ok(())
}
