//! Errors of wlv-ctrl.

use core::fmt;
use wlv_kin::{KinError, Real};

/// A parameter is out of its allowed range.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ParamError<T> {
    /// A controller parameter; `field` is its path in `Params` (e.g. `vmc.kpz`).
    Invalid {
        /// The field.
        field: &'static str,
        /// Its value.
        value: T,
        /// The allowed range, in words.
        allowed: &'static str,
    },
    /// The controller's copy of the vehicle geometry is invalid.
    Geometry(KinError<T>),
}

impl<T: Real> fmt::Display for ParamError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ParamError::Invalid {
                field,
                value,
                allowed,
            } => write!(
                f,
                "controller parameter `{field}` = {} is invalid: allowed {allowed}",
                value.to_f64()
            ),
            ParamError::Geometry(e) => write!(f, "controller geometry: {e}"),
        }
    }
}

impl<T: Real> core::error::Error for ParamError<T> {}

/// `Ok` if `value` is finite and `ok`, else the error naming `field` and its `allowed` range.
pub(crate) fn check<T: Real>(
    field: &'static str,
    value: T,
    ok: bool,
    allowed: &'static str,
) -> Result<(), ParamError<T>> {
    if value.is_finite() && ok {
        Ok(())
    } else {
        Err(ParamError::Invalid {
            field,
            value,
            allowed,
        })
    }
}
