//! `wlv run`: run every variant of a scenario; write MCAP, CSV, plots and summary.json.

use crate::mcap_log::{McapLog, RunInfo};
use crate::scenario::{self, Run, Scenario};
use crate::series::{self, Event, EventTracker, Metrics, TraceRow};
use crate::{output, plots, Failure};
use anyhow::{Context, Result};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use wlv_sim::{Ground, Outcome, Recorder, Sample};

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
    /// Run only this variant.
    #[arg(long)]
    pub variant: Option<String>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
    /// Also log the controller's exact inputs and outputs at the control rate on
    /// `/controller/io`, for `wlv replay`.
    #[arg(long)]
    pub log_controller_io: bool,
}

/// One run's entry in summary.json.
#[derive(Serialize, Debug, Clone)]
pub struct RunResult {
    /// Variant name.
    pub variant: String,
    /// "completed" or "failed".
    pub outcome: &'static str,
    /// Why it failed.
    pub failure: Option<String>,
    /// When it failed, s.
    pub failure_time_s: Option<f64>,
    /// The metrics.
    pub metrics: Metrics,
    /// Files written, relative to the output directory.
    pub files: Vec<String>,
}

/// summary.json.
#[derive(Serialize, Debug)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// wlv version.
    pub wlv_version: &'static str,
    /// One per variant.
    pub runs: Vec<RunResult>,
}

/// What a run records as it goes.
struct RunRecorder {
    config: wlv_sim::SimConfig,
    mcap: Option<McapLog>,
    csv: Option<csv::Writer<BufWriter<File>>>,
    trace: Vec<TraceRow>,
    tracker: EventTracker,
    events: Vec<Event>,
    error: Option<anyhow::Error>,
    interrupted: Arc<AtomicBool>,
    progress: ProgressBar,
    last_t: f64,
    controller_io: bool,
}

impl RunRecorder {
    fn record_inner(&mut self, s: &Sample) -> Result<()> {
        let sp = self.config.setpoint.at(s.t_s);
        let dt = s.t_s - self.last_t;
        self.last_t = s.t_s;
        let new_events = self.tracker.update(s, dt);
        if let Some(log) = &mut self.mcap {
            log.write_sample(s, &sp)?;
            for e in &new_events {
                log.write_event(e)?;
            }
        }
        self.events.extend(new_events);
        if let Some(w) = &mut self.csv {
            w.serialize(series::csv_row(s, &sp))?;
        }
        self.trace.push(TraceRow::of(s, &sp));
        self.progress.set_position((s.t_s * 1000.0) as u64);
        Ok(())
    }
}

impl Recorder for RunRecorder {
    fn record(&mut self, sample: &Sample) {
        if self.error.is_none() {
            if let Err(e) = self.record_inner(sample) {
                self.error = Some(e);
            }
        }
    }

    fn wants_control_steps(&self) -> bool {
        self.controller_io && self.mcap.is_some()
    }

    fn record_control(
        &mut self,
        t_s: f64,
        sensors: &wlv_ctrl::Sensors<f32>,
        setpoint: &wlv_ctrl::Setpoint<f32>,
        command: &wlv_ctrl::Command<f32>,
    ) {
        if self.error.is_some() {
            return;
        }
        let input = wlv_ctrl::trace::encode_input(sensors, setpoint);
        let output = wlv_ctrl::trace::encode_output(command);
        if let Some(log) = &mut self.mcap {
            if let Err(e) = log.write_control(t_s, &input, &output) {
                self.error = Some(e);
            }
        }
    }

    fn stop_requested(&self) -> Option<String> {
        if self.interrupted.load(Ordering::Relaxed) {
            Some("interrupted (Ctrl-C)".into())
        } else {
            self.error
                .as_ref()
                .map(|e| format!("writing the logs failed: {e:#}"))
        }
    }
}

/// The seeds of a run, for the log's metadata.
fn seeds(cfg: &wlv_sim::SimConfig) -> String {
    let terrain = match cfg.terrain {
        wlv_sim::Terrain::Obstacles { seed, .. } | wlv_sim::Terrain::Iso8608 { seed, .. } => {
            format!("terrain {seed}")
        }
        _ => "terrain none".into(),
    };
    format!("{terrain}, sensors {}", cfg.sensors.seed)
}

