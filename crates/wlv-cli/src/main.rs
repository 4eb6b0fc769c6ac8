//! `wlv`: the command-line front end of the wheel-legged vehicle toolkit.
//!
//! Exit status: 0 success, 1 a check failed (e.g. a run failed), 2 bad input or usage.

mod cmd;

use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// Design, control and simulate wheel-legged vehicles.
#[derive(Parser, Debug)]
#[command(name = "wlv", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Joint angles and leg vectors that put the body in a posture.
    Pose(cmd::pose::PoseArgs),
    /// Run every variant of a scenario; write MCAP, CSV, plots and summary.json.
    Run(cmd::run::RunArgs),
    /// Validate a scenario file without running it.
    Check(cmd::check::CheckArgs),
    /// Run a grid or random sample over scenario fields, in parallel; or merge shards.
    Sweep(cmd::sweep::SweepArgs),
    /// Tune a variant's gains for its robot by CMA-ES against its scenario.
    Tune(cmd::tune::TuneArgs),
    /// Run every experiment of the thesis and write docs/reproduction/REPORT.md.
    Reproduce(cmd::reproduce::ReproduceArgs),
    /// Run faults and disturbances x controllers and write docs/faults/REPORT.md.
    Faults(cmd::faults::FaultsArgs),
    /// Run the design study and write docs/design-study/REPORT.md.
    Study(cmd::study::StudyArgs),
    /// Replay a log's controller inputs through the current controller; export a firmware trace.
    Replay(cmd::replay::ReplayArgs),
    /// Time the simulation loop: plant, controller, logging.
    Bench(cmd::bench::BenchArgs),
    /// Runs side by side: metrics, where their configurations differ, an overlay plot.
    Compare(cmd::compare::CompareArgs),
    /// List the bundled scenarios (run one by name: `wlv run terrain-2`).
    Scenarios(cmd::scenarios::ScenariosArgs),
    /// The vehicle of a scenario as URDF (for ROS, Gazebo, MuJoCo, Foxglove's URDF layer).
    Urdf(cmd::urdf::UrdfArgs),
    /// The plant against answers known without it; write docs/validation/REPORT.md.
    Validate(cmd::validate::ValidateArgs),
}

/// An error that carries its exit status.
#[derive(Debug)]
pub struct Failure {
    /// Exit status: 1 check failed, 2 bad input.
    pub code: u8,
    /// What went wrong.
    pub error: anyhow::Error,
}

impl Failure {
    /// Bad input (exit status 2).
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Self {
            code: 2,
            error: error.into(),
        }
    }

    /// A run failed or a check did not hold (exit status 1).
    pub fn check(error: impl Into<anyhow::Error>) -> Self {
        Self {
            code: 1,
            error: error.into(),
        }
    }
}

impl From<wlv_cli::Error> for Failure {
    fn from(e: wlv_cli::Error) -> Self {
        let code = match e.kind {
            wlv_cli::ErrorKind::Input => 2,
            wlv_cli::ErrorKind::Run => 1,
        };
        Self {
            code,
            error: e.error,
        }
    }
}

/// `wlv ... | head` should end quietly when head has read enough, as Unix tools do, not with
/// a panic message: `println!` panics on a closed pipe, and this hook turns that one panic into
/// the exit status of a process killed by SIGPIPE (141). The workspace forbids `unsafe`, so
/// restoring SIGPIPE's default action is not an option.
fn quiet_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let msg = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if msg.contains("Broken pipe") {
            std::process::exit(141);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_broken_pipe();
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Pose(args) => cmd::pose::run(&args),
        Command::Check(args) => cmd::check::run(&args),
        Command::Run(args) => cmd::run::run(&args),
        Command::Scenarios(args) => cmd::scenarios::run(&args),
        Command::Bench(args) => cmd::bench::run(&args),
        Command::Compare(args) => cmd::compare::run(&args),
        Command::Sweep(args) => cmd::sweep::run(&args),
        Command::Tune(args) => cmd::tune::run(&args),
        Command::Reproduce(args) => cmd::reproduce::run(&args),
        Command::Faults(args) => cmd::faults::run(&args),
        Command::Replay(args) => cmd::replay::run(&args),
        Command::Study(args) => cmd::study::run(&args),
        Command::Urdf(args) => cmd::urdf::run(&args),
        Command::Validate(args) => cmd::validate::run(&args),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(f) => {
            eprintln!("wlv: error: {:#}", f.error);
            ExitCode::from(f.code)
        }
    }
}
