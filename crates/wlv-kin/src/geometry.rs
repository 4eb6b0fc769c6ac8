//! The vehicle's geometry: link lengths, hip positions, wheel size, default posture.

use crate::{Branch, JointAngles, KinError, LegId, LegLinks, Real, Vec3};

/// The geometry of the vehicle as the kinematics and the controller see it.
///
/// Frames: the body frame sits at the body's centre of mass, x forward, y left, z up. The hip
/// joint centres form a rectangle around it: front hips at `x = hip_front_x_m`, rear hips at
/// `x = hip_rear_x_m` (negative), left hips at `y = +hip_y_m`, right at `y = -hip_y_m`, all at
/// `z = hip_z_m`. Each leg moves in the vertical plane through its hip; its wheel turns on an
/// axle `wheel_outboard_m` outboard of that plane.
///
/// Defaults (`Default`): the thesis's vehicle (Table 2-1, Table 3-2/3-3, 5.3.1), with the hip
/// positions derived from Table 5-2 and the lateral values wlv chose (docs/vehicle.md).
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct VehicleGeometry<T> {
    /// Thigh (hip to knee) length l1, m. Default 0.290.
    pub thigh_length_m: T,
    /// Calf (knee to wheel centre) length l2, m. Default 0.280.
    pub calf_length_m: T,
    /// Wheel radius, m. Default 0.100.
    pub wheel_radius_m: T,
    /// Wheel width, m. Default 0.060.
    pub wheel_width_m: T,
    /// Longitudinal position of the front hips from the centre of mass, m (> 0). Default 0.320.
    pub hip_front_x_m: T,
    /// Longitudinal position of the rear hips from the centre of mass, m (< 0). Default -0.320.
    pub hip_rear_x_m: T,
    /// Lateral distance of each hip from the centre plane, m (> 0). Default 0.150.
    pub hip_y_m: T,
    /// Height of the hips relative to the centre of mass, m. Default -0.050 (below).
    pub hip_z_m: T,
    /// Distance of the wheel centre plane outboard of the leg plane, m (>= 0). Default 0.050.
    pub wheel_outboard_m: T,
    /// Default (and initial) joint angles of the front legs. Default hip 150 deg, knee -120 deg.
    pub front_default: JointAngles<T>,
    /// Default (and initial) joint angles of the rear legs. Default hip 30 deg, knee 120 deg.
    pub rear_default: JointAngles<T>,
    /// Default stand height: centre of mass above the plane through the wheel centres
    /// (the thesis's construction plane, 2.5), m. Default 0.335.
    pub stand_height_m: T,
}

impl<T: Real> Default for VehicleGeometry<T> {
    fn default() -> Self {
        let f = T::from_f64;
        Self {
            thigh_length_m: f(0.290),
            calf_length_m: f(0.280),
            wheel_radius_m: f(0.100),
            wheel_width_m: f(0.060),
            hip_front_x_m: f(0.320),
            hip_rear_x_m: f(-0.320),
            hip_y_m: f(0.150),
            hip_z_m: f(-0.050),
            wheel_outboard_m: f(0.050),
            front_default: JointAngles::from_deg(f(150.0), f(-120.0)),
            rear_default: JointAngles::from_deg(f(30.0), f(120.0)),
            stand_height_m: f(0.335),
        }
    }
}

impl<T: Real> VehicleGeometry<T> {
    /// The two link lengths.
    #[inline]
    pub fn links(&self) -> LegLinks<T> {
        LegLinks {
            thigh_m: self.thigh_length_m,
            calf_m: self.calf_length_m,
        }
    }

    /// The default joint angles of a leg.
    #[inline]
    pub fn default_angles(&self, leg: LegId) -> JointAngles<T> {
        if leg.is_front() {
            self.front_default
        } else {
            self.rear_default
        }
    }

    /// The hip joint centre in the body frame, m.
    #[inline]
    pub fn hip_in_body(&self, leg: LegId) -> Vec3<T> {
        let x = if leg.is_front() {
            self.hip_front_x_m
        } else {
            self.hip_rear_x_m
        };
        let y = if leg.is_left() {
            self.hip_y_m
        } else {
            -self.hip_y_m
        };
        Vec3::new(x, y, self.hip_z_m)
    }

