//! The plant's description: geometry, masses, contact and motors. Read-only during a run.

use crate::{SimError, WheelContact, WheelModel};
use wlv_ctrl::MotorLimits;
use wlv_kin::VehicleGeometry;

/// The physical vehicle (the thesis's values by default; see docs/vehicle.md).
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Plant {
    /// Geometry (lengths, hip positions, default posture).
    pub geometry: VehicleGeometry<f64>,
    /// Body + load, kg (one rigid brick). Default 60.
    pub body_mass_kg: f64,
    /// The brick's size (x, y, z), m. Default 0.80 x 0.30 x 0.10.
    pub body_size_m: [f64; 3],
    /// A payload on the body, kg (a 0.1 m cube). Default 0. The body frame stays at the
    /// brick's centre; the centre of mass moves, and the controller is not told.
    pub payload_kg: f64,
    /// Where the payload sits in the body frame, m. Default the brick's centre.
    pub payload_position_m: [f64; 3],
    /// Thigh mass, kg. Default 0.3.
    pub thigh_mass_kg: f64,
    /// Calf mass, kg. Default 0.3.
    pub calf_mass_kg: f64,
    /// Wheel mass, kg. Default 2.5.
    pub wheel_mass_kg: f64,
    /// How the wheels meet the ground: ball or tyre, and rolling resistance.
    pub wheel: WheelContact,
    /// Friction coefficient wheel-ground. Default 0.9 (rapier has one coefficient: the
    /// thesis's dynamic 0.89 cannot be expressed).
    pub friction: f64,
    /// Contact stiffness expressed as rapier's contact natural frequency, Hz. Rapier's
    /// contact is rigid at velocity level and soft only in how it pushes penetration out, with
    /// a stiffness of about `m_eff (2 pi f)^2`, `m_eff` the effective mass rapier sees at the
    /// contact. 100 Hz gives the thesis's 1e6 N/m: measured from the static penetration under
    /// each wheel's load, 1.02e6, 1.00e6 and 1.07e6 N/m at stand heights 0.25, 0.335 and 0.42 m
    /// (`m_eff` changes with the legs' posture; tests/tyre.rs holds it within 20 %). Default
    /// 100.
    pub contact_natural_frequency_hz: f64,
    /// Damping ratio of that penetration correction. Default 3: the ratio the thesis's
    /// 1e4 N s/m would have on 1e6 N/m and a 2.5 kg wheel (1e4 / (2 sqrt(1e6 * 2.5))), but it
    /// only shapes how penetration is pushed out; the contact itself is inelastic (no rebound),
    /// so the thesis's damping has no exact counterpart.
    pub contact_damping_ratio: f64,
    /// Hip and knee motors.
    pub joint_motor: MotorLimits<f64>,
    /// Wheel motors.
    pub wheel_motor: MotorLimits<f64>,
    /// Mechanical end stops on the hips and knees: each hip at the edges of its branch's
    /// domain (Eq 3-1), each knee 1 deg from straight and `knee_fold_stop_deg` from fully
    /// folded. Default true (a robot has them; without them a limp leg folds through itself).
    pub joint_stops: bool,
    /// How far from fully folded the knees' stop is, deg. Default 20.
    pub knee_fold_stop_deg: f64,
}

impl Plant {
    /// The end stops of a leg's hip and knee, rad (joint angles as the kinematics count them).
    pub fn joint_stops(&self, branch: wlv_kin::Branch) -> [[f64; 2]; 2] {
        let (h0, h1) = branch.hip_domain::<f64>();
        let fold = std::f64::consts::PI - self.knee_fold_stop_deg.to_radians();
        let straight = 1f64.to_radians();
        let knee = match branch {
            wlv_kin::Branch::Elbow => [-fold, -straight],
            wlv_kin::Branch::Knee => [straight, fold],
        };
        [[h0, h1], knee]
    }
}

impl Default for Plant {
    fn default() -> Self {
        Self {
            geometry: VehicleGeometry::default(),
            body_mass_kg: 60.0,
            body_size_m: [0.8, 0.3, 0.1],
            payload_kg: 0.0,
            payload_position_m: [0.0, 0.0, 0.0],
            thigh_mass_kg: 0.3,
            calf_mass_kg: 0.3,
            wheel_mass_kg: 2.5,
            wheel: WheelContact::default(),
            friction: 0.9,
            contact_natural_frequency_hz: 100.0,
            contact_damping_ratio: 3.0,
            joint_motor: MotorLimits::thesis_joint(),
            wheel_motor: MotorLimits::thesis_wheel(),
            joint_stops: true,
            knee_fold_stop_deg: 20.0,
        }
    }
}

impl Plant {
    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.body_mass_kg
            + self.payload_kg
            + 4.0 * (self.thigh_mass_kg + self.calf_mass_kg + self.wheel_mass_kg)
    }
}

