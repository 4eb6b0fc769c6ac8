//! Your own controller in the simulator: a deliberately simple one, with every recorder,
//! metric and scenario of `wlv run` unchanged.
//!
//! The controller: each joint is a PD servo on the angles that the inverse kinematics gives
//! for a posture; that posture's pitch is the set point plus a PD on the IMU's pitch error, so
//! the legs' sag under the load is corrected; the wheels follow their speed with a P loop.
//!
//! ```sh
//! cargo run --release -p wlv-cli --example own_controller [OUT_DIR]
//! ```
//! runs the bundled `step-test` scenario (stand, then pitch to 10 deg at 1 s) with it and
//! writes the same MCAP, CSV and plot as `wlv run` into `OUT_DIR` (default
//! `out/own-controller`).

use std::path::{Path, PathBuf};
use wlv_cli::experiment::run::{run_variant_with, RunOptions, RunOutput};
use wlv_cli::scenario;
use wlv_ctrl::{Command, HeightReference, LegTorques, Sensors, Setpoint, VehicleController};
use wlv_kin::{JointAngles, Posture, VehicleGeometry};

/// A PD on pitch over joint servos.
struct PitchPd {
    geometry: VehicleGeometry<f32>,
    /// Pitch correction per radian of error, and per rad/s of pitch rate.
    kp_pitch: f32,
    kd_pitch: f32,
    /// Joint servo, N m/rad and N m s/rad.
    kp_joint: f32,
    kd_joint: f32,
    /// Wheel speed loop, N m per rad/s.
    kp_wheel: f32,
    /// Last reachable joint targets (kept when a posture is out of reach).
    targets: [JointAngles<f32>; 4],
}

impl PitchPd {
    fn new(geometry: VehicleGeometry<f32>) -> Self {
        let targets = wlv_kin::LegId::ALL.map(|leg| geometry.default_angles(leg));
        Self {
            geometry,
            kp_pitch: 1.0,
            kd_pitch: 0.05,
            kp_joint: 600.0,
            kd_joint: 15.0,
            kp_wheel: 2.0,
            targets,
        }
    }
}

impl VehicleController<f32> for PitchPd {
    fn step(&mut self, s: &Sensors<f32>, sp: &Setpoint<f32>) -> Command<f32> {
        let pitch = s.imu.attitude.pitch_rad;
        let pitch_rate = s.imu.angular_velocity_rad_s.y;
        let stand_height_m = match sp.height_reference {
            HeightReference::Ground => sp.height_m,
            HeightReference::World => sp.height_m - self.geometry.wheel_radius_m,
        };
        let posture = Posture {
            roll_rad: sp.roll_rad,
            pitch_rad: sp.pitch_rad + self.kp_pitch * (sp.pitch_rad - pitch)
                - self.kd_pitch * pitch_rate,
            stand_height_m,
        };
        if let Ok(q) = self.geometry.joint_angles_for(posture) {
            self.targets = q;
        }
        let mut cmd = Command::default();
        for ((out, q), l) in cmd.legs.iter_mut().zip(self.targets).zip(s.legs) {
            *out = LegTorques {
                hip_nm: self.kp_joint * (q.hip_rad - l.hip_rad) - self.kd_joint * l.hip_rad_s,
                knee_nm: self.kp_joint * (q.knee_rad - l.knee_rad) - self.kd_joint * l.knee_rad_s,
                wheel_nm: self.kp_wheel * (sp.wheel_speed_rad_s - l.wheel_rad_s),
            };
        }
        cmd
    }
}

/// Runs `step-test` (its first variant's plant, terrain and set points; `sets` as `--set`)
/// with [`PitchPd`], writing the logs into `out` if given.
fn run(sets: &[String], out: Option<&Path>) -> anyhow::Result<RunOutput> {
    let s = scenario::load(Path::new("step-test"), sets, Some("vmc"))?;
    let run = &s.runs[0];
    let geometry = wlv_kin::VehicleGeometry::<f32>::default();
    let opts = RunOptions {
        out_dir: out.map(Path::to_path_buf),
        ..RunOptions::default()
    };
    if let Some(dir) = out {
        std::fs::create_dir_all(dir)?;
    }
    run_variant_with(&s, run, &opts, Some(Box::new(PitchPd::new(geometry))))
}

fn main() -> anyhow::Result<()> {
    let dir = std::env::args()
        .nth(1)
        .map_or_else(|| PathBuf::from("out/own-controller"), PathBuf::from);
    let out = run(&[], Some(&dir))?;
    let m = &out.result.metrics;
    println!(
        "step-test with a PD on pitch: {}; pitch {:.2} deg at the end (asked 10), knee peak {:.1} N m",
        out.result.outcome,
        out.trace.last().map_or(f64::NAN, |r| r.pitch_deg),
        m.peak_knee_torque_nm
    );
    println!(
        "wrote {} into {}",
        out.result.files.join(", "),
        dir.display()
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The user's controller drives the simulation: the body follows its pitch step, and the
    /// pitch loop is what takes out the legs' sag (without it the joint servos alone sag).
    #[test]
    fn a_pd_on_pitch_follows_the_step() -> anyhow::Result<()> {
        let sets = [
            "duration_s=4.0".to_string(),
            "metrics.from_s=3.0".to_string(),
        ];
        let out = run(&sets, None)?;
        assert_eq!(out.result.outcome, "completed", "{:?}", out.result.failure);
        let end = out.trace.last().map_or(f64::NAN, |r| r.pitch_deg);
        assert!((end - 10.0).abs() < 0.3, "pitch at the end {end} deg");
        // the controller's torques reached the plant
        assert!(out.result.metrics.peak_knee_torque_nm > 5.0);
        Ok(())
    }
}
