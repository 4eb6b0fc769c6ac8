//! Sweeps: a grid or a seeded random sample over any scenario fields, run in parallel,
//! one CSV row of metrics per run, plots of each metric against each swept field; shards for
//! cluster array jobs and a merge to join them.

use crate::experiment::run::{progress, run_variant, RunOptions, RunResult};
use crate::record::plots;
use crate::scenario::{self, Run, Scenario};
use crate::{output, Error};
use anyhow::{anyhow, bail, Context, Result};
use rayon::prelude::*;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::Arc;

/// A sweep file.
#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
pub struct SweepFile {
    /// What it asks.
    #[serde(default)]
    description: String,
    /// The scenario: a path relative to the sweep file, or a bundled name.
    scenario: String,
    /// Variants to run (default: all of the scenario's).
    #[serde(default)]
    variants: Vec<String>,
    /// Fixed overrides, `field = value`.
    #[serde(default)]
    set: BTreeMap<String, toml::Value>,
    /// Every combination of these values.
    #[serde(default)]
    grid: BTreeMap<String, Vec<toml::Value>>,
    /// Or a seeded uniform sample.
    random: Option<RandomSample>,
    /// Or explicit points, each a table `field = value` (every point the same fields): for
    /// fields that must change together.
    #[serde(default)]
    points: Vec<BTreeMap<String, toml::Value>>,
}

#[derive(Deserialize, Debug)]
#[serde(deny_unknown_fields)]
struct RandomSample {
    samples: usize,
    #[serde(default)]
    seed: u64,
    /// `field = [low, high]`.
    ranges: BTreeMap<String, [f64; 2]>,
}

/// One point of the sweep.
#[derive(Clone, Debug)]
pub struct Point {
    /// Its index in the whole sweep.
    pub index: usize,
    /// The swept fields' values.
    pub values: Vec<(String, toml::Value)>,
}

fn points(f: &SweepFile) -> Result<Vec<Point>> {
    let mut out = Vec::new();
    if !f.points.is_empty() {
        if f.random.is_some() || !f.grid.is_empty() {
            bail!("give one of [grid], [random] or [[points]]");
        }
        let keys: Vec<&String> = f.points[0].keys().collect();
        for (index, p) in f.points.iter().enumerate() {
            if p.keys().collect::<Vec<_>>() != keys {
                bail!("point {index} does not set the same fields as point 0");
            }
            let values = p.iter().map(|(k, v)| (k.clone(), v.clone())).collect();
            out.push(Point { index, values });
        }
        return Ok(out);
    }
    match (&f.random, f.grid.is_empty()) {
        (Some(_), false) => bail!("give either [grid] or [random], not both"),
        (None, true) => bail!("nothing to sweep: add a [grid] or a [random] table"),
        (None, false) => {
            let fields: Vec<(&String, &Vec<toml::Value>)> = f.grid.iter().collect();
            if let Some((k, _)) = fields.iter().find(|(_, v)| v.is_empty()) {
                bail!("grid field `{k}` has no values");
            }
            let total: usize = fields.iter().map(|(_, v)| v.len()).product();
            for index in 0..total {
                let mut rest = index;
                let mut values = Vec::new();
                // the last field varies fastest
                for (k, v) in fields.iter().rev() {
                    values.push(((*k).clone(), v[rest % v.len()].clone()));
                    rest /= v.len();
                }
                values.reverse();
                out.push(Point { index, values });
            }
        }
        (Some(r), true) => {
            let mut rng = wlv_sim::SplitMix64::new(r.seed);
            for index in 0..r.samples {
                let values = r
                    .ranges
                    .iter()
                    .map(|(k, [lo, hi])| (k.clone(), toml::Value::Float(rng.uniform(*lo, *hi))))
                    .collect();
                out.push(Point { index, values });
            }
        }
    }
    Ok(out)
}

