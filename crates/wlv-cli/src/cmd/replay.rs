//! `wlv replay`: feed a log's recorded controller inputs through the current wlv-ctrl and report
//! how its outputs differ from the recorded ones; export the inputs as a firmware trace; check a
//! firmware's outputs against the host's on the same trace.

use crate::Failure;
use anyhow::anyhow;
use clap::Args;
use std::path::PathBuf;
use wlv_cli::output::write_atomic;
use wlv_cli::replay::{
    export_trace, host_commands, log_config, parity, policy_words, read_log, replay,
};

/// Arguments of `wlv replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// A log written with `wlv run --log-controller-io`.
    log: Option<PathBuf>,
    /// Change the controller before replaying, e.g. `--set controller.vmc.kpz=6000`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    sets: Vec<String>,
    /// Write the recorded inputs as a firmware trace instead of replaying, with the run's
    /// software: its controller (with any --set changes), supervisor and course.
    #[arg(long, value_name = "FILE")]
    export_trace: Option<PathBuf>,
    /// With --export-trace: also write the run's learned policy (`[policy]`) as the MCU reads
    /// it, for --trace's --policy and the firmware.
    #[arg(long, value_name = "FILE", requires = "export_trace")]
    export_policy: Option<PathBuf>,
    /// With --export-trace: first instant to export, s.
    #[arg(long, default_value_t = 0.0)]
    from_s: f64,
    /// With --export-trace: last instant to export, s.
    #[arg(long, default_value_t = f64::INFINITY)]
    to_s: f64,
    /// Parity check: a trace file (run on the host through the software its header describes)
    /// ...
    #[arg(long, value_name = "FILE")]
    trace: Option<PathBuf>,
    /// With --trace: the learned policy on top of the trace's controller (a file of
    /// --export-policy), as the firmware ran it.
    #[arg(long, value_name = "FILE", requires = "trace")]
    policy: Option<PathBuf>,
    /// With --trace: print the host's commands in the firmware's format instead of comparing.
    #[arg(long, requires = "trace")]
    print_commands: bool,
    /// ... against a firmware's output (`C <step> <30 hex words>` lines).
    #[arg(long, value_name = "FILE", requires = "trace")]
    compare: Option<PathBuf>,
}

/// Runs `wlv replay`.
pub fn run(args: &ReplayArgs) -> Result<(), Failure> {
    if let (Some(trace), true) = (&args.trace, args.print_commands) {
        for line in host_commands(trace, args.policy.as_deref()).map_err(Failure::input)? {
            println!("{line}");
        }
        return Ok(());
    }
    if let (Some(trace), None) = (&args.trace, &args.compare) {
        return Err(Failure::input(anyhow!(
            "--trace {}: give --compare FILE or --print-commands",
            trace.display()
        )));
    }
    if let (Some(trace), Some(fw)) = (&args.trace, &args.compare) {
        let cmp = parity(trace, args.policy.as_deref(), fw).map_err(Failure::input)?;
        print!("{}", cmp.table("host vs firmware"));
        return if cmp.identical() {
            Ok(())
        } else {
            Err(Failure {
                code: 1,
                error: anyhow!("the firmware's outputs differ from the host's"),
            })
        };
    }
    let log = args
        .log
        .as_ref()
        .ok_or_else(|| Failure::input(anyhow!("give a log (or --trace with --compare)")))?;
    let (records, config) = read_log(log).map_err(Failure::input)?;
    if records.is_empty() {
        return Err(Failure::input(anyhow!(
            "{}: /controller/io has no messages",
            log.display()
        )));
    }
    let label = log.with_extension("config.toml");
    if let Some(out) = &args.export_trace {
        let config = log_config(config, &args.sets, &label)?;
        if let Some(path) = &args.export_policy {
            let policy = config.policy.as_ref().ok_or_else(|| {
                Failure::input(anyhow!(
                    "--export-policy: {}'s run had no learned policy (`[policy]`)",
                    log.display()
                ))
            })?;
            let bytes = policy_words(policy).map_err(Failure::input)?;
            write_atomic(path, &bytes).map_err(wlv_cli::Error::run)?;
            println!(
                "wrote the policy ({} bytes) to {}",
                bytes.len(),
                path.display()
            );
        }
        let (steps, bytes) = export_trace(&records, &config, args.from_s, args.to_s, out)?;
        println!(
            "wrote {steps} control steps ({bytes} bytes) to {}",
            out.display()
        );
        return Ok(());
    }
    // the run's controller, as configured then, with any changes asked now
    let cmp = replay(&records, config, &args.sets, &label)?;
    print!("{}", cmp.table(&format!("{}", log.display())));
    if cmp.identical() {
        Ok(())
    } else {
        Err(Failure {
            code: 1,
            error: anyhow!("the controller's outputs differ from the recorded ones"),
        })
    }
}