/// Runs one variant into `dir`; returns its result and its trace.
pub fn run_one(
    scenario: &Scenario,
    run: &Run,
    dir: Option<&Path>,
    interrupted: Arc<AtomicBool>,
    progress: ProgressBar,
) -> Result<(RunResult, Vec<TraceRow>)> {
    run_one_with(scenario, run, dir, interrupted, progress, false)
}

/// [`run_one`], optionally logging the controller's I/O at the control rate.
pub fn run_one_with(
    scenario: &Scenario,
    run: &Run,
    dir: Option<&Path>,
    interrupted: Arc<AtomicBool>,
    progress: ProgressBar,
    controller_io: bool,
) -> Result<(RunResult, Vec<TraceRow>)> {
    let cfg = run.config.clone();
    let ground: Ground = cfg.validate()?;
    let mut files = Vec::new();
    let (mcap, csv) = match dir {
        Some(dir) => {
            let x_end = cfg.start_x_m
                + cfg.setpoint.wheel_speed_deg_s.max_abs().to_radians()
                    * cfg.plant.geometry.wheel_radius_m
                    * cfg.duration_s
                + 1.0;
            let config_toml = toml::to_string(&cfg).unwrap_or_default();
            let info = RunInfo {
                scenario: &scenario.name,
                variant: &run.variant,
                scenario_toml: &scenario.text,
                config_toml: &config_toml,
                seeds: &seeds(&cfg),
            };
            let mcap_path = dir.join(format!("{}.mcap", run.variant));
            let log = McapLog::create(
                &mcap_path,
                &info,
                &cfg.plant,
                &ground,
                (cfg.start_x_m - 1.0, x_end),
            )?;
            let csv_path = dir.join(format!("{}.csv", run.variant));
            let tmp = output::temp_path(&csv_path);
            let file =
                File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
            let mut w = csv::Writer::from_writer(BufWriter::new(file));
            w.write_record(series::csv_header())?;
            files.push(format!("{}.mcap", run.variant));
            files.push(format!("{}.csv", run.variant));
            (Some(log), Some(w))
        }
        None => (None, None),
    };
    progress.set_length((cfg.duration_s * 1000.0) as u64);
    let mut rec = RunRecorder {
        config: cfg.clone(),
        mcap,
        csv,
        trace: Vec::new(),
        tracker: EventTracker::default(),
        events: Vec::new(),
        error: None,
        interrupted,
        progress: progress.clone(),
        last_t: 0.0,
        controller_io,
    };
    if let Some(log) = &mut rec.mcap {
        log.write_event(&Event {
            t_s: 0.0,
            level: 2,
            message: format!("start: {} / {}", scenario.name, run.variant),
        })?;
    }
    let summary = wlv_sim::run(cfg.clone(), &mut rec)?;
    progress.finish_and_clear();
    let (outcome, failure, failure_time_s) = match &summary.outcome {
        Outcome::Completed => ("completed", None, None),
        Outcome::Failed { reason, time_s } => ("failed", Some(reason.clone()), Some(*time_s)),
    };
    // close the files, also after a failure or Ctrl-C: what was recorded is kept
    if let Some(mut log) = rec.mcap.take() {
        let t = summary.sim_time_s.max(rec.last_t);
        let end = match &failure {
            Some(r) => Event {
                t_s: t,
                level: 4,
                message: format!("failed: {r}"),
            },
            None => Event {
                t_s: t,
                level: 2,
                message: "end: completed".into(),
            },
        };
        log.write_event(&end)?;
        log.finish()?;
    }
    if let Some(w) = rec.csv.take() {
        let inner = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
        let file = inner
            .into_inner()
            .map_err(|e| anyhow::anyhow!("csv: {}", e.error()))?;
        file.sync_all()?;
        if let Some(dir) = dir {
            output::commit(&dir.join(format!("{}.csv", run.variant)))?;
        }
    }
    if let Some(e) = rec.error.take() {
        return Err(e);
    }
    let mut metrics = series::metrics(&rec.trace, &cfg, &ground, &run.metrics, &rec.tracker);
    metrics.sim_time_s = summary.sim_time_s;
    metrics.wall_time_s = summary.wall_time_s;
    metrics.real_time_factor = summary.real_time_factor;
    if let Some(dir) = dir {
        let png = format!("{}.png", run.variant);
        plots::run_plot(
            &dir.join(&png),
            &format!("{} / {}", scenario.name, run.variant),
            &rec.trace,
        )?;
        files.push(png);
    }
    Ok((
        RunResult {
            variant: run.variant.clone(),
            outcome,
            failure,
            failure_time_s,
            metrics,
            files,
        },
        rec.trace,
    ))
}

