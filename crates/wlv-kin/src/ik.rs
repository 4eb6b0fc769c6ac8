//! Inverse kinematics of one leg in its hip frame: the geometric method (Eq 3-2 to 3-10) and
//! the algebraic method (Eq 3-11 to 3-26), on the elbow (front) or knee (rear) branch, inside
//! the joint domain of Eq 3-1.
//!
//! Sign note: the thesis writes Eq 3-10 and 3-26 with the magnitude of the knee angle. With the
//! signed knee angle t2 of the FK (Eq 3-13) both read `t1 = atan2(y, x) - atan2(l2 sin t2,
//! l1 + l2 cos t2)`, which is what is implemented (and what Table 5-2 confirms).

use crate::{Branch, Joint, JointAngles, KinError, LegLinks, Real, Vec2, VectorExt};

/// The knee angle magnitude and its sine/cosine from the distance to the target (Eq 3-2, 3-3):
/// checks reach and finiteness first.
fn knee_from_distance<T: Real>(
    links: LegLinks<T>,
    target: Vec2<T>,
) -> Result<(T, T, T), KinError<T>> {
    if !target.is_finite() {
        return Err(KinError::NonFinite {
            leg: None,
            input: "wheel target",
        });
    }
    let (l1, l2) = (links.thigh_m, links.calf_m);
    let r = target.norm();
    if r > links.max_reach_m() {
        return Err(KinError::TooFar {
            leg: None,
            distance_m: r,
            reach_m: links.max_reach_m(),
        });
    }
    if r < links.min_reach_m() {
        return Err(KinError::TooNear {
            leg: None,
            distance_m: r,
            reach_m: links.min_reach_m(),
        });
    }
    // Eq 3-2; rounding can push |c2| a hair past 1 at the reach limits.
    let c2 = ((r * r - l1 * l1 - l2 * l2) / (T::TWO * l1 * l2)).clamp_to(-T::ONE, T::ONE);
    // Eq 3-3, positive root; the branch sign is applied by the caller.
    let s2 = (T::ONE - c2 * c2).max_of(T::ZERO).sqrt();
    Ok((r, s2, c2))
}

/// Wraps a hip angle into [-pi/2, 3pi/2), so that both branches' domains ((0, pi/2) and
/// (pi/2, pi)) sit away from the wrap and an out-of-domain angle is reported near its domain.
fn wrap_hip<T: Real>(a: T) -> T {
    let two_pi = T::TWO * T::PI;
    let lo = -T::FRAC_PI_2;
    if a < lo {
        a + two_pi
    } else if a >= lo + two_pi {
        a - two_pi
    } else {
        a
    }
}

fn check_domain<T: Real>(branch: Branch, q: JointAngles<T>) -> Result<JointAngles<T>, KinError<T>> {
    let (k0, k1) = branch.knee_domain::<T>();
    if !(q.knee_rad > k0 && q.knee_rad < k1) {
        return Err(KinError::OutsideJointDomain {
            leg: None,
            joint: Joint::Knee,
            angle_rad: q.knee_rad,
            min_rad: k0,
            max_rad: k1,
        });
    }
    let (h0, h1) = branch.hip_domain::<T>();
    if !(q.hip_rad > h0 && q.hip_rad < h1) {
        return Err(KinError::OutsideJointDomain {
            leg: None,
            joint: Joint::Hip,
            angle_rad: q.hip_rad,
            min_rad: h0,
            max_rad: h1,
        });
    }
    Ok(q)
}

