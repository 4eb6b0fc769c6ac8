//! The speed of the whole loop: steps per second of scenario variants, bare and with every
//! log, with both joint models, in one process so the figures are ratios measured together.

use crate::experiment::run::{run_variant, RunOptions};
use crate::scenario::{self, Run, Scenario};
use crate::Error;
use anyhow::{anyhow, Context};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use wlv_sim::{JointModel, Recorder, Sample, VelocityTerms};

/// Drops every sample: the loop's own cost.
struct Null;

impl Recorder for Null {
    fn record(&mut self, _: &Sample) {}
}

/// MuJoCo's physics-only rate for an independent model of this vehicle on a flat plane (13
/// bodies, 1 ms step), measured on a 2-vCPU AMD EPYC x86-64 VM (24 GiB): the
/// reference of the flat-ground case. Not measured in this process: compare with care
/// (`wlv bench --mujoco` measures [`MujocoBaseline`] in the same run).
pub const MUJOCO_FLAT_STEPS_PER_S: f64 = 82_600.0;

/// The MuJoCo baseline's script (`assets/mujoco_flat.py`), carried by the binary so that
/// `wlv bench --mujoco` runs from anywhere.
pub const MUJOCO_SCRIPT: &str = include_str!("../../assets/mujoco_flat.py");

/// Steps of each timed repetition of the MuJoCo baseline.
const MUJOCO_STEPS: u32 = 20_000;

/// MuJoCo's physics-only rate for the vehicle of a scenario standing on a plane (its URDF from
/// `wlv urdf`, a free base, a position servo a joint, 1 ms steps), measured in this run.
#[derive(Serialize, Deserialize, Debug, Clone, PartialEq)]
pub struct MujocoBaseline {
    /// The `mujoco` Python package's version.
    pub mujoco_version: String,
    /// `mj_step` steps per wall-clock second (best of the repetitions).
    pub steps_per_s: f64,
    /// Bodies of the model MuJoCo built, without the world.
    pub bodies: u32,
    /// Its degrees of freedom.
    pub dofs: u32,
    /// Contacts at the end (two a wheel: MuJoCo's cylinder on a plane).
    pub contacts: u32,
    /// The base's height after the settling second, m.
    pub base_height_m: f64,
    /// The base's height at the end, m (it stood still if equal to the first).
    pub final_base_height_m: f64,
    /// wlv's bare loop on the same scenario over MuJoCo's rate, the two timed back to back
    /// once per repetition: the median of those pairs ([`mujoco_paired`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired_ratio: Option<f64>,
}

/// One timed case.
#[derive(Serialize, Deserialize, Debug, Clone)]
pub struct Case {
    /// What was timed: `scenario / variant, joints: loop`.
    pub name: String,
    /// The scenario.
    pub scenario: String,
    /// The variant.
    pub variant: String,
    /// `multibody` or `impulse`.
    pub joints: String,
    /// Whether the multibody's mass matrices used rapier's published arithmetic instead of the
    /// vendored one (`SimConfig::mass_arithmetic`): the same-run baseline of the
    /// vendored crate's speed-up. False in files of wlv 0.1.
    #[serde(default)]
    pub published_arithmetic: bool,
    /// How the multibody's velocity-product forces entered a step (files from before the
    /// option: `semi-implicit`, then the only way).
    #[serde(default = "semi_implicit")]
    pub velocity_terms: VelocityTerms,
    /// Whether the MCAP, CSV and trace were written (the plots, drawn after the loop, are not
    /// timed).
    pub logs: bool,
    /// Physics steps per wall-clock second (best of the repetitions).
    pub steps_per_s: f64,
    /// For a baseline (a loop timed alternately with its scenario's own case): the own case's
    /// rate over this one's, each repetition's pair run back to back, the median over the
    /// repetitions. Steadier than the ratio of the bests when the machine's speed wanders.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub paired_ratio: Option<f64>,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
    /// Why the timed run failed, if it did (its rate is then of a shorter run that broke).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub failure: Option<String>,
}

fn semi_implicit() -> VelocityTerms {
    VelocityTerms::SemiImplicit
}

