//! The speed of the whole loop: steps per second of scenario variants, bare and with every
//! log, with both joint models, in one process so the figures are ratios measured together.

use crate::experiment::run::{run_variant, RunOptions};
use crate::scenario::{self, Scenario};
use crate::Error;
use anyhow::{anyhow, Context};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use wlv_sim::{JointModel, Recorder, Sample};

/// Drops every sample: the loop's own cost.
struct Null;

impl Recorder for Null {
    fn record(&mut self, _: &Sample) {}
}

/// MuJoCo's physics-only rate for an independent model of this vehicle on a flat plane (13
/// bodies, 1 ms step), measured on the project's 2-core machine when issue 20 was filed: the
/// reference of the flat-ground case. Not measured in this process: compare with care.
pub const MUJOCO_FLAT_STEPS_PER_S: f64 = 82_600.0;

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
    /// Whether the MCAP, CSV and trace were written (the plots, drawn after the loop, are not
    /// timed).
    pub logs: bool,
    /// Physics steps per wall-clock second (best of the repetitions).
    pub steps_per_s: f64,
    /// Simulated over wall-clock time.
    pub real_time_factor: f64,
}

/// Every case of one `wlv bench`.
#[derive(Serialize, Deserialize, Debug, Clone)]
pub struct BenchReport {
    /// Repetitions of each case (the best is kept).
    pub repeat: u32,
    /// Every case, in the order timed.
    pub cases: Vec<Case>,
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
            let mut this = run.clone();
            this.config.joints = model;
            let joints = match model {
                JointModel::Multibody => "multibody",
                JointModel::Impulse => "impulse",
            };
            for logs in [false, true] {
                let mut best: f64 = 0.0;
                for _ in 0..repeat.max(1) {
                    let rtf = if logs {
                        let out = run_variant(&s, &this, &RunOptions::into_dir(&dir))
                            .map_err(Error::run)?;
                        out.result.metrics.real_time_factor
                    } else {
                        wlv_sim::run(this.config.clone(), &mut Null)
                            .map_err(Error::run)?
                            .real_time_factor
                    };
                    best = best.max(rtf);
                }
                let what = if logs {
                    "+ MCAP, CSV, trace"
                } else {
                    "plant + controller"
                };
                cases.push(Case {
                    name: format!("{} / {}, {joints}: {what}", s.name, run.variant),
                    scenario: s.name.clone(),
                    variant: run.variant.clone(),
                    joints: joints.into(),
                    logs,
                    steps_per_s: best / this.config.physics_dt_s,
                    real_time_factor: best,
                });
            }
        }
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(BenchReport {
        repeat: repeat.max(1),
        cases,
    })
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
