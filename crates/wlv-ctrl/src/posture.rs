//! The posture handed to the leg-vector calculator: the set posture, or in attitude mode the
//! *virtual desired posture* of the thesis's 6.2, set posture + PID(set - measured) per loop;
//! then the posture limits.

use crate::io::{HeightReference, Setpoint};
use crate::{AttitudeLoops, Diagnostics, PidState, PostureLimits};
use wlv_kin::{Posture, Real};

/// The PID states of the attitude loops.
pub(crate) struct LoopStates<'a, T> {
    pub pitch: &'a mut PidState<T>,
    pub roll: &'a mut PidState<T>,
    pub height: &'a mut PidState<T>,
}

/// What the attitude loops measure.
#[derive(Clone, Copy)]
pub(crate) struct Measured<T> {
    /// The IMU's roll and pitch, rad.
    pub roll_rad: T,
    pub pitch_rad: T,
    /// Stand height from the encoders, m.
    pub stand_height_m: T,
    /// The centre of mass's estimated world height, m.
    pub world_height_m: T,
}

/// The stand height asked by a set point: its height, less the wheel radius when it is a
/// height above the ground (world reference).
#[inline]
pub(crate) fn set_stand_height<T: Real>(sp: &Setpoint<T>, wheel_radius_m: T) -> T {
    match sp.height_reference {
        HeightReference::Ground => sp.height_m,
        HeightReference::World => sp.height_m - wheel_radius_m,
    }
}

/// The set posture with the attitude loops' outputs added (Table 6-1: the pitch and roll loops
/// work in degrees, the height loop in metres). Each loop's terms go to `diag`.
#[inline]
pub(crate) fn virtual_posture<T: Real>(
    loops: &AttitudeLoops<T>,
    states: LoopStates<'_, T>,
    sp: &Setpoint<T>,
    set_stand_height_m: T,
    measured: Measured<T>,
    dt: T,
    diag: &mut Diagnostics<T>,
) -> Posture<T> {
    let mut posture = Posture {
        roll_rad: sp.roll_rad,
        pitch_rad: sp.pitch_rad,
        stand_height_m: set_stand_height_m,
    };
    if loops.pitch_enabled {
        let t = loops.pitch.update(
            states.pitch,
            sp.pitch_rad.rad_to_deg(),
            measured.pitch_rad.rad_to_deg(),
            dt,
        );
        posture.pitch_rad += t.output.deg_to_rad();
        diag.pitch_pid = t;
    }
    if loops.roll_enabled {
        let t = loops.roll.update(
            states.roll,
            sp.roll_rad.rad_to_deg(),
            measured.roll_rad.rad_to_deg(),
            dt,
        );
        posture.roll_rad += t.output.deg_to_rad();
        diag.roll_pid = t;
    }
    if loops.height_enabled {
        let height = match sp.height_reference {
            HeightReference::Ground => measured.stand_height_m,
            HeightReference::World => measured.world_height_m,
        };
        let t = loops.height.update(states.height, sp.height_m, height, dt);
        posture.stand_height_m += t.output;
        diag.height_pid = t;
    }
    posture
}

impl<T: Real> PostureLimits<T> {
    /// The posture within the limits (tilt, stand height), and whether it had to be moved.
    #[inline]
    pub fn apply(&self, posture: Posture<T>) -> (Posture<T>, bool) {
        let limited = Posture {
            roll_rad: posture
                .roll_rad
                .clamp_to(-self.max_tilt_rad, self.max_tilt_rad),
            pitch_rad: posture
                .pitch_rad
                .clamp_to(-self.max_tilt_rad, self.max_tilt_rad),
            stand_height_m: posture
                .stand_height_m
                .clamp_to(self.min_stand_height_m, self.max_stand_height_m),
        };
        (limited, limited != posture)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Params;

    #[test]
    fn the_pitch_loop_adds_its_output_in_degrees() {
        let p = Params::<f64>::default();
        let (mut a, mut b, mut c) = (
            PidState::default(),
            PidState::default(),
            PidState::default(),
        );
        let mut diag = Diagnostics::default();
        let sp = Setpoint::standing(0.335);
        // 1 deg nose down measured: the first step's P term is kp * (0 - 1) = -8 deg (Table
        // 6-1), the I term ki * e * dt = -0.01, the D term starts at zero
        let measured = Measured {
            roll_rad: 0.0,
            pitch_rad: 1f64.to_radians(),
            stand_height_m: 0.335,
            world_height_m: 0.435,
        };
        let loops = AttitudeLoops {
            roll_enabled: false,
            height_enabled: false,
            ..p.attitude
        };
        let states = LoopStates {
            pitch: &mut a,
            roll: &mut b,
            height: &mut c,
        };
        let posture = virtual_posture(&loops, states, &sp, 0.335, measured, 0.001, &mut diag);
        let want = -(8.0 + 10.0 * 0.001);
        assert!((posture.pitch_rad.to_degrees() - want).abs() < 1e-9);
        assert!((diag.pitch_pid.output - want).abs() < 1e-9);
        assert_eq!(posture.roll_rad, 0.0);
        assert_eq!(posture.stand_height_m, 0.335);
    }

    #[test]
    fn a_world_height_set_point_is_the_stand_height_plus_the_wheel() {
        let mut sp = Setpoint::standing(0.435);
        sp.height_reference = HeightReference::World;
        assert!((set_stand_height(&sp, 0.1) - 0.335).abs() < 1e-12);
        sp.height_reference = HeightReference::Ground;
        assert_eq!(set_stand_height(&sp, 0.1), 0.435);
    }

    #[test]
    fn the_limits_clamp_tilt_and_height() {
        let lim = PostureLimits {
            max_tilt_rad: 0.2,
            min_stand_height_m: 0.2,
            max_stand_height_m: 0.4,
        };
        let inside = Posture {
            roll_rad: 0.1,
            pitch_rad: -0.1,
            stand_height_m: 0.3,
        };
        assert_eq!(lim.apply(inside), (inside, false));
        let (out, moved) = lim.apply(Posture {
            roll_rad: -0.5,
            pitch_rad: 0.3,
            stand_height_m: 0.5,
        });
        assert!(moved);
        assert_eq!(
            (out.roll_rad, out.pitch_rad, out.stand_height_m),
            (-0.2, 0.2, 0.4)
        );
    }
}