impl<T: Real> LegLinks<T> {
    /// Inverse kinematics by the geometric method (Eq 3-2 to 3-10): the knee angle from the
    /// cosine law, the hip angle as `beta - psi`, where `beta = atan2(y, x)` is the direction
    /// of the leg vector and `psi` the angle between it and the thigh.
    ///
    /// `target` is the wheel centre in the hip frame (x forward, y down). Errors: non-finite
    /// input, out of reach (too far or too near, with the distance), or a solution outside the
    /// branch's joint domain (with the angle). Never NaN, never a silently clamped angle.
    ///
    /// ```
    /// use wlv_kin::{Branch, JointAngles, LegLinks, Vec2};
    /// let links = LegLinks { thigh_m: 0.29_f64, calf_m: 0.28 };
    /// let q = links.ik_geometric(Branch::Elbow, Vec2::new(-0.0086603, 0.285))?;
    /// assert!((q.hip_rad.to_degrees() - 150.0).abs() < 1e-3);
    /// assert!((q.knee_rad.to_degrees() + 120.0).abs() < 1e-3);
    /// # Ok::<(), wlv_kin::KinError<f64>>(())
    /// ```
    pub fn ik_geometric(
        self,
        branch: Branch,
        target: Vec2<T>,
    ) -> Result<JointAngles<T>, KinError<T>> {
        let (_, s2, c2) = knee_from_distance(self, target)?;
        // Eq 3-4: the sign picks the branch (negative knee for the front elbow).
        let knee = branch.knee_sign::<T>() * s2.atan2(c2);
        // Eq 3-6, 3-9, 3-10.
        let beta = target.y.atan2(target.x);
        let (sk, ck) = knee.sin_cos();
        let psi = (self.calf_m * sk).atan2(self.thigh_m + self.calf_m * ck);
        check_domain(branch, JointAngles::new(wrap_hip(beta - psi), knee))
    }

    /// Inverse kinematics by the algebraic method (Eq 3-11 to 3-26): equating the homogeneous
    /// transform of the two links with the target's gives Eq 3-20 for the knee, then the linear
    /// system Eq 3-21/3-22 `x = k1 c1 - k2 s1`, `y = k1 s1 + k2 c1` (`k1 = l1 + l2 c2`,
    /// `k2 = l2 s2`) is solved for `(c1, s1)` and the hip angle is `atan2(s1, c1)`.
    ///
    /// Same contract as [`LegLinks::ik_geometric`]; the two agree to rounding.
    pub fn ik_algebraic(
        self,
        branch: Branch,
        target: Vec2<T>,
    ) -> Result<JointAngles<T>, KinError<T>> {
        let (_, s2_abs, c2) = knee_from_distance(self, target)?;
        let s2 = branch.knee_sign::<T>() * s2_abs;
        let k1 = self.thigh_m + self.calf_m * c2;
        let k2 = self.calf_m * s2;
        // (c1, s1) * r^2; the common positive factor cancels in atan2.
        let c1 = k1 * target.x + k2 * target.y;
        let s1 = k1 * target.y - k2 * target.x;
        let knee = s2.atan2(c2);
        check_domain(branch, JointAngles::new(wrap_hip(s1.atan2(c1)), knee))
    }

    /// Inverse kinematics that never fails on a finite target: the target is moved to the
    /// nearest point the leg can reach with a margin (the knee kept at least `margin_rad` from
    /// straight and from folded, the hip at least `margin_rad` inside its domain), and the
    /// result says whether it had to. Non-finite targets are still an error.
    ///
    /// A controller that calls it every step with the same margin can build the
    /// [`IkLimits`] once and call [`LegLinks::ik_clamped_within`]: the same answer, bit for
    /// bit, without the margin's two cosines.
    pub fn ik_clamped(
        self,
        branch: Branch,
        target: Vec2<T>,
        margin_rad: T,
    ) -> Result<ClampedIk<T>, KinError<T>> {
        if !margin_rad.is_finite() {
            return Err(KinError::NonFinite {
                leg: None,
                input: "wheel target",
            });
        }
        self.ik_clamped_within(branch, target, &IkLimits::new(margin_rad))
    }

    /// [`LegLinks::ik_clamped`] with its margin's limits computed beforehand.
    pub fn ik_clamped_within(
        self,
        branch: Branch,
        target: Vec2<T>,
        limits: &IkLimits<T>,
    ) -> Result<ClampedIk<T>, KinError<T>> {
        let c = self.clamp_target::<true>(branch, target, limits)?;
        // Eq 3-4: the knee's angle from its (clamped) cosine and signed sine
        let knee = c.knee_sin.atan2(c.knee_cos);
        Ok(ClampedIk {
            angles: JointAngles::new(c.hip_rad, knee),
            reached_m: c.reached_m,
            clamped: c.clamped,
            miss_m: (c.reached_m - target).norm(),
        })
    }

