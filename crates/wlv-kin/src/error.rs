//! The errors of wlv-kin: small `Copy` values that say what failed, where, and by how much.

use crate::{Joint, LegId, Real};
use core::fmt;

/// Why a kinematic computation has no answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum KinError<T> {
    /// An input was NaN or infinite; `input` names it.
    NonFinite {
        /// The leg, when the input belongs to one.
        leg: Option<LegId>,
        /// Which input.
        input: &'static str,
    },
    /// The target is farther from the hip than the straight leg reaches.
    TooFar {
        /// The leg, when known.
        leg: Option<LegId>,
        /// Distance hip to target, m.
        distance_m: T,
        /// The longest reach (`l1 + l2`), m.
        reach_m: T,
    },
    /// The target is nearer to the hip than the fully folded leg reaches.
    TooNear {
        /// The leg, when known.
        leg: Option<LegId>,
        /// Distance hip to target, m.
        distance_m: T,
        /// The shortest reach (`|l1 - l2|`), m.
        reach_m: T,
    },
    /// The solution lies outside the joint domain of Eq 3-1 (or its mirror for rear legs).
    OutsideJointDomain {
        /// The leg, when known.
        leg: Option<LegId>,
        /// Which joint.
        joint: Joint,
        /// The angle the target needs, rad.
        angle_rad: T,
        /// Open lower bound, rad.
        min_rad: T,
        /// Open upper bound, rad.
        max_rad: T,
    },
    /// A geometry parameter is out of its allowed range.
    InvalidGeometry {
        /// The field of `VehicleGeometry`.
        field: &'static str,
        /// Its value (SI units).
        value: T,
        /// The allowed range, in words.
        allowed: &'static str,
    },
}

impl<T: Copy> KinError<T> {
    /// The same error, tagged with the leg it belongs to.
    pub fn with_leg(self, leg: LegId) -> Self {
        let l = Some(leg);
        match self {
            KinError::NonFinite { input, .. } => KinError::NonFinite { leg: l, input },
            KinError::TooFar {
                distance_m,
                reach_m,
                ..
            } => KinError::TooFar {
                leg: l,
                distance_m,
                reach_m,
            },
            KinError::TooNear {
                distance_m,
                reach_m,
                ..
            } => KinError::TooNear {
                leg: l,
                distance_m,
                reach_m,
            },
            KinError::OutsideJointDomain {
                joint,
                angle_rad,
                min_rad,
                max_rad,
                ..
            } => KinError::OutsideJointDomain {
                leg: l,
                joint,
                angle_rad,
                min_rad,
                max_rad,
            },
            e @ KinError::InvalidGeometry { .. } => e,
        }
    }

    /// The leg the error belongs to, if any.
    pub fn leg(&self) -> Option<LegId> {
        match *self {
            KinError::NonFinite { leg, .. }
            | KinError::TooFar { leg, .. }
            | KinError::TooNear { leg, .. }
            | KinError::OutsideJointDomain { leg, .. } => leg,
            KinError::InvalidGeometry { .. } => None,
        }
    }
}

impl<T: Real> KinError<T> {
    /// How far out of reach the target is: metres beyond the reach for `TooFar`/`TooNear`,
    /// radians beyond the domain for `OutsideJointDomain`, zero otherwise.
    pub fn excess(&self) -> T {
        match *self {
            KinError::TooFar {
                distance_m,
                reach_m,
                ..
            } => distance_m - reach_m,
            KinError::TooNear {
                distance_m,
                reach_m,
                ..
            } => reach_m - distance_m,
            KinError::OutsideJointDomain {
                angle_rad,
                min_rad,
                max_rad,
                ..
            } => {
                if angle_rad <= min_rad {
                    min_rad - angle_rad
                } else {
                    angle_rad - max_rad
                }
            }
            _ => T::ZERO,
        }
    }
}

struct LegPrefix(Option<LegId>);

impl fmt::Display for LegPrefix {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.0 {
            Some(l) => write!(f, "leg {l}: "),
            None => Ok(()),
        }
    }
}

impl<T: Real> fmt::Display for KinError<T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            KinError::NonFinite { leg, input } => {
                write!(f, "{}{input} is not a finite number", LegPrefix(leg))
            }
            KinError::TooFar {
                leg,
                distance_m,
                reach_m,
            } => write!(
                f,
                "{}target is {:.4} m from the hip, {:.4} m beyond the straight leg's reach of {:.4} m",
                LegPrefix(leg),
                distance_m.to_f64(),
                (distance_m - reach_m).to_f64(),
                reach_m.to_f64()
            ),
            KinError::TooNear {
                leg,
                distance_m,
                reach_m,
            } => write!(
                f,
                "{}target is {:.4} m from the hip, {:.4} m inside the folded leg's reach of {:.4} m",
                LegPrefix(leg),
                distance_m.to_f64(),
                (reach_m - distance_m).to_f64(),
                reach_m.to_f64()
            ),
            KinError::OutsideJointDomain {
                leg,
                joint,
                angle_rad,
                min_rad,
                max_rad,
            } => write!(
                f,
                "{}{} angle would be {:.3} deg, {:.3} deg outside its domain ({:.1}, {:.1}) deg",
                LegPrefix(leg),
                joint.name(),
                angle_rad.rad_to_deg().to_f64(),
                self.excess().rad_to_deg().to_f64(),
                min_rad.rad_to_deg().to_f64(),
                max_rad.rad_to_deg().to_f64()
            ),
            KinError::InvalidGeometry {
                field,
                value,
                allowed,
            } => write!(
                f,
                "geometry field `{field}` = {} is invalid: allowed {allowed}",
                value.to_f64()
            ),
        }
    }
}

impl<T: Real> core::error::Error for KinError<T> {}
