//! The skyhook legs (not the thesis's): each leg's vertical spring and damper act on its hip's
//! world height and vertical speed against the desired body pose, plus its share of the
//! supported weight as feed-forward, so the wheels follow the ground while the body is held in
//! space.

use crate::{SkyhookGains, GRAVITY_M_S2};
use wlv_kin::{LegId, Mat3, Real, Vec3, VehicleGeometry};

/// What the skyhook legs act on.
#[derive(Clone, Copy)]
pub(crate) struct BodyState<T> {
    /// Level frame from body frame, by the IMU's roll and pitch.
    pub level_from_body: Mat3<T>,
    /// Body angular velocity (the gyro), rad/s.
    pub angular_velocity_rad_s: Vec3<T>,
    /// The centre of mass's estimated world height, m, and vertical speed, m/s.
    pub height_m: T,
    pub vertical_speed_m_s: T,
}

/// The share of the weight the front pair carries: `-x_rear / (x_front - x_rear)` of the hips'
/// axle positions (the static moment balance about the centre of mass), clamped to 0..1.
#[inline]
pub(crate) fn front_share<T: Real>(g: &VehicleGeometry<T>) -> T {
    let axle_x = |a: LegId, b: LegId| {
        (g.hip_frame_origin_in_body(a).x + g.hip_frame_origin_in_body(b).x) / T::from_f64(2.0)
    };
    let x_front = axle_x(LegId::FrontLeft, LegId::FrontRight);
    let x_rear = axle_x(LegId::RearLeft, LegId::RearRight);
    let span = x_front - x_rear;
    if span > T::from_f64(1e-6) {
        (-x_rear / span).clamp_to(T::ZERO, T::ONE)
    } else {
        T::from_f64(0.5)
    }
}

impl<T: Real> SkyhookGains<T> {
    /// Each leg's vertical force on its wheel, up positive, N: minus the lift on its hip.
    /// `world_height_m` is the centre of mass's desired world height, `want` the desired
    /// attitude's world-from-body rotation (no yaw); `integral` holds each hip's tilt-error
    /// integrator.
    #[inline]
    pub(crate) fn wheel_forces(
        &self,
        g: &VehicleGeometry<T>,
        body: &BodyState<T>,
        world_height_m: T,
        want: &Mat3<T>,
        integral: &mut [T; 4],
        dt: T,
    ) -> [T; 4] {
        let weight = self.supported_mass_kg * T::from_f64(GRAVITY_M_S2);
        let w = body.level_from_body * body.angular_velocity_rad_s;
        let front = front_share(g);
        let half = T::from_f64(0.5);
        let mut force = [T::ZERO; 4];
        for ((f, leg), integral) in force.iter_mut().zip(LegId::ALL).zip(integral.iter_mut()) {
            let share = if leg.is_front() {
                front
            } else {
                T::ONE - front
            };
            let carried = weight * half * share;
            let h = body.level_from_body * g.hip_frame_origin_in_body(leg);
            let h_des = *want * g.hip_frame_origin_in_body(leg);
            // (w x h).z
            let v_hip = body.vertical_speed_m_s + w.x * h.y - w.y * h.x;
            let error = (world_height_m + h_des.z) - (body.height_m + h.z);
            // the integral sees the tilt only: the heave's low frequencies are the
            // estimator's (it follows the legs there), an integral on them would fight it
            let tilt_error = h_des.z - h.z;
            *integral = (*integral + self.ki * tilt_error * dt).clamp_to(-carried, carried);
            *f = -(carried + self.kpz * error - self.kdz * v_hip + *integral);
        }
        force
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    #[test]
    fn the_thesis_body_shares_its_weight_equally() {
        // hips at x = +-0.32 m: half on each pair
        let g = VehicleGeometry::<f64>::default();
        assert!((front_share(&g) - 0.5).abs() < 1e-12);
        let rear_further = VehicleGeometry {
            hip_rear_x_m: -0.48,
            ..g
        };
        // a 0.32 + 0.48 m span with the centre 0.48 m from the rear: 60 % on the front
        let share = front_share(&rear_further);
        let x_f = rear_further.hip_frame_origin_in_body(LegId::FrontLeft).x;
        let x_r = rear_further.hip_frame_origin_in_body(LegId::RearLeft).x;
        assert!((share - (-x_r / (x_f - x_r))).abs() < 1e-12);
        assert!(share > 0.55 && share < 0.65, "{share}");
    }

    #[test]
    fn at_its_height_and_level_each_leg_carries_its_share() {
        let p = Params::<f64>::default();
        let g = p.geometry;
        let level = wlv_kin::Attitude::<f64>::default().world_from_body();
        let body = BodyState {
            level_from_body: level,
            angular_velocity_rad_s: Vec3::new(0.0, 0.0, 0.0),
            height_m: 0.435,
            vertical_speed_m_s: 0.0,
        };
        let mut integral = [0.0; 4];
        let f = p
            .skyhook
            .wheel_forces(&g, &body, 0.435, &level, &mut integral, 0.001);
        let quarter = 62.4 * GRAVITY_M_S2 / 4.0;
        for fi in f {
            assert!((fi + quarter).abs() < 1e-9, "{fi} vs {}", -quarter);
        }
        // 1 cm low and sinking at 0.1 m/s: kpz 0.01 + kdz 0.1 more push on the ground
        let low = BodyState {
            height_m: 0.425,
            vertical_speed_m_s: -0.1,
            ..body
        };
        let f = p
            .skyhook
            .wheel_forces(&g, &low, 0.435, &level, &mut integral, 0.001);
        let more = 5000.0 * 0.01 + 1500.0 * 0.1;
        assert!((f[0] + quarter + more).abs() < 1e-9, "{}", f[0]);
    }
}
