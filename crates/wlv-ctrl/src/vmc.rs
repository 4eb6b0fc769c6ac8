//! Virtual model control (thesis 4.3): a spring-damper per leg between the wheel centre and
//! its desired point in the hip frame, turned into joint torques by `tau = J^T F` (Eq 4-10);
//! and the inverse-kinematics compensation of 6.3.

use crate::VmcGains;
use wlv_kin::{JointAngles, Mat2, Real, Vec2};

/// The virtual force on the wheel, Eq 4-6 and 4-7, as the thesis writes it: x forward, z *up*
/// (z = -y of the hip frame). The desired velocities are zero: differentiating the virtual
/// posture feeds its noise into the dampers.
///
/// `target` and `measured` are wheel centres in the hip frame (x forward, y down), `velocity`
/// the wheel centre's velocity there.
#[inline]
pub(crate) fn virtual_force<T: Real>(
    gains: &VmcGains<T>,
    target: Vec2<T>,
    measured: Vec2<T>,
    velocity: Vec2<T>,
) -> Vec2<T> {
    let fx = forward_force(gains, target, measured, velocity);
    let fz = gains.kpz * (measured.y - target.y) + gains.kdz * velocity.y;
    Vec2::new(fx, fz)
}

/// The forward part of [`virtual_force`] alone (the skyhook mode keeps it).
#[inline]
pub(crate) fn forward_force<T: Real>(
    gains: &VmcGains<T>,
    target: Vec2<T>,
    measured: Vec2<T>,
    velocity: Vec2<T>,
) -> T {
    gains.kpx * (target.x - measured.x) - gains.kdx * velocity.x
}

/// Joint torques of a virtual force given with z up (Eq 4-10: `J^T` of the force in the hip
/// frame's (x, down)), with the leg's Jacobian at its measured angles.
#[inline]
pub(crate) fn joint_torques<T: Real>(jacobian: &Mat2<T>, force_z_up: Vec2<T>) -> (T, T) {
    let tau = jacobian.transpose() * Vec2::new(force_z_up.x, -force_z_up.y);
    (tau.x, tau.y)
}

/// 6.3's inverse-kinematics compensation added to a leg's torques: `tau += kp (q_des - q)`.
#[inline]
pub(crate) fn ik_compensation<T: Real>(
    (hip, knee): (T, T),
    kp: T,
    q_des: JointAngles<T>,
    q: JointAngles<T>,
) -> (T, T) {
    (
        hip + kp * (q_des.hip_rad - q.hip_rad),
        knee + kp * (q_des.knee_rad - q.knee_rad),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    #[test]
    fn springs_and_dampers_by_hand() {
        let g = Params::<f64>::default().vmc;
        let target = Vec2::new(0.01, 0.30);
        let measured = Vec2::new(0.0, 0.29);
        let velocity = Vec2::new(0.1, -0.2);
        let f = virtual_force(&g, target, measured, velocity);
        // fx = 3000 * 0.01 - 400 * 0.1 = -10; fz = 5000 * (0.29 - 0.30) + 1500 * (-0.2) = -350
        assert!((f.x + 10.0).abs() < 1e-9, "{}", f.x);
        assert!((f.y + 350.0).abs() < 1e-9, "{}", f.y);
    }

    #[test]
    fn the_force_is_mapped_with_its_z_flipped_into_the_hip_frame() {
        let links = Params::<f64>::default().geometry.links();
        let q = JointAngles::new(150f64.to_radians(), -120f64.to_radians());
        let f = Vec2::new(20.0, 100.0);
        let by_hand = links.joint_torques(q, Vec2::new(20.0, -100.0));
        assert_eq!(
            joint_torques(&links.jacobian(q), f),
            (by_hand.hip_nm, by_hand.knee_nm)
        );
    }

    #[test]
    fn ik_compensation_adds_kp_times_the_error() {
        let q_des = JointAngles::new(1.0, -1.0);
        let q = JointAngles::new(0.9, -1.2);
        let (h, k) = ik_compensation((1.0, 2.0), 10.0, q_des, q);
        assert!(
            (h - 2.0).abs() < 1e-12 && (k - 4.0).abs() < 1e-12,
            "{h} {k}"
        );
    }
}
