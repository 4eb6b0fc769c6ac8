//! The joint servo of position mode: a PID per joint on the IK angles (the integral, held
//! within the motor's peak, removes the sag a PD leaves under the legs' load).

use crate::PositionGains;
use wlv_kin::{JointAngles, Real};

impl<T: Real> PositionGains<T> {
    /// Hip and knee torques toward `q_des` from `q` turning at `q_dot`; `integral` is the
    /// leg's (hip, knee) integrators, held within `peak_nm`.
    #[inline]
    pub fn torques(
        &self,
        integral: &mut [T; 2],
        q_des: JointAngles<T>,
        q: JointAngles<T>,
        q_dot: JointAngles<T>,
        peak_nm: T,
        dt: T,
    ) -> (T, T) {
        let mut out = [T::ZERO; 2];
        let errors = [
            (q_des.hip_rad - q.hip_rad, q_dot.hip_rad),
            (q_des.knee_rad - q.knee_rad, q_dot.knee_rad),
        ];
        for ((o, acc), (e, rate)) in out.iter_mut().zip(integral.iter_mut()).zip(errors) {
            *acc = (*acc + self.ki_nm_per_rad_s * e * dt).clamp_to(-peak_nm, peak_nm);
            *o = self.kp_nm_per_rad * e - self.kd_nm_s_per_rad * rate + *acc;
        }
        (out[0], out[1])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pid_per_joint_by_hand() {
        let g = PositionGains {
            kp_nm_per_rad: 100.0,
            kd_nm_s_per_rad: 10.0,
            ki_nm_per_rad_s: 1000.0,
        };
        let mut i = [0.0, 149.9];
        let (h, k) = g.torques(
            &mut i,
            JointAngles::new(1.0, -1.0),
            JointAngles::new(0.9, -1.1),
            JointAngles::new(0.5, 0.0),
            150.0,
            0.001,
        );
        // hip: 100 * 0.1 - 10 * 0.5 + 1000 * 0.1 * 0.001 = 5.1
        assert!((h - 5.1).abs() < 1e-9, "{h}");
        // knee: the integral stops at the 150 N m peak: 100 * 0.1 + 150 = 160
        assert_eq!(i[1], 150.0);
        assert!((k - 160.0).abs() < 1e-9, "{k}");
    }
}
