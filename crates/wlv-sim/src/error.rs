//! Errors of wlv-sim.

use thiserror::Error;

/// Why a simulation could not be set up.
#[derive(Debug, Error)]
pub enum SimError {
    /// The terrain mesh was rejected.
    #[error("terrain mesh rejected by rapier: {0}")]
    Terrain(String),
    /// The multibody could not be assembled.
    #[error("vehicle assembly failed: {0}")]
    Assembly(&'static str),
    /// The controller's parameters are invalid.
    #[error("{0}")]
    Controller(String),
    /// The configuration is invalid.
    #[error("invalid simulation config: {field} = {value}: allowed {allowed}")]
    Config {
        /// Field.
        field: &'static str,
        /// Value.
        value: f64,
        /// Allowed range.
        allowed: &'static str,
    },
}
