//! The leg-vector calculator (thesis 2.5, Eq 2-4 to 2-8): from a desired posture to the desired
//! wheel centre of each leg in its hip frame.

use crate::{
    Attitude, JointAngles, KinError, LegId, Mat3, MatrixExt, Real, Vec2, Vec3, VectorExt,
    VehicleGeometry,
};

/// A posture of the body relative to the ground under it: roll, pitch and stand height (the
/// height of the centre of mass above the plane through the wheel centres).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct Posture<T> {
    /// Roll, rad; positive = left side up.
    pub roll_rad: T,
    /// Pitch, rad; positive = nose down.
    pub pitch_rad: T,
    /// Stand height above the construction plane, m.
    pub stand_height_m: T,
}

impl<T: Real> Posture<T> {
    /// A level posture at the given stand height.
    #[inline]
    pub fn level(stand_height_m: T) -> Self {
        Self {
            roll_rad: T::ZERO,
            pitch_rad: T::ZERO,
            stand_height_m,
        }
    }
    /// All fields finite.
    #[inline]
    pub fn is_finite(self) -> bool {
        self.roll_rad.is_finite() && self.pitch_rad.is_finite() && self.stand_height_m.is_finite()
    }
}

/// The desired wheel centre of one leg, from [`VehicleGeometry::leg_vectors`].
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LegVector<T: Real> {
    /// In the hip frame (x forward, y down), m: what the leg's two joints can produce.
    pub in_hip_m: Vec2<T>,
    /// How far the wheel ends up from its nominal point along the world's y (positive to the
    /// left), m. A two-joint leg moves its wheel only in its own plane; with roll that plane
    /// does not pass through the nominal point, so the wheel is put where the plane meets the
    /// nominal point's world-horizontal line across the track: at the right height and x, and
    /// this far sideways (about `h sin(roll)`; the wheel slides there on the ground). Zero
    /// without roll.
    pub sideways_m: T,
}

impl<T: Real> VehicleGeometry<T> {
    /// Leg vectors for a posture, from the default nominal wheel points
    /// ([`VehicleGeometry::nominal_wheel_points`]).
    ///
    /// ```
    /// use wlv_kin::{Posture, VehicleGeometry};
    /// let g = VehicleGeometry::<f64>::default();
    /// let v = g.leg_vectors(Posture::level(0.335))?;
    /// // Level at the default height: every wheel 0.285 m below its hip.
    /// assert!(v.iter().all(|l| (l.in_hip_m.y - 0.285).abs() < 1e-12));
    /// # Ok::<(), wlv_kin::KinError<f64>>(())
    /// ```
    pub fn leg_vectors(&self, posture: Posture<T>) -> Result<[LegVector<T>; 4], KinError<T>> {
        self.leg_vectors_to(posture, &self.nominal_wheel_points())
    }

    /// Leg vectors for a posture and given wheel points `O B_i` on the construction plane
    /// (relative to the point O below the centre of mass, level frame, z ignored), Eq 2-8:
    ///
    /// `(A B)_hip = R_hip_body R_body_world (-O G - R_world_body (G A)_body + O B)`
    ///
    /// with `O G = (0, 0, stand height)` and `R_world_body` from roll and pitch (yaw does not
    /// change a posture relative to the ground). The hip frame has x along the body's x and
    /// y along the body's -z.
    pub fn leg_vectors_to(
        &self,
        posture: Posture<T>,
        wheel_points: &[Vec3<T>; 4],
    ) -> Result<[LegVector<T>; 4], KinError<T>> {
        let world_from_body =
            Attitude::new(posture.roll_rad, posture.pitch_rad, T::ZERO).world_from_body();
        self.leg_vectors_rotated(posture, &world_from_body, wheel_points)
    }

