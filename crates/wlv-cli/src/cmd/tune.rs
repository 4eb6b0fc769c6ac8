//! `wlv tune`: a variant's gains tuned for its robot by CMA-ES against its scenario.

use crate::Failure;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use wlv_cli::experiment::tune::{tune, Objective, TuneOptions, TuneReport};
use wlv_cli::scenario::ScenarioError;

/// Arguments of `wlv tune`.
#[derive(Args, Debug)]
pub struct TuneArgs {
    /// The scenario file (or a bundled scenario's name).
    scenario: PathBuf,
    /// The variant whose gains are tuned.
    #[arg(long)]
    variant: String,
    /// Override a field in every run, e.g. `--set plant.body_mass_kg=30` (repeatable; written
    /// into the tuned file's variants).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// A further scenario the same gains must work in (repeatable): it runs its own variant
    /// of the same name with the same `--set`s, and a candidate's cost is the worst of all.
    #[arg(long, value_name = "SCENARIO")]
    also: Vec<PathBuf>,
    /// A gain to tune (repeatable; default: the mode's usual gains, e.g. for `skyhook`
    /// controller.skyhook.kpz, kdz, leg_kdz and controller.vmc.kpx, kdx).
    #[arg(long = "param", value_name = "KEY")]
    params: Vec<String>,
    /// What to minimise; lift-offs (0.01 deg each) and time at peak torque (0.5 deg a second)
    /// are added to it, and a failed run costs 100-200.
    #[arg(long, value_enum, default_value_t = Objective::MaxTilt)]
    objective: Objective,
    /// Runs at most: the start gains' run, then whole generations of the optimizer's
    /// candidates (4 + 3 ln n of them for n gains) as many as fit.
    #[arg(long, default_value_t = 120)]
    budget: usize,
    /// Parallel runs. Default: all cores.
    #[arg(long, short)]
    jobs: Option<usize>,
    /// The optimizer's seed (the same seed, budget and scenario give the same result).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Initial step of the search, as ln(gain): 0.5 is about a factor of 1.6.
    #[arg(long, default_value_t = 0.5)]
    step: f64,
    /// Output directory. Default `out/tune/`.
    #[arg(long)]
    out: Option<PathBuf>,
    /// No progress lines.
    #[arg(long, short)]
    quiet: bool,
}

/// Runs `wlv tune`.
pub fn run(args: &TuneArgs) -> Result<(), Failure> {
    if !(args.step > 0.0 && args.step <= 3.0) {
        return Err(Failure::input(anyhow::anyhow!(
            "--step {}: allowed 0 < step <= 3 (ln of a factor)",
            args.step
        )));
    }
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let opts = tune_options(args, interrupted);
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out/tune"));
    let quiet = args.quiet;
    let report = tune(&args.scenario, &opts, &out, &|g| {
        if !quiet {
            eprintln!(
                "generation {:>3}: {:>4} runs, best cost {:.3} (so far {:.3}), step {:.3}",
                g.generation, g.runs, g.best_cost, g.best_so_far, g.sigma
            );
        }
    })
    .map_err(tune_failure)?;
    print_report(&report);
    println!(
        "wrote {} (variants {} and {}) and {}-tune.json in {}",
        report.file.display(),
        report.variant,
        report.tuned_variant,
        report.scenario,
        out.display()
    );
    Ok(())
}

/// The tuning's options from the arguments.
fn tune_options(args: &TuneArgs, interrupted: Arc<AtomicBool>) -> TuneOptions {
    TuneOptions {
        variant: args.variant.clone(),
        sets: args.sets.clone(),
        also: args.also.clone(),
        params: args.params.clone(),
        objective: args.objective,
        budget: args.budget,
        jobs: args
            .jobs
            .unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())),
        seed: args.seed,
        step: args.step,
        interrupted,
    }
}

/// A tuning error as a failure: of the input (a scenario's error, a bad option), else of the
/// check.
fn tune_failure(e: anyhow::Error) -> Failure {
    let input = e
        .chain()
        .any(|c| c.downcast_ref::<ScenarioError>().is_some())
        || e.to_string().starts_with("--");
    if input {
        Failure::input(e)
    } else {
        Failure::check(e)
    }
}

/// Prints what the tuning found: the gains, and the initial and tuned runs' scores (and each
/// scenario's, with `--also`).
fn print_report(report: &TuneReport) {
    println!(
        "{} / {}: {} runs in {:.0} s ({}), objective {:?}",
        report.scenario,
        report.variant,
        report.runs,
        report.wall_time_s,
        report.stopped,
        report.objective
    );
    println!("{:<36} {:>12} {:>12}", "gain", "initial", "tuned");
    for p in &report.params {
        println!("{:<36} {:>12.4} {:>12.4}", p.key, p.initial, p.tuned);
    }
    println!(
        "{:<10} {:>9} {:>9} {:>9} {:>7} {:>9} {:>9}",
        "", "outcome", "|pitch|", "|roll|", "lifts", "peak s", "cost"
    );
    for (name, e) in [("initial", &report.initial), ("tuned", &report.best)] {
        println!(
            "{:<10} {:>9} {:>9.3} {:>9.3} {:>7} {:>9.2} {:>9.3}",
            name,
            e.outcome,
            e.max_abs_pitch_deg,
            e.max_abs_roll_deg,
            e.liftoffs,
            e.time_at_peak_torque_s,
            e.cost
        );
    }
    for (name, e) in [("initial", &report.initial), ("tuned", &report.best)] {
        for s in &e.scenarios {
            println!(
                "{:<10} {:>9} {:>9.3} {:>9.3} {:>7} {:>9} {:>9.3}  {}",
                name,
                s.outcome,
                s.max_abs_pitch_deg,
                s.max_abs_roll_deg,
                "",
                "",
                s.cost,
                s.scenario
            );
        }
    }
}
