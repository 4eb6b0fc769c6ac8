//! Vectors and matrices: nalgebra's fixed-size types, on the stack, with what wlv-kin adds to
//! them for an MCU.
//!
//! nalgebra's arithmetic (sums, products, matrix times vector, transposes) gives the same bits
//! and the same instructions on the Cortex-M4F as hand-written component formulas. Its square
//! root and trigonometry do not: they go through simba's `ComplexField`, which on a
//! `thumbv7em` target is libm in software (57 instructions for the length of a 2-vector
//! against 22 with the FPU's `vsqrt`; 2,185 for a rotation from roll, pitch and yaw against
//! 190; `docs/embedded.md`). So [`Real`] does not implement `ComplexField`, and lengths go
//! through [`VectorExt`], which calls [`Real::sqrt`] and [`Real::hypot`]. In code generic over
//! [`Real`], `v.norm()` is [`VectorExt::norm`]; on a concrete `f64` vector, where nalgebra's own
//! `norm` applies, nalgebra's is taken (the same bits for a 3-vector; a 2-vector's differs from
//! `hypot` in the last bit at most).

use crate::Real;

/// A planar vector, e.g. a wheel centre in a hip frame (`x` forward, `y` down).
pub type Vec2<T> = nalgebra::Vector2<T>;
/// A vector in space.
pub type Vec3<T> = nalgebra::Vector3<T>;
/// A 2x2 matrix (`Mat2::new` takes the elements row by row; `m12` is row 1, column 2).
pub type Mat2<T> = nalgebra::Matrix2<T>;
/// A 3x3 matrix (`Mat3::new` takes the elements row by row; `m12` is row 1, column 2).
pub type Mat3<T> = nalgebra::Matrix3<T>;

/// What wlv-kin adds to nalgebra's vectors for any [`Real`].
pub trait VectorExt<T> {
    /// Euclidean length, through [`Real::sqrt`] (a 2-vector: [`Real::hypot`]).
    fn norm(&self) -> T;
    /// Every component finite.
    fn is_finite(&self) -> bool;
}

/// What wlv-kin adds to nalgebra's square matrices for any [`Real`].
pub trait MatrixExt<T> {
    /// Every element finite.
    fn is_finite(&self) -> bool;
    /// Determinant.
    fn determinant(&self) -> T;
}

impl<T: Real> VectorExt<T> for Vec2<T> {
    #[inline]
    fn norm(&self) -> T {
        self.x.hypot(self.y)
    }
    #[inline]
    fn is_finite(&self) -> bool {
        // x * 0 is 0 for finite x, NaN otherwise: one test for both
        self.x * T::ZERO + self.y * T::ZERO == T::ZERO
    }
}

impl<T: Real> VectorExt<T> for Vec3<T> {
    #[inline]
    fn norm(&self) -> T {
        self.dot(self).sqrt()
    }
    #[inline]
    fn is_finite(&self) -> bool {
        // x * 0 is 0 for finite x, NaN otherwise: one test for the three
        let z = T::ZERO;
        self.x * z + self.y * z + self.z * z == z
    }
}

impl<T: Real> MatrixExt<T> for Mat2<T> {
    #[inline]
    fn is_finite(&self) -> bool {
        let z = T::ZERO;
        self.m11 * z + self.m12 * z + self.m21 * z + self.m22 * z == z
    }
    #[inline]
    fn determinant(&self) -> T {
        self.m11 * self.m22 - self.m12 * self.m21
    }
}

impl<T: Real> MatrixExt<T> for Mat3<T> {
    #[inline]
    fn is_finite(&self) -> bool {
        // x * 0 is 0 for finite x, NaN otherwise: one test for the nine
        let z = T::ZERO;
        let sum = self.iter().fold(z, |acc, x| acc + *x * z);
        sum == z
    }
    #[inline]
    fn determinant(&self) -> T {
        let a = self;
        a.m11 * (a.m22 * a.m33 - a.m23 * a.m32) - a.m12 * (a.m21 * a.m33 - a.m23 * a.m31)
            + a.m13 * (a.m21 * a.m32 - a.m22 * a.m31)
    }
}
