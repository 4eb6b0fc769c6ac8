//! One scenario run: a variant simulated with every recorder, its metrics and files; and a
//! whole scenario (every variant, the overlay plot, summary.json).

use crate::output;
use crate::record::{
    health, metrics, plots, CsvLog, Event, Health, LiveView, McapLog, Metrics, RunInfo, RunLogs,
    RunRecorder, TerrainView, TraceRow,
};
use crate::scenario::{Run, Scenario};
use anyhow::Result;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use wlv_sim::{Ground, Outcome, RunSummary, SimConfig, VehicleController};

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
    /// Whether the controller read anything filled from the simulation's ground truth (see
    /// `SimConfig::uses_ground_truth`).
    pub uses_ground_truth: bool,
    /// Everything the controller read that the simulation filled from its ground truth
    /// (`SimConfig::ground_truth_read`: "attitude", "vertical velocity and height", "pose").
    pub ground_truth_read: Vec<&'static str>,
    /// With a supervisor: its states as they changed (the first: passive at the start).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub supervisor: Option<Vec<crate::record::SupervisorChange>>,
    /// The largest force of the ground on the body and the links (not the wheels), N.
    pub peak_body_ground_force_n: f64,
    /// What happened to the vehicle and when: the scheduled events (pushes, faults, payloads)
    /// and the supervisor's changes of state; marked on the run's plot too.
    pub events: Vec<RunEvent>,
    /// Whether the run, completed, did what a vehicle should (`record::health`): an unhealthy
    /// run makes `wlv run` exit 1 as a failed one does.
    pub health: Health,
    /// The metrics.
    pub metrics: Metrics,
    /// Files written, relative to the output directory.
    pub files: Vec<String>,
    /// With `--pil`: the MCU's figures.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pil: Option<crate::pil::PilReport>,
}

/// A moment of a run: when, and what.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct RunEvent {
    /// When, s.
    pub t_s: f64,
    /// What.
    pub what: String,
}

/// The scheduled events and the supervisor's changes of state (its first, passive at the
/// start, left out), in time order.
fn run_events(cfg: &SimConfig, supervisor: &[crate::record::SupervisorChange]) -> Vec<RunEvent> {
    let mut out: Vec<RunEvent> = cfg
        .event
        .iter()
        .map(|e| RunEvent {
            t_s: e.t_s,
            what: e.describe(),
        })
        .collect();
    out.extend(supervisor.iter().skip(1).map(|c| RunEvent {
        t_s: c.t_s,
        what: match &c.fault {
            Some(f) => format!("supervisor: {} ({f})", c.state),
            None => format!("supervisor: {}", c.state),
        },
    }));
    out.sort_by(|a, b| a.t_s.total_cmp(&b.t_s));
    out
}

/// A variant's configuration as it ran.
#[derive(Serialize, Debug)]
pub struct ResolvedRun {
    /// Variant name.
    pub variant: String,
    /// Its configuration.
    pub config: wlv_sim::SimConfig,
}

/// summary.json.
#[derive(Serialize, Debug)]
pub struct Summary {
    /// Scenario name.
    pub scenario: String,
    /// wlv version.
    pub wlv_version: &'static str,
    /// The `--set key=value` overrides of the command line, in order.
    pub overrides: Vec<String>,
    /// Each variant's configuration as it ran (defaults, file, variant and overrides merged,
    /// the controller's model following the plant): what `wlv check --print-resolved` prints.
    pub resolved: Vec<ResolvedRun>,
    /// One per variant.
    pub runs: Vec<RunResult>,
}

/// How to run: where the files go (none: metrics only), what else to log, when to stop.
#[derive(Clone)]
pub struct RunOptions {
    /// Output directory for `<variant>.mcap`, `.csv` and `.png`; `None` writes nothing.
    pub out_dir: Option<PathBuf>,
    /// Also log the controller's exact I/O at the control rate on `/controller/io`.
    pub controller_io: bool,
    /// Set to stop the run (it ends as failed, "interrupted"; the logs are closed and kept).
    pub interrupted: Arc<AtomicBool>,
    /// Progress in simulated milliseconds.
    pub progress: ProgressBar,
    /// Also serve every message of the MCAP on this live view (`wlv run --live`); needs
    /// `out_dir`.
    pub live: Option<Arc<LiveView>>,
    /// Pace the run to real time: a simulated second takes at least a second of wall time.
    pub real_time: bool,
    /// Run the robot's software on the MCU image under QEMU, in lockstep (`wlv run --pil`).
    pub pil: Option<crate::pil::PilOptions>,
}