/// `K/N` of `--shard`: the K-th of N slices (K = 1..N).
pub fn parse_shard(s: &str) -> Result<(usize, usize)> {
    let (k, n) = s
        .split_once('/')
        .ok_or_else(|| anyhow!("--shard {s}: expected K/N, e.g. 3/8"))?;
    let (k, n): (usize, usize) = (k.trim().parse()?, n.trim().parse()?);
    if n == 0 || k == 0 || k > n {
        bail!("--shard {s}: K must be 1..N");
    }
    Ok((k, n))
}

/// Metrics plotted against each swept field.
pub const PLOTTED: [&str; 6] = [
    "max_abs_pitch_deg",
    "max_abs_roll_deg",
    "height_rise_m",
    "peak_hip_torque_nm",
    "peak_knee_torque_nm",
    "mean_speed_mps",
];

fn load_sweep(
    path: &Path,
    text: &str,
    base: Option<(&Path, &str)>,
) -> Result<(SweepFile, Scenario, PathBuf), Error> {
    let file: SweepFile =
        toml::from_str(text).map_err(|e| Error::input(anyhow!("{}: {e}", path.display())))?;
    if let Some((p, t)) = base {
        let s = scenario::from_text(p, t.to_string(), &[], None).map_err(Error::input)?;
        return Ok((file, s, p.to_path_buf()));
    }
    let scenario_path = {
        let p = path.parent().unwrap_or(Path::new(".")).join(&file.scenario);
        if p.exists() {
            p
        } else {
            PathBuf::from(&file.scenario)
        }
    };
    let base = scenario::load(&scenario_path, &[], None).map_err(Error::input)?;
    Ok((file, base, scenario_path))
}

/// What a sweep produced.
pub struct SweepOutcome {
    /// The sweep's name (its file stem).
    pub stem: String,
    /// Its description.
    pub description: String,
    /// The swept fields, in column order.
    pub fields: Vec<String>,
    /// Per run: the point, the variant, the result, in run order.
    pub rows: Vec<(Point, String, RunResult)>,
    /// Wall-clock time, s.
    pub wall_s: f64,
    /// Threads used.
    pub threads: usize,
    /// The CSV written.
    pub csv_path: PathBuf,
    /// Plot files written (names in the output directory).
    pub plots: Vec<String>,
}

/// One run of a sweep: its point, the point's scenario and the variant's run.
type Job = (Point, Scenario, Run);

/// One finished run: its point, its variant, its result.
type Row = (Point, String, RunResult);

/// Every run of the points of this shard, each point loaded and validated before anything runs.
fn plan(
    file: &SweepFile,
    base: &Scenario,
    scenario_path: &Path,
    points: &[Point],
    shard: Option<(usize, usize)>,
) -> Result<Vec<Job>, Error> {
    let fixed: Vec<String> = file.set.iter().map(|(k, v)| format!("{k}={v}")).collect();
    // every variant asked for must exist: a misspelt one would silently run nothing
    let names: Vec<&str> = base.runs.iter().map(|r| r.variant.as_str()).collect();
    let unknown: Vec<&String> = file
        .variants
        .iter()
        .filter(|v| !names.contains(&v.as_str()))
        .collect();
    if !unknown.is_empty() {
        return Err(Error::input(anyhow!(
            "`variants`: {} not in {} (its variants: {})",
            unknown
                .iter()
                .map(|v| format!("`{v}`"))
                .collect::<Vec<_>>()
                .join(", "),
            scenario_path.display(),
            names.join(", ")
        )));
    }
    let mut jobs = Vec::new();
    for p in points
        .iter()
        .filter(|p| shard.is_none_or(|(k, n)| p.index % n == k - 1))
    {
        let mut sets = fixed.clone();
        sets.extend(p.values.iter().map(|(k, v)| format!("{k}={v}")));
        let s =
            scenario::from_text(scenario_path, base.text.clone(), &sets, None).map_err(|e| {
                Error::input(anyhow!("sweep point {} ({}): {e}", p.index, sets.join(" ")))
            })?;
        for r in s
            .runs
            .iter()
            .filter(|r| file.variants.is_empty() || file.variants.contains(&r.variant))
        {
            jobs.push((p.clone(), s.clone(), r.clone()));
        }
    }
    if jobs.is_empty() {
        return Err(Error::input(anyhow!("no runs: check `variants`")));
    }
    Ok(jobs)
}