    /// [`VehicleGeometry::leg_vectors_to`] with the posture's rotation given:
    /// `world_from_body` of its roll and pitch (yaw 0), for a caller that needs it too.
    pub fn leg_vectors_rotated(
        &self,
        posture: Posture<T>,
        world_from_body: &Mat3<T>,
        wheel_points: &[Vec3<T>; 4],
    ) -> Result<[LegVector<T>; 4], KinError<T>> {
        if !posture.is_finite() || !world_from_body.is_finite() {
            return Err(KinError::NonFinite {
                leg: None,
                input: "posture",
            });
        }
        let world_from_body = *world_from_body;
        let body_from_world = world_from_body.transpose();
        let mut out = [LegVector::default(); 4];
        for (slot, leg) in out.iter_mut().zip(LegId::ALL) {
            let ob = match wheel_points.get(leg.index()) {
                Some(p) => Vec3::new(p.x, p.y, T::ZERO),
                None => Vec3::zeros(),
            };
            if !ob.is_finite() {
                return Err(KinError::NonFinite {
                    leg: Some(leg),
                    input: "wheel point",
                });
            }
            // Eq 2-7, in the level ground frame.
            let og = Vec3::new(T::ZERO, T::ZERO, posture.stand_height_m);
            let ga = world_from_body * self.hip_frame_origin_in_body(leg);
            let ab_world = ob - og - ga;
            // Eq 2-8 takes `ab` to the body frame and drops its y, which a planar leg cannot
            // produce; with roll that also changes the wheel's height, and the body reaches
            // only atan(sin r) of the roll asked (9.85 deg of 10). Instead solve for the point
            // of the leg's plane (body y = 0 from A) with the world x and z of `ab`:
            // [R00 R02; R20 R22] (x, z) = (ab_x, ab_z), det = cos(roll).
            let m = &world_from_body;
            let (r00, r02, r20, r22) = (m.m11, m.m13, m.m31, m.m33);
            let det = r00 * r22 - r02 * r20;
            let (x, z) = if det.abs() > T::from_f64(1e-9) {
                (
                    (ab_world.x * r22 - r02 * ab_world.z) / det,
                    (r00 * ab_world.z - r20 * ab_world.x) / det,
                )
            } else {
                let ab_body = body_from_world * ab_world;
                (ab_body.x, ab_body.z)
            };
            let reached_y = m.m21 * x + m.m23 * z;
            *slot = LegVector {
                in_hip_m: Vec2::new(x, -z),
                sideways_m: reached_y - ab_world.y,
            };
        }
        Ok(out)
    }

    /// Joint angles that put the body in `posture` (leg vectors, then geometric IK per leg).
    /// An unreachable posture is an error naming the leg and how far out of reach it is.
    ///
    /// ```
    /// use wlv_kin::{Posture, VehicleGeometry};
    /// let g = VehicleGeometry::<f64>::default();
    /// let p = Posture { roll_rad: 0.0, pitch_rad: 10f64.to_radians(), stand_height_m: 0.335 };
    /// let q = g.joint_angles_for(p)?;
    /// // Table 5-2 of the thesis: front hip 142.7027 deg, rear knee 106.3955 deg.
    /// assert!((q[0].hip_rad.to_degrees() - 142.7027).abs() < 1e-3);
    /// assert!((q[3].knee_rad.to_degrees() - 106.3955).abs() < 1e-3);
    /// # Ok::<(), wlv_kin::KinError<f64>>(())
    /// ```
    pub fn joint_angles_for(
        &self,
        posture: Posture<T>,
    ) -> Result<[JointAngles<T>; 4], KinError<T>> {
        let vectors = self.leg_vectors(posture)?;
        let links = self.links();
        let mut out = [JointAngles::default(); 4];
        for ((slot, leg), v) in out.iter_mut().zip(LegId::ALL).zip(vectors) {
            *slot = links
                .ik_geometric(leg.branch(), v.in_hip_m)
                .map_err(|e| e.with_leg(leg))?;
        }
        Ok(out)
    }
}

impl<T: Real> VehicleGeometry<T> {
    /// Checks every field: lengths positive and finite, hips on a rectangle around the centre
    /// of mass, default postures inside the joint domain, default stand height reachable with
    /// the body level. The error names the field and the allowed range.
    pub fn validate(&self) -> Result<(), KinError<T>> {
        self.validate_fields()?;
        if self
            .joint_angles_for(Posture::level(self.stand_height_m))
            .is_err()
        {
            return Err(KinError::InvalidGeometry {
                field: "stand_height_m",
                value: self.stand_height_m,
                allowed:
                    "a height the legs reach with the body level from the default wheel points",
            });
        }
        Ok(())
    }
}
