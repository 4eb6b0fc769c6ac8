//! `wlv tune`: a variant's gains tuned for its robot against its scenario by CMA-ES (the
//! `cmaes` crate), each candidate a whole run with the scenario's sensor imperfections, within
//! the motor limits, and penalised for chattering (lift-offs, time at peak torque).
//!
//! The search runs in the logarithm of each gain relative to its start (so every gain stays
//! positive and a step means the same factor for a gain of 20 as for one of 30,000), within a
//! factor of 20 either way. The tuned variant is written into a copy of the scenario beside the
//! original variant, and that file is read back: its tuned variant must resolve to exactly the
//! configuration that was scored, or nothing is claimed.

use super::run::{run_variant, RunOptions, RunResult};
use crate::output;
use crate::scenario::{self, Scenario};
use anyhow::{anyhow, bail, Context, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use wlv_ctrl::Mode;

/// What the search minimises (before the health penalties).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, clap::ValueEnum)]
#[serde(rename_all = "kebab-case")]
pub enum Objective {
    /// The larger of max |pitch| and max |roll|, deg, over the metrics window.
    MaxTilt,
    /// The larger of the pitch and roll peak-to-peak, deg.
    TiltPtp,
}

/// Cost of a lift-off, deg of tilt.
const LIFTOFF_COST_DEG: f64 = 0.01;
/// Cost of a second with a motor at its peak torque, deg.
const PEAK_COST_DEG_PER_S: f64 = 0.5;
/// A failed run (tipped, stalled, the terrain not crossed) costs this and more the earlier it
/// ended, so that surviving longer is still progress.
const FAILED_COST: f64 = 100.0;
/// The search's bound on ln(gain / start): a factor of 20 either way.
const MAX_LOG_FACTOR: f64 = 3.0;

/// How to tune.
#[derive(Clone, Debug)]
pub struct TuneOptions {
    /// The variant whose gains are tuned.
    pub variant: String,
    /// `--set key=value` overrides, applied to every run (and written into the tuned file).
    pub sets: Vec<String>,
    /// Further scenarios the same gains must work in: each runs its own variant of the same
    /// name with the same `--set`s, and a candidate's cost is the worst of all its scenarios'.
    pub also: Vec<PathBuf>,
    /// The gains to tune (dotted keys); empty: the mode's usual gains
    /// ([`default_params`]).
    pub params: Vec<String>,
    /// What to minimise.
    pub objective: Objective,
    /// Runs at most (the initial run not counted).
    pub budget: usize,
    /// Threads.
    pub jobs: usize,
    /// The optimizer's seed.
    pub seed: u64,
    /// Initial step, in ln(gain) (0.5: about a factor of 1.6).
    pub step: f64,
    /// Set to stop (Ctrl-C): the best so far is written.
    pub interrupted: Arc<AtomicBool>,
}

/// The gains a mode is usually tuned by.
pub fn default_params(mode: Mode) -> &'static [&'static str] {
    match mode {
        Mode::Skyhook => &[
            "controller.skyhook.kpz",
            "controller.skyhook.kdz",
            "controller.skyhook.leg_kdz",
            "controller.vmc.kpx",
            "controller.vmc.kdx",
        ],
        Mode::Attitude => &[
            "controller.attitude.pitch.kp",
            "controller.attitude.pitch.ki",
            "controller.attitude.pitch.kd",
            "controller.attitude.roll.kp",
            "controller.attitude.roll.ki",
            "controller.attitude.roll.kd",
            "controller.vmc.kpz",
            "controller.vmc.kdz",
        ],
        Mode::Position => &[
            "controller.position.kp_nm_per_rad",
            "controller.position.kd_nm_s_per_rad",
            "controller.position.ki_nm_per_rad_s",
        ],
        _ => &[
            "controller.vmc.kpx",
            "controller.vmc.kdx",
            "controller.vmc.kpz",
            "controller.vmc.kdz",
        ],
    }
}