/// The jobs on `pool`, with one progress bar over them all; the rows in run order.
fn run_jobs(
    jobs: &[Job],
    pool: &rayon::ThreadPool,
    quiet: bool,
    label: &str,
) -> Result<Vec<Row>, Error> {
    let interrupted = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupted.clone();
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let bar = progress(quiet, label);
    bar.set_length(jobs.len() as u64);
    let done = AtomicUsize::new(0);
    let results: Vec<Result<Row>> = pool.install(|| {
        jobs.par_iter()
            .map(|(p, s, r)| {
                let opts = RunOptions {
                    interrupted: interrupted.clone(),
                    ..RunOptions::default()
                };
                let res = run_variant(s, r, &opts)?.result;
                let n = done.fetch_add(1, Ordering::Relaxed) + 1;
                bar.set_position(n as u64);
                Ok((p.clone(), r.variant.clone(), res))
            })
            .collect()
    });
    bar.finish_and_clear();
    let mut rows = Vec::new();
    for r in results {
        rows.push(r.map_err(Error::run)?);
    }
    rows.sort_by_key(|(p, v, _)| (p.index, v.clone()));
    Ok(rows)
}

/// `runs.csv`: a row per run, the swept fields, the outcome and every metric.
fn write_csv(path: &Path, fields: &[String], rows: &[Row]) -> Result<(), Error> {
    let metric_names: Vec<String> = rows
        .first()
        .and_then(|(_, _, r)| serde_json::to_value(&r.metrics).ok())
        .and_then(|v| v.as_object().map(|m| m.keys().cloned().collect()))
        .unwrap_or_default();
    let mut w = csv::Writer::from_writer(Vec::new());
    let mut header = vec!["run".to_string(), "variant".into()];
    header.extend(fields.iter().cloned());
    header.extend(["outcome".to_string(), "failure".into()]);
    header.extend(metric_names.iter().cloned());
    w.write_record(&header).map_err(Error::run)?;
    for (p, v, r) in rows {
        let mut rec = vec![p.index.to_string(), v.clone()];
        rec.extend(p.values.iter().map(|(_, x)| match x {
            toml::Value::String(s) => s.clone(),
            other => other.to_string(),
        }));
        rec.push(r.outcome.to_string());
        rec.push(r.failure.clone().unwrap_or_default());
        let m = serde_json::to_value(&r.metrics).unwrap_or_default();
        rec.extend(metric_names.iter().map(|k| m[k].to_string()));
        w.write_record(&rec).map_err(Error::run)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| Error::run(anyhow!("csv: {e}")))?;
    output::write_atomic(path, &bytes).map_err(Error::run)
}

/// Each metric against each numeric field, one colour per variant; the files written.
fn write_plots(
    dir: &Path,
    stem: &str,
    fields: &[String],
    rows: &[Row],
    plotted: &[&str],
) -> Result<Vec<String>, Error> {
    let mut plots = Vec::new();
    for (fi, field) in fields.iter().enumerate() {
        for &metric in plotted {
            let mut by_variant: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
            for (p, v, r) in rows {
                let x = match &p.values[fi].1 {
                    toml::Value::Float(f) => *f,
                    toml::Value::Integer(i) => *i as f64,
                    _ => continue,
                };
                let m = serde_json::to_value(&r.metrics).unwrap_or_default();
                if let Some(y) = m[metric].as_f64() {
                    let label = if r.outcome == "failed" {
                        format!("{v} (failed)")
                    } else {
                        v.clone()
                    };
                    by_variant.entry(label).or_default().push((x, y));
                }
            }
            if by_variant.is_empty() {
                continue;
            }
            let series: Vec<(String, Vec<(f64, f64)>)> = by_variant.into_iter().collect();
            let name = format!("{metric}_vs_{}.png", field.replace('.', "-"));
            plots::scatter(
                &dir.join(&name),
                &format!("{stem}: {metric}"),
                field,
                metric,
                &series,
            )
            .map_err(Error::run)?;
            plots.push(name);
        }
    }
    Ok(plots)
}

