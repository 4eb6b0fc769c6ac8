//! `wlv faults`: a matrix of faults and disturbances x controllers under the supervisor, each
//! cell an outcome (survived, safe stop, fell), written as `REPORT.md` and `results.json`: by
//! default on terrain 2 at 1.0 m/s with the thesis's vehicle (docs/faults), or on a scenario of
//! one's own, its robot, terrain and speed, the pushes and payloads scaled to its weight.

use crate::experiment::run::{progress, run_variant, RunOptions, RunOutput, RunResult};
use crate::record::{plots, TraceRow};
use crate::scenario;
use crate::{output, Error};
use anyhow::anyhow;
use indicatif::ProgressBar;
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// What to run and where.
#[derive(Clone, Debug, Default)]
pub struct FaultsOptions {
    /// Output directory.
    pub out: PathBuf,
    /// The scenario (a file or a bundled name); `None`: terrain 2 at 1.0 m/s, the thesis's
    /// vehicle.
    pub scenario: Option<PathBuf>,
    /// Its variants to run (empty: `attitude-tuned` and `skyhook-robust` for terrain 2, every
    /// variant of another scenario).
    pub variants: Vec<String>,
    /// Parallel runs; `None`: all cores.
    pub jobs: Option<usize>,
    /// No progress bar.
    pub quiet: bool,
}

/// The faults: id, what, the `[[event]]` as an inline table (empty: none). All at 6 s (on
/// terrain 2 the vehicle is then 1 m onto the waves). `PUSH` is the push's force (300 N on
/// the thesis's vehicle, in proportion to the weight on another), `PAYLOAD` the payload's mass
/// (a third of the body's: 20 kg on the thesis's).
pub const FAULTS: [(&str, &str, &str); 12] = [
    ("none", "no fault", ""),
    (
        "push-side",
        "PUSH N sideways for 0.2 s",
        "{t_s=6.0, kind=\"push\", force_n=[0.0, PUSH, 0.0], duration_s=0.2}",
    ),
    (
        "push-back",
        "PUSH N backwards for 0.2 s, 0.1 m above the centre of mass",
        "{t_s=6.0, kind=\"push\", force_n=[-PUSH, 0.0, 0.0], point_m=[0.0, 0.0, 0.1], duration_s=0.2}",
    ),
    (
        "knee-limp",
        "FL knee limp (to the end)",
        "{t_s=6.0, kind=\"motor\", joint=\"FL.knee\", fault=\"limp\"}",
    ),
    (
        "hip-stuck",
        "RR hip stuck (to the end)",
        "{t_s=6.0, kind=\"motor\", joint=\"RR.hip\", fault=\"stuck\"}",
    ),
    (
        "knee-derate",
        "FR knee derated to 30 % (to the end)",
        "{t_s=6.0, kind=\"motor\", joint=\"FR.knee\", fault=\"derate\", factor=0.3}",
    ),
    (
        "encoder-loss",
        "FL knee encoder lost for 50 ms",
        "{t_s=6.0, kind=\"motor\", joint=\"FL.knee\", fault=\"encoder-loss\", duration_s=0.05}",
    ),
    (
        "imu-freeze-short",
        "IMU frozen for 50 ms",
        "{t_s=6.0, kind=\"imu\", fault=\"freeze\", duration_s=0.05}",
    ),
    (
        "imu-freeze-long",
        "IMU frozen for 1 s",
        "{t_s=6.0, kind=\"imu\", fault=\"freeze\", duration_s=1.0}",
    ),
    (
        "imu-dropout",
        "IMU readings NaN for 50 ms",
        "{t_s=6.0, kind=\"imu\", fault=\"dropout\", duration_s=0.05}",
    ),
    (
        "gyro-saturate",
        "gyro clipped at 5 deg/s for 2 s",
        "{t_s=6.0, kind=\"imu\", fault=\"saturate\", gyro_limit_deg_s=5.0, duration_s=2.0}",
    ),
    (
        "payload",
        "PAYLOAD kg put on the body 0.2 m ahead of the centre of mass",
        "{t_s=6.0, kind=\"payload\", mass_kg=PAYLOAD, point_m=[0.2, 0.0, 0.1]}",
    ),
];

