//! Setpoint schedules: piecewise-linear signals of time, like the thesis's signal builder.

use crate::{Plant, SimError};
use wlv_ctrl::{HeightReference, Setpoint};

/// A piecewise-linear signal through `(t_s, value)` points, held constant before the first
/// and after the last. Empty means zero. Two points at the same time make a step. In a
/// scenario file it is either a number (a constant) or a list of `[t_s, value]` pairs.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(from = "SignalRepr"))]
pub struct Signal(pub Vec<[f64; 2]>);

/// What a scenario may write for a signal.
#[cfg(feature = "serde")]
#[derive(serde::Deserialize)]
#[serde(untagged, expecting = "a number or a list of [t_s, value] pairs")]
enum SignalRepr {
    Constant(f64),
    Points(Vec<[f64; 2]>),
}

#[cfg(feature = "serde")]
impl From<SignalRepr> for Signal {
    fn from(r: SignalRepr) -> Self {
        match r {
            SignalRepr::Constant(v) => Signal::constant(v),
            SignalRepr::Points(p) => Signal(p),
        }
    }
}

impl Signal {
    /// A constant.
    pub fn constant(v: f64) -> Self {
        Signal(vec![[0.0, v]])
    }

    /// The value at time `t_s`.
    pub fn at(&self, t_s: f64) -> f64 {
        let pts = &self.0;
        let (Some(first), Some(last)) = (pts.first(), pts.last()) else {
            return 0.0;
        };
        if t_s <= first[0] {
            return first[1];
        }
        for w in pts.windows(2) {
            let ([t0, v0], [t1, v1]) = (w[0], w[1]);
            if t_s <= t1 {
                return if t1 > t0 {
                    v0 + (v1 - v0) * (t_s - t0) / (t1 - t0)
                } else {
                    v1
                };
            }
        }
        last[1]
    }
}

/// What the operator asks for over a run.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct SetpointSchedule {
    /// Roll, degrees.
    pub roll_deg: Signal,
    /// Pitch, degrees (positive nose down).
    pub pitch_deg: Signal,
    /// Height, m (stand height, or world height of the centre of mass).
    pub height_m: Signal,
    /// Which height.
    pub height_reference: HeightReference,
    /// Wheel speed, degrees per second.
    pub wheel_speed_deg_s: Signal,
    /// Forward speed over the ground, m/s (added to the wheel speed).
    pub speed_m_s: Signal,
    /// Yaw rate, degrees per second, positive turning left. Setting it (even to 0) turns on
    /// skid steering: the yaw loop then holds this rate; unset, the four wheels aim at one speed.
    pub yaw_rate_deg_s: Signal,
}

impl Default for SetpointSchedule {
    fn default() -> Self {
        Self {
            roll_deg: Signal::default(),
            pitch_deg: Signal::default(),
            height_m: Signal::constant(0.335),
            height_reference: HeightReference::Ground,
            wheel_speed_deg_s: Signal::default(),
            speed_m_s: Signal::default(),
            yaw_rate_deg_s: Signal::default(),
        }
    }
}

impl SetpointSchedule {
    /// The setpoint at time `t_s`.
    pub fn at(&self, t_s: f64) -> Setpoint<f32> {
        Setpoint {
            roll_rad: self.roll_deg.at(t_s).to_radians() as f32,
            pitch_rad: self.pitch_deg.at(t_s).to_radians() as f32,
            height_m: self.height_m.at(t_s) as f32,
            height_reference: self.height_reference,
            wheel_speed_rad_s: self.wheel_speed_deg_s.at(t_s).to_radians() as f32,
            speed_m_s: self.speed_m_s.at(t_s) as f32,
            yaw_rate_rad_s: self.yaw_rate_deg_s.at(t_s).to_radians() as f32,
            yaw_control: !self.yaw_rate_deg_s.0.is_empty(),
        }
    }
}

impl Signal {
    /// Checks the points are finite, in time order, and their values within `lo..=hi`.
    pub fn validate(&self, field: &str, lo: f64, hi: f64, allowed: &str) -> Result<(), SimError> {
        let mut last_t = f64::NEG_INFINITY;
        for (i, [t, v]) in self.0.iter().copied().enumerate() {
            if !(t.is_finite() && t >= last_t) {
                return Err(SimError::invalid(
                    format!("{field}[{i}]"),
                    t,
                    "finite times in increasing order, s",
                ));
            }
            if !(v.is_finite() && (lo..=hi).contains(&v)) {
                return Err(SimError::invalid(format!("{field}[{i}]"), v, allowed));
            }
            last_t = t;
        }
        Ok(())
    }

    /// The largest |value|.
    pub fn max_abs(&self) -> f64 {
        self.0.iter().map(|p| p[1].abs()).fold(0.0, f64::max)
    }
}

impl SetpointSchedule {
    /// Checks every signal against what the plant can do.
    pub fn validate(&self, plant: &Plant) -> Result<(), SimError> {
        self.roll_deg
            .validate("setpoint.roll_deg", -30.0, 30.0, "-30..30 deg")?;
        self.pitch_deg
            .validate("setpoint.pitch_deg", -30.0, 30.0, "-30..30 deg")?;
        let g = &plant.geometry;
        let reach = g.thigh_length_m + g.calf_length_m;
        let top = reach + g.wheel_radius_m + g.hip_z_m.abs();
        self.height_m.validate(
            "setpoint.height_m",
            0.05,
            top,
            &format!("0.05..{top:.3} m (the legs' reach)"),
        )?;
        let w = plant.wheel_motor.no_load_speed_rad_s.to_degrees();
        self.wheel_speed_deg_s.validate(
            "setpoint.wheel_speed_deg_s",
            -w,
            w,
            &format!("|speed| <= the wheel motor's no-load speed, {w:.0} deg/s"),
        )?;
        let v = plant.wheel_motor.no_load_speed_rad_s * g.wheel_radius_m;
        self.speed_m_s.validate(
            "setpoint.speed_m_s",
            -v,
            v,
            &format!("|speed| <= the wheels' no-load ground speed, {v:.2} m/s"),
        )?;
        self.yaw_rate_deg_s
            .validate("setpoint.yaw_rate_deg_s", -360.0, 360.0, "-360..360 deg/s")
    }
}
