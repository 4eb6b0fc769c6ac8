//! The parameters as words: one visitor per parameter struct hands over every field once, in
//! the order of the words, and one encoder and one decoder serve them all.

use super::{COURSE_PARAM_WORDS, ODOMETRY_WORDS, PARAM_WORDS, SUPERVISOR_PARAM_WORDS};
use crate::guidance::{FollowLaw, GuidanceParams, OdometryTuning};
use crate::{AttitudeSource, Mode, Params, PidConfig, SupervisorParams, VerticalSource};

/// One parameter field, as a visitor hands it over.
enum Field<'a> {
    F32(&'a mut f32),
    Bool(&'a mut bool),
    U32(&'a mut u32),
    Mode(&'a mut Mode),
    Source(&'a mut VerticalSource),
    Attitude(&'a mut AttitudeSource),
    Law(&'a mut FollowLaw),
}

impl Field<'_> {
    /// The field's word (f32 as its bits; flags and choices as small integers).
    fn word(&self) -> u32 {
        match self {
            Field::F32(x) => x.to_bits(),
            Field::Bool(b) => u32::from(**b),
            Field::U32(u) => **u,
            Field::Mode(m) => mode_word(**m),
            Field::Source(s) => match s {
                VerticalSource::Truth => 0,
                VerticalSource::Inertial => 1,
            },
            Field::Attitude(a) => match a {
                AttitudeSource::Imu => 0,
                AttitudeSource::Ahrs => 1,
            },
            Field::Law(l) => match l {
                FollowLaw::PurePursuit => 0,
                FollowLaw::Stanley => 1,
            },
        }
    }

    /// Sets the field from its word; false if the word is not one of its values.
    fn set(&mut self, word: u32) -> bool {
        match self {
            Field::F32(x) => **x = f32::from_bits(word),
            Field::U32(u) => **u = word,
            Field::Bool(b) => **b = word == 1,
            Field::Mode(m) => match Mode::ALL.iter().find(|c| mode_word(**c) == word) {
                Some(c) => **m = *c,
                None => return false,
            },
            Field::Source(s) => {
                **s = if word == 1 {
                    VerticalSource::Inertial
                } else {
                    VerticalSource::Truth
                }
            }
            Field::Attitude(a) => {
                **a = if word == 1 {
                    AttitudeSource::Ahrs
                } else {
                    AttitudeSource::Imu
                }
            }
            Field::Law(l) => {
                **l = if word == 1 {
                    FollowLaw::Stanley
                } else {
                    FollowLaw::PurePursuit
                }
            }
        }
        // every two-valued field: 0 or 1
        matches!(self, Field::F32(_) | Field::U32(_) | Field::Mode(_)) || word <= 1
    }
}

/// A section's fields in their order: hands each of `S`'s fields to the callback.
type Visit<S> = fn(&mut S, &mut dyn FnMut(Field<'_>));

/// The words of the fields `visit` hands over of `value`.
fn encode<S: Copy, const N: usize>(value: &S, visit: Visit<S>) -> [u32; N] {
    let mut w = [0u32; N];
    let mut slots = w.iter_mut();
    let mut copy = *value;
    visit(&mut copy, &mut |f| {
        if let Some(slot) = slots.next() {
            *slot = f.word();
        }
    });
    w
}

/// The fields of `value` set from `w`; false if a word is not one of its field's values.
fn decode<S, const N: usize>(value: &mut S, w: &[u32; N], visit: Visit<S>) -> bool {
    let mut words = w.iter().copied();
    let mut ok = true;
    visit(value, &mut |mut f| {
        ok &= f.set(words.next().unwrap_or(u32::MAX))
    });
    ok
}

/// A PID's five gains and limits.
fn visit_pid(c: &mut PidConfig<f32>, v: &mut dyn FnMut(Field<'_>)) {
    for x in [
        &mut c.kp,
        &mut c.ki,
        &mut c.kd,
        &mut c.d_filter_hz,
        &mut c.output_limit,
    ] {
        v(Field::F32(x));
    }
}

/// Every field of `p`, once each, in the order of the words.
fn visit_params(p: &mut Params<f32>, v: &mut dyn FnMut(Field<'_>)) {
    visit_geometry(&mut p.geometry, v);
    visit_laws(p, v);
    visit_limits(p, v);
}

/// The vehicle's geometry, in the order of the words.
fn visit_geometry(g: &mut wlv_kin::VehicleGeometry<f32>, v: &mut dyn FnMut(Field<'_>)) {
    for x in [
        &mut g.thigh_length_m,
        &mut g.calf_length_m,
        &mut g.wheel_radius_m,
        &mut g.wheel_width_m,
        &mut g.hip_front_x_m,
        &mut g.hip_rear_x_m,
        &mut g.hip_y_m,
        &mut g.hip_z_m,
        &mut g.wheel_outboard_m,
        &mut g.front_default.hip_rad,
        &mut g.front_default.knee_rad,
        &mut g.rear_default.hip_rad,
        &mut g.rear_default.knee_rad,
        &mut g.stand_height_m,
    ] {
        v(Field::F32(x));
    }
}

/// The mode and its laws' gains (VMC, the position servo, the attitude loops), in the order
/// of the words.
fn visit_laws(p: &mut Params<f32>, v: &mut dyn FnMut(Field<'_>)) {
    use Field::{Bool, F32};
    v(Field::Mode(&mut p.mode));
    for x in [
        &mut p.vmc.kpx,
        &mut p.vmc.kdx,
        &mut p.vmc.kpz,
        &mut p.vmc.kdz,
        &mut p.ik_comp_kp_nm_per_deg,
        &mut p.position.kp_nm_per_rad,
        &mut p.position.kd_nm_s_per_rad,
        &mut p.position.ki_nm_per_rad_s,
    ] {
        v(F32(x));
    }
    let a = &mut p.attitude;
    visit_pid(&mut a.pitch, v);
    visit_pid(&mut a.roll, v);
    visit_pid(&mut a.height, v);
    for x in [
        &mut a.pitch_enabled,
        &mut a.roll_enabled,
        &mut a.height_enabled,
    ] {
        v(Bool(x));
    }
}

/// The wheels' and steering's gains, the motors, the posture limits, the skyhook, the
/// estimator, the hold and the AHRS, in the order of the words.
fn visit_limits(p: &mut Params<f32>, v: &mut dyn FnMut(Field<'_>)) {
    use Field::{F32, U32};
    let (w, st) = (&mut p.wheel, &mut p.steering);
    let (jm, wm, pl) = (
        &mut p.joint_motor,
        &mut p.wheel_motor,
        &mut p.posture_limits,
    );
    for x in [
        &mut w.kp_nm_s_per_rad,
        &mut w.ki_nm_per_rad,
        &mut w.max_accel_rad_s2,
        &mut st.kp_m_s_per_rad_s,
        &mut st.ki_m_s_per_rad,
        &mut st.feedforward,
        &mut st.max_differential_m_s,
        &mut st.turn_inset_m,
        &mut st.inset_full_rate_rad_s,
        &mut st.inset_rate_m_s,
        &mut jm.peak_torque_nm,
        &mut jm.continuous_torque_nm,
        &mut jm.no_load_speed_rad_s,
        &mut wm.peak_torque_nm,
        &mut wm.continuous_torque_nm,
        &mut wm.no_load_speed_rad_s,
        &mut pl.max_tilt_rad,
        &mut pl.min_stand_height_m,
        &mut pl.max_stand_height_m,
        &mut p.skyhook.kpz,
        &mut p.skyhook.kdz,
        &mut p.skyhook.leg_kdz,
        &mut p.skyhook.supported_mass_kg,
        &mut p.skyhook.ki,
    ] {
        v(F32(x));
    }
    v(Field::Source(&mut p.estimator.source));
    for x in [
        &mut p.estimator.crossover_hz,
        &mut p.estimator.damping,
        &mut p.estimator.bias_crossover_hz,
        &mut p.ik_margin_rad,
    ] {
        v(F32(x));
    }
    v(U32(&mut p.max_hold_steps));
    v(Field::Attitude(&mut p.attitude_source));
    for x in [
        &mut p.ahrs.kp,
        &mut p.ahrs.ki,
        &mut p.ahrs.gate,
        &mut p.ahrs.level_calibration_s,
    ] {
        v(F32(x));
    }
}

/// A mode's word.
const fn mode_word(m: Mode) -> u32 {
    match m {
        Mode::Position => 0,
        Mode::GroundRelative => 1,
        Mode::Vmc => 2,
        Mode::VmcIk => 3,
        Mode::Attitude => 4,
        Mode::Skyhook => 5,
    }
}

/// The parameters as words (f32 as their bits; flags, the mode and the estimator's source as
/// small integers).
pub fn encode_params(p: &Params<f32>) -> [u32; PARAM_WORDS] {
    encode(p, visit_params)
}

/// The parameters back from their words, or `None` if a flag, the mode or the source is not
/// one of its values (they are not validated: [`crate::Controller::new`] does that).
pub fn decode_params(w: &[u32; PARAM_WORDS]) -> Option<Params<f32>> {
    let mut p = Params::<f32>::default();
    decode(&mut p, w, visit_params).then_some(p)
}

/// Every supervisor parameter, in the order of the words.
fn supervisor_fields(p: &mut SupervisorParams<f32>, v: &mut dyn FnMut(Field<'_>)) {
    use Field::{F32, U32};
    for x in [
        &mut p.stand_up_s,
        &mut p.sit_down_s,
        &mut p.sit_stand_height_m,
        &mut p.max_tilt_rad,
    ] {
        v(F32(x));
    }
    v(U32(&mut p.stale_imu_steps));
    v(U32(&mut p.rejected_steps));
    for x in [
        &mut p.joint_margin_rad,
        &mut p.overload_derate_s,
        &mut p.overload_stop_s,
        &mut p.derate_factor,
        &mut p.wheel_spin_rad_s,
        &mut p.wheel_spin_s,
        &mut p.collapse_m,
        &mut p.collapse_s,
        &mut p.saturated_s,
        &mut p.astray_m,
        &mut p.astray_s,
        &mut p.joint_damping_nm_s_per_rad,
        &mut p.wheel_damping_nm_s_per_rad,
        &mut p.max_joint_step_nm,
        &mut p.max_wheel_step_nm,
        &mut p.blend_s,
    ] {
        v(F32(x));
    }
}

/// The supervisor's parameters as words (f32 as their bits, the step counts as integers).
pub fn encode_supervisor_params(p: &SupervisorParams<f32>) -> [u32; SUPERVISOR_PARAM_WORDS] {
    encode(p, supervisor_fields)
}

/// The supervisor's parameters back from their words (any words are some parameters; they
/// are not validated: [`SupervisorParams::validate`] does that).
pub fn decode_supervisor_params(w: &[u32; SUPERVISOR_PARAM_WORDS]) -> SupervisorParams<f32> {
    let mut p = SupervisorParams::<f32>::default();
    decode(&mut p, w, supervisor_fields);
    p
}

/// Every guidance parameter, in the order of the words.
fn guidance_fields(p: &mut GuidanceParams<f32>, v: &mut dyn FnMut(Field<'_>)) {
    use Field::F32;
    for x in [
        &mut p.speed_m_s,
        &mut p.max_lateral_accel_m_s2,
        &mut p.max_accel_m_s2,
        &mut p.lookahead_min_m,
        &mut p.lookahead_s,
        &mut p.max_yaw_rate_rad_s,
    ] {
        v(F32(x));
    }
    v(Field::U32(&mut p.laps));
    v(Field::Law(&mut p.law));
    for x in [
        &mut p.stanley_gain_per_s,
        &mut p.stanley_softening_m_s,
        &mut p.stanley_heading_time_s,
        &mut p.stanley_offset_m,
    ] {
        v(F32(x));
    }
}

/// Guidance's parameters as words.
pub fn encode_guidance_params(p: &GuidanceParams<f32>) -> [u32; COURSE_PARAM_WORDS] {
    encode(p, guidance_fields)
}

/// Guidance's parameters back from their words, or `None` if the law is not one (they are not
/// validated: [`crate::guidance::Guidance::new`] does that).
pub fn decode_guidance_params(w: &[u32; COURSE_PARAM_WORDS]) -> Option<GuidanceParams<f32>> {
    let mut p = GuidanceParams::<f32>::default();
    decode(&mut p, w, guidance_fields).then_some(p)
}

/// Every figure of the dead reckoning's tuning, in the order of the words.
fn odometry_fields(t: &mut OdometryTuning<f32>, v: &mut dyn FnMut(Field<'_>)) {
    v(Field::Bool(&mut t.inertial));
    for x in [
        &mut t.accel_noise,
        &mut t.bias_walk,
        &mut t.initial_bias_m_s2,
        &mut t.wheel_error_m_s,
        &mut t.wheel_error_per_lateral_s,
        &mut t.lateral_error_m_s,
        &mut t.lateral_error_per_lateral_s,
        &mut t.error_time_s,
        &mut t.bias_learning_lateral_m_s2,
        &mut t.slip_gate_m_s,
        &mut t.standstill_error_m_s,
    ] {
        v(Field::F32(x));
    }
}

/// The dead reckoning's tuning as words.
pub fn encode_odometry(t: &OdometryTuning<f32>) -> [u32; ODOMETRY_WORDS] {
    encode(t, odometry_fields)
}

/// The dead reckoning's tuning back from its words, or `None` if the flag is not 0 or 1.
pub fn decode_odometry(w: &[u32; ODOMETRY_WORDS]) -> Option<OdometryTuning<f32>> {
    let mut t = OdometryTuning::<f32>::default();
    decode(&mut t, w, odometry_fields).then_some(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count<S: Default>(visit: Visit<S>) -> usize {
        let mut n = 0;
        visit(&mut S::default(), &mut |_| n += 1);
        n
    }

    #[test]
    fn every_parameter_has_one_word() {
        assert_eq!(count(visit_params), PARAM_WORDS);
        assert_eq!(count(supervisor_fields), SUPERVISOR_PARAM_WORDS);
        assert_eq!(count(guidance_fields), COURSE_PARAM_WORDS);
        assert_eq!(count(odometry_fields), ODOMETRY_WORDS);
    }

    #[test]
    fn a_bad_mode_or_flag_word_is_refused() {
        let good = encode_params(&Params::default());
        assert_eq!(decode_params(&good), Some(Params::default()));
        // the mode is word 14 (after the geometry), the first flag 38, the estimator source
        // 65, the attitude source 71
        for (i, bad) in [(14, 6), (38, 2), (65, 2), (71, 2)] {
            let mut w = good;
            w[i] = bad;
            assert_eq!(decode_params(&w), None, "word {i} = {bad} accepted");
        }
        let law = encode_guidance_params(&GuidanceParams::default());
        let mut bad = law;
        bad[7] = 2;
        assert_eq!(decode_guidance_params(&bad), None);
        let mut stanley = law;
        stanley[7] = 1;
        assert_eq!(
            decode_guidance_params(&stanley).map(|p| p.law),
            Some(FollowLaw::Stanley)
        );
        let mut odometry = encode_odometry(&OdometryTuning::default());
        assert_eq!(decode_odometry(&odometry), Some(OdometryTuning::default()));
        odometry[0] = 7;
        assert_eq!(decode_odometry(&odometry), None);
    }

    #[test]
    fn every_field_round_trips() {
        let p = Params::<f32> {
            ik_margin_rad: 0.03,
            mode: Mode::Skyhook,
            attitude_source: AttitudeSource::Ahrs,
            ..Params::default()
        };
        assert_eq!(decode_params(&encode_params(&p)), Some(p));
        let s = SupervisorParams::<f32> {
            stale_imu_steps: 9,
            blend_s: 0.25,
            ..SupervisorParams::default()
        };
        assert_eq!(decode_supervisor_params(&encode_supervisor_params(&s)), s);
        let g = GuidanceParams::<f32> {
            laps: 3,
            stanley_offset_m: 0.1,
            ..GuidanceParams::default()
        };
        assert_eq!(decode_guidance_params(&encode_guidance_params(&g)), Some(g));
        let t = OdometryTuning::<f32> {
            inertial: false,
            slip_gate_m_s: 0.3,
            ..OdometryTuning::default()
        };
        assert_eq!(decode_odometry(&encode_odometry(&t)), Some(t));
    }
}