/// The controllers of the default matrix (variants of terrain-2).
pub const VARIANTS: [&str; 2] = ["attitude-tuned", "skyhook-robust"];

/// The push of the matrix on the thesis's vehicle, N, and the weight it is in proportion to.
const PUSH_N: f64 = 300.0;

/// Under the supervisor (its stand-up from standing is a 2 s pause: the wheels start at 2 s),
/// for any scenario.
const SUPERVISED: [&str; 2] = [
    "supervisor={requests=[[0.0, \"stand-up\"]]}",
    "metrics.from_s=2.0",
];

/// terrain 2 at 1.0 m/s, the waves 3 m out, under the supervisor.
const BASE: [&str; 5] = [
    "setpoint.wheel_speed_deg_s=573",
    "terrain.start_x_m=3.0",
    "duration_s=16",
    "supervisor={requests=[[0.0, \"stand-up\"]]}",
    "metrics.from_s=2.0",
];

/// How a cell ended.
#[derive(Serialize, Debug, Clone, Copy, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum Verdict {
    /// Completed, no supervisor fault, |roll| and |pitch| within 5 deg.
    Survived,
    /// The supervisor stopped the vehicle, it did not tip over, and the body and links met the
    /// ground with less than twice the vehicle's weight.
    SafeStop,
    /// Neither.
    Fell,
}

impl Verdict {
    fn name(self) -> &'static str {
        match self {
            Verdict::Survived => "survived",
            Verdict::SafeStop => "safe stop",
            Verdict::Fell => "fell",
        }
    }
}

/// One cell.
#[derive(Serialize, Debug, Clone)]
pub struct Cell {
    /// The fault's id.
    pub fault: &'static str,
    /// The controller.
    pub variant: String,
    /// The outcome.
    pub verdict: Verdict,
    /// Why the supervisor stopped it, and when, s.
    pub stopped: Option<(String, f64)>,
    /// The run as summary.json has it.
    pub run: RunResult,
}

/// The largest push of 0.2 s survived in one direction, found by bisection.
#[derive(Serialize, Debug, Clone)]
pub struct PushLimit {
    /// The controller.
    pub variant: String,
    /// Which way: `left`, `forward`, `backward`.
    pub direction: &'static str,
    /// The largest force survived, N.
    pub survived_n: f64,
    /// The smallest force tried that was not, N (`PUSH_MAX_N` if none failed).
    pub failed_n: f64,
}

/// The largest payload put on the body while driving that a controller holds, found by
/// bisection.
#[derive(Serialize, Debug, Clone)]
pub struct PayloadLimit {
    /// The controller.
    pub variant: String,
    /// The largest mass survived, kg.
    pub survived_kg: f64,
    /// The smallest mass tried that was not, kg (`PAYLOAD_MAX_KG` if none failed).
    pub failed_kg: f64,
}

/// What `wlv faults` found.
#[derive(Serialize, Debug, Clone)]
pub struct FaultsReport {
    /// The scenario it ran on.
    #[serde(skip)]
    pub scenario: String,
    /// The matrix.
    pub cells: Vec<Cell>,
    /// The largest pushes survived.
    pub pushes: Vec<PushLimit>,
    /// The largest payloads held.
    pub payloads: Vec<PayloadLimit>,
}

/// The push directions: name and unit force in the world.
const DIRECTIONS: [(&str, [f64; 3]); 3] = [
    ("left", [0.0, 1.0, 0.0]),
    ("forward", [1.0, 0.0, 0.0]),
    ("backward", [-1.0, 0.0, 0.0]),
];
/// The push bisection's range on the thesis's vehicle (in proportion to the weight on
/// another), N, and its steps (1500 / 2^6: 23 N).
const PUSH_MAX_N: f64 = 1500.0;
const PUSH_STEPS: usize = 6;

