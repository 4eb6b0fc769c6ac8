//! Just enough fixed-size linear algebra for a two-joint leg: 2- and 3-vectors, 2x2 and 3x3
//! matrices on the stack. Plain `Copy` data with public fields; no indexing that can panic.

use crate::Real;
use core::ops::{Add, Mul, Neg, Sub};

/// A planar vector, e.g. a wheel centre in a hip frame (`x` forward, `y` down).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Vec2<T> {
    /// First component.
    pub x: T,
    /// Second component.
    pub y: T,
}

/// A vector in space.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Vec3<T> {
    /// x component.
    pub x: T,
    /// y component.
    pub y: T,
    /// z component.
    pub z: T,
}

/// A 2x2 matrix stored by rows: `m[r][c]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat2<T> {
    /// Rows.
    pub m: [[T; 2]; 2],
}

/// A 3x3 matrix stored by rows: `m[r][c]`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Mat3<T> {
    /// Rows.
    pub m: [[T; 3]; 3],
}

impl<T: Real> Vec2<T> {
    /// A new vector.
    #[inline]
    pub const fn new(x: T, y: T) -> Self {
        Self { x, y }
    }
    /// Euclidean length.
    #[inline]
    pub fn norm(self) -> T {
        self.x.hypot(self.y)
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y
    }
    /// Both components finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        // x * 0 is 0 for finite x, NaN otherwise: one test for both
        self.x * T::ZERO + self.y * T::ZERO == T::ZERO
    }
    /// Scaled by `s`.
    #[inline]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s)
    }
}

impl<T: Real> Vec3<T> {
    /// A new vector.
    #[inline]
    pub const fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// The zero vector.
    #[inline]
    pub fn zero() -> Self {
        Self::new(T::ZERO, T::ZERO, T::ZERO)
    }
    /// Euclidean length.
    #[inline]
    pub fn norm(self) -> T {
        self.dot(self).sqrt()
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    #[inline]
    pub fn cross(self, o: Self) -> Self {
        Self::new(
            self.y * o.z - self.z * o.y,
            self.z * o.x - self.x * o.z,
            self.x * o.y - self.y * o.x,
        )
    }
    /// All components finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        // x * 0 is 0 for finite x, NaN otherwise: one test for the three
        let z = T::ZERO;
        self.x * z + self.y * z + self.z * z == z
    }
    /// Scaled by `s`.
    #[inline]
    pub fn scale(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}

macro_rules! impl_vec_ops {
    ($v:ident { $($f:ident),+ }) => {
        impl<T: Real> Add for $v<T> {
            type Output = Self;
            #[inline]
            fn add(self, o: Self) -> Self { Self { $($f: self.$f + o.$f),+ } }
        }
        impl<T: Real> Sub for $v<T> {
            type Output = Self;
            #[inline]
            fn sub(self, o: Self) -> Self { Self { $($f: self.$f - o.$f),+ } }
        }
        impl<T: Real> Neg for $v<T> {
            type Output = Self;
            #[inline]
            fn neg(self) -> Self { Self { $($f: -self.$f),+ } }
        }
    };
}
impl_vec_ops!(Vec2 { x, y });
impl_vec_ops!(Vec3 { x, y, z });

impl<T: Real> Mat2<T> {
    /// From rows.
    #[inline]
    pub const fn from_rows(r0: [T; 2], r1: [T; 2]) -> Self {
        Self { m: [r0, r1] }
    }
    /// Transpose.
    #[inline]
    pub fn transpose(self) -> Self {
        let [[a, b], [c, d]] = self.m;
        Self::from_rows([a, c], [b, d])
    }
    /// Determinant.
    #[inline]
    pub fn det(self) -> T {
        let [[a, b], [c, d]] = self.m;
        a * d - b * c
    }
    /// Matrix times vector.
    #[inline]
    pub fn mul_vec(self, v: Vec2<T>) -> Vec2<T> {
        let [[a, b], [c, d]] = self.m;
        Vec2::new(a * v.x + b * v.y, c * v.x + d * v.y)
    }
}

impl<T: Real> Mat3<T> {
    /// From rows.
    #[inline]
    pub const fn from_rows(r0: [T; 3], r1: [T; 3], r2: [T; 3]) -> Self {
        Self { m: [r0, r1, r2] }
    }
    /// The identity.
    #[inline]
    pub fn identity() -> Self {
        let (o, z) = (T::ONE, T::ZERO);
        Self::from_rows([o, z, z], [z, o, z], [z, z, o])
    }
    /// True unless an element is NaN or infinite.
    #[inline]
    pub fn is_finite(&self) -> bool {
        // x * 0 is 0 for finite x, NaN otherwise: one test for the nine
        let z = T::ZERO;
        let sum = self.m.iter().flatten().fold(z, |acc, x| acc + *x * z);
        sum == z
    }
    /// Transpose (the inverse, for a rotation).
    #[inline]
    pub fn transpose(self) -> Self {
        let [[a, b, c], [d, e, f], [g, h, i]] = self.m;
        Self::from_rows([a, d, g], [b, e, h], [c, f, i])
    }
    /// Column `c` as a vector (`c` is 0, 1 or 2; anything else gives column 2).
    #[inline]
    pub fn column(self, c: usize) -> Vec3<T> {
        let [r0, r1, r2] = self.m;
        match c {
            0 => Vec3::new(r0[0], r1[0], r2[0]),
            1 => Vec3::new(r0[1], r1[1], r2[1]),
            _ => Vec3::new(r0[2], r1[2], r2[2]),
        }
    }
    /// Matrix times vector.
    #[inline]
    pub fn mul_vec(self, v: Vec3<T>) -> Vec3<T> {
        let [r0, r1, r2] = self.m;
        Vec3::new(
            r0[0] * v.x + r0[1] * v.y + r0[2] * v.z,
            r1[0] * v.x + r1[1] * v.y + r1[2] * v.z,
            r2[0] * v.x + r2[1] * v.y + r2[2] * v.z,
        )
    }
    /// Matrix product `self * o`.
    #[inline]
    pub fn mul_mat(self, o: Self) -> Self {
        let c0 = self.mul_vec(o.column(0));
        let c1 = self.mul_vec(o.column(1));
        let c2 = self.mul_vec(o.column(2));
        Self::from_rows([c0.x, c1.x, c2.x], [c0.y, c1.y, c2.y], [c0.z, c1.z, c2.z])
    }
}

impl<T: Real> Mul<Vec3<T>> for Mat3<T> {
    type Output = Vec3<T>;
    #[inline]
    fn mul(self, v: Vec3<T>) -> Vec3<T> {
        self.mul_vec(v)
    }
}

impl<T: Real> Mul for Mat3<T> {
    type Output = Self;
    #[inline]
    fn mul(self, o: Self) -> Self {
        self.mul_mat(o)
    }
}
