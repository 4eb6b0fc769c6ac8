//! Where the controller's model of the vehicle differs from the plant it drives: a copied
//! controller block keeps the geometry, motors and supported mass of the robot it came from.

use crate::SimConfig;
use wlv_ctrl::{Mode, MotorLimits};
use wlv_kin::VehicleGeometry;

/// Relative difference past which two model values differ (the controller's are f32).
const REL_TOL: f64 = 1e-4;
/// Relative difference of the supported mass past which the skyhook's feed-forward is off.
const MASS_TOL: f64 = 0.05;

fn differs(plant: f64, model: f32) -> bool {
    let m = f64::from(model);
    (plant - m).abs() > REL_TOL * plant.abs().max(1.0) || !m.is_finite()
}

fn geometry_fields<T: Copy>(g: &VehicleGeometry<T>) -> [(&'static str, T); 14] {
    [
        ("thigh_length_m", g.thigh_length_m),
        ("calf_length_m", g.calf_length_m),
        ("wheel_radius_m", g.wheel_radius_m),
        ("wheel_width_m", g.wheel_width_m),
        ("hip_front_x_m", g.hip_front_x_m),
        ("hip_rear_x_m", g.hip_rear_x_m),
        ("hip_y_m", g.hip_y_m),
        ("hip_z_m", g.hip_z_m),
        ("wheel_outboard_m", g.wheel_outboard_m),
        ("front_default.hip_rad", g.front_default.hip_rad),
        ("front_default.knee_rad", g.front_default.knee_rad),
        ("rear_default.hip_rad", g.rear_default.hip_rad),
        ("rear_default.knee_rad", g.rear_default.knee_rad),
        ("stand_height_m", g.stand_height_m),
    ]
}

fn motor_mismatches(name: &str, plant: &MotorLimits<f64>, model: &MotorLimits<f32>) -> Vec<String> {
    [
        ("peak_torque_nm", plant.peak_torque_nm, model.peak_torque_nm),
        (
            "continuous_torque_nm",
            plant.continuous_torque_nm,
            model.continuous_torque_nm,
        ),
        (
            "no_load_speed_rad_s",
            plant.no_load_speed_rad_s,
            model.no_load_speed_rad_s,
        ),
    ]
    .into_iter()
    .filter(|(_, p, m)| differs(*p, *m))
    .map(|(field, p, m)| format!("controller.{name}.{field} = {m} but the plant's is {p}"))
    .collect()
}

impl SimConfig {
    /// The mass the four legs carry in the plant (body, payload, thighs and calves; the wheels
    /// stand on the ground), kg: what `controller.skyhook.supported_mass_kg` models.
    pub fn plant_supported_mass_kg(&self) -> f64 {
        let p = &self.plant;
        p.body_mass_kg + p.payload_kg + 4.0 * (p.thigh_mass_kg + p.calf_mass_kg)
    }

    /// Where the controller's model of the vehicle differs from the plant: its geometry, its
    /// motors' limits, and (for `skyhook`) the mass it holds up, each as a sentence naming the
    /// field. Empty when `model_mismatch_deliberate` is set. The scenario loader makes the
    /// geometry and the motors follow the plant unless a file writes them.
    pub fn model_mismatches(&self) -> Vec<String> {
        if self.model_mismatch_deliberate {
            return Vec::new();
        }
        let c = &self.controller;
        let mut out = Vec::new();
        let model = geometry_fields(&c.geometry);
        for ((field, p), (_, m)) in geometry_fields(&self.plant.geometry).iter().zip(model) {
            if differs(*p, m) {
                out.push(format!(
                    "controller.geometry.{field} = {m} but the plant's is {p}"
                ));
            }
        }
        out.extend(motor_mismatches(
            "joint_motor",
            &self.plant.joint_motor,
            &c.joint_motor,
        ));
        out.extend(motor_mismatches(
            "wheel_motor",
            &self.plant.wheel_motor,
            &c.wheel_motor,
        ));
        if c.mode == Mode::Skyhook {
            let plant = self.plant_supported_mass_kg();
            let model = f64::from(c.skyhook.supported_mass_kg);
            if (model - plant).abs() > MASS_TOL * plant || !model.is_finite() {
                out.push(format!(
                    "controller.skyhook.supported_mass_kg = {} but the plant's legs carry \
                     {plant:.2} kg (body {}, payload {}, thighs and calves {:.2}): the weight \
                     feed-forward is off by {:+.0} %",
                    c.skyhook.supported_mass_kg,
                    self.plant.body_mass_kg,
                    self.plant.payload_kg,
                    4.0 * (self.plant.thigh_mass_kg + self.plant.calf_mass_kg),
                    100.0 * (model - plant) / plant
                ));
            }
        }
        out
    }
}