/// The median of `own[i] / other[i]` (rates measured back to back).
fn paired_median(own: &[f64], other: &[f64]) -> f64 {
    let mut r: Vec<f64> = own.iter().zip(other).map(|(a, b)| a / b).collect();
    r.sort_by(f64::total_cmp);
    match r.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => r[n / 2],
        n => 0.5 * (r[n / 2 - 1] + r[n / 2]),
    }
}

/// Every case of one `wlv bench`.
#[derive(Serialize, Deserialize, Debug, Clone)]
pub struct BenchReport {
    /// Repetitions of each case (the best is kept).
    pub repeat: u32,
    /// Every case, in the order timed.
    pub cases: Vec<Case>,
    /// MuJoCo's rate on the flat-ground scenario's vehicle, measured after the cases (with
    /// `--mujoco`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mujoco: Option<MujocoBaseline>,
}

/// A scenario and a variant to time.
#[derive(Debug, Clone)]
pub struct Target {
    /// A scenario file or a bundled name.
    pub scenario: PathBuf,
    /// The variant (`None`: `attitude` if it has one, else its first).
    pub variant: Option<String>,
    /// Whether impulse joints are timed too.
    pub both_joint_models: bool,
}

/// The default cases: terrain 2 (both joint models), flat ground (`step-test`) and scattered
/// obstacles (`terrain-1`), each bare and with every log.
pub fn default_targets() -> Vec<Target> {
    [
        ("terrain-2", true),
        ("step-test", false),
        ("terrain-1", false),
    ]
    .into_iter()
    .map(|(s, both)| Target {
        scenario: s.into(),
        variant: None,
        both_joint_models: both,
    })
    .collect()
}

fn temp_dir() -> anyhow::Result<PathBuf> {
    let d = std::env::temp_dir().join(format!("wlv-bench-{}", std::process::id()));
    std::fs::create_dir_all(&d)?;
    Ok(d)
}

fn load(target: &Target) -> Result<Scenario, Error> {
    let variant = match &target.variant {
        Some(v) => v.clone(),
        None => {
            let all = scenario::load(&target.scenario, &[], None).map_err(Error::input)?;
            let names: Vec<&str> = all.runs.iter().map(|r| r.variant.as_str()).collect();
            match names.iter().find(|n| **n == "attitude").or(names.first()) {
                Some(n) => n.to_string(),
                None => return Err(Error::input(anyhow!("no run"))),
            }
        }
    };
    scenario::load(&target.scenario, &[], Some(&variant)).map_err(Error::input)
}

