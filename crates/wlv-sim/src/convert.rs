//! The one place where rapier's glam types meet wlv-kin's.

use rapier3d::prelude::{Real, Vector};

/// wlv-kin vector (f64) to rapier's.
pub fn v3(v: wlv_kin::Vec3<f64>) -> Vector {
    Vector::new(v.x as Real, v.y as Real, v.z as Real)
}

/// rapier's vector to wlv-kin's (f64).
pub fn k3(v: Vector) -> wlv_kin::Vec3<f64> {
    wlv_kin::Vec3::new(f64::from(v.x), f64::from(v.y), f64::from(v.z))
}