impl Default for RunOptions {
    fn default() -> Self {
        Self {
            out_dir: None,
            controller_io: false,
            interrupted: Arc::new(AtomicBool::new(false)),
            progress: ProgressBar::hidden(),
            live: None,
            real_time: false,
            pil: None,
        }
    }
}

impl RunOptions {
    /// Files into `dir`, no progress bar.
    pub fn into_dir(dir: &Path) -> Self {
        Self {
            out_dir: Some(dir.to_path_buf()),
            ..Self::default()
        }
    }
}

/// What one run gives: its summary.json entry and its trace.
#[derive(Debug, Clone)]
pub struct RunOutput {
    /// The result.
    pub result: RunResult,
    /// Every logged sample, reduced for plots; of a run longer than
    /// [`crate::record::trace::IN_MEMORY_ROWS`] samples, an envelope (each field's smallest
    /// and largest over buckets of samples, see [`crate::record::trace::Trace`]; the metrics
    /// are taken over every sample).
    pub trace: Vec<TraceRow>,
}

/// The seeds of a run, for the log's metadata.
fn seeds(cfg: &SimConfig) -> String {
    let terrain = match cfg.terrain {
        wlv_sim::Terrain::Obstacles { seed, .. } | wlv_sim::Terrain::Iso8608 { seed, .. } => {
            format!("terrain {seed}")
        }
        _ => "terrain none".into(),
    };
    format!("{terrain}, sensors {}", cfg.sensors.seed)
}

/// Opens the MCAP and CSV logs of a run in `dir`.
fn open_logs(
    scenario: &Scenario,
    run: &Run,
    ground: &Ground,
    dir: &Path,
    live: Option<Arc<LiveView>>,
) -> Result<(McapLog, CsvLog)> {
    let cfg = &run.config;
    let x_end = cfg.start_x_m
        + cfg.setpoint.wheel_speed_deg_s.max_abs().to_radians()
            * cfg.plant.geometry.wheel_radius_m
            * cfg.duration_s
        + 1.0;
    let config_toml = toml::to_string(cfg).unwrap_or_default();
    let info = RunInfo {
        scenario: &scenario.name,
        variant: &run.variant,
        scenario_toml: &scenario.text,
        config_toml: &config_toml,
        seeds: &seeds(cfg),
    };
    let view = if cfg.drives_in_the_plane() {
        TerrainView::Plane(cfg.ground_region(ground))
    } else {
        TerrainView::Along((cfg.start_x_m - 1.0, x_end))
    };
    let mut mcap = McapLog::create(
        &dir.join(format!("{}.mcap", run.variant)),
        &info,
        &cfg.plant,
        ground,
        view,
        live,
    )?;
    if let Some(course) = &cfg.course {
        mcap.write_course(course, ground)?;
    }
    let csv = CsvLog::create(&dir.join(format!("{}.csv", run.variant)))?;
    Ok((mcap, csv))
}

/// Runs one variant with the thesis's controller of its configuration.
pub fn run_variant(scenario: &Scenario, run: &Run, opts: &RunOptions) -> Result<RunOutput> {
    run_variant_with(scenario, run, opts, None)
}

