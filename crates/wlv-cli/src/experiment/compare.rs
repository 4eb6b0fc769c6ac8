//! `wlv compare`: runs of different files or versions side by side, from what they wrote
//! (summary.json and the CSVs): their metrics, where their configurations differ, an overlay.

use crate::record::{plots, TraceRow};
use crate::Error;
use anyhow::{anyhow, Context};
use serde_json::Value;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The metrics compared, in the order printed.
pub const METRICS: [&str; 12] = [
    "max_abs_pitch_deg",
    "max_abs_roll_deg",
    "height_rise_m",
    "peak_hip_torque_nm",
    "peak_knee_torque_nm",
    "peak_wheel_torque_nm",
    "time_at_peak_torque_s",
    "time_over_continuous_torque_s",
    "liftoffs",
    "mean_speed_mps",
    "sim_time_s",
    "real_time_factor",
];

/// One run of one output folder.
#[derive(Debug, Clone)]
pub struct ComparedRun {
    /// `folder/variant`.
    pub label: String,
    /// Its folder.
    pub dir: PathBuf,
    /// Its entry of summary.json's `runs`.
    pub result: Value,
    /// Its configuration as it ran (summary.json's `resolved`), flattened to dotted keys; empty
    /// for a summary written before wlv recorded it.
    pub config: BTreeMap<String, Value>,
}

fn flatten(v: &Value, at: &str, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) => {
            for (k, v) in m {
                let key = if at.is_empty() {
                    k.clone()
                } else {
                    format!("{at}.{k}")
                };
                flatten(v, &key, out);
            }
        }
        _ => {
            out.insert(at.to_string(), v.clone());
        }
    }
}

/// Reads every run of each `path` (a summary.json, or a folder holding one).
pub fn load(paths: &[PathBuf]) -> Result<Vec<ComparedRun>, Error> {
    let mut runs = Vec::new();
    for p in paths {
        let file = if p.is_dir() {
            p.join("summary.json")
        } else {
            p.clone()
        };
        let dir = file.parent().unwrap_or(Path::new(".")).to_path_buf();
        let text = std::fs::read_to_string(&file)
            .with_context(|| format!("cannot read {}", file.display()))
            .map_err(Error::input)?;
        let summary: Value = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a summary.json", file.display()))
            .map_err(Error::input)?;
        let Some(results) = summary["runs"].as_array() else {
            return Err(Error::input(anyhow!(
                "{}: not a summary.json of `wlv run` (no `runs`)",
                file.display()
            )));
        };
        let folder = dir
            .file_name()
            .map_or_else(|| dir.display().to_string(), |n| n.to_string_lossy().into());
        for r in results {
            let variant = r["variant"].as_str().unwrap_or("?").to_string();
            let mut config = BTreeMap::new();
            if let Some(resolved) = summary["resolved"].as_array() {
                if let Some(c) = resolved.iter().find(|c| c["variant"] == r["variant"]) {
                    flatten(&c["config"], "", &mut config);
                }
            }
            runs.push(ComparedRun {
                label: format!("{folder}/{variant}"),
                dir: dir.clone(),
                result: r.clone(),
                config,
            });
        }
    }
    if runs.is_empty() {
        return Err(Error::input(anyhow!("no run to compare")));
    }
    Ok(runs)
}

/// The configuration keys whose values are not the same in every run that recorded its
/// configuration, with each run's value (`None`: the run has no such key).
pub fn config_differences(runs: &[ComparedRun]) -> Vec<(String, Vec<Option<Value>>)> {
    let with: Vec<&ComparedRun> = runs.iter().filter(|r| !r.config.is_empty()).collect();
    let mut keys: Vec<&String> = with.iter().flat_map(|r| r.config.keys()).collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .filter_map(|k| {
            let values: Vec<Option<Value>> =
                runs.iter().map(|r| r.config.get(k).cloned()).collect();
            let recorded: Vec<&Option<Value>> = runs
                .iter()
                .zip(&values)
                .filter(|(r, _)| !r.config.is_empty())
                .map(|(_, v)| v)
                .collect();
            let same = recorded.windows(2).all(|w| w[0] == w[1]);
            (!same).then(|| (k.clone(), values))
        })
        .collect()
}

/// A run's trace from its CSV (time, attitude, height): what the overlay plot draws.
fn read_trace(run: &ComparedRun) -> Result<Vec<TraceRow>, Error> {
    let variant = run.result["variant"].as_str().unwrap_or("?");
    let path = run.dir.join(format!("{variant}.csv"));
    let mut r = ::csv::Reader::from_path(&path)
        .with_context(|| format!("cannot read {}", path.display()))
        .map_err(Error::input)?;
    let headers = r
        .headers()
        .map_err(|e| Error::input(anyhow!("{}: {e}", path.display())))?;
    let col = |name: &str| {
        headers
            .iter()
            .position(|h| h == name)
            .ok_or_else(|| Error::input(anyhow!("{}: no column `{name}`", path.display())))
    };
    let (t, pitch, roll, z) = (
        col("t_s")?,
        col("pitch_deg")?,
        col("roll_deg")?,
        col("z_m")?,
    );
    let mut rows = Vec::new();
    for rec in r.records() {
        let rec = rec.map_err(|e| Error::input(anyhow!("{}: {e}", path.display())))?;
        let num = |i: usize| -> f64 { rec.get(i).and_then(|s| s.parse().ok()).unwrap_or(f64::NAN) };
        rows.push(TraceRow {
            t_s: num(t),
            pitch_deg: num(pitch),
            roll_deg: num(roll),
            z_m: num(z),
            ..TraceRow::default()
        });
    }
    Ok(rows)
}

/// Draws every run's pitch, roll and height over time into one PNG.
pub fn overlay(runs: &[ComparedRun], path: &Path) -> Result<(), Error> {
    let traces: Vec<(String, Vec<TraceRow>)> = runs
        .iter()
        .map(|r| Ok((r.label.clone(), read_trace(r)?)))
        .collect::<Result<_, Error>>()?;
    let views: Vec<(String, &[TraceRow])> = traces
        .iter()
        .map(|(l, t)| (l.clone(), t.as_slice()))
        .collect();
    plots::overlay_plot(path, "wlv compare", &views).map_err(Error::run)
}