/// The payload bisection's steps (over twice the body's mass: on the thesis's vehicle 120 /
/// 2^6, 1.9 kg); where it is put on the body (as the matrix's payload: 0.2 m ahead of the
/// centre of mass, 0.1 m up).
const PAYLOAD_STEPS: usize = 6;
const PAYLOAD_POINT: &str = "[0.2, 0.0, 0.1]";

/// What the matrix runs on: a scenario's text, its variants, the settings put over it, and
/// its vehicle's weight and body mass (what the pushes and payloads scale with).
#[derive(Clone, Debug)]
pub struct Subject {
    /// The scenario's path (for its messages) and text.
    path: PathBuf,
    text: String,
    /// Its name.
    pub name: String,
    /// The controllers run.
    pub variants: Vec<String>,
    /// The `--set`s over it.
    sets: Vec<String>,
    /// The vehicle's weight, N.
    pub weight_n: f64,
    /// Its body's mass, kg.
    pub body_mass_kg: f64,
    /// Whether it is the default: terrain 2 at 1.0 m/s, the thesis's vehicle.
    pub thesis: bool,
}

impl Subject {
    /// The default matrix's, or `scenario`'s with `variants` (empty: all of them).
    pub fn new(scenario: Option<&Path>, variants: &[String]) -> Result<Self, Error> {
        let thesis = scenario.is_none();
        let path = scenario.map_or_else(|| PathBuf::from("terrain-2"), Path::to_path_buf);
        let (path, text) = scenario::read_named(&path).map_err(Error::input)?;
        let s = scenario::from_text(&path, text.clone(), &[], None).map_err(Error::input)?;
        let variants: Vec<String> = if !variants.is_empty() {
            variants.to_vec()
        } else if thesis {
            VARIANTS.iter().map(|v| v.to_string()).collect()
        } else {
            s.runs.iter().map(|r| r.variant.clone()).collect()
        };
        for v in &variants {
            if !s.runs.iter().any(|r| &r.variant == v) {
                let known: Vec<&str> = s.runs.iter().map(|r| r.variant.as_str()).collect();
                return Err(Error::input(anyhow!(
                    "{}: field `--variant`: no variant `{v}` (it has {})",
                    path.display(),
                    known.join(", ")
                )));
            }
        }
        let plant = &s.runs[0].config.plant;
        let duration = s.runs[0].config.duration_s;
        let mut sets: Vec<String> = if thesis {
            BASE.iter().map(|s| s.to_string()).collect()
        } else {
            SUPERVISED.iter().map(|s| s.to_string()).collect()
        };
        if !thesis && duration < 16.0 {
            // the faults come at 6 s: 10 s to see what they did
            sets.push("duration_s=16".into());
        }
        Ok(Self {
            name: s.name.clone(),
            path,
            text,
            variants,
            sets,
            weight_n: plant.total_mass_kg() * 9.80665,
            body_mass_kg: plant.body_mass_kg,
            thesis,
        })
    }

    /// The weight over the thesis's vehicle's: what the pushes scale with (1 for it).
    fn push_scale(&self) -> f64 {
        self.weight_n / (wlv_sim::Plant::default().total_mass_kg() * 9.80665)
    }

    /// A fault's event with its push and payload for this vehicle.
    fn fault(&self, event: &str) -> String {
        let push = PUSH_N * self.push_scale();
        event
            .replace("PUSH", &format!("{push:.1}"))
            .replace("PAYLOAD", &format!("{:.1}", self.body_mass_kg / 3.0))
    }

