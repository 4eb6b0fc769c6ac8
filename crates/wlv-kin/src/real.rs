//! The scalar type the kinematics is generic over.
//!
//! Every transcendental function goes through [`libm`], on the host as on the MCU, so that an
//! f32 build gives the same bits on x86_64 and on a Cortex-M4F (see `docs/embedded.md`).

use core::fmt::{Debug, Display};
use core::ops::{Add, AddAssign, Div, DivAssign, Mul, MulAssign, Neg, Sub, SubAssign};

/// A real number: implemented for `f32` (the robot's MCU) and `f64` (the simulation).
///
/// It is a `nalgebra::Scalar` with `Zero`, `One` and the four operations, so nalgebra's
/// vectors and matrices of it add, multiply and transpose; it is not a simba `ComplexField`, so
/// its square root and trigonometry are always wlv-kin's own (see [`VectorExt`](crate::VectorExt)).
pub trait Real:
    Copy
    + nalgebra::Scalar
    + num_traits::Zero
    + num_traits::One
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
    + DivAssign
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
/// f32 sine and cosine in f32 arithmetic only (Cephes' `sinf`/`cosf`: reduction by pi/4 in
/// three parts, degree-7 and degree-8 polynomials on [-pi/4, pi/4]). libm's `sinf` computes in
/// f64, which a Cortex-M4F does in software: about 1,200 instructions a call, and the controller
/// makes some fifty a step (115k of the 133k instructions measured under QEMU). These take about
/// 40. Error: within 2.5e-7 absolute of the true value for |x| <= 8192 rad (7.5e-8 measured against
/// f64 `sin`/`cos` by `crates/wlv-kin/tests/thesis.rs`); beyond that, libm's algorithm bit for
/// bit up to 4.2e8 rad (`sincosf_libm`). The same code runs on the host, so host and MCU still
/// agree bit for bit.
mod fast_trig {
    pub(super) const FOPI: f32 = 1.273_239_5; // 4 / pi
    const DP1: f32 = 0.785_156_25;
    const DP2: f32 = 2.418_756_5e-4;
    const DP3: f32 = 3.774_895e-8;
    const LIMIT: f32 = 8192.0;

    /// (sin, cos) of `x`.
    #[inline]
    // `!(a <= b)` is meant: it is true for NaN too
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn sincosf_fast(x: f32) -> (f32, f32) {
        if x.abs() * FOPI < 1.0 {
            // octant 0 (|x| < pi/4: a body's tilt, most link angles): the reduction leaves
            // r = |x| and picks (sin_p, cos_p) with x's sign; the polynomials are odd and even
            // in r, so evaluating them at x gives the same bits, but for the sign of a zero
            // (the sine's last sum makes -0 + +0 = +0 of it): a zero is its own sine
            if x == 0.0 {
                return (x, 1.0);
            }
            return (sin_poly(x), cos_poly(x));
        }
        sincosf_reduced(x)
    }

    /// [`sincosf_fast`] by its general path: the octant reduction.
    #[inline(always)]
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub(super) fn sincosf_reduced(x: f32) -> (f32, f32) {
        if !(x.abs() <= LIMIT) {
            // large or NaN (one comparison for both): the exact (slow) routine
            return sincosf_libm(x);
        }
        // by the sign bit, so that sin(-0) is -0 as libm's
        let (sign_x, ax) = if x.is_sign_negative() {
            (-1.0f32, -x)
        } else {
            (1.0f32, x)
        };
        // the octant, made even
        let mut j = (ax * FOPI) as u32;
        let mut y = j as f32;
        if j & 1 != 0 {
            j += 1;
            y += 1.0;
        }
        let j = j & 7;
        let r = ((ax - y * DP1) - y * DP2) - y * DP3;
        let (sin_p, cos_p) = (sin_poly(r), cos_poly(r));
        // octant 0: (sin, cos); 2: (cos, -sin); 4: (-sin, -cos); 6: (-cos, sin)
        let (s, c) = match j {
            0 => (sin_p, cos_p),
            2 => (cos_p, -sin_p),
            4 => (-sin_p, -cos_p),
            _ => (-cos_p, sin_p),
        };
        (sign_x * s, c)
    }

