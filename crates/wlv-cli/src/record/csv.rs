//! The CSV layout: one row per logged sample, one column per number, units in the names.

use super::trace::{joint_name, leg_name, JOINTS};
use crate::output;
use anyhow::{Context, Result};
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use wlv_ctrl::Setpoint;
use wlv_kin::LegId;
use wlv_sim::Sample;

/// The CSV header: one column per number, units in the names.
pub fn header() -> Vec<String> {
    let mut h: Vec<String> = [
        "t_s",
        "x_m",
        "y_m",
        "z_m",
        "roll_deg",
        "pitch_deg",
        "yaw_deg",
        "speed_m_s",
        "desired_roll_deg",
        "desired_pitch_deg",
        "desired_height_m",
        "virtual_roll_deg",
        "virtual_pitch_deg",
        "virtual_stand_height_m",
        "stand_height_m",
        "imu_roll_deg",
        "imu_pitch_deg",
        "vertical_speed_m_s",
        "estimated_height_m",
        "estimated_vertical_speed_m_s",
        "estimated_roll_deg",
        "estimated_pitch_deg",
    ]
    .iter()
    .map(|s| (*s).to_string())
    .collect();
    for k in 0..JOINTS {
        let n = joint_name(k);
        for suffix in [
            "angle_deg",
            "speed_deg_s",
            "commanded_torque_nm",
            "torque_nm",
        ] {
            h.push(format!("{n}_{suffix}"));
        }
    }
    for leg in LegId::ALL {
        let n = leg_name(leg);
        for suffix in [
            "contact_fx_n",
            "contact_fy_n",
            "contact_fz_n",
            "vmc_fx_n",
            "vmc_fz_n",
            "desired_x_m",
            "desired_down_m",
        ] {
            h.push(format!("{n}_{suffix}"));
        }
    }
    h
}

/// The CSV row of a sample, in [`header`]'s order.
pub fn row(s: &Sample, sp: &Setpoint<f32>) -> Vec<f64> {
    let d = &s.diagnostics;
    let deg = |r: f32| f64::from(r).to_degrees();
    let mut r = vec![
        s.t_s,
        s.position_m.x,
        s.position_m.y,
        s.position_m.z,
        s.attitude.roll_rad.to_degrees(),
        s.attitude.pitch_rad.to_degrees(),
        s.attitude.yaw_rad.to_degrees(),
        s.velocity_m_s.x,
        deg(sp.roll_rad),
        deg(sp.pitch_rad),
        f64::from(sp.height_m),
        deg(d.virtual_posture.roll_rad),
        deg(d.virtual_posture.pitch_rad),
        f64::from(d.virtual_posture.stand_height_m),
        f64::from(d.measured_stand_height_m),
        deg(s.sensors.imu.attitude.roll_rad),
        deg(s.sensors.imu.attitude.pitch_rad),
        s.velocity_m_s.z,
        f64::from(d.world_height_estimate_m),
        f64::from(d.vertical_velocity_estimate_m_s),
        deg(d.attitude.roll_rad),
        deg(d.attitude.pitch_rad),
    ];
    for j in &s.joints {
        r.extend([
            j.angle_rad.to_degrees(),
            j.speed_rad_s.to_degrees(),
            j.commanded_nm,
            j.applied_nm,
        ]);
    }
    for (i, l) in d.legs.iter().enumerate() {
        let f = s.contact_force_n[i];
        r.extend([
            f.x,
            f.y,
            f.z,
            f64::from(l.virtual_force_n.x),
            f64::from(l.virtual_force_n.y),
            f64::from(l.desired_m.x),
            f64::from(l.desired_m.y),
        ]);
    }
    r
}

/// A run's CSV log, written to a temporary sibling until [`CsvLog::finish`] renames it.
pub struct CsvLog {
    writer: ::csv::Writer<BufWriter<File>>,
    path: PathBuf,
}

impl CsvLog {
    /// Creates the temporary file and writes the header.
    pub fn create(path: &Path) -> Result<Self> {
        let tmp = output::temp_path(path);
        let file =
            File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut writer = ::csv::Writer::from_writer(BufWriter::new(file));
        writer
            .write_record(header())
            .with_context(|| format!("cannot write {}", tmp.display()))?;
        Ok(Self {
            writer,
            path: path.to_path_buf(),
        })
    }

    /// One row.
    pub fn write(&mut self, s: &Sample, sp: &Setpoint<f32>) -> Result<()> {
        self.writer
            .serialize(row(s, sp))
            .with_context(|| format!("cannot write {}", output::temp_path(&self.path).display()))
    }

    /// Flushes, syncs and renames the file to its name.
    pub fn finish(self) -> Result<PathBuf> {
        let inner = self
            .writer
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {e}", self.path.display()))?;
        let file = inner
            .into_inner()
            .map_err(|e| anyhow::anyhow!("cannot write {}: {}", self.path.display(), e.error()))?;
        file.sync_all()?;
        output::commit(&self.path)?;
        Ok(self.path)
    }
}