/// Times every target, each case `repeat` times (the best kept), bare and with every log.
pub fn bench(targets: &[Target], repeat: u32) -> Result<BenchReport, Error> {
    let dir = temp_dir().map_err(Error::run)?;
    let mut cases = Vec::new();
    for target in targets {
        let s = load(target)?;
        let run = s
            .runs
            .first()
            .ok_or_else(|| Error::input(anyhow!("no run")))?
            .clone();
        let models: &[JointModel] = if target.both_joint_models {
            &[JointModel::Multibody, JointModel::Impulse]
        } else {
            &[JointModel::Multibody]
        };
        for &model in models {
            bench_model(&s, &run, model, repeat, &dir, &mut cases)?;
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(BenchReport {
        repeat: repeat.max(1),
        cases,
        mujoco: None,
    })
}

/// The loop's variants timed against each other: (rapier's published arithmetic, velocity
/// terms), the scenario's own first.
fn baselines_of(model: JointModel, own: VelocityTerms) -> Vec<(bool, VelocityTerms)> {
    // the multibody's bare loop is timed with semi-implicit velocity terms and as
    // rapier publishes it (its arithmetic, semi-implicit terms) too, alternating with the
    // scenario's own so that all see the same machine
    let mut baselines = vec![(false, own)];
    if model == JointModel::Multibody {
        if own != VelocityTerms::SemiImplicit {
            baselines.push((false, VelocityTerms::SemiImplicit));
        }
        baselines.push((true, VelocityTerms::SemiImplicit));
    }
    baselines
}

/// Times one run in one joint model, bare (with its baselines) and with every log (alone),
/// and adds its cases.
fn bench_model(
    s: &Scenario,
    run: &Run,
    model: JointModel,
    repeat: u32,
    dir: &Path,
    cases: &mut Vec<Case>,
) -> Result<(), Error> {
    let mut this = run.clone();
    this.config.joints = model;
    let joints = match model {
        JointModel::Multibody => "multibody",
        JointModel::Impulse => "impulse",
    };
    let baselines = baselines_of(model, this.config.velocity_terms);
    for logs in [false, true] {
        let variants = if logs {
            &baselines[..1]
        } else {
            &baselines[..]
        };
        let (all, failures) = time_variants(s, &this, variants, logs, repeat, dir)?;
        let best: Vec<f64> = all
            .iter()
            .map(|r| r.iter().copied().fold(0.0, f64::max))
            .collect();
        let what = if logs {
            "+ MCAP, CSV, trace"
        } else {
            "plant + controller"
        };
        for (k, &(published, terms)) in variants.iter().enumerate() {
            let label = match (k, published) {
                (0, _) => joints.to_string(),
                (_, true) => {
                    format!("{joints} (rapier as published: its arithmetic, semi-implicit terms)")
                }
                (_, false) => format!("{joints} (semi-implicit velocity terms)"),
            };
            cases.push(Case {
                name: format!("{} / {}, {label}: {what}", s.name, run.variant),
                scenario: s.name.clone(),
                variant: run.variant.clone(),
                joints: joints.into(),
                published_arithmetic: published,
                velocity_terms: terms,
                logs,
                steps_per_s: best[k] / this.config.physics_dt_s,
                paired_ratio: (k > 0).then(|| paired_median(&all[0], &all[k])),
                real_time_factor: best[k],
                failure: failures[k].clone(),
            });
        }
    }
    Ok(())
}

/// Each variant's real-time factors (one a repetition), and why its run failed, if it did.
type Timings = (Vec<Vec<f64>>, Vec<Option<String>>);

/// Each variant's real-time factor in every repetition, the variants alternating within a
/// repetition; with `logs`, through the whole run and its files in `dir`. And why each
/// variant's run failed, if it did.
fn time_variants(
    s: &Scenario,
    this: &Run,
    variants: &[(bool, VelocityTerms)],
    logs: bool,
    repeat: u32,
    dir: &Path,
) -> Result<Timings, Error> {
    let mut all = vec![Vec::new(); variants.len()];
    let mut failures = vec![None; variants.len()];
    for _ in 0..repeat.max(1) {
        for (k, &(published, terms)) in variants.iter().enumerate() {
            let mut timed = this.clone();
            timed.config.velocity_terms = terms;
            timed.config.mass_arithmetic = if published {
                wlv_sim::MassArithmetic::PUBLISHED
            } else {
                wlv_sim::MassArithmetic::VENDORED
            };
            let (rtf, failure) = if logs {
                let out = run_variant(s, &timed, &RunOptions::into_dir(dir)).map_err(Error::run)?;
                let why = out
                    .result
                    .failure
                    .map(|f| format!("{f} at {:.2} s", out.result.failure_time_s.unwrap_or(0.0)));
                (out.result.metrics.real_time_factor, why)
            } else {
                let out = wlv_sim::run(timed.config, &mut Null).map_err(Error::run)?;
                let why = match out.outcome {
                    wlv_sim::Outcome::Completed => None,
                    wlv_sim::Outcome::Failed { reason, time_s } => {
                        Some(format!("{reason} at {time_s:.2} s"))
                    }
                };
                (out.real_time_factor, why)
            };
            all[k].push(rtf);
            if let (Some(slot @ None), Some(why)) = (failures.get_mut(k), failure) {
                *slot = Some(why);
            }
        }
    }
    Ok((all, failures))
}

/// Times MuJoCo on the vehicle of `scenario` with `sets` (its URDF, its standing posture)
/// through `python` with the `mujoco` package: [`MUJOCO_SCRIPT`] in a temporary directory.
pub fn mujoco_baseline(
    python: &str,
    scenario: &Path,
    sets: &[String],
    repeat: u32,
) -> Result<MujocoBaseline, Error> {
    let s = scenario::load(scenario, sets, None).map_err(Error::input)?;
    let run = s
        .runs
        .first()
        .ok_or_else(|| Error::input(anyhow!("{}: no run", s.name)))?;
    let plant = &run.config.plant;
    let dir = tempfile::tempdir().map_err(|e| Error::run(anyhow!(e)))?;
    let (urdf, script) = (
        dir.path().join("vehicle.urdf"),
        dir.path().join("mujoco_flat.py"),
    );
    std::fs::write(&urdf, crate::urdf::urdf(plant, "wlv")).map_err(|e| Error::run(anyhow!(e)))?;
    std::fs::write(&script, MUJOCO_SCRIPT).map_err(|e| Error::run(anyhow!(e)))?;
    let (f, r) = (plant.geometry.front_default, plant.geometry.rear_default);
    let posture =
        [f.hip_rad, f.knee_rad, r.hip_rad, r.knee_rad].map(|a| a.to_degrees().to_string());
    let out = std::process::Command::new(python)
        .arg(&script)
        .arg(&urdf)
        .arg(MUJOCO_STEPS.to_string())
        .arg(repeat.max(1).to_string())
        .args(posture)
        .output()
        .with_context(|| format!("--mujoco: cannot run `{python}`"))
        .map_err(Error::input)?;
    if !out.status.success() {
        let err = String::from_utf8_lossy(&out.stderr);
        let hint = if err.contains("No module named") {
            " (install it: `pip install mujoco`)"
        } else {
            ""
        };
        return Err(Error::run(anyhow!(
            "--mujoco: `{python} mujoco_flat.py` failed{hint}: {}",
            err.trim().lines().last().unwrap_or("no message")
        )));
    }
    let text = String::from_utf8_lossy(&out.stdout);
    serde_json::from_str(text.trim().lines().last().unwrap_or(""))
        .with_context(|| format!("--mujoco: unexpected output of the script: {}", text.trim()))
        .map_err(Error::run)
}

/// MuJoCo ([`mujoco_baseline`]) and wlv's bare loop on `scenario` (its `attitude` variant, or
/// its first), timed alternately, once each per repetition: MuJoCo's best run, with the median
/// of the pairs' ratio wlv / MuJoCo, steadier than the ratio of the bests on a machine whose
/// speed wanders.
pub fn mujoco_paired(python: &str, scenario: &Path, repeat: u32) -> Result<MujocoBaseline, Error> {
    let target = Target {
        scenario: scenario.into(),
        variant: None,
        both_joint_models: false,
    };
    let s = load(&target)?;
    let run = s
        .runs
        .first()
        .ok_or_else(|| Error::input(anyhow!("{}: no run", s.name)))?;
    let (mut own, mut theirs) = (Vec::new(), Vec::new());
    let mut best: Option<MujocoBaseline> = None;
    for _ in 0..repeat.max(1) {
        let rtf = wlv_sim::run(run.config.clone(), &mut Null)
            .map(|out| out.real_time_factor)
            .map_err(Error::run)?;
        own.push(rtf / run.config.physics_dt_s);
        let m = mujoco_baseline(python, scenario, &[], 1)?;
        theirs.push(m.steps_per_s);
        if best.as_ref().is_none_or(|b| m.steps_per_s > b.steps_per_s) {
            best = Some(m);
        }
    }
    let mut best = best.ok_or_else(|| Error::run(anyhow!("--mujoco: no run")))?;
    best.paired_ratio = Some(paired_median(&own, &theirs));
    Ok(best)
}

/// Reads an earlier `wlv bench --json`.
pub fn read_report(path: &Path) -> Result<BenchReport, Error> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read {}", path.display()))
        .map_err(Error::input)?;
    serde_json::from_str(&text)
        .with_context(|| format!("{}: not the output of `wlv bench --json`", path.display()))
        .map_err(Error::input)
}

#[cfg(test)]
mod tests {
    use super::paired_median;

    /// The median of the pairs' ratios, pair by pair (not the ratio of the medians).
    #[test]
    fn the_paired_median_takes_each_pair_in_turn() {
        // ratios 2, 4, 2: median 2 (the ratio of the medians would be 4)
        assert_eq!(paired_median(&[2.0, 4.0, 6.0], &[1.0, 1.0, 3.0]), 2.0);
        // ratios 1, 3, 2, 5: the mean of the middle two
        assert_eq!(paired_median(&[1.0, 3.0, 2.0, 5.0], &[1.0; 4]), 2.5);
        assert!(paired_median(&[], &[]).is_nan());
    }
}