/// [`run_variant`], with a controller of the caller's when one is given.
pub fn run_variant_with(
    scenario: &Scenario,
    run: &Run,
    opts: &RunOptions,
    controller: Option<Box<dyn VehicleController<f32> + Send>>,
) -> Result<RunOutput> {
    // checked once here: the plant takes it as it is
    let valid = run.config.clone().check()?;
    let (cfg, ground) = (valid.config(), valid.ground());
    let dir = opts.out_dir.as_deref();
    let mut files = Vec::new();
    let pil = match (&opts.pil, &controller) {
        (Some(p), None) => {
            Some(crate::pil::Pil::start(cfg, p).map_err(|e| anyhow::anyhow!("{e}"))?)
        }
        (Some(_), Some(_)) => {
            anyhow::bail!("--pil runs the bundled software, not a controller of the caller's")
        }
        _ => None,
    };
    let mut rec = start_recorder(scenario, run, cfg, ground, opts, &mut files)?;
    let mut shared = None;
    let summary = match (controller, pil) {
        (Some(c), _) => wlv_sim::run_with(valid.clone(), c, &mut rec),
        (None, Some((pil, link))) => {
            rec = rec.stopped_by(link.failure.clone());
            shared = Some(link);
            wlv_sim::run_with_software(valid.clone(), Box::new(pil), &mut rec)
        }
        (None, None) => wlv_sim::run(valid.clone(), &mut rec),
    };
    let pil = shared.and_then(|s| s.report.lock().ok().and_then(|r| r.clone()));
    // everything sent is written before the files close, also after an error; the wait for
    // the writer's backlog counts in the run's wall time (a writer slower than the simulation
    // must show in the real-time factor)
    let drain = std::time::Instant::now();
    let mut rec = rec.finish()?;
    let drain_s = drain.elapsed().as_secs_f64();
    let summary = summary?;
    opts.progress.finish_and_clear();
    let (outcome, failure, failure_time_s) = match &summary.outcome {
        Outcome::Completed => ("completed", None, None),
        Outcome::Failed { reason, time_s } => ("failed", Some(reason.clone()), Some(*time_s)),
    };
    close_logs(&mut rec, &summary, failure.as_deref())?;
    let mut metrics = metrics::metrics(&rec.trace, cfg, ground, &run.metrics, &rec.tracker)
        .map_err(|e| anyhow::anyhow!("cannot read the run's trace back for its metrics: {e}"))?;
    metrics.sim_time_s = summary.sim_time_s;
    metrics.wall_time_s = summary.wall_time_s + drain_s;
    metrics.real_time_factor = summary.sim_time_s / metrics.wall_time_s.max(f64::MIN_POSITIVE);
    // a failed run is not judged: its failure says what went wrong
    let health = if failure.is_none() {
        health::assess(&rec.trace, cfg, &metrics, &rec.tracker, &run.metrics.health)
            .map_err(|e| anyhow::anyhow!("cannot read the run's trace back for its health: {e}"))?
    } else {
        Health::default()
    };
    let events = run_events(cfg, &rec.tracker.supervisor);
    if let Some(dir) = dir {
        let with = (events.as_slice(), &metrics);
        write_plots(dir, scenario, run, cfg, rec.trace.kept(), with, &mut files)?;
    }
    Ok(RunOutput {
        result: RunResult {
            variant: run.variant.clone(),
            outcome,
            failure,
            failure_time_s,
            uses_ground_truth: cfg.uses_ground_truth(),
            ground_truth_read: cfg.ground_truth_read(),
            supervisor: cfg
                .supervisor
                .as_ref()
                .map(|_| rec.tracker.supervisor.clone()),
            peak_body_ground_force_n: rec.tracker.peak_body_ground_force_n,
            events,
            health,
            metrics,
            files,
            pil,
        },
        trace: rec.trace.into_kept(),
    })
}

/// The run's recorder: its logs opened when there is an output directory (their names added
/// to `files`), the start logged.
fn start_recorder(
    scenario: &Scenario,
    run: &Run,
    cfg: &SimConfig,
    ground: &Ground,
    opts: &RunOptions,
    files: &mut Vec<String>,
) -> Result<RunRecorder> {
    let (mcap, csv) = match opts.out_dir.as_deref() {
        Some(dir) => {
            let (m, c) = open_logs(scenario, run, ground, dir, opts.live.clone())?;
            files.push(format!("{}.mcap", run.variant));
            files.push(format!("{}.csv", run.variant));
            (Some(m), Some(c))
        }
        None => (None, None),
    };
    opts.progress.set_length((cfg.duration_s * 1000.0) as u64);
    let mut logs = RunLogs::new(cfg.setpoint.clone(), mcap, csv, opts.progress.clone());
    logs.tracker.scheduled = cfg.event.iter().map(wlv_sim::Event::describe).collect();
    logs.tracker.min_stand_fraction = run.metrics.health.min_stand();
    logs.tracker.wheel_radius_m = cfg.plant.geometry.wheel_radius_m;
    if let Some(log) = &mut logs.mcap {
        log.write_event(&Event {
            t_s: 0.0,
            level: 2,
            message: format!("start: {} / {}", scenario.name, run.variant),
        })?;
    }
    Ok(RunRecorder::new(logs, opts.interrupted.clone(), opts.controller_io)?.paced(opts.real_time))
}

