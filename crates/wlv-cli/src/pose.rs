//! The posture calculator: the joint angles and leg vectors that put the body in a posture.

use serde::Serialize;
use wlv_kin::{LegId, Posture, VehicleGeometry};

/// One leg's answer.
#[derive(Serialize, Debug, Clone, PartialEq)]
pub struct LegPose {
    /// `FL`, `FR`, `RL` or `RR`.
    pub leg: &'static str,
    /// Hip angle, deg.
    pub hip_deg: f64,
    /// Knee angle, deg.
    pub knee_deg: f64,
    /// Wheel centre in the hip frame, forward, m.
    pub x_m: f64,
    /// Wheel centre in the hip frame, down, m.
    pub y_m: f64,
}

/// Every leg's joint angles and wheel centre for a posture of `geometry` (roll positive left
/// side up, pitch positive nose down, stand height above the wheel centres' plane); the error
/// says why it is unreachable.
pub fn legs(
    geometry: &VehicleGeometry<f64>,
    roll_deg: f64,
    pitch_deg: f64,
    height_m: f64,
) -> Result<Vec<LegPose>, String> {
    let posture = Posture {
        roll_rad: roll_deg.to_radians(),
        pitch_rad: pitch_deg.to_radians(),
        stand_height_m: height_m,
    };
    let vectors = geometry.leg_vectors(posture).map_err(|e| e.to_string())?;
    let angles = geometry
        .joint_angles_for(posture)
        .map_err(|e| e.to_string())?;
    Ok(LegId::ALL
        .iter()
        .map(|&leg| {
            let (v, q) = (vectors[leg.index()], angles[leg.index()]);
            LegPose {
                leg: leg.name(),
                hip_deg: q.hip_rad.to_degrees(),
                knee_deg: q.knee_rad.to_degrees(),
                x_m: v.in_hip_m.x,
                y_m: v.in_hip_m.y,
            }
        })
        .collect())
}