    /// A fault's description with its push and payload for this vehicle, in whole units where
    /// they are whole.
    fn describe(&self, what: &str) -> String {
        let whole = |v: f64| {
            if (v - v.round()).abs() < 0.05 {
                format!("{v:.0}")
            } else {
                format!("{v:.1}")
            }
        };
        what.replace("PUSH", &whole(PUSH_N * self.push_scale()))
            .replace("PAYLOAD", &whole(self.body_mass_kg / 3.0))
    }

    /// The push bisection's range, N.
    fn push_max_n(&self) -> f64 {
        PUSH_MAX_N * self.push_scale()
    }

    /// The payload bisection's range, kg: twice the body's mass (120 kg on the thesis's).
    fn payload_max_kg(&self) -> f64 {
        2.0 * self.body_mass_kg
    }
}

/// The verdict of a run of a vehicle of `weight_n`.
pub fn verdict(r: &RunResult, weight_n: f64) -> (Verdict, Option<(String, f64)>) {
    let stop = r.supervisor.as_ref().and_then(|changes| {
        changes
            .iter()
            .find(|c| c.state == "fault" || c.state == "damping")
            .map(|c| (c.fault.clone().unwrap_or_else(|| c.state.into()), c.t_s))
    });
    let m = &r.metrics;
    let level = m.max_abs_roll_deg <= 5.0 && m.max_abs_pitch_deg <= 5.0;
    let v = if r.outcome == "completed" && stop.is_none() && level {
        Verdict::Survived
    } else if r.outcome == "completed"
        && stop.is_some()
        && r.peak_body_ground_force_n < 2.0 * weight_n
    {
        Verdict::SafeStop
    } else {
        Verdict::Fell
    };
    (v, stop)
}

/// One run of the subject's `variant` with its settings and `event` (an inline table, or
/// empty): its summary and trace.
fn run_one(subject: &Subject, variant: &str, event: &str) -> Result<RunOutput, Error> {
    let mut sets = subject.sets.clone();
    if !event.is_empty() {
        sets.push(format!("event=[{event}]"));
    }
    let s = scenario::from_text(&subject.path, subject.text.clone(), &sets, Some(variant))
        .map_err(Error::input)?;
    let run = s
        .runs
        .first()
        .ok_or_else(|| Error::input(anyhow!("no variant {variant}")))?;
    run_variant(&s, run, &RunOptions::default()).map_err(Error::run)
}