fn motor(prefix: &str, m: &MotorLimits<f64>) -> Result<(), SimError> {
    for (name, v) in [
        ("peak_torque_nm", m.peak_torque_nm),
        ("continuous_torque_nm", m.continuous_torque_nm),
        ("no_load_speed_rad_s", m.no_load_speed_rad_s),
    ] {
        if !(v.is_finite() && v > 0.0) {
            return Err(SimError::invalid(format!("{prefix}.{name}"), v, "> 0"));
        }
    }
    if m.continuous_torque_nm > m.peak_torque_nm {
        return Err(SimError::invalid(
            format!("{prefix}.continuous_torque_nm"),
            m.continuous_torque_nm,
            format!("<= peak_torque_nm ({})", m.peak_torque_nm),
        ));
    }
    Ok(())
}

impl Plant {
    /// Checks every field; the error names it (`plant.body_mass_kg`).
    pub fn validate(&self) -> Result<(), SimError> {
        self.geometry
            .validate()
            .map_err(|e| SimError::geometry("plant.geometry", e))?;
        self.validate_masses()?;
        self.validate_body()?;
        let f = self.friction;
        if !(f.is_finite() && (0.0..=3.0).contains(&f)) {
            return Err(SimError::invalid("plant.friction", f, "0..3"));
        }
        self.validate_wheel()?;
        motor("plant.joint_motor", &self.joint_motor)?;
        motor("plant.wheel_motor", &self.wheel_motor)
    }

    /// Checks the masses and the contact's natural frequency and damping ratio.
    fn validate_masses(&self) -> Result<(), SimError> {
        for (field, v, max) in [
            ("plant.body_mass_kg", self.body_mass_kg, 1e4),
            ("plant.thigh_mass_kg", self.thigh_mass_kg, 1e3),
            ("plant.calf_mass_kg", self.calf_mass_kg, 1e3),
            ("plant.wheel_mass_kg", self.wheel_mass_kg, 1e3),
            (
                "plant.contact_natural_frequency_hz",
                self.contact_natural_frequency_hz,
                1e4,
            ),
            (
                "plant.contact_damping_ratio",
                self.contact_damping_ratio,
                100.0,
            ),
        ] {
            if !(v.is_finite() && v > 0.0 && v <= max) {
                return Err(SimError::invalid(field, v, format!("0 < value <= {max}")));
            }
        }
        Ok(())
    }

    /// Checks the body's size and the payload's mass and position on it.
    fn validate_body(&self) -> Result<(), SimError> {
        for (i, v) in self.body_size_m.iter().enumerate() {
            if !(v.is_finite() && *v > 0.0 && *v <= 10.0) {
                return Err(SimError::invalid(
                    format!("plant.body_size_m[{i}]"),
                    *v,
                    "0 < size <= 10 m",
                ));
            }
        }
        if !(self.payload_kg.is_finite() && (0.0..=1e3).contains(&self.payload_kg)) {
            return Err(SimError::invalid(
                "plant.payload_kg",
                self.payload_kg,
                "0..1000",
            ));
        }
        for (i, (v, half)) in self
            .payload_position_m
            .iter()
            .zip(self.body_size_m)
            .enumerate()
        {
            if !(v.is_finite() && v.abs() <= half) {
                return Err(SimError::invalid(
                    format!("plant.payload_position_m[{i}]"),
                    *v,
                    "on the body: |x| <= its size along that axis",
                ));
            }
        }
        Ok(())
    }

    /// Checks the wheel's crown, tread stiffness and rolling resistance.
    fn validate_wheel(&self) -> Result<(), SimError> {
        let w = &self.wheel;
        let crown_max = (self.geometry.wheel_width_m / 2.0).min(self.geometry.wheel_radius_m);
        if w.model != WheelModel::Ball
            && !(w.crown_radius_m.is_finite()
                && w.crown_radius_m > 0.0
                && w.crown_radius_m <= crown_max)
        {
            return Err(SimError::invalid(
                "plant.wheel.crown_radius_m",
                w.crown_radius_m,
                format!("0 < crown <= half the wheel's width and its radius ({crown_max} m)"),
            ));
        }
        if !(w.tread_stiffness_n_m.is_finite() && w.tread_stiffness_n_m > 0.0) {
            return Err(SimError::invalid(
                "plant.wheel.tread_stiffness_n_m",
                w.tread_stiffness_n_m,
                "> 0 N/m",
            ));
        }
        if !(w.rolling_resistance.is_finite() && (0.0..=0.5).contains(&w.rolling_resistance)) {
            return Err(SimError::invalid(
                "plant.wheel.rolling_resistance",
                w.rolling_resistance,
                "0..0.5",
            ));
        }
        Ok(())
    }
}