/// Runs a sweep given as text (`path` names it and anchors its relative scenario path) into
/// `dir`: every point validated first, then the runs in parallel, then the CSV and the plots.
pub fn execute(
    path: &Path,
    text: &str,
    dir: &Path,
    threads: Option<usize>,
    shard: Option<(usize, usize)>,
    quiet: bool,
    plotted: &[&str],
) -> Result<SweepOutcome, Error> {
    execute_on(path, text, None, dir, threads, shard, quiet, plotted)
}

/// [`execute`] with `base` (a path for its messages, and its text) in place of the scenario the
/// sweep names.
#[allow(clippy::too_many_arguments)]
pub fn execute_on(
    path: &Path,
    text: &str,
    base: Option<(&Path, &str)>,
    dir: &Path,
    threads: Option<usize>,
    shard: Option<(usize, usize)>,
    quiet: bool,
    plotted: &[&str],
) -> Result<SweepOutcome, Error> {
    let (file, base, scenario_path) = load_sweep(path, text, base)?;
    let all = points(&file).map_err(|e| Error::input(anyhow!("{}: {e}", path.display())))?;
    let jobs = plan(&file, &base, &scenario_path, &all, shard)?;
    let stem = path
        .file_stem()
        .map_or("sweep".into(), |s| s.to_string_lossy().into_owned());
    std::fs::create_dir_all(dir)
        .with_context(|| format!("cannot create {}", dir.display()))
        .map_err(Error::input)?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.unwrap_or(0))
        .build()
        .map_err(|e| Error::input(anyhow!("--jobs: {e}")))?;
    let started = std::time::Instant::now();
    let rows = run_jobs(&jobs, &pool, quiet, &stem)?;
    let wall = started.elapsed().as_secs_f64();
    let fields: Vec<String> = all
        .first()
        .map(|p| p.values.iter().map(|(k, _)| k.clone()).collect())
        .unwrap_or_default();
    let csv_name = match shard {
        Some((k, n)) => format!("runs-shard-{k}-of-{n}.csv"),
        None => "runs.csv".into(),
    };
    let csv_path = dir.join(&csv_name);
    write_csv(&csv_path, &fields, &rows)?;
    let plots = write_plots(dir, &stem, &fields, &rows, plotted)?;
    Ok(SweepOutcome {
        stem,
        description: file.description.clone(),
        fields,
        rows,
        wall_s: wall,
        threads: pool.current_num_threads(),
        csv_path,
        plots,
    })
}

/// Joins the CSVs of a sharded sweep into `out`: the same header in every shard, rows sorted
/// by run, no run twice. Returns the number of rows.
pub fn merge_shards(inputs: &[PathBuf], out: &Path) -> Result<usize> {
    let mut header: Option<csv::StringRecord> = None;
    let mut rows: Vec<(usize, String, csv::StringRecord)> = Vec::new();
    for input in inputs {
        let mut r = csv::Reader::from_path(input)
            .with_context(|| format!("cannot read {}", input.display()))?;
        let h = r.headers()?.clone();
        match &header {
            None => header = Some(h),
            Some(first) if *first != h => bail!(
                "{}: its columns differ from the first shard's",
                input.display()
            ),
            _ => {}
        }
        for rec in r.records() {
            let rec = rec?;
            let run: usize = rec
                .get(0)
                .unwrap_or("")
                .parse()
                .with_context(|| format!("{}: bad run index", input.display()))?;
            let variant = rec.get(1).unwrap_or("").to_string();
            rows.push((run, variant, rec));
        }
    }
    rows.sort_by(|a, b| (a.0, &a.1).cmp(&(b.0, &b.1)));
    for w in rows.windows(2) {
        if w[0].0 == w[1].0 && w[0].1 == w[1].1 {
            bail!("run {} ({}) is in two shards", w[0].0, w[0].1);
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    if let Some(h) = &header {
        w.write_record(h)?;
    }
    for (_, _, rec) in &rows {
        w.write_record(rec)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow!("csv: {e}"))?;
    output::write_atomic(out, &bytes)?;
    Ok(rows.len())
}