    /// libm's `sincosf` beyond the fast range, bit for bit, up to |x| = 2^28 pi/2 (about
    /// 4.2e8 rad): its reduction by pi/2 in f64 (25 + 53 bits of pi/2) and its f64 kernels
    /// (libm's `rem_pio2f`, `k_sinf`, `k_cosf`, from FreeBSD's msun). Beyond that, where an
    /// f32 angle's spacing is 32 rad or more, the sine and cosine of `x` modulo the f64 nearest
    /// 2 pi (taken exactly; within 1e-7 of those of that angle), instead of libm's exact
    /// reduction by the true 2 pi for huge arguments (`rem_pio2_large`: 7 kB of an MCU's
    /// flash). The two differ there by 2.4e-16 rad times x / 2 pi: from 2e-8 rad at 4.2e8 up
    /// to any angle near f32::MAX, where an angle means nothing.
    /// NaN and infinities give NaN. Out of line and cold: inlined, its f64 frame would be set
    /// up on every call of the fast path.
    #[cold]
    #[inline(never)]
    // libm's constants as libm writes them (the same f64s)
    #[allow(clippy::excessive_precision, clippy::approx_constant)]
    fn sincosf_libm(x: f32) -> (f32, f32) {
        const TOINT: f64 = 1.5 / f64::EPSILON;
        const INV_PIO2: f64 = 6.366_197_723_675_813_824_33e-1;
        const PIO2_1: f64 = 1.570_796_310_901_641_845_70;
        const PIO2_1T: f64 = 1.589_325_477_352_819_669_16e-8;
        let ix = x.to_bits() & 0x7fff_ffff;
        if ix >= 0x7f80_0000 {
            return (f32::NAN, f32::NAN);
        }
        let mut x64 = f64::from(x);
        if ix >= 0x4dc9_0fdb {
            // x = m 2^k, m < 2^24 an integer, 5 <= k <= 104: x modulo TAU (the f64 nearest
            // 2 pi) as m (2^k mod TAU), 2^k mod TAU by doubling, each step exact (2p - TAU
            // with 2p in [TAU, 2 TAU) is exact, Sterbenz), the product m (2^k mod TAU) then
            // within the medium range
            use core::f64::consts::TAU;
            let mut power = 1.0;
            for _ in 0..(ix >> 23).saturating_sub(150) {
                power *= 2.0;
                if power >= TAU {
                    power -= TAU;
                }
            }
            let m = f64::from((ix & 0x7f_ffff) + 0x80_0000) * power;
            x64 = if x.is_sign_negative() { -m } else { m };
        }
        // round to the nearest multiple of pi/2 (round-to-nearest assumed, as libm does)
        let f_n = (x64 * INV_PIO2 + TOINT) - TOINT;
        let y = x64 - f_n * PIO2_1 - f_n * PIO2_1T;
        let (s, c) = (k_sinf(y), k_cosf(y));
        // |f_n| < 2^28 here: the cast is exact
        match (f_n as i32) & 3 {
            0 => (s, c),
            1 => (c, -s),
            2 => (-s, -c),
            _ => (-c, s),
        }
    }

    /// libm's `k_sinf`: sin(y) for |y| <= pi/4 in f64, rounded to f32.
    #[allow(clippy::excessive_precision)]
    fn k_sinf(x: f64) -> f32 {
        const S1: f64 = -0.166_666_666_416_265_235_595;
        const S2: f64 = 0.008_333_329_385_889_463_175_6;
        const S3: f64 = -0.000_198_393_348_360_966_317_347;
        const S4: f64 = 0.000_002_718_311_493_989_821_906_4;
        let z = x * x;
        let w = z * z;
        let r = S3 + z * S4;
        let s = z * x;
        ((x + s * (S1 + z * S2)) + s * w * r) as f32
    }

    /// libm's `k_cosf`: cos(y) for |y| <= pi/4 in f64, rounded to f32.
    #[allow(clippy::excessive_precision)]
    fn k_cosf(x: f64) -> f32 {
        const C0: f64 = -0.499_999_997_251_031_003_120;
        const C1: f64 = 0.041_666_623_323_739_063_189_4;
        const C2: f64 = -0.001_388_676_377_460_992_946_92;
        const C3: f64 = 0.000_024_390_448_796_277_409_065_4;
        let z = x * x;
        let w = z * z;
        let r = C2 + z * C3;
        (((1.0 + z * C0) + w * C1) + (w * z) * r) as f32
    }

