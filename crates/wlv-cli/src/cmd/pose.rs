//! `wlv pose`: the posture calculator for people setting up a robot.

use crate::Failure;
use anyhow::anyhow;
use clap::Args;
use serde::Serialize;
use wlv_cli::pose::{legs, LegPose};
use wlv_kin::VehicleGeometry;

/// Arguments of `wlv pose`.
#[derive(Args, Debug)]
pub struct PoseArgs {
    /// Desired roll, degrees (positive: left side up).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    roll_deg: f64,
    /// Desired pitch, degrees (positive: nose down).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pitch_deg: f64,
    /// Stand height: centre of mass above the plane through the wheel centres, metres.
    #[arg(long, default_value_t = 0.335, allow_negative_numbers = true)]
    height_m: f64,
    /// Print one JSON object instead of a table.
    #[arg(long)]
    json: bool,
    /// Use this scenario's robot (its plant's geometry; a file or a bundled name) and reject
    /// postures past its controller's tilt limit. Default: the thesis's vehicle.
    #[arg(long)]
    scenario: Option<std::path::PathBuf>,
}

#[derive(Serialize)]
struct PoseOut {
    legs: Vec<LegPose>,
}

/// Runs `wlv pose`.
pub fn run(args: &PoseArgs) -> Result<(), Failure> {
    for (name, v) in [
        ("--roll-deg", args.roll_deg),
        ("--pitch-deg", args.pitch_deg),
        ("--height-m", args.height_m),
    ] {
        if !v.is_finite() {
            return Err(Failure::input(anyhow!(
                "{name} must be a finite number, got {v}"
            )));
        }
    }
    let geometry = match &args.scenario {
        None => VehicleGeometry::<f64>::default(),
        Some(path) => {
            let s = wlv_cli::scenario::load(path, &[], None).map_err(Failure::input)?;
            let Some(run) = s.runs.first() else {
                return Err(Failure::input(anyhow!("no run in {}", path.display())));
            };
            let limit = f64::from(run.config.controller.posture_limits.max_tilt_rad).to_degrees();
            for (name, v) in [
                ("--roll-deg", args.roll_deg),
                ("--pitch-deg", args.pitch_deg),
            ] {
                if v.abs() > limit {
                    return Err(Failure::input(anyhow!(
                        "{name} {v}: past the controller's tilt limit of {limit:.1} deg (controller.posture_limits.max_tilt_rad)"
                    )));
                }
            }
            run.config.plant.geometry
        }
    };
    let legs = legs(&geometry, args.roll_deg, args.pitch_deg, args.height_m).map_err(|e| {
        Failure::input(anyhow!(
            "posture roll {} deg, pitch {} deg, height {} m is unreachable: {e}",
            args.roll_deg,
            args.pitch_deg,
            args.height_m
        ))
    })?;
    if args.json {
        let text = serde_json::to_string(&PoseOut { legs }).map_err(Failure::input)?;
        println!("{text}");
    } else {
        println!(
            "posture: roll {:.3} deg, pitch {:.3} deg, stand height {:.4} m",
            args.roll_deg, args.pitch_deg, args.height_m
        );
        println!(
            "{:<4} {:>11} {:>11} {:>10} {:>10}",
            "leg", "hip_deg", "knee_deg", "x_m", "y_m"
        );
        for l in &legs {
            println!(
                "{:<4} {:>11.4} {:>11.4} {:>10.5} {:>10.5}",
                l.leg, l.hip_deg, l.knee_deg, l.x_m, l.y_m
            );
        }
        println!("(x_m, y_m: wheel centre in the hip frame, x forward, y down)");
    }
    Ok(())
}