    /// The origin of the leg's hip frame in the body frame: the hip joint axis where it meets
    /// the wheel centre plane. The wheel centre moves in the hip frame's plane, so this is the
    /// point the leg vector starts from.
    #[inline]
    pub fn hip_frame_origin_in_body(&self, leg: LegId) -> Vec3<T> {
        let h = self.hip_in_body(leg);
        let out = if leg.is_left() {
            self.wheel_outboard_m
        } else {
            -self.wheel_outboard_m
        };
        Vec3::new(h.x, h.y + out, h.z)
    }

    /// A wheel centre given in the hip frame (x forward, y down) expressed in the body frame.
    #[inline]
    pub fn hip_to_body(&self, leg: LegId, p: crate::Vec2<T>) -> Vec3<T> {
        let o = self.hip_frame_origin_in_body(leg);
        Vec3::new(o.x + p.x, o.y, o.z - p.y)
    }

    /// Forward kinematics of a leg in the body frame: the wheel centre, m.
    #[inline]
    pub fn wheel_in_body(&self, leg: LegId, q: JointAngles<T>) -> Vec3<T> {
        self.hip_to_body(leg, self.links().wheel_in_hip(q))
    }

    /// The nominal wheel points `O B_i` on the construction plane (Eq 2-4): where the default
    /// posture puts each wheel centre, relative to the point O below the centre of mass, in a
    /// level frame (x forward, y left, z = 0 on the plane).
    pub fn nominal_wheel_points(&self) -> [Vec3<T>; 4] {
        LegId::ALL.map(|leg| {
            let w = self.wheel_in_body(leg, self.default_angles(leg));
            Vec3::new(w.x, w.y, T::ZERO)
        })
    }

    /// Checks every field on its own: lengths positive and finite, hips on a rectangle around
    /// the centre of mass, default postures inside the joint domain (`validate`, in the leg
    /// vectors' module, adds the stand height's reach).
    pub(crate) fn validate_fields(&self) -> Result<(), KinError<T>> {
        let bad = |field, value, allowed| {
            Err(KinError::InvalidGeometry {
                field,
                value,
                allowed,
            })
        };
        let positive = "a finite value > 0";
        let max_len = T::from_f64(10.0);
        for (field, v) in [
            ("thigh_length_m", self.thigh_length_m),
            ("calf_length_m", self.calf_length_m),
            ("wheel_radius_m", self.wheel_radius_m),
            ("wheel_width_m", self.wheel_width_m),
            ("stand_height_m", self.stand_height_m),
        ] {
            if !(v.is_finite() && v > T::ZERO && v < max_len) {
                return bad(field, v, "0 < value < 10 m");
            }
        }
        if !(self.hip_front_x_m.is_finite() && self.hip_front_x_m > T::ZERO) {
            return bad(
                "hip_front_x_m",
                self.hip_front_x_m,
                "a finite value > 0 (front hips ahead of the centre of mass)",
            );
        }
        if !(self.hip_rear_x_m.is_finite() && self.hip_rear_x_m < T::ZERO) {
            return bad(
                "hip_rear_x_m",
                self.hip_rear_x_m,
                "a finite value < 0 (rear hips behind the centre of mass)",
            );
        }
        if !(self.hip_y_m.is_finite() && self.hip_y_m > T::ZERO) {
            return bad("hip_y_m", self.hip_y_m, positive);
        }
        if !self.hip_z_m.is_finite() {
            return bad("hip_z_m", self.hip_z_m, "a finite value");
        }
        if !(self.wheel_outboard_m.is_finite() && self.wheel_outboard_m >= T::ZERO) {
            return bad(
                "wheel_outboard_m",
                self.wheel_outboard_m,
                "a finite value >= 0",
            );
        }
        for (field, q, branch) in [
            ("front_default.hip_rad", self.front_default, Branch::Elbow),
            ("rear_default.hip_rad", self.rear_default, Branch::Knee),
        ] {
            let (h0, h1) = branch.hip_domain::<T>();
            let (k0, k1) = branch.knee_domain::<T>();
            if !(q.hip_rad > h0 && q.hip_rad < h1) {
                let allowed = match branch {
                    Branch::Elbow => "90 < hip < 180 deg (front legs)",
                    Branch::Knee => "0 < hip < 90 deg (rear legs)",
                };
                return bad(field, q.hip_rad, allowed);
            }
            if !(q.knee_rad > k0 && q.knee_rad < k1) {
                let (field, allowed) = match branch {
                    Branch::Elbow => ("front_default.knee_rad", "-180 < knee < 0 deg (front legs)"),
                    Branch::Knee => ("rear_default.knee_rad", "0 < knee < 180 deg (rear legs)"),
                };
                return bad(field, q.knee_rad, allowed);
            }
        }
        Ok(())
    }
}