/// One scored run.
#[derive(Clone, Debug, Serialize)]
pub struct Evaluation {
    /// The gains, in the order of [`TuneReport::params`].
    pub gains: Vec<f64>,
    /// The cost minimised.
    pub cost: f64,
    /// "completed" or "failed".
    pub outcome: &'static str,
    /// Why it failed.
    pub failure: Option<String>,
    /// Max |pitch|, deg.
    pub max_abs_pitch_deg: f64,
    /// Max |roll|, deg.
    pub max_abs_roll_deg: f64,
    /// Pitch peak-to-peak, deg.
    pub pitch_ptp_deg: f64,
    /// Roll peak-to-peak, deg.
    pub roll_ptp_deg: f64,
    /// Wheel lift-offs.
    pub liftoffs: u32,
    /// Time any motor spent at its peak torque, s.
    pub time_at_peak_torque_s: f64,
    /// Whether every wheel crossed the terrain.
    pub terrain_crossed: bool,
    /// With `--also`: every scenario's own score, the tuned scenario's first (the cost above
    /// is the worst of them; the other fields are the tuned scenario's).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub scenarios: Vec<ScenarioScore>,
}

/// One scenario's score of a candidate.
#[derive(Clone, Debug, Serialize)]
pub struct ScenarioScore {
    /// Scenario name.
    pub scenario: String,
    /// Its cost.
    pub cost: f64,
    /// "completed" or "failed".
    pub outcome: &'static str,
    /// Max |pitch|, deg.
    pub max_abs_pitch_deg: f64,
    /// Max |roll|, deg.
    pub max_abs_roll_deg: f64,
}

/// One gain: its key, where it started and where it ended.
#[derive(Clone, Debug, Serialize)]
pub struct ParamReport {
    /// Dotted key.
    pub key: String,
    /// Its value in the scenario (with the `--set`s).
    pub initial: f64,
    /// The tuned value.
    pub tuned: f64,
}

/// One generation of the search.
#[derive(Clone, Debug, Serialize)]
pub struct Generation {
    /// Generation number, from 1.
    pub generation: usize,
    /// Runs so far.
    pub runs: usize,
    /// The best cost of this generation.
    pub best_cost: f64,
    /// The best cost so far.
    pub best_so_far: f64,
    /// The optimizer's step size (in ln gain).
    pub sigma: f64,
}

/// What `wlv tune` found, as `<scenario>-tune.json` has it.
#[derive(Clone, Debug, Serialize)]
pub struct TuneReport {
    /// Scenario name.
    pub scenario: String,
    /// The variant tuned.
    pub variant: String,
    /// The tuned variant's name in the written file.
    pub tuned_variant: String,
    /// The `--set`s.
    pub overrides: Vec<String>,
    /// The further scenarios scored (`--also`), by name.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub also: Vec<String>,
    /// What was minimised.
    pub objective: Objective,
    /// Cost per lift-off and per second at peak torque, deg; a failed run's base cost.
    pub penalties: [f64; 3],
    /// Seed, budget, threads.
    pub seed: u64,
    /// Runs allowed.
    pub budget: usize,
    /// Runs made (the initial one included).
    pub runs: usize,
    /// The gains.
    pub params: Vec<ParamReport>,
    /// The scenario's own gains, scored.
    pub initial: Evaluation,
    /// The best found.
    pub best: Evaluation,
    /// The search, generation by generation.
    pub generations: Vec<Generation>,
    /// Why it stopped.
    pub stopped: String,
    /// Wall time, s.
    pub wall_time_s: f64,
    /// The scenario file written.
    pub file: PathBuf,
}

/// The cost of a run's result.
fn cost(r: &RunResult, objective: Objective, duration_s: f64) -> f64 {
    let m = &r.metrics;
    let tilt = match objective {
        Objective::MaxTilt => m.max_abs_pitch_deg.max(m.max_abs_roll_deg),
        Objective::TiltPtp => m.pitch_ptp_deg.max(m.roll_ptp_deg),
    };
    let health =
        LIFTOFF_COST_DEG * f64::from(m.liftoffs) + PEAK_COST_DEG_PER_S * m.time_at_peak_torque_s;
    let cost = if r.outcome == "failed" || !m.terrain_crossed {
        let lived = r.failure_time_s.unwrap_or(m.sim_time_s) / duration_s.max(1e-9);
        FAILED_COST * (2.0 - lived.clamp(0.0, 1.0)) + tilt.min(90.0)
    } else {
        tilt + health
    };
    if cost.is_finite() {
        cost
    } else {
        FAILED_COST * 3.0
    }
}

