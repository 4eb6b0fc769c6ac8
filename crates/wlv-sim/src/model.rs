//! The plant's description: geometry, masses, contact and motors. Read-only during a run.

use wlv_ctrl::MotorLimits;
use wlv_kin::VehicleGeometry;

/// The physical vehicle (SPEC.md's values by default).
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
    /// Thigh mass, kg. Default 0.3.
    pub thigh_mass_kg: f64,
    /// Calf mass, kg. Default 0.3.
    pub calf_mass_kg: f64,
    /// Wheel mass, kg. Default 2.5.
    pub wheel_mass_kg: f64,
    /// Friction coefficient wheel-ground. Default 0.9 (rapier has one coefficient: the
    /// thesis's dynamic 0.89 cannot be expressed).
    pub friction: f64,
    /// Contact stiffness expressed as rapier's contact natural frequency, Hz. Rapier's
    /// contact is soft only in how it pushes penetration out: the effective stiffness is about
    /// `m_wheel (2 pi f)^2`, so 100 Hz on a 2.5 kg wheel gives the thesis's 1e6 N/m (measured
    /// static penetration 0.17 mm under 178 N). The thesis's 1e4 N s/m damping has no
    /// counterpart: velocity-level contacts are inelastic. Default 100.
    pub contact_natural_frequency_hz: f64,
    /// Damping ratio of that contact spring. Default 3 (= 1e4 / (2 sqrt(1e6 * 2.5))).
    pub contact_damping_ratio: f64,
    /// Hip and knee motors.
    pub joint_motor: MotorLimits<f64>,
    /// Wheel motors.
    pub wheel_motor: MotorLimits<f64>,
}

impl Default for Plant {
    fn default() -> Self {
        Self {
            geometry: VehicleGeometry::default(),
            body_mass_kg: 60.0,
            body_size_m: [0.8, 0.3, 0.1],
            thigh_mass_kg: 0.3,
            calf_mass_kg: 0.3,
            wheel_mass_kg: 2.5,
            friction: 0.9,
            contact_natural_frequency_hz: 100.0,
            contact_damping_ratio: 3.0,
            joint_motor: MotorLimits::thesis_joint(),
            wheel_motor: MotorLimits::thesis_wheel(),
        }
    }
}

impl Plant {
    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.body_mass_kg + 4.0 * (self.thigh_mass_kg + self.calf_mass_kg + self.wheel_mass_kg)
    }
}