    /// The wheel centre [`LegLinks::ik_clamped_within`] reaches, bit for bit, and whether it
    /// had to move the target, without the joint angles: for a control law that needs only
    /// the reachable point (the skyhook), it saves both atan2 of the IK when the target's
    /// direction is clearly inside the hip's clamped domain (the usual case).
    pub fn reach_clamped_within(
        self,
        branch: Branch,
        target: Vec2<T>,
        limits: &IkLimits<T>,
    ) -> Result<ClampedReach<T>, KinError<T>> {
        let c = self.clamp_target::<false>(branch, target, limits)?;
        Ok(ClampedReach {
            reached_m: c.reached_m,
            clamped: c.clamped,
        })
    }

    /// What [`LegLinks::ik_clamped_within`] and [`LegLinks::reach_clamped_within`] share: the
    /// knee's clamped cosine and sine, the clamped hip angle (computed only if `ANGLES`, or
    /// if the target's direction is near or past a hip bound), the wheel centre reached and
    /// whether the target was moved.
    #[inline(always)]
    fn clamp_target<const ANGLES: bool>(
        self,
        branch: Branch,
        target: Vec2<T>,
        limits: &IkLimits<T>,
    ) -> Result<ClampedTarget<T>, KinError<T>> {
        if !target.is_finite() {
            return Err(KinError::NonFinite {
                leg: None,
                input: "wheel target",
            });
        }
        let (l1, l2) = (self.thigh_m, self.calf_m);
        let r = target.norm();
        let c2_raw = (r * r - l1 * l1 - l2 * l2) / (T::TWO * l1 * l2);
        // Eq 3-2, 3-3: the knee's cosine and sine (the branch's sign)
        let ck = c2_raw.clamp_to(limits.min_knee_cos, limits.max_knee_cos);
        let sk = branch.knee_sign::<T>() * (T::ONE - ck * ck).max_of(T::ZERO).sqrt();
        // The hip angle `beta - psi` (Eq 3-6, 3-9, 3-10) as one angle: the target's direction
        // rotated back by psi, the direction of (l1 + l2 ck, l2 sk) (the algebraic method's
        // Eq 3-21/3-22). A target at the hip itself has no direction: the hip at mid-domain.
        let (a, b) = (l1 + l2 * ck, l2 * sk);
        // (cos, sin) of the hip angle times rho
        let (hx, hy) = (target.x * a + target.y * b, target.y * a - target.x * b);
        let rho = (hx * hx + hy * hy).sqrt();
        let directed = r > T::ZERO && rho > T::ZERO;
        // The wheel centre the angles reach (Eq 3-13) needs no sine or cosine: the hip's from
        // the atan2's own arguments, or at a clamp the bound's, computed once. Clearly inside,
        // the atan2 would give an angle strictly within the bounds: not clamped, not needed.
        let (hip, hip_moved, (s1, c1)) = if !ANGLES && directed && limits.inside(branch, hx, hy) {
            let inv = T::ONE / rho;
            (T::ZERO, false, (hy * inv, hx * inv))
        } else {
            let (h0, h1) = branch.hip_domain::<T>();
            let (lo, hi) = limits.hip_range(branch);
            let hip_raw = if r > T::ZERO {
                wrap_hip(hy.atan2(hx))
            } else {
                wrap_hip((h0 + h1) * T::HALF)
            };
            let hip = hip_raw.clamp_to(lo, hi);
            let trig = if hip == lo {
                limits.hip_bound_trig(branch, 0)
            } else if hip == hi {
                limits.hip_bound_trig(branch, 1)
            } else if directed {
                let inv = T::ONE / rho;
                (hy * inv, hx * inv)
            } else {
                hip.sin_cos()
            };
            (hip, hip != hip_raw, trig)
        };
        let (s12, c12) = (s1 * ck + c1 * sk, c1 * ck - s1 * sk);
        Ok(ClampedTarget {
            knee_cos: ck,
            knee_sin: sk,
            hip_rad: hip,
            reached_m: Vec2::new(l1 * c1 + l2 * c12, l1 * s1 + l2 * s12),
            clamped: ck != c2_raw || hip_moved,
        })
    }
}

/// See [`LegLinks::clamp_target`].
struct ClampedTarget<T> {
    knee_cos: T,
    knee_sin: T,
    /// The clamped hip angle; zero where it was not computed.
    hip_rad: T,
    reached_m: Vec2<T>,
    clamped: bool,
}