fn evaluation(r: &RunResult, gains: Vec<f64>, cost: f64) -> Evaluation {
    let m = &r.metrics;
    Evaluation {
        gains,
        cost,
        outcome: r.outcome,
        failure: r.failure.clone(),
        max_abs_pitch_deg: m.max_abs_pitch_deg,
        max_abs_roll_deg: m.max_abs_roll_deg,
        pitch_ptp_deg: m.pitch_ptp_deg,
        roll_ptp_deg: m.roll_ptp_deg,
        liftoffs: m.liftoffs,
        time_at_peak_torque_s: m.time_at_peak_torque_s,
        terrain_crossed: m.terrain_crossed,
        scenarios: Vec::new(),
    }
}

/// The value at a dotted key of a serialized configuration.
fn value_at(v: &toml::Value, key: &str) -> Option<f64> {
    let mut here = v;
    for p in key.split('.') {
        here = here.get(p)?;
    }
    here.as_float()
        .or_else(|| here.as_integer().map(|i| i as f64))
}

/// `sets` plus one `key=value` per gain (each value with a decimal point, as TOML floats).
fn candidate_sets(base: &[String], keys: &[String], gains: &[f64]) -> Vec<String> {
    let mut sets = base.to_vec();
    sets.extend(keys.iter().zip(gains).map(|(k, g)| format!("{k}={g:?}")));
    sets
}

/// The gains of a point of the search (ln of the factor on each start value, bounded).
fn gains_of(x: &[f64], initial: &[f64]) -> Vec<f64> {
    x.iter()
        .zip(initial)
        .map(|(xi, g0)| g0 * xi.clamp(-MAX_LOG_FACTOR, MAX_LOG_FACTOR).exp())
        .collect()
}

/// Loads the variant with these sets and runs it without files: its result and cost, and
/// the scenario's name.
fn score(
    path: &Path,
    variant: &str,
    sets: &[String],
    objective: Objective,
    interrupted: &Arc<AtomicBool>,
) -> Result<(RunResult, f64, String)> {
    let s = scenario::load_variants(path, sets, &[variant.to_string()])?;
    let run = s
        .runs
        .first()
        .ok_or_else(|| anyhow!("{}: no variant {variant}", path.display()))?;
    let opts = RunOptions {
        interrupted: interrupted.clone(),
        ..RunOptions::default()
    };
    let r = run_variant(&s, run, &opts)?.result;
    let c = cost(&r, objective, run.config.duration_s);
    Ok((r, c, s.name))
}

/// A candidate scored in the tuned scenario and in every `--also` one: the tuned scenario's
/// result, with the worst cost of them all (and each one's score when there are several).
fn score_all(
    paths: &[&Path],
    opts: &TuneOptions,
    sets: &[String],
    gains: Vec<f64>,
) -> Result<(RunResult, Evaluation)> {
    let mut first: Option<RunResult> = None;
    let mut worst = f64::NEG_INFINITY;
    let mut scores = Vec::new();
    for path in paths {
        let (r, c, name) = score(path, &opts.variant, sets, opts.objective, &opts.interrupted)?;
        worst = worst.max(c);
        scores.push(ScenarioScore {
            scenario: name,
            cost: c,
            outcome: r.outcome,
            max_abs_pitch_deg: r.metrics.max_abs_pitch_deg,
            max_abs_roll_deg: r.metrics.max_abs_roll_deg,
        });
        first.get_or_insert(r);
    }
    let r = first.ok_or_else(|| anyhow!("no scenario to score"))?;
    let mut e = evaluation(&r, gains, worst);
    if scores.len() > 1 {
        e.scenarios = scores;
    }
    Ok((r, e))
}

