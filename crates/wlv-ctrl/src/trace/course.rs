//! A trace's course section: the path, guidance's parameters, the dead reckoning's tuning, the
//! start pose and the start step, as words.

use super::params::{
    decode_guidance_params, decode_odometry, encode_guidance_params, encode_odometry,
};
use super::{COURSE_PARAM_WORDS, COURSE_WORDS, ODOMETRY_WORDS};
use crate::guidance::{Guidance, Path, Pose2, MAX_WAYPOINTS};
use crate::CoursePlan;

/// The course section's words (all zero for a run without a course). The guidance is taken
/// as at its start: its path and parameters.
pub fn encode_course(plan: Option<&CoursePlan<f32>>) -> [u32; COURSE_WORDS] {
    let mut w = [0u32; COURSE_WORDS];
    let Some(plan) = plan else {
        return w;
    };
    let path = plan.guidance.path();
    let mut slots = w.iter_mut();
    let mut put = |v: u32| {
        if let Some(slot) = slots.next() {
            *slot = v;
        }
    };
    put(1);
    put(path.len() as u32);
    put(u32::from(path.is_closed()));
    for i in 0..MAX_WAYPOINTS {
        let p = if i < path.len() {
            path.point(i)
        } else {
            Default::default()
        };
        put(p.x.to_bits());
        put(p.y.to_bits());
    }
    for v in encode_guidance_params(plan.guidance.params()) {
        put(v);
    }
    for v in encode_odometry(&plan.odometry) {
        put(v);
    }
    let s = plan.start_pose;
    for v in [s.x_m, s.y_m, s.yaw_rad] {
        put(v.to_bits());
    }
    put(plan.start_step);
    w
}

/// The course section back from its words: `Some(None)` for a run without a course, `None` if
/// a flag, the count or the law is not one of its values, or the path or guidance's parameters
/// are refused ([`Path::new`], [`Guidance::new`]).
pub fn decode_course(w: &[u32; COURSE_WORDS]) -> Option<Option<CoursePlan<f32>>> {
    let mut words = w.iter().copied();
    let mut next = || words.next().unwrap_or(u32::MAX);
    match next() {
        0 => return Some(None),
        1 => {}
        _ => return None,
    }
    let n = next() as usize;
    let closed = match next() {
        0 => false,
        1 => true,
        _ => return None,
    };
    let mut points = [[0.0f32; 2]; MAX_WAYPOINTS];
    for p in &mut points {
        *p = [f32::from_bits(next()), f32::from_bits(next())];
    }
    let mut gw = [0u32; COURSE_PARAM_WORDS];
    for slot in &mut gw {
        *slot = next();
    }
    let mut ow = [0u32; ODOMETRY_WORDS];
    for slot in &mut ow {
        *slot = next();
    }
    let start_pose = Pose2 {
        x_m: f32::from_bits(next()),
        y_m: f32::from_bits(next()),
        yaw_rad: f32::from_bits(next()),
    };
    let start_step = next();
    let path = Path::new(points.get(..n)?, closed).ok()?;
    let guidance = Guidance::new(path, decode_guidance_params(&gw)?).ok()?;
    Some(Some(CoursePlan {
        guidance,
        odometry: decode_odometry(&ow)?,
        start_pose,
        start_step,
    }))
}
