//! `wlv bench`: steps per second of the whole loop on flat ground, terrain 2 and obstacles,
//! bare and with logging, in one process so the figures are ratios measured in the same run.

use crate::Failure;
use clap::Args;
use std::collections::HashMap;
use std::path::PathBuf;
use wlv_cli::experiment::bench::{
    bench, default_targets, mujoco_paired, read_report, BenchReport, Target,
    MUJOCO_FLAT_STEPS_PER_S,
};

/// Arguments of `wlv bench`.
#[derive(Args, Debug)]
pub struct BenchArgs {
    /// Time only this scenario, with both joint models (default: terrain 2, flat ground
    /// (`step-test`) and obstacles (`terrain-1`)).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Variant to time (default: `attitude` if the scenario has it, else its first).
    #[arg(long, requires = "scenario")]
    variant: Option<String>,
    /// Repetitions of each case (the best is reported).
    #[arg(long, default_value_t = 3)]
    repeat: u32,
    /// Print JSON (what `--compare` reads).
    #[arg(long)]
    json: bool,
    /// An earlier `wlv bench --json`: print each case's ratio to it.
    #[arg(long, value_name = "OLD.json")]
    compare: Option<PathBuf>,
    /// Also time MuJoCo on the flat-ground scenario's vehicle (its URDF standing on a plane,
    /// physics only) through this Python with the `mujoco` package, after the cases: the
    /// flat-ground ratio measured in the same run.
    #[arg(long, value_name = "PYTHON", num_args = 0..=1, default_missing_value = "python3")]
    mujoco: Option<String>,
}

/// Runs `wlv bench`.
pub fn run(args: &BenchArgs) -> Result<(), Failure> {
    let old = match &args.compare {
        Some(p) => Some(read_report(p)?),
        None => None,
    };
    let targets = match &args.scenario {
        Some(s) => vec![Target {
            scenario: s.clone(),
            variant: args.variant.clone(),
            both_joint_models: true,
        }],
        None => default_targets(),
    };
    let mut report = bench(&targets, args.repeat)?;
    if let Some(python) = &args.mujoco {
        let flat = match &args.scenario {
            Some(s) => s.clone(),
            None => PathBuf::from("step-test"),
        };
        report.mujoco = Some(mujoco_paired(python, &flat, args.repeat)?);
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&report).map_err(Failure::check)?
        );
        return Ok(());
    }
    print_cases(&report, old.as_ref(), args.compare.is_some());
    print_baselines(&report);
    print_mujoco(&report, args.scenario.is_some());
    Ok(())
}

/// Prints each case's steps per second, against its scenario's first case and the old run.
fn print_cases(report: &BenchReport, old: Option<&BenchReport>, comparing: bool) {
    let old: HashMap<&str, f64> = old
        .iter()
        .flat_map(|r| r.cases.iter().map(|c| (c.name.as_str(), c.steps_per_s)))
        .collect();
    println!(
        "best of {} (1 ms steps; the first case of each scenario is its ratios' base):",
        report.repeat
    );
    let width = report.cases.iter().map(|c| c.name.len()).max().unwrap_or(0);
    let mut base = 1.0;
    let mut scenario = "";
    for c in &report.cases {
        if c.scenario != scenario {
            scenario = &c.scenario;
            base = c.steps_per_s;
        }
        let vs_old = match old.get(c.name.as_str()) {
            Some(o) => format!("  {:.2}x the old run", c.steps_per_s / o),
            None if comparing => "  (not in the old run)".into(),
            None => String::new(),
        };
        println!(
            "  {:<width$} {:>7.0} steps/s  RTF {:>5.1}  ({:.2}){vs_old}",
            c.name,
            c.steps_per_s,
            c.real_time_factor,
            c.steps_per_s / base
        );
        if let Some(f) = &c.failure {
            println!("      the timed run failed ({f}): its rate is of a shorter run that broke");
        }
    }
}

/// Prints each baseline's ratio to its loop's own case.
fn print_baselines(report: &BenchReport) {
    // each baseline against its loop's own case, the first of its scenario, joints and logs
    for (i, b) in report.cases.iter().enumerate() {
        let own = report
            .cases
            .iter()
            .position(|c| c.scenario == b.scenario && c.joints == b.joints && c.logs == b.logs);
        let Some(own) = own.filter(|&k| k != i).map(|k| &report.cases[k]) else {
            continue;
        };
        let what = if b.published_arithmetic {
            "rapier as published (its mass-matrix arithmetic, semi-implicit velocity terms)"
        } else {
            "semi-implicit velocity terms"
        };
        let paired = b
            .paired_ratio
            .map(|r| format!("; the median of each repetition's pair {r:.2}x"))
            .unwrap_or_default();
        println!(
            "{} / {}, {}: {:.2}x the steps/s of {what} (alternating in this run{paired})",
            b.scenario,
            b.variant,
            b.joints,
            own.steps_per_s / b.steps_per_s
        );
    }
}

/// Prints the flat-ground case against MuJoCo: measured in this run with `--mujoco`, else the
/// figure measured before. `one_scenario`: `--scenario` was given.
fn print_mujoco(report: &BenchReport, one_scenario: bool) {
    let flat = report.cases.iter().find(|c| {
        c.joints == "multibody"
            && !c.logs
            && !c.published_arithmetic
            && (one_scenario || c.scenario == "step-test")
    });
    if let (Some(flat), Some(m)) = (flat, &report.mujoco) {
        let paired = m
            .paired_ratio
            .map(|r| {
                format!(
                    "; timed alternately with it after the cases, the median of {} pairs {r:.2}",
                    report.repeat
                )
            })
            .unwrap_or_default();
        println!(
            "{} / {}, plant + controller: {:.2} of MuJoCo {} on the same vehicle standing on a \
             plane, physics only, measured after it: {:.0} steps/s ({} bodies, {} degrees of \
             freedom, {} contacts){paired}",
            flat.scenario,
            flat.variant,
            flat.steps_per_s / m.steps_per_s,
            m.mujoco_version,
            m.steps_per_s,
            m.bodies,
            m.dofs,
            m.contacts
        );
    } else if let Some(flat) = flat.filter(|c| c.scenario == "step-test") {
        println!(
            "flat ground, plant + controller: {:.2} of MuJoCo's physics-only {:.0} steps/s \
             (an independent model, measured on a 2-vCPU AMD EPYC VM, not in this run; \
             `--mujoco` measures it here)",
            flat.steps_per_s / MUJOCO_FLAT_STEPS_PER_S,
            MUJOCO_FLAT_STEPS_PER_S
        );
    }
}