/// The gains tuned (dotted keys) and their start values in the resolved configuration.
fn start_gains(run: &scenario::Run, opts: &TuneOptions) -> Result<(Vec<String>, Vec<f64>)> {
    let resolved = toml::Value::try_from(&run.config)?;
    // a suspension the scenario gives as a natural frequency and a damping ratio is tuned in
    // that form (its kpz and kdz cannot be set beside it)
    let by_frequency = |block: &str| run.suspensions.iter().find(|(b, _, _)| *b == block);
    let keys: Vec<String> = if opts.params.is_empty() {
        default_params(run.config.controller.mode)
            .iter()
            .map(|k| {
                let (block, gain) = k
                    .strip_prefix("controller.")
                    .and_then(|r| r.split_once('.'))
                    .unwrap_or(("", ""));
                match (by_frequency(block).is_some(), gain) {
                    (true, "kpz") => format!("controller.{block}.natural_frequency_hz"),
                    (true, "kdz") => format!("controller.{block}.damping_ratio"),
                    _ => k.to_string(),
                }
            })
            .collect()
    } else {
        opts.params.clone()
    };
    let mut initial = Vec::new();
    for k in &keys {
        let form = k
            .strip_prefix("controller.")
            .and_then(|r| r.split_once('.'));
        let suspension = match form {
            Some((block, "natural_frequency_hz" | "damping_ratio")) => {
                let Some(&(_, f, z)) = by_frequency(block) else {
                    bail!(
                        "--param {k}: the scenario gives controller.{block}'s suspension as kpz and kdz: tune those, or write it as natural_frequency_hz and damping_ratio"
                    );
                };
                Some(if k.ends_with("natural_frequency_hz") {
                    f
                } else {
                    z
                })
            }
            _ => None,
        };
        let v = suspension
            .or_else(|| value_at(&resolved, k))
            .ok_or_else(|| {
                anyhow!(
                "--param {k}: not a number in the configuration (see `wlv scenarios --defaults`)"
            )
            })?;
        if !(v > 0.0 && v.is_finite()) {
            bail!(
                "--param {k}: starts at {v}; a gain is tuned by factors of its start value, so \
                 it must start above 0 (give it one with --set {k}=...)"
            );
        }
        initial.push(v);
    }
    Ok((keys, initial))
}

/// What the search made: every run scored (the initial one first), generation by generation,
/// and why it stopped.
struct Search {
    /// Every run scored, the initial one first.
    seen: Vec<Evaluation>,
    /// The search, generation by generation.
    generations: Vec<Generation>,
    /// Why it stopped.
    stopped: String,
}

/// The lowest cost of the runs scored so far.
fn lowest_cost(seen: &Mutex<Vec<Evaluation>>) -> f64 {
    seen.lock()
        .unwrap_or_else(|p| p.into_inner())
        .iter()
        .map(|e| e.cost)
        .fold(f64::INFINITY, f64::min)
}

/// The candidates of one CMA-ES generation for `dimensions` gains (the optimizer's default,
/// `4 + floor(3 ln n)`).
fn population(dimensions: usize) -> usize {
    cmaes::CMAESOptions::new(vec![0.0; dimensions.max(1)], 1.0).population_size
}

/// Runs the CMA-ES search from the start gains; an error when no candidate could be run.
fn search(
    paths: &[&Path],
    opts: &TuneOptions,
    keys: &[String],
    initial: &[f64],
    initial_eval: Evaluation,
    progress: &dyn Fn(&Generation),
) -> Result<Search> {
    // every run the optimizer makes, for the report and the best's metrics
    let seen: Mutex<Vec<Evaluation>> = Mutex::new(vec![initial_eval]);
    let first_error: Mutex<Option<anyhow::Error>> = Mutex::new(None);
    let objective = |x: &cmaes::DVector<f64>| -> f64 {
        let gains = gains_of(x.as_slice(), initial);
        let sets = candidate_sets(&opts.sets, keys, &gains);
        match score_all(paths, opts, &sets, gains) {
            Ok((_, e)) => {
                let c = e.cost;
                seen.lock().unwrap_or_else(|p| p.into_inner()).push(e);
                c
            }
            Err(e) => {
                // a candidate the configuration rejects (out of a field's range): a failure
                let mut slot = first_error.lock().unwrap_or_else(|p| p.into_inner());
                slot.get_or_insert(e);
                FAILED_COST * 3.0
            }
        }
    };
    // at most `budget` runs in all: the start gains' run and whole generations
    let generations = (opts.budget.saturating_sub(1) / population(keys.len())).max(1);
    let mut cma = cmaes::CMAESOptions::new(vec![0.0; keys.len()], opts.step)
        .max_generations(generations)
        .seed(opts.seed)
        .build(objective)
        .map_err(|e| anyhow!("the optimizer rejected its options: {e:?}"))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(opts.jobs.max(1))
        .build()?;
    let mut generations = Vec::new();
    let stopped = loop {
        let done = pool.install(|| cma.next_parallel());
        let best_so_far = lowest_cost(&seen);
        let g = Generation {
            generation: cma.generation(),
            runs: cma.function_evals() + 1,
            best_cost: cma.current_best_individual().map_or(f64::NAN, |i| i.value),
            best_so_far,
            sigma: cma.sigma(),
        };
        progress(&g);
        generations.push(g);
        if opts.interrupted.load(Ordering::Relaxed) {
            break "interrupted (Ctrl-C)".to_string();
        }
        if let Some(t) = done {
            break format!("{:?}", t.reasons);
        }
    };
    let seen = seen.into_inner().unwrap_or_else(|p| p.into_inner());
    if seen.len() == 1 {
        if let Some(e) = first_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
            return Err(e.context("no candidate could be run"));
        }
    }
    Ok(Search {
        seen,
        generations,
        stopped,
    })
}