    /// sin(r) for |r| <= pi/4 (degree 7, odd in r).
    #[inline(always)]
    fn sin_poly(r: f32) -> f32 {
        let z = r * r;
        ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * r + r
    }

    /// cos(r) for |r| <= pi/4 (degree 8, even in r).
    #[inline(always)]
    fn cos_poly(r: f32) -> f32 {
        let z = r * r;
        ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0
    }

    /// sin of `x`.
    #[inline]
    pub fn sinf_fast(x: f32) -> f32 {
        sincosf_fast(x).0
    }

    /// cos of `x`.
    #[inline]
    pub fn cosf_fast(x: f32) -> f32 {
        sincosf_fast(x).1
    }

    /// The square root, correctly rounded. On a 32-bit Arm with a hardware FPU (the `eabihf`
    /// targets: Cortex-M4F, M7, M33) it is the FPU's `vsqrt.f32` (14 cycles); libm's `sqrtf`
    /// does it in integer arithmetic there (about 100 instructions, 8 calls a step). IEEE 754
    /// rounds both to the same bits, so host and MCU still agree bit for bit. This is the only
    /// `unsafe` in wlv-kin and wlv-ctrl.
    #[inline]
    pub fn sqrtf_fast(x: f32) -> f32 {
        #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
        {
            let bits: u32;
            // SAFETY: register-only FPU instructions; s0 is saved and restored on the stack
            // around them (Rust's `sreg` operands need the double-precision `vfp2` feature,
            // which the single-precision FPU of a Cortex-M4F lacks), nothing else is touched.
            #[allow(unsafe_code)]
            unsafe {
                core::arch::asm!(
                    "vpush {{s0}}",
                    "vmov s0, {x}",
                    "vsqrt.f32 s0, s0",
                    "vmov {y}, s0",
                    "vpop {{s0}}",
                    x = in(reg) x.to_bits(),
                    y = lateout(reg) bits,
                    options(pure, readonly, preserves_flags),
                );
            }
            f32::from_bits(bits)
        }
        #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
        {
            ::libm::sqrtf(x)
        }
    }

    /// Whether `t` is finite and not zero, by one unsigned comparison of its magnitude's bits
    /// less one: a zero wraps round, and infinity (0x7f80_0000) and NaN lie above the largest
    /// finite float. (The compiler makes some 16 integer instructions of `t.abs() < inf` and
    /// `t != 0`.)
    #[inline(always)]
    pub(super) fn ordinary(t: f32) -> bool {
        (t.to_bits() & 0x7fff_ffff).wrapping_sub(1) < 0x7f7f_ffff
    }

    /// atan(x) for |x| <= tan(pi/8) (Cephes' `atanf` polynomial).
    #[inline]
    fn atan_poly(x: f32) -> f32 {
        let z = x * x;
        (((8.053_744_5e-2 * z - 1.387_768_6e-1) * z + 1.997_771_1e-1) * z - 3.333_295e-1) * z * x
            + x
    }

    /// `atan2(y, x)` in f32 arithmetic only (Cephes' `atanf`: the ratio reduced to
    /// |t| <= tan(pi/8) by pi/4 or pi/2, a degree-9 odd polynomial, then the quadrant). libm's
    /// `atan2f` is f32 too but takes some 85 instructions a call on a Cortex-M4F, eight calls a
    /// step; this about 35. Error within 4e-7 rad of the true angle (measured by
    /// `crates/wlv-kin/tests/thesis.rs`). Zeros, infinities and NaN go to libm, so their
    /// signed-zero and infinity conventions are libm's.
    #[inline]
    // `!(a < b)` is meant: it is true for NaN too
    #[allow(clippy::neg_cmp_op_on_partial_ord)]
    pub fn atan2f_fast(y: f32, x: f32) -> f32 {
        const TAN_3PI_8: f32 = 2.414_213_6;
        const TAN_PI_8: f32 = 0.414_213_57;
        let t = y / x;
        // zeros, infinities and NaN (in either) all give a ratio of 0, infinity or NaN; so
        // does an ordinary ratio that underflows or overflows, which libm handles as well
        if !ordinary(t) {
            return ::libm::atan2f(y, x);
        }
        let (neg, a) = if t < 0.0 { (true, -t) } else { (false, t) };
        let atan_a = if a > TAN_3PI_8 {
            core::f32::consts::FRAC_PI_2 + atan_poly(-1.0 / a)
        } else if a > TAN_PI_8 {
            core::f32::consts::FRAC_PI_4 + atan_poly((a - 1.0) / (a + 1.0))
        } else {
            atan_poly(a)
        };
        let atan_t = if neg { -atan_a } else { atan_a };
        // atan(y / x) is in (-pi/2, pi/2): the left half-plane is pi away
        if x > 0.0 {
            atan_t
        } else if y > 0.0 {
            atan_t + core::f32::consts::PI
        } else {
            atan_t - core::f32::consts::PI
        }
    }

