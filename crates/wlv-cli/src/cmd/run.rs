//! `wlv run`: run every variant of a scenario; write MCAP, CSV, plots and summary.json.

use crate::Failure;
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use wlv_cli::experiment::run::{progress, run_scenario, table, RunOptions};
use wlv_cli::record::live::DEFAULT_ADDR;
use wlv_cli::record::LiveView;
use wlv_cli::scenario;

/// Arguments of `wlv run`.
#[derive(Args, Debug)]
pub struct RunArgs {
    /// The scenario file.
    pub scenario: PathBuf,
    /// Output directory. Default `out/<scenario>/`.
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// Override a field, e.g. `--set controller.vmc.kpz=6000` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub sets: Vec<String>,
    /// Run only this variant (repeatable: `--variant a --variant b`).
    #[arg(long)]
    pub variant: Vec<String>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also log the controller's exact inputs and outputs at the control rate on
    /// `/controller/io`, for `wlv replay`.
    #[arg(long)]
    pub log_controller_io: bool,
    /// Serve the run over the Foxglove WebSocket protocol while it simulates, on ADDR
    /// (default 127.0.0.1:8765; port 0 picks a free one): in Foxglove, Open connection >
    /// Foxglove WebSocket > ws://ADDR. Put it after the scenario, or write `--live=ADDR`.
    #[arg(long, value_name = "ADDR", num_args = 0..=1, default_missing_value = DEFAULT_ADDR)]
    pub live: Option<String>,
    /// Pace the run to real time (a simulated second takes a second), to watch it live.
    #[arg(long)]
    pub real_time: bool,
    /// With `--live`: wait until a client connects before simulating.
    #[arg(long, requires = "live")]
    pub wait_for_client: bool,
    /// Processor in the loop: run the robot's software on the Cortex-M4F image under QEMU in
    /// lockstep with the plant (the image of `firmware/m4f-qemu`'s `pil`, built now unless its
    /// path is given). Put it after the scenario, or write `--pil=IMAGE`.
    #[arg(long, value_name = "IMAGE", num_args = 0..=1)]
    pub pil: Option<Option<PathBuf>>,
    /// With `--pil`: the QEMU binary.
    #[arg(long, default_value = "qemu-system-arm", requires = "pil")]
    pub qemu: String,
}

/// Runs `wlv run`.
pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let scenario = scenario::load_variants(&args.scenario, &args.sets, &args.variant)
        .map_err(Failure::input)?;
    for r in &scenario.runs {
        for w in r.config.design_warnings() {
            eprintln!("warning: variant `{}`: {w}", r.variant);
        }
    }
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("out").join(&scenario.name));
    std::fs::create_dir_all(&dir)
        .with_context(|| format!("cannot create the output directory {}", dir.display()))
        .map_err(Failure::input)?;
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        // a second handler cannot be set (tests call run twice in one process): ignore that
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let live = match &args.live {
        Some(addr) => {
            let view = LiveView::start(addr).map_err(Failure::input)?;
            eprintln!(
                "live: serving on ws://{} (Foxglove: Open connection > Foxglove WebSocket)",
                view.addr()
            );
            if args.wait_for_client {
                eprintln!("live: waiting for a client to connect (Ctrl-C to stop)");
                if !view.wait_for_client(&interrupted) {
                    return Err(Failure::check(anyhow::anyhow!(
                        "interrupted before a client connected; nothing was run"
                    )));
                }
            }
            Some(Arc::new(view))
        }
        None => None,
    };
    let pil = match &args.pil {
        Some(image) => {
            let opts = wlv_cli::pil::PilOptions {
                image: image.clone(),
                qemu: args.qemu.clone(),
            };
            if let Some(r) = scenario.runs.iter().find(|r| r.config.policy.is_some()) {
                return Err(Failure::input(anyhow::anyhow!(
                    "--pil: variant `{}` of {} has a learned policy, which the firmware in the \
                     loop does not run; remove `[policy]` (firmware/m4f-qemu/run.sh's policy \
                     mode replays one on the MCU)",
                    r.variant,
                    scenario.name
                )));
            }
            if !wlv_cli::pil::qemu_found(&opts.qemu) {
                return Err(Failure::input(anyhow::anyhow!(
                    "--pil: {} not found (apt-get install qemu-system-arm, or --qemu PATH)",
                    opts.qemu
                )));
            }
            let image = wlv_cli::pil::image(&opts)?;
            Some(wlv_cli::pil::PilOptions {
                image: Some(image),
                ..opts
            })
        }
        None => None,
    };
    let opts = RunOptions {
        controller_io: args.log_controller_io,
        interrupted,
        live,
        real_time: args.real_time,
        pil,
        ..RunOptions::default()
    };
    let out = run_scenario(&scenario, &dir, &opts, &|label| progress(args.quiet, label))
        .map_err(Failure::check)?;
    println!("{}: {}", scenario.name, scenario.description);
    print!("{}", table(&out.results));
    let top_down = out
        .results
        .iter()
        .any(|r| r.files.iter().any(|f| f.ends_with("-top.png")));
    println!(
        "wrote {}: summary.json, {}{} (open the .mcap files in Foxglove with foxglove/wlv.json)",
        dir.display(),
        if out.overlay {
            "overlay.png, <variant>.{mcap,csv,png}"
        } else {
            "<variant>.{mcap,csv,png}"
        },
        if top_down {
            ", <variant>-top.png (from above)"
        } else {
            ""
        }
    );
    if let Some(mb) = wlv_cli::output::peak_memory_mb() {
        println!("peak memory {mb:.0} MB (the process's resident high-water mark)");
    }
    if out.interrupted {
        return Err(Failure::check(anyhow::anyhow!(
            "interrupted; the logs written so far are closed and kept"
        )));
    }
    if out.results.iter().any(|r| r.outcome == "failed") {
        return Err(Failure::check(anyhow::anyhow!(
            "a run failed (see the table)"
        )));
    }
    if out
        .results
        .iter()
        .any(|r| !r.health.healthy && r.health.judged)
    {
        return Err(Failure::check(anyhow::anyhow!(
            "a run is unhealthy (see the table; thresholds in [metrics.health])"
        )));
    }
    Ok(())
}