/// Writes `<out>/<scenario>-tuned.toml` and reads it back: its tuned variant must resolve to
/// the configuration scored with the best gains. The file written.
fn write_tuned_file(
    path: &Path,
    scenario: &Scenario,
    opts: &TuneOptions,
    keys: &[String],
    gains: &[f64],
    tuned_variant: &str,
    out: &Path,
) -> Result<PathBuf> {
    std::fs::create_dir_all(out)
        .with_context(|| format!("cannot create the output directory {}", out.display()))?;
    let file = out.join(format!("{}-tuned.toml", scenario.name));
    let text = tuned_file(scenario, opts, keys, gains, tuned_variant)?;
    output::write_atomic(&file, text.as_bytes())?;
    // the file must give exactly the configuration that was scored
    let back = scenario::load_variants(&file, &[], &[tuned_variant.to_string()])
        .with_context(|| format!("{}: the tuned file does not load", file.display()))?;
    let scored = scenario::load_variants(
        path,
        &candidate_sets(&opts.sets, keys, gains),
        std::slice::from_ref(&opts.variant),
    )?;
    let same = match (back.runs.first(), scored.runs.first()) {
        (Some(a), Some(b)) => {
            toml::Value::try_from(&a.config)? == toml::Value::try_from(&b.config)?
        }
        _ => false,
    };
    if !same {
        bail!(
            "{}: its variant {tuned_variant} does not resolve to the configuration scored (a \
             --set its variants cannot carry?); the report is not written",
            file.display()
        );
    }
    Ok(file)
}

/// The run of lowest cost (`initial` if there is none).
fn lowest_of(seen: &[Evaluation], initial: &Evaluation) -> Evaluation {
    seen.iter()
        .min_by(|a, b| a.cost.total_cmp(&b.cost))
        .cloned()
        .unwrap_or_else(|| initial.clone())
}

/// Each gain's key, start value and tuned value.
fn param_reports(keys: &[String], initial: &[f64], tuned: &[f64]) -> Vec<ParamReport> {
    keys.iter()
        .zip(initial)
        .zip(tuned)
        .map(|((k, i), t)| ParamReport {
            key: k.clone(),
            initial: *i,
            tuned: *t,
        })
        .collect()
}

/// Tunes `path`'s variant; writes `<out>/<scenario>-tuned.toml` and `<out>/<scenario>-tune.json`.
/// `progress` hears of each generation.
pub fn tune(
    path: &Path,
    opts: &TuneOptions,
    out: &Path,
    progress: &dyn Fn(&Generation),
) -> Result<TuneReport> {
    let start = std::time::Instant::now();
    let scenario = scenario::load_variants(path, &opts.sets, std::slice::from_ref(&opts.variant))?;
    let run = scenario
        .runs
        .first()
        .ok_or_else(|| anyhow!("{}: no variant {}", path.display(), opts.variant))?;
    let (keys, initial) = start_gains(run, opts)?;
    let lambda = population(keys.len());
    if opts.budget < lambda + 1 {
        bail!(
            "--budget {}: allowed {} or more runs (the start gains' run and one generation of {lambda} candidates for {} gains)",
            opts.budget,
            lambda + 1,
            keys.len()
        );
    }

    let paths: Vec<&Path> = std::iter::once(path)
        .chain(opts.also.iter().map(PathBuf::as_path))
        .collect();
    let (_, initial_eval) = score_all(&paths, opts, &opts.sets, initial.clone())?;
    let Search {
        seen,
        generations,
        stopped,
    } = search(
        &paths,
        opts,
        &keys,
        &initial,
        initial_eval.clone(),
        progress,
    )?;
    let best = lowest_of(&seen, &initial_eval);

    let tuned_variant = format!("{}-tuned", opts.variant);
    let file = write_tuned_file(
        path,
        &scenario,
        opts,
        &keys,
        &best.gains,
        &tuned_variant,
        out,
    )?;

    let report = TuneReport {
        scenario: scenario.name.clone(),
        variant: opts.variant.clone(),
        tuned_variant,
        overrides: opts.sets.clone(),
        also: initial_eval
            .scenarios
            .iter()
            .skip(1)
            .map(|s| s.scenario.clone())
            .collect(),
        objective: opts.objective,
        penalties: [LIFTOFF_COST_DEG, PEAK_COST_DEG_PER_S, FAILED_COST],
        seed: opts.seed,
        budget: opts.budget,
        runs: seen.len(),
        params: param_reports(&keys, &initial, &best.gains),
        initial: initial_eval,
        best,
        generations,
        stopped,
        wall_time_s: start.elapsed().as_secs_f64(),
        file,
    };
    output::write_atomic(
        &out.join(format!("{}-tune.json", scenario.name)),
        &serde_json::to_vec_pretty(&report)?,
    )?;
    Ok(report)
}

