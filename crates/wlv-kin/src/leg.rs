//! Leg names, branches and joint angles.

use crate::Real;

/// One of the four legs, in the order used everywhere in wlv: FL, FR, RL, RR.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum LegId {
    /// Front left.
    FrontLeft = 0,
    /// Front right.
    FrontRight = 1,
    /// Rear left.
    RearLeft = 2,
    /// Rear right.
    RearRight = 3,
}

impl LegId {
    /// All legs in array order.
    pub const ALL: [LegId; 4] = [
        LegId::FrontLeft,
        LegId::FrontRight,
        LegId::RearLeft,
        LegId::RearRight,
    ];

    /// Index into `[_; 4]` arrays (0..4).
    #[inline]
    pub const fn index(self) -> usize {
        self as usize
    }

    /// Short upper-case name: "FL", "FR", "RL", "RR".
    pub const fn name(self) -> &'static str {
        match self {
            LegId::FrontLeft => "FL",
            LegId::FrontRight => "FR",
            LegId::RearLeft => "RL",
            LegId::RearRight => "RR",
        }
    }

    /// Lower-case name used for frames and topics: "fl", "fr", "rl", "rr".
    pub const fn frame_name(self) -> &'static str {
        match self {
            LegId::FrontLeft => "fl",
            LegId::FrontRight => "fr",
            LegId::RearLeft => "rl",
            LegId::RearRight => "rr",
        }
    }

    /// True for the two front legs.
    #[inline]
    pub const fn is_front(self) -> bool {
        matches!(self, LegId::FrontLeft | LegId::FrontRight)
    }

    /// True for the two left legs (positive body y).
    #[inline]
    pub const fn is_left(self) -> bool {
        matches!(self, LegId::FrontLeft | LegId::RearLeft)
    }

    /// The inverse-kinematics branch of this leg in the front-elbow-rear-knee layout
    /// (thesis 2.1, Fig 2-2(d)): front knees point backward, rear knees forward.
    #[inline]
    pub const fn branch(self) -> Branch {
        if self.is_front() {
            Branch::Elbow
        } else {
            Branch::Knee
        }
    }
}

impl core::fmt::Display for LegId {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// Which of the two inverse-kinematics solutions a leg uses, and so its joint domain
/// (Eq 3-1, with the rear legs mirrored).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Branch {
    /// Front legs: hip in (pi/2, pi), knee in (-pi, 0); the knee points backward.
    Elbow,
    /// Rear legs: hip in (0, pi/2), knee in (0, pi); the knee points forward.
    Knee,
}

impl Branch {
    /// The open interval of the hip angle, radians.
    pub fn hip_domain<T: Real>(self) -> (T, T) {
        match self {
            Branch::Elbow => (T::FRAC_PI_2, T::PI),
            Branch::Knee => (T::ZERO, T::FRAC_PI_2),
        }
    }
    /// The open interval of the knee angle, radians.
    pub fn knee_domain<T: Real>(self) -> (T, T) {
        match self {
            Branch::Elbow => (-T::PI, T::ZERO),
            Branch::Knee => (T::ZERO, T::PI),
        }
    }
    /// The sign of the knee angle on this branch: -1 (elbow) or +1 (knee).
    pub fn knee_sign<T: Real>(self) -> T {
        match self {
            Branch::Elbow => -T::ONE,
            Branch::Knee => T::ONE,
        }
    }
    /// Whether `angles` lies inside this branch's open joint domain.
    pub fn contains<T: Real>(self, angles: JointAngles<T>) -> bool {
        let (h0, h1) = self.hip_domain::<T>();
        let (k0, k1) = self.knee_domain::<T>();
        angles.hip_rad > h0 && angles.hip_rad < h1 && angles.knee_rad > k0 && angles.knee_rad < k1
    }
}

/// A leg joint.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum Joint {
    /// Hip joint (body to thigh), angle t1.
    Hip,
    /// Knee joint (thigh to calf), angle t2, relative to the thigh.
    Knee,
}

impl Joint {
    /// "hip" or "knee".
    pub const fn name(self) -> &'static str {
        match self {
            Joint::Hip => "hip",
            Joint::Knee => "knee",
        }
    }
}

/// The two joint angles of one leg in its hip frame (Chapter 3): `hip_rad` = t1 from the hip
/// frame's x axis (forward) toward its y axis (down), `knee_rad` = t2 of the calf relative to
/// the thigh, same sense.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct JointAngles<T> {
    /// Hip angle t1, radians.
    pub hip_rad: T,
    /// Knee angle t2, radians.
    pub knee_rad: T,
}

impl<T: Real> JointAngles<T> {
    /// New joint angles, radians.
    #[inline]
    pub const fn new(hip_rad: T, knee_rad: T) -> Self {
        Self { hip_rad, knee_rad }
    }
    /// New joint angles from degrees.
    #[inline]
    pub fn from_deg(hip_deg: T, knee_deg: T) -> Self {
        Self::new(hip_deg.deg_to_rad(), knee_deg.deg_to_rad())
    }
    /// Both angles finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.hip_rad.is_finite() && self.knee_rad.is_finite()
    }
}