    /// `sqrt(x^2 + y^2)` in f32: libm's `hypotf` works in f64 (soft-float on the M4F, some
    /// 300 instructions). The lengths here are metres and newtons, far from overflow; the
    /// result is within 1 ulp of the exact one.
    #[inline]
    pub fn hypotf_fast(x: f32, y: f32) -> f32 {
        if x.is_infinite() || y.is_infinite() {
            return f32::INFINITY;
        }
        sqrtf_fast(x * x + y * y)
    }
}

/// libm's functions plus the fast f32 sine and cosine, so the macro below names them alike.
mod libm {
    pub use super::fast_trig::{
        atan2f_fast, cosf_fast, hypotf_fast, sincosf_fast, sinf_fast, sqrtf_fast,
    };
    pub use ::libm::*;
}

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

impl_real!(
    f32,
    f32,
    sinf_fast,
    cosf_fast,
    sincosf_fast,
    atan2f_fast,
    sqrtf_fast,
    acosf,
    fabsf,
    hypotf_fast
);
impl_real!(f64, f64, sin, cos, sincos, atan2, sqrt, acos, fabs, hypot);

#[cfg(test)]
mod tests {
    use super::fast_trig::{atan2f_fast, ordinary, sincosf_fast, sincosf_reduced, FOPI};
    use proptest::prelude::*;

    /// The octant-0 shortcut and the reduction agree bit for bit (the sign of zero too).
    fn same_bits(x: f32) {
        let (s, c) = sincosf_fast(x);
        let (rs, rc) = sincosf_reduced(x);
        assert_eq!(
            (s.to_bits(), c.to_bits()),
            (rs.to_bits(), rc.to_bits()),
            "x = {x:e}"
        );
    }

    #[test]
    fn the_octant_0_shortcut_at_its_edges() {
        // pi/4 and the floats next to where |x| * 4/pi reaches 1, zeros, tiny and subnormal
        let edge = 1.0 / FOPI;
        let mut x = edge;
        for _ in 0..64 {
            same_bits(x);
            same_bits(-x);
            x = f32::from_bits(x.to_bits() - 1);
        }
        let mut x = edge;
        for _ in 0..64 {
            same_bits(x);
            same_bits(-x);
            x = f32::from_bits(x.to_bits() + 1);
        }
        for x in [
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            -1e-40,
            1e-30,
            core::f32::consts::FRAC_PI_4,
        ] {
            same_bits(x);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn the_octant_0_shortcut_is_the_reduction(x in -0.8f32..0.8) {
            same_bits(x);
        }
    }

    #[test]
    fn ordinary_is_finite_and_not_zero() {
        let specials = [
            0.0,
            -0.0,
            f32::MIN_POSITIVE,
            -f32::MIN_POSITIVE,
            1e-45,
            -1e-45,
            1.0,
            -2.5,
            f32::MAX,
            f32::MIN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            f32::from_bits(0x7fc0_0001),
            f32::from_bits(0xff80_0001),
        ];
        for t in specials {
            assert_eq!(
                ordinary(t),
                t.is_finite() && t != 0.0,
                "{t:e} {:#x}",
                t.to_bits()
            );
        }
    }

    #[test]
    fn atan2_of_zeros_infinities_and_nan_is_libm_s() {
        let v = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            1e-38,
            3e38,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        for y in v {
            for x in v {
                let (a, b) = (atan2f_fast(y, x), libm::atan2f(y, x));
                if !(y / x).is_finite() || y / x == 0.0 {
                    assert!(
                        a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
                        "{y} {x}"
                    );
                }
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(20_000))]
        #[test]
        fn ordinary_on_any_bits(bits in any::<u32>()) {
            let t = f32::from_bits(bits);
            prop_assert_eq!(ordinary(t), t.is_finite() && t != 0.0);
        }
    }
}