/// Sets the dotted `key` of `t` to `v`, making the tables on the way.
fn set_dotted(t: &mut toml::Table, key: &str, v: toml::Value) -> Result<()> {
    let parts: Vec<&str> = key.split('.').collect();
    let (last, init) = parts.split_last().ok_or_else(|| anyhow!("an empty key"))?;
    let mut here = t;
    for p in init {
        here = here
            .entry(p.to_string())
            .or_insert_with(|| toml::Value::Table(toml::Table::new()))
            .as_table_mut()
            .ok_or_else(|| anyhow!("{key}: {p} is not a table"))?;
    }
    here.insert(last.to_string(), v);
    Ok(())
}

/// The scenario with two variants: the original (with the `--set`s) and the tuned one.
fn tuned_file(
    scenario: &Scenario,
    opts: &TuneOptions,
    keys: &[String],
    gains: &[f64],
    tuned_variant: &str,
) -> Result<String> {
    let mut doc: toml::Table = scenario
        .text
        .parse()
        .with_context(|| format!("{}: cannot re-read the scenario", scenario.name))?;
    let variants = doc.remove("variant");
    let mut original = match variants {
        Some(toml::Value::Array(list)) => list
            .into_iter()
            .filter_map(|v| match v {
                toml::Value::Table(t) => Some(t),
                _ => None,
            })
            .find(|t| t.get("name").and_then(|n| n.as_str()) == Some(opts.variant.as_str()))
            .ok_or_else(|| anyhow!("{}: no variant {}", scenario.name, opts.variant))?,
        _ => {
            let mut t = toml::Table::new();
            t.insert("name".into(), toml::Value::String(opts.variant.clone()));
            t
        }
    };
    // the --sets go into each variant (a variant's own values come after the file's)
    for s in &opts.sets {
        let (k, v) = s
            .split_once('=')
            .ok_or_else(|| anyhow!("--set {s}: want key=value"))?;
        let value: toml::Value = format!("v = {v}")
            .parse::<toml::Table>()
            .ok()
            .and_then(|mut t| t.remove("v"))
            .unwrap_or_else(|| toml::Value::String(v.to_string()));
        set_dotted(&mut original, k.trim(), value)?;
    }
    let mut tuned = original.clone();
    tuned.insert(
        "name".into(),
        toml::Value::String(tuned_variant.to_string()),
    );
    for (k, g) in keys.iter().zip(gains) {
        set_dotted(&mut tuned, k, toml::Value::Float(*g))?;
    }
    doc.insert(
        "variant".into(),
        toml::Value::Array(vec![
            toml::Value::Table(original),
            toml::Value::Table(tuned),
        ]),
    );
    let header = format!(
        "# Written by `wlv tune {} --variant {}`{}: `{tuned_variant}` holds the tuned gains\n\
         # ({}), `{}` the scenario's own; `wlv run` this file to compare them.\n",
        scenario.name,
        opts.variant,
        opts.sets
            .iter()
            .map(|s| format!(" --set {s}"))
            .collect::<String>(),
        keys.join(", "),
        opts.variant
    );
    Ok(header + &toml::to_string(&doc)?)
}