/// The margin of [`LegLinks::ik_clamped`] and what follows from it, computed once: the
/// knee-cosine range, and the sine and cosine of each branch's hip bounds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IkLimits<T> {
    margin_rad: T,
    min_knee_cos: T,
    max_knee_cos: T,
    /// The hip's range within the margin, elbow branch then knee branch.
    hip_ranges: [(T, T); 2],
    /// (sin, cos) of the lower and upper hip bound, elbow branch then knee branch.
    hip_bounds: [[(T, T); 2]; 2],
    /// (sin, cos) of the hip bounds moved [`INSIDE_RAD`] further in, per branch; `None` where
    /// that leaves no room.
    inside_bounds: [Option<[(T, T); 2]>; 2],
}

/// How far inside its clamped domain a hip direction must be for
/// [`LegLinks::reach_clamped_within`] to skip the atan2: far above the atan2's error (4e-7 rad)
/// and the cross products' rounding, so the skipped angle would surely not have been clamped.
const INSIDE_RAD: f64 = 1e-3;

impl<T: Real> IkLimits<T> {
    /// The limits of a margin, rad (taken within [0, pi/4]; NaN stays NaN and clamps nothing).
    pub fn new(margin_rad: T) -> Self {
        let m = margin_rad.clamp_to(T::ZERO, T::FRAC_PI_2 * T::HALF);
        let range = |b: Branch| {
            let (h0, h1) = b.hip_domain::<T>();
            (h0 + m, h1 - m)
        };
        let bounds = |b: Branch| {
            let (lo, hi) = range(b);
            [lo.sin_cos(), hi.sin_cos()]
        };
        let inside = |b: Branch| {
            let (h0, h1) = b.hip_domain::<T>();
            let d = m + T::from_f64(INSIDE_RAD);
            // (NaN compares false: no fast path)
            (h1 - d > h0 + d).then(|| [(h0 + d).sin_cos(), (h1 - d).sin_cos()])
        };
        Self {
            margin_rad: m,
            min_knee_cos: (T::PI - m).cos(),
            max_knee_cos: m.cos(),
            hip_ranges: [range(Branch::Elbow), range(Branch::Knee)],
            hip_bounds: [bounds(Branch::Elbow), bounds(Branch::Knee)],
            inside_bounds: [inside(Branch::Elbow), inside(Branch::Knee)],
        }
    }

    /// Whether the direction (`x`, `y`) (not zero) lies strictly between the branch's inner
    /// bounds: counter-clockwise of the lower and clockwise of the upper, an arc of less than
    /// pi (the hip domains span pi/2).
    #[inline]
    fn inside(&self, branch: Branch, x: T, y: T) -> bool {
        let b = match branch {
            Branch::Elbow => &self.inside_bounds[0],
            Branch::Knee => &self.inside_bounds[1],
        };
        match *b {
            Some([(s_lo, c_lo), (s_hi, c_hi)]) => {
                c_lo * y - s_lo * x > T::ZERO && x * s_hi - y * c_hi > T::ZERO
            }
            None => false,
        }
    }

    /// The margin, rad, within [0, pi/4].
    pub fn margin_rad(&self) -> T {
        self.margin_rad
    }

    /// The branch's hip range within the margin: its domain moved in by the margin.
    #[inline]
    fn hip_range(&self, branch: Branch) -> (T, T) {
        match branch {
            Branch::Elbow => self.hip_ranges[0],
            Branch::Knee => self.hip_ranges[1],
        }
    }

    /// (sin, cos) of the branch's lower (`which` 0) or upper (1) hip bound.
    #[inline]
    fn hip_bound_trig(&self, branch: Branch, which: usize) -> (T, T) {
        let b = match branch {
            Branch::Elbow => &self.hip_bounds[0],
            Branch::Knee => &self.hip_bounds[1],
        };
        b.get(which).copied().unwrap_or((T::ZERO, T::ONE))
    }
}

/// The answer of [`LegLinks::reach_clamped_within`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClampedReach<T: Real> {
    /// The wheel centre the clamped IK reaches, in the hip frame, m.
    pub reached_m: Vec2<T>,
    /// True if the target had to be moved.
    pub clamped: bool,
}

/// The answer of [`LegLinks::ik_clamped`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClampedIk<T: Real> {
    /// Joint angles inside the domain.
    pub angles: JointAngles<T>,
    /// The wheel centre those angles reach, in the hip frame, m.
    pub reached_m: Vec2<T>,
    /// True if the target had to be moved.
    pub clamped: bool,
    /// Distance from the asked target to the reached point, m.
    pub miss_m: T,
}