/// The largest 0.2 s push survived, by bisection over 0 .. the push range.
fn largest_push(
    subject: &Subject,
    variant: &str,
    (direction, unit): (&'static str, [f64; 3]),
) -> Result<PushLimit, Error> {
    let (lo, hi) = bisect(subject, variant, subject.push_max_n(), PUSH_STEPS, |f| {
        let [x, y, z] = unit.map(|u| u * f);
        format!("{{t_s=6.0, kind=\"push\", force_n=[{x:.1}, {y:.1}, {z:.1}], duration_s=0.2}}")
    })?;
    Ok(PushLimit {
        variant: variant.to_string(),
        direction,
        survived_n: lo,
        failed_n: hi,
    })
}

/// Bisection over `0 .. max` in `steps` halvings of the largest value whose event (made by
/// `event`) the variant survives: (survived, the smallest value tried that was not).
fn bisect(
    subject: &Subject,
    variant: &str,
    max: f64,
    steps: usize,
    event: impl Fn(f64) -> String,
) -> Result<(f64, f64), Error> {
    let (mut lo, mut hi) = (0.0, max);
    for _ in 0..steps {
        let x = (lo + hi) / 2.0;
        let r = run_one(subject, variant, &event(x))?.result;
        if verdict(&r, subject.weight_n).0 == Verdict::Survived {
            lo = x;
        } else {
            hi = x;
        }
    }
    Ok((lo, hi))
}

/// The largest payload held, by bisection over 0 .. the payload range, put on at 6 s.
fn largest_payload(subject: &Subject, variant: &str) -> Result<PayloadLimit, Error> {
    let max = subject.payload_max_kg();
    let (survived_kg, failed_kg) = bisect(subject, variant, max, PAYLOAD_STEPS, |m| {
        format!("{{t_s=6.0, kind=\"payload\", mass_kg={m:.3}, point_m={PAYLOAD_POINT}}}")
    })?;
    Ok(PayloadLimit {
        variant: variant.to_string(),
        survived_kg,
        failed_kg,
    })
}

/// One run of the matrix: fault, controller, the fault's event.
type Job = (&'static str, String, String);

/// Runs the matrix and the push limits, writes the report; returns what it found.
pub fn run(opts: &FaultsOptions) -> Result<FaultsReport, Error> {
    let subject = Subject::new(opts.scenario.as_deref(), &opts.variants)?;
    let mut jobs: Vec<Job> = Vec::new();
    for (fault, _, event) in FAULTS {
        for variant in &subject.variants {
            jobs.push((fault, variant.clone(), subject.fault(event)));
        }
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.unwrap_or(0))
        .build()
        .map_err(|e| Error::run(anyhow!("{e}")))?;
    let bar = progress(opts.quiet, "faults");
    bar.set_length(jobs.len() as u64);
    let cells = pool.install(|| run_matrix(&subject, &jobs, &bar));
    let (pushes, payloads) = run_limits(&pool, &subject);
    bar.finish_and_clear();
    let pushes: Vec<PushLimit> = pushes.into_iter().collect::<Result<_, _>>()?;
    let payloads: Vec<PayloadLimit> = payloads.into_iter().collect::<Result<_, _>>()?;
    let (mut cells, traces): (Vec<Cell>, Vec<Vec<TraceRow>>) = cells
        .into_iter()
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    // the wall clock's figures change every run: kept out of the committed results
    for c in &mut cells {
        c.run.metrics.wall_time_s = 0.0;
        c.run.metrics.real_time_factor = 0.0;
    }
    let report = FaultsReport {
        scenario: subject.name.clone(),
        cells,
        pushes,
        payloads,
    };
    write_report(opts, &subject, &report, &traces)?;
    Ok(report)
}

/// Every run of the matrix, in parallel: each cell and its trace.
fn run_matrix(
    subject: &Subject,
    jobs: &[Job],
    bar: &ProgressBar,
) -> Vec<Result<(Cell, Vec<TraceRow>), Error>> {
    jobs.par_iter()
        .map(|(fault, variant, event)| {
            let out = run_one(subject, variant, event)?;
            bar.inc(1);
            let (verdict, stopped) = verdict(&out.result, subject.weight_n);
            let cell = Cell {
                fault,
                variant: variant.clone(),
                verdict,
                stopped,
                run: out.result,
            };
            Ok((cell, out.trace))
        })
        .collect()
}

/// The largest push survived (each controller, each direction) and the largest payload held
/// (each controller), each bisection in parallel on `pool`.
#[allow(clippy::type_complexity)]
fn run_limits(
    pool: &rayon::ThreadPool,
    subject: &Subject,
) -> (
    Vec<Result<PushLimit, Error>>,
    Vec<Result<PayloadLimit, Error>>,
) {
    let limits: Vec<(&str, (&'static str, [f64; 3]))> = subject
        .variants
        .iter()
        .flat_map(|v| DIRECTIONS.iter().map(move |d| (v.as_str(), *d)))
        .collect();
    let pushes: Vec<Result<PushLimit, Error>> = pool.install(|| {
        limits
            .par_iter()
            .map(|(v, d)| largest_push(subject, v, *d))
            .collect()
    });
    let payloads: Vec<Result<PayloadLimit, Error>> = pool.install(|| {
        subject
            .variants
            .par_iter()
            .map(|v| largest_payload(subject, v))
            .collect()
    });
    (pushes, payloads)
}

/// Writes one plot a fault, `results.json` and `REPORT.md` into `opts.out`.
fn write_report(
    opts: &FaultsOptions,
    subject: &Subject,
    report: &FaultsReport,
    traces: &[Vec<TraceRow>],
) -> Result<(), Error> {
    std::fs::create_dir_all(&opts.out).map_err(|e| Error::run(anyhow::Error::from(e)))?;
    // one plot a fault: both controllers' pitch, roll and height
    for (fault, what, _) in FAULTS {
        let runs: Vec<(String, &[TraceRow])> = report
            .cells
            .iter()
            .zip(traces)
            .filter(|(c, _)| c.fault == fault)
            .map(|(c, t)| (c.variant.to_string(), t.as_slice()))
            .collect();
        plots::overlay_plot(
            &opts.out.join(format!("{fault}.png")),
            &subject.describe(what),
            &runs,
        )
        .map_err(Error::run)?;
    }
    let json = serde_json::to_vec_pretty(report).map_err(|e| Error::run(anyhow::Error::from(e)))?;
    output::write_atomic(&opts.out.join("results.json"), &json).map_err(Error::run)?;
    output::write_atomic(
        &opts.out.join("REPORT.md"),
        render(subject, report).as_bytes(),
    )
    .map_err(Error::run)
}

/// REPORT.md.
fn render(subject: &Subject, report: &FaultsReport) -> String {
    let mut s = String::new();
    let (command, ground) = if subject.thesis {
        (
            "faults".to_string(),
            "Terrain 2 at 1.0 m/s (the waves 3 m out), under the supervisor \
             (docs/supervisor.md), each fault at 6 s, the vehicle then 1 m onto the waves."
                .to_string(),
        )
    } else {
        (
            format!("faults {}", subject.path.display()),
            format!(
                "Scenario `{}`: its vehicle, terrain and speed, under the supervisor \
                 (docs/supervisor.md), each fault at 6 s; the pushes in proportion to its \
                 weight ({:.0} N), the payload a third of its body's mass.",
                subject.name, subject.weight_n
            ),
        )
    };
    let _ = writeln!(
        s,
        "# Faults and disturbances\n\nGenerated by `cargo run --release -p wlv-cli -- {command}` \
         (wlv {}). {ground} \
         *survived*: completed, no supervisor fault, |roll| and |pitch| within 5 deg (from 2 s); \
         *safe stop*: the supervisor stopped it, it did not tip over, and the body and links met \
         the ground with less than twice the vehicle's weight ({:.0} N); *fell*: neither.\n",
        env!("CARGO_PKG_VERSION"),
        2.0 * subject.weight_n
    );
    write_matrix(&mut s, subject, &report.cells);
    write_limits(&mut s, subject, report);
    let _ = writeln!(
        s,
        "\n## Each fault\n\nEach controller's pitch, roll and centre-of-mass height against \
         time; the fault comes at 6 s."
    );
    for (fault, what, _) in FAULTS {
        let what = subject.describe(what);
        let _ = writeln!(s, "\n### {what}\n\n![{what}]({fault}.png)");
    }
    s
}

/// The matrix as a table: a row a fault, a column a controller.
fn write_matrix(s: &mut String, subject: &Subject, cells: &[Cell]) {
    let _ = write!(s, "| fault |");
    for v in &subject.variants {
        let _ = write!(s, " {v} |");
    }
    let _ = writeln!(s, "\n|---|{}", "---|".repeat(subject.variants.len()));
    for (fault, what, _) in FAULTS {
        let _ = write!(s, "| {} |", subject.describe(what));
        for v in &subject.variants {
            let c = cells.iter().find(|c| c.fault == fault && &c.variant == v);
            let text = match c {
                Some(c) => cell_text(c),
                None => "not run".into(),
            };
            let _ = write!(s, " {text} |");
        }
        let _ = writeln!(s);
    }
}

/// A cell of the matrix: the outcome, the tilt, and why and when it stopped, the ground
/// force and the failure where there are any.
fn cell_text(c: &Cell) -> String {
    let m = &c.run.metrics;
    let mut t = format!(
        "**{}**: roll {:.2}, pitch {:.2} deg",
        c.verdict.name(),
        m.max_abs_roll_deg,
        m.max_abs_pitch_deg
    );
    if let Some((why, at)) = &c.stopped {
        let _ = write!(t, "; stopped at {at:.2} s ({why})");
    }
    if c.run.peak_body_ground_force_n > 0.0 {
        let _ = write!(t, "; ground {:.0} N", c.run.peak_body_ground_force_n);
    }
    if let Some(f) = &c.run.failure {
        let _ = write!(t, "; {f}");
    }
    t
}

/// The tables of the largest push survived and the largest payload held.
fn write_limits(s: &mut String, subject: &Subject, report: &FaultsReport) {
    let _ = writeln!(
        s,
        "\n## The largest push survived\n\nA push of 0.2 s at the centre of mass at 6 s, \
         its force found by bisection over 0 to {:.0} N in {PUSH_STEPS} steps \
         (survived: as above).\n\n| controller | direction | survived | not survived |\n|---|---|---|---|",
        subject.push_max_n()
    );
    for p in &report.pushes {
        let _ = writeln!(
            s,
            "| {} | {} | {:.0} N | {:.0} N |",
            p.variant, p.direction, p.survived_n, p.failed_n
        );
    }
    let _ = writeln!(
        s,
        "\n## The largest payload held\n\nA mass put on the body at 6 s while driving, at \
         {PAYLOAD_POINT} m from the centre of mass (body frame), found by bisection over 0 to \
         {:.0} kg in {PAYLOAD_STEPS} steps (held: survived, as above; the \
         vehicle weighs {:.1} kg).\n\n| controller | held | not held |\n|---|---|---|",
        subject.payload_max_kg(),
        subject.weight_n / 9.80665
    );
    for p in &report.payloads {
        let _ = writeln!(
            s,
            "| {} | {:.1} kg | {:.1} kg |",
            p.variant, p.survived_kg, p.failed_kg
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The default matrix is the thesis's (terrain 2, its two controllers, 300 N, 20 kg); a
    /// scenario of one's own brings its variants, and the pushes and payload scale with its
    /// vehicle; an unknown variant is refused naming those it has.
    #[test]
    fn a_scenario_brings_its_robot_and_its_variants() {
        let thesis = Subject::new(None, &[]).unwrap();
        assert!(thesis.thesis);
        assert_eq!(thesis.variants, VARIANTS);
        assert_eq!(thesis.describe("PUSH N, PAYLOAD kg"), "300 N, 20 kg");
        assert_eq!(thesis.payload_max_kg(), 120.0);
        let own = Subject::new(Some(Path::new("light-robot")), &[]).unwrap();
        assert!(!own.thesis);
        assert_eq!(own.variants, ["skyhook-robust"]);
        let ratio = own.weight_n / thesis.weight_n;
        assert!(ratio > 0.3 && ratio < 0.9, "{ratio}");
        let push: f64 = own
            .fault("PUSH")
            .parse()
            .unwrap_or_else(|e| panic!("{e}: {}", own.fault("PUSH")));
        assert!((push - 300.0 * ratio).abs() < 0.06, "{push}");
        assert_eq!(own.fault("PAYLOAD"), "10.0");
        // its own speed and terrain: only the supervisor's settings and the length put over it
        assert!(
            own.sets.iter().all(|s| !s.contains("wheel_speed")),
            "{:?}",
            own.sets
        );
        assert!(own.sets.iter().any(|s| s.starts_with("supervisor=")));
        let e = Subject::new(Some(Path::new("light-robot")), &["nope".into()]).unwrap_err();
        assert!(format!("{e:#}").contains("skyhook-robust"), "{e:#}");
    }
}