/// Closes the logs (the MCAP with its last event: the end, or `failure`) and flushes the
/// trace; the first write error of the run, if any.
fn close_logs(rec: &mut RunLogs, summary: &RunSummary, failure: Option<&str>) -> Result<()> {
    // close the files, also after a failure or Ctrl-C: what was recorded is kept
    if let Some(mut log) = rec.mcap.take() {
        let t = summary.sim_time_s.max(rec.last_t);
        let end = match failure {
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
    // the first write error is the one to report (finishing that log would only fail again)
    if let Some(e) = rec.error.take() {
        return Err(e);
    }
    if let Some(w) = rec.csv.take() {
        w.finish()?;
    }
    rec.trace.flush()?;
    Ok(())
}

/// Writes the run's plot (and, driving in the plane, its top-down plot) into `dir`; their
/// names added to `files`.
fn write_plots(
    dir: &Path,
    scenario: &Scenario,
    run: &Run,
    cfg: &SimConfig,
    trace: &[TraceRow],
    (events, metrics): (&[RunEvent], &Metrics),
    files: &mut Vec<String>,
) -> Result<()> {
    let png = format!("{}.png", run.variant);
    let marks: Vec<plots::Mark> = events
        .iter()
        .map(|e| plots::Mark {
            t_s: e.t_s,
            label: e.what.clone(),
        })
        .collect();
    plots::run_plot(
        &dir.join(&png),
        &format!("{} / {}", scenario.name, run.variant),
        trace,
        cfg.plant.geometry.wheel_radius_m,
        &marks,
    )?;
    files.push(png);
    if cfg.drives_in_the_plane() {
        let png = format!("{}-top.png", run.variant);
        let course = cfg.course.as_ref().map(|c| c.outline());
        let note = match (metrics.path_rms_error_m, metrics.path_max_error_m) {
            (Some(rms), Some(max)) => Some(format!(
                "path error: rms {:.0} mm, max {:.0} mm",
                rms * 1e3,
                max * 1e3
            )),
            _ => None,
        };
        // (the ground was built for the run already: this cannot fail)
        let terrain = cfg.validate().map(|g| g.footprints()).unwrap_or_default();
        plots::top_down_plot(
            &dir.join(&png),
            &format!("{} / {} from above", scenario.name, run.variant),
            &terrain,
            course.as_deref(),
            trace,
            note.as_deref(),
        )?;
        files.push(png);
    }
    Ok(())
}

/// What running a whole scenario gave.
#[derive(Debug)]
pub struct ScenarioOutput {
    /// One per variant run.
    pub results: Vec<RunResult>,
    /// Whether the overlay plot was written (more than one variant).
    pub overlay: bool,
    /// Whether it was interrupted before every variant ran.
    pub interrupted: bool,
}

/// Runs every variant of a scenario into `dir` as `base` says (each with a progress bar made
/// by `progress(label)`), then writes `overlay.png` and `summary.json`. An error from a run is
/// returned as it happens; nothing already written is lost.
pub fn run_scenario(
    scenario: &Scenario,
    dir: &Path,
    base: &RunOptions,
    progress: &dyn Fn(&str) -> ProgressBar,
) -> Result<ScenarioOutput> {
    let interrupted = base.interrupted.clone();
    let mut results = Vec::new();
    let mut traces = Vec::new();
    for run in &scenario.runs {
        let opts = RunOptions {
            out_dir: Some(dir.to_path_buf()),
            progress: progress(&format!("{}/{}", scenario.name, run.variant)),
            ..base.clone()
        };
        let out = run_variant(scenario, run, &opts)?;
        results.push(out.result);
        traces.push((run.variant.clone(), out.trace));
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
    }
    let overlay: Vec<(String, &[TraceRow])> = traces
        .iter()
        .map(|(n, t)| (n.clone(), t.as_slice()))
        .collect();
    if overlay.len() > 1 {
        plots::overlay_plot(&dir.join("overlay.png"), &scenario.name, &overlay)?;
    }
    let summary = Summary {
        scenario: scenario.name.clone(),
        wlv_version: env!("CARGO_PKG_VERSION"),
        overrides: scenario.overrides.clone(),
        resolved: scenario
            .runs
            .iter()
            .filter(|r| results.iter().any(|res| res.variant == r.variant))
            .map(|r| ResolvedRun {
                variant: r.variant.clone(),
                config: r.config.clone(),
            })
            .collect(),
        runs: results.clone(),
    };
    output::write_atomic(
        &dir.join("summary.json"),
        &serde_json::to_vec_pretty(&summary)?,
    )?;
    Ok(ScenarioOutput {
        results,
        overlay: overlay.len() > 1,
        interrupted: interrupted.load(Ordering::Relaxed),
    })
}

/// The summary table printed after a run: attitude, torques and the run's health (lift-offs,
/// time with a motor at its peak and over its continuous rating).
pub fn table(results: &[RunResult]) -> String {
    let mut s = format!(
        "{:<22} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>7} {:>6}\n",
        "variant",
        "outcome",
        "|pitch|",
        "|roll|",
        "rise",
        "hip",
        "knee",
        "wheel",
        "lift",
        "peak",
        "cont",
        "RTF"
    );
    s += &format!(
        "{:<22} {:>9} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>6} {:>7} {:>7} {:>6}\n",
        "", "", "max deg", "max deg", "mm", "N m", "N m", "N m", "offs", "s", "s", ""
    );
    for r in results {
        let m = &r.metrics;
        s += &format!(
            "{:<22} {:>9} {:>9.3} {:>9.3} {:>8.1} {:>8.1} {:>8.1} {:>8.1} {:>6} {:>7.2} {:>7.2} {:>6.1}\n",
            r.variant,
            if r.health.judged && !r.health.healthy {
                "unhealthy"
            } else {
                r.outcome
            },
            m.max_abs_pitch_deg,
            m.max_abs_roll_deg,
            m.height_rise_m * 1000.0,
            m.peak_hip_torque_nm,
            m.peak_knee_torque_nm,
            m.peak_wheel_torque_nm,
            m.liftoffs,
            m.time_at_peak_torque_s,
            m.time_over_continuous_torque_s,
            m.real_time_factor
        );
        if !m.terrain_crossed && r.failure.is_none() {
            s += "    warning: the run ended before every wheel left the terrain: lengthen duration_s\n";
        }
        if let Some(f) = &r.failure {
            s += &format!(
                "    failed at {:.2} s: {f}\n",
                r.failure_time_s.unwrap_or(0.0)
            );
        }
        if let (Some(rms), Some(max)) = (m.path_rms_error_m, m.path_max_error_m) {
            let finished = m.course_time_s.map_or("not finished".to_string(), |t| {
                format!("finished at {t:.1} s")
            });
            s += &format!(
                "    course: path error rms {rms:.3} m, max {max:.3} m, {finished}, mean speed {:.2} m/s\n",
                m.mean_speed_mps
            );
        }
        if !r.ground_truth_read.is_empty() {
            s += &format!(
                "    reads the simulation's truth: {} (what a robot would estimate)\n",
                r.ground_truth_read.join(", ")
            );
        }
        if let Some(p) = &r.pil {
            s += &format!(
                "    processor in the loop: {} steps on the Cortex-M4F (QEMU), {:.0} instructions a \
                 step (max {}), {:.1} % of a period at 168 MHz; lockstep at {:.0} steps/s\n",
                p.steps,
                p.mean_instructions,
                p.max_instructions,
                100.0 * p.load_at_168_mhz,
                p.lockstep_steps_per_s
            );
        }
        for f in &r.health.findings {
            s += &format!("    unhealthy ({}): {}\n", f.rule, f.reason);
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