/// The summary table printed after a run.
pub fn table(results: &[RunResult]) -> String {
    let mut s = format!(
        "{:<22} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>6}\n",
        "variant", "outcome", "|pitch|", "|roll|", "rise", "hip", "knee", "wheel", "RTF"
    );
    s += &format!(
        "{:<22} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>6}\n",
        "", "", "max deg", "max deg", "mm", "N m", "N m", "N m", ""
    );
    for r in results {
        let m = &r.metrics;
        s += &format!(
            "{:<22} {:>9} {:>9.3} {:>9.3} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>6.1}\n",
            r.variant,
            r.outcome,
            m.max_abs_pitch_deg,
            m.max_abs_roll_deg,
            m.height_rise_m * 1000.0,
            m.peak_hip_torque_nm,
            m.peak_knee_torque_nm,
            m.peak_wheel_torque_nm,
            m.real_time_factor
        );
        if let Some(f) = &r.failure {
            s += &format!(
                "    failed at {:.2} s: {f}\n",
                r.failure_time_s.unwrap_or(0.0)
            );
        }
    }
    s
}

/// A progress bar on stderr, hidden when quiet or not a terminal.
pub fn progress(quiet: bool, label: &str) -> ProgressBar {
    if quiet || !std::io::IsTerminal::is_terminal(&std::io::stderr()) {
        return ProgressBar::hidden();
    }
    let pb = ProgressBar::new(1);
    if let Ok(style) =
        ProgressStyle::with_template("{prefix:>24} [{bar:40}] {pos:>6}/{len} ms sim  {elapsed}")
    {
        pb.set_style(style.progress_chars("=> "));
    }
    pb.set_prefix(label.to_string());
    pb
}

/// Runs `wlv run`.
pub fn run(args: &RunArgs) -> Result<(), Failure> {
    let scenario = scenario::load(&args.scenario, &args.sets, args.variant.as_deref())
        .map_err(Failure::input)?;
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
    let mut results = Vec::new();
    let mut traces = Vec::new();
    for run in &scenario.runs {
        let pb = progress(args.quiet, &format!("{}/{}", scenario.name, run.variant));
        let (result, trace) = run_one_with(
            &scenario,
            run,
            Some(&dir),
            interrupted.clone(),
            pb,
            args.log_controller_io,
        )
        .map_err(|e| Failure { code: 1, error: e })?;
        results.push(result);
        traces.push((run.variant.clone(), trace));
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
    }
    let overlay: Vec<(String, &[TraceRow])> = traces
        .iter()
        .map(|(n, t)| (n.clone(), t.as_slice()))
        .collect();
    if overlay.len() > 1 {
        plots::overlay_plot(&dir.join("overlay.png"), &scenario.name, &overlay)
            .map_err(|e| Failure { code: 1, error: e })?;
    }
    let summary = Summary {
        scenario: scenario.name.clone(),
        wlv_version: env!("CARGO_PKG_VERSION"),
        runs: results.clone(),
    };
    let json = serde_json::to_vec_pretty(&summary).map_err(|e| Failure {
        code: 1,
        error: e.into(),
    })?;
    output::write_atomic(&dir.join("summary.json"), &json)
        .map_err(|e| Failure { code: 1, error: e })?;
    println!("{}: {}", scenario.name, scenario.description);
    print!("{}", table(&results));
    println!(
        "wrote {}: summary.json, {} (open the .mcap files in Foxglove with foxglove/wlv.json)",
        dir.display(),
        if overlay.len() > 1 {
            "overlay.png, <variant>.{mcap,csv,png}"
        } else {
            "<variant>.{mcap,csv,png}"
        }
    );
    if interrupted.load(Ordering::Relaxed) {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!("interrupted; the logs written so far are closed and kept"),
        });
    }
    if results.iter().any(|r| r.outcome == "failed") {
        return Err(Failure {
            code: 1,
            error: anyhow::anyhow!("a run failed (see the table)"),
        });
    }
    Ok(())
}
