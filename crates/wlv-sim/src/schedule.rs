//! Setpoint schedules: piecewise-linear signals of time, like the thesis's signal builder.

use wlv_ctrl::{HeightReference, Setpoint};

/// A piecewise-linear signal through `(t_s, value)` points, held constant before the first
/// and after the last. Empty means zero.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Signal(pub Vec<[f64; 2]>);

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
}

impl Default for SetpointSchedule {
    fn default() -> Self {
        Self {
            roll_deg: Signal::default(),
            pitch_deg: Signal::default(),
            height_m: Signal::constant(0.335),
            height_reference: HeightReference::Ground,
            wheel_speed_deg_s: Signal::default(),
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
        }
    }
}
