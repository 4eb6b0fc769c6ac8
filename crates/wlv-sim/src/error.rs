//! Errors of wlv-sim.

use thiserror::Error;
use wlv_ctrl::ParamError;
use wlv_kin::KinError;

/// Why a simulation could not be set up.
#[derive(Debug, Error)]
pub enum SimError {
    /// The terrain mesh was rejected.
    #[error("terrain mesh rejected by rapier: {0}")]
    Terrain(String),
    /// The multibody could not be assembled.
    #[error("vehicle assembly failed: {0}")]
    Assembly(&'static str),
    /// A field of the configuration is out of its range.
    #[error("`{field}` = {value} is invalid: allowed {allowed}")]
    Config {
        /// The field's path in [`crate::SimConfig`], e.g. `controller.vmc.kpz`.
        field: String,
        /// Its value, as written (a number, or the text of a choice).
        value: String,
        /// The allowed range or choices, in words.
        allowed: String,
    },
    /// A reading from a plant outside wlv that cannot be used: that plant diverged.
    #[error("the plant's reading at t = {t_s:.3} s is not finite: `{field}` = {value}")]
    Reading {
        /// When, s.
        t_s: f64,
        /// Which reading, e.g. `legs[2].knee_rad`.
        field: String,
        /// Its value (a NaN or an infinity).
        value: f32,
    },
}

impl SimError {
    /// A field out of its range.
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        SimError::Config {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// A geometry error, with `prefix` the geometry's path (`plant.geometry`).
    pub(crate) fn geometry(prefix: &str, e: KinError<f64>) -> Self {
        match e {
            KinError::InvalidGeometry {
                field,
                value,
                allowed,
            } => SimError::invalid(format!("{prefix}.{field}"), value, allowed),
            other => SimError::invalid(
                format!("{prefix}.stand_height_m"),
                f64::NAN,
                format!("a stand height the default posture reaches ({other})"),
            ),
        }
    }

    /// A controller-parameter error (paths under `controller`).
    pub(crate) fn controller(e: ParamError<f32>) -> Self {
        match e {
            ParamError::Invalid {
                field,
                value,
                allowed,
            } => SimError::invalid(format!("controller.{field}"), f64::from(value), allowed),
            ParamError::Geometry(k) => {
                let k = match k {
                    KinError::InvalidGeometry {
                        field,
                        value,
                        allowed,
                    } => KinError::InvalidGeometry {
                        field,
                        value: f64::from(value),
                        allowed,
                    },
                    _ => KinError::InvalidGeometry {
                        field: "stand_height_m",
                        value: f64::NAN,
                        allowed: "reachable",
                    },
                };
                SimError::geometry("controller.geometry", k)
            }
        }
    }
}
