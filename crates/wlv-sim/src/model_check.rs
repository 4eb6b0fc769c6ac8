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

/// A set stand height this far from the plant's own (a share of it) warns: the body sinks or
/// rises that much at the start.
const STAND_TOL: f64 = 0.1;

impl SimConfig {
    /// What a robot builder should hear before running: a height set point far from the
    /// plant's stand height (the body sinks or rises at the start), and the static torque the
    /// hips and knees need to hold the body at the plant's standing posture against the
    /// motors' continuous and peak ratings (a plain calculation: each leg carries a quarter of
    /// the supported weight, `tau = J^T f` at the default joint angles, Eq 4-9). Sentences
    /// naming the fields; empty when nothing is wrong.
    pub fn design_warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let g = &self.plant.geometry;
        let (set, reference) = (
            self.setpoint.height_m.at(0.0),
            self.setpoint.height_reference,
        );
        let set_stand = match reference {
            wlv_ctrl::HeightReference::Ground => set,
            wlv_ctrl::HeightReference::World => set - g.wheel_radius_m,
        };
        if (set_stand - g.stand_height_m).abs() > STAND_TOL * g.stand_height_m {
            out.push(format!(
                "setpoint.height_m = {set} ({reference:?} reference) asks a stand height of \
                 {set_stand:.3} m; the plant stands at {:.3} m (plant.geometry.stand_height_m): \
                 the body {} {:.3} m at the start",
                g.stand_height_m,
                if set_stand < g.stand_height_m {
                    "sinks"
                } else {
                    "rises"
                },
                (set_stand - g.stand_height_m).abs()
            ));
        }
        let weight_n = self.plant_supported_mass_kg() * wlv_ctrl::GRAVITY_M_S2;
        let links = g.links();
        let m = &self.plant.joint_motor;
        let mut need = [0.0f64; 2];
        for leg in wlv_kin::LegId::ALL {
            let (_, j) = links.wheel_and_jacobian(g.default_angles(leg));
            // the ground's push up on the wheel, (x forward, y down): (0, -W/4)
            for (n, col) in need.iter_mut().zip([0, 1]) {
                *n = n.max((j[(1, col)] * weight_n / 4.0).abs());
            }
        }
        for (joint, tau) in ["hips", "knees"].into_iter().zip(need) {
            if tau > m.peak_torque_nm {
                out.push(format!(
                    "the {joint} need {tau:.0} N m to hold the body standing, more than the \
                     motors' peak {} N m (plant.joint_motor.peak_torque_nm): the legs cannot \
                     carry {:.0} kg",
                    m.peak_torque_nm,
                    self.plant_supported_mass_kg()
                ));
            } else if tau > m.continuous_torque_nm {
                out.push(format!(
                    "the {joint} need {tau:.0} N m to hold the body standing, more than the \
                     motors' continuous {} N m (plant.joint_motor.continuous_torque_nm): they \
                     overheat standing still",
                    m.continuous_torque_nm
                ));
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use crate::SimConfig;

    /// The thesis's vehicle stands within its motors; ten tonnes on its legs do not; a set
    /// point far from the stand height is named.
    #[test]
    fn design_warnings_name_what_the_legs_cannot_carry() {
        let mut c = SimConfig::default();
        assert!(c.design_warnings().is_empty(), "{:?}", c.design_warnings());
        // the static knee torque by hand: a quarter of the weight times the knee's lever
        let (_, j) = c
            .plant
            .geometry
            .links()
            .wheel_and_jacobian(c.plant.geometry.default_angles(wlv_kin::LegId::FrontLeft));
        let knee = (j[(1, 1)] * c.plant_supported_mass_kg() * 9.80665 / 4.0).abs();
        assert!(knee > 1.0 && knee < 50.0, "{knee}");
        c.plant.body_mass_kg = 10_000.0;
        let w = c.design_warnings();
        assert!(
            w.iter()
                .any(|w| w.contains("knees") && w.contains("cannot carry")),
            "{w:?}"
        );
        // enough to overheat, not to fall: over the continuous rating, under the peak
        let mut c = SimConfig::default();
        let (supported, body) = (c.plant_supported_mass_kg(), c.plant.body_mass_kg);
        let scale = 1.5 * c.plant.joint_motor.continuous_torque_nm / knee;
        c.plant.body_mass_kg = supported * scale - (supported - body);
        let w = c.design_warnings();
        assert!(
            w.iter()
                .any(|w| w.contains("knees") && w.contains("overheat")),
            "{w:?}"
        );
        let mut c = SimConfig::default();
        c.setpoint.height_m = crate::Signal::constant(c.plant.geometry.stand_height_m - 0.1);
        let w = c.design_warnings();
        assert!(w.iter().any(|w| w.contains("sinks 0.100 m")), "{w:?}");
    }
}
