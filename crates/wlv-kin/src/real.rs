//! The scalar type the kinematics is generic over.
//!
//! Every transcendental function goes through [`libm`], on the host as on the MCU, so that an
//! f32 build gives the same bits on x86_64 and on a Cortex-M4F (see `EMBEDDED.md`).

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number: implemented for `f32` (the robot's MCU) and `f64` (the simulation).
pub trait Real:
    Copy
    + PartialOrd
    + Default
    + Debug
    + Display
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Send
    + Sync
    + 'static
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// 0.5.
    const HALF: Self;
    /// pi.
    const PI: Self;
    /// pi / 2.
    const FRAC_PI_2: Self;
    /// Machine epsilon.
    const EPSILON: Self;

    /// Converts from f64 (rounding to nearest for f32).
    fn from_f64(v: f64) -> Self;
    /// Converts to f64 (exact).
    fn to_f64(self) -> f64;
    /// Sine.
    fn sin(self) -> Self;
    /// Cosine.
    fn cos(self) -> Self;
    /// Sine and cosine at once (one argument reduction).
    fn sin_cos(self) -> (Self, Self);
    /// Four-quadrant arctangent of `self / x`, in [-pi, pi].
    fn atan2(self, x: Self) -> Self;
    /// Square root (NaN for negative input).
    fn sqrt(self) -> Self;
    /// Arccosine (NaN outside [-1, 1]).
    fn acos(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `sqrt(self^2 + y^2)` without undue overflow.
    fn hypot(self, y: Self) -> Self;
    /// True unless NaN or infinite.
    fn is_finite(self) -> bool;

    /// The larger of two values; `self` if `other` is NaN.
    #[inline]
    fn max_of(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }
    /// The smaller of two values; `self` if `other` is NaN.
    #[inline]
    fn min_of(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// `self` limited to `[lo, hi]` (assumes `lo <= hi`); NaN stays NaN.
    #[inline]
    fn clamp_to(self, lo: Self, hi: Self) -> Self {
        if self < lo {
            lo
        } else if self > hi {
            hi
        } else {
            self
        }
    }
    /// Degrees to radians.
    #[inline]
    fn deg_to_rad(self) -> Self {
        self * (Self::PI / Self::from_f64(180.0))
    }
    /// Radians to degrees.
    #[inline]
    fn rad_to_deg(self) -> Self {
        self * (Self::from_f64(180.0) / Self::PI)
    }
}

/// Implements [`Real`] for a primitive float with the given libm functions.
macro_rules! impl_real {
    ($t:ident, $consts:ident, $sin:ident, $cos:ident, $sincos:ident, $atan2:ident, $sqrt:ident, $acos:ident, $abs:ident, $hypot:ident) => {
        impl Real for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            const TWO: Self = 2.0;
            const HALF: Self = 0.5;
            const PI: Self = core::$consts::consts::PI;
            const FRAC_PI_2: Self = core::$consts::consts::FRAC_PI_2;
            const EPSILON: Self = $t::EPSILON;
            #[inline]
            fn from_f64(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn to_f64(self) -> f64 {
                self as f64
            }
            #[inline]
            fn sin(self) -> Self {
                libm::$sin(self)
            }
            #[inline]
            fn cos(self) -> Self {
                libm::$cos(self)
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                libm::$sincos(self)
            }
            #[inline]
            fn atan2(self, x: Self) -> Self {
                libm::$atan2(self, x)
            }
            #[inline]
            fn sqrt(self) -> Self {
                libm::$sqrt(self)
            }
            #[inline]
            fn acos(self) -> Self {
                libm::$acos(self)
            }
            #[inline]
            fn abs(self) -> Self {
                libm::$abs(self)
            }
            #[inline]
            fn hypot(self, y: Self) -> Self {
                libm::$hypot(self, y)
            }
            #[inline]
            fn is_finite(self) -> bool {
                $t::is_finite(self)
            }
        }
    };
}

impl_real!(f32, f32, sinf, cosf, sincosf, atan2f, sqrtf, acosf, fabsf, hypotf);
impl_real!(f64, f64, sin, cos, sincos, atan2, sqrt, acos, fabs, hypot);
