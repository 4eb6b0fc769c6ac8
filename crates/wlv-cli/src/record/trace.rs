//! The compact trace a run keeps in memory for plots and metrics, and the names of legs and
//! joints used by every recorder.

use wlv_ctrl::Setpoint;
use wlv_kin::LegId;
use wlv_sim::Sample;

/// Hip, knee and wheel of four legs.
pub const JOINTS: usize = 12;

/// A wheel is on the ground when the normal force exceeds this, N.
pub const CONTACT_N: f64 = 1.0;

/// `fl_hip`, `fl_knee`, `fl_wheel`, ... in `motor_index` order.
pub fn joint_name(k: usize) -> String {
    let leg = LegId::ALL.get(k / 3).copied().unwrap_or(LegId::FrontLeft);
    let joint = ["hip", "knee", "wheel"]
        .get(k % 3)
        .copied()
        .unwrap_or("hip");
    format!("{}_{joint}", leg_name(leg))
}

/// `fl`, `fr`, `rl`, `rr`.
pub fn leg_name(leg: LegId) -> &'static str {
    match leg {
        LegId::FrontLeft => "fl",
        LegId::FrontRight => "fr",
        LegId::RearLeft => "rl",
        LegId::RearRight => "rr",
    }
}
/// One logged instant, reduced to what plots and metrics need.
#[derive(Clone, Debug, Default)]
pub struct TraceRow {
    /// s
    pub t_s: f64,
    /// Centre of mass x, m.
    pub x_m: f64,
    /// Centre of mass z, m.
    pub z_m: f64,
    /// deg
    pub roll_deg: f64,
    /// deg
    pub pitch_deg: f64,
    /// Centre of mass above the mean of the wheel centres, m (the stand height on flat
    /// ground with the body level).
    pub stand_height_m: f64,
    /// Set-point roll, deg.
    pub desired_roll_deg: f64,
    /// Set-point pitch, deg.
    pub desired_pitch_deg: f64,
    /// Wheel centres' x, m.
    pub wheel_x_m: [f64; 4],
    /// Wheel centres' z, m.
    pub wheel_z_m: [f64; 4],
    /// Applied joint torques, N m.
    pub torque_nm: [f64; JOINTS],
    /// The controller's torques before the motors, N m.
    pub commanded_nm: [f64; JOINTS],
    /// Joint speeds, rad/s.
    pub speed_rad_s: [f64; JOINTS],
    /// Set-point height, m.
    pub desired_height_m: f64,
    /// Joint angles, deg.
    pub angle_deg: [f64; JOINTS],
    /// Centre of mass y, m.
    pub y_m: f64,
    /// True heading, deg.
    pub yaw_deg: f64,
    /// True yaw rate about the world's z, deg/s.
    pub yaw_rate_deg_s: f64,
    /// The controller's yaw-rate set point, deg/s, and whether it steered.
    pub yaw_rate_set_deg_s: f64,
    /// See `yaw_rate_set_deg_s`.
    pub yaw_control: bool,
    /// Horizontal speed of the centre of mass, m/s.
    pub horizontal_speed_m_s: f64,
    /// With a course: the pose guidance was given (x, y m, yaw deg).
    pub pose_estimate: Option<[f64; 3]>,
    /// With a course: guidance has finished it.
    pub course_done: bool,
}

impl TraceRow {
    /// The row of a sample.
    pub fn of(s: &Sample, sp: &Setpoint<f32>) -> Self {
        let mut r = TraceRow {
            t_s: s.t_s,
            x_m: s.position_m.x,
            z_m: s.position_m.z,
            roll_deg: s.attitude.roll_rad.to_degrees(),
            pitch_deg: s.attitude.pitch_rad.to_degrees(),
            desired_roll_deg: f64::from(sp.roll_rad).to_degrees(),
            desired_pitch_deg: f64::from(sp.pitch_rad).to_degrees(),
            ..TraceRow::default()
        };
        for (i, w) in s.wheel_centre_m.iter().enumerate() {
            r.wheel_x_m[i] = w.x;
            r.wheel_z_m[i] = w.z;
        }
        for (k, j) in s.joints.iter().enumerate() {
            r.torque_nm[k] = j.applied_nm;
            r.commanded_nm[k] = j.commanded_nm;
            r.speed_rad_s[k] = j.speed_rad_s;
            r.angle_deg[k] = j.angle_rad.to_degrees();
        }
        r.desired_height_m = f64::from(sp.height_m);
        r.stand_height_m = r.z_m - r.wheel_z_m.iter().sum::<f64>() / 4.0;
        r.y_m = s.position_m.y;
        r.yaw_deg = s.attitude.yaw_rad.to_degrees();
        r.yaw_rate_deg_s =
            wlv_ctrl::world_yaw_rate(&s.attitude, &s.angular_velocity_rad_s).to_degrees();
        r.yaw_rate_set_deg_s = f64::from(s.setpoint.yaw_rate_rad_s).to_degrees();
        r.yaw_control = s.setpoint.yaw_control;
        r.horizontal_speed_m_s = s.velocity_m_s.x.hypot(s.velocity_m_s.y);
        r.pose_estimate = s.pose_estimate.map(|p| {
            [
                f64::from(p.x_m),
                f64::from(p.y_m),
                f64::from(p.yaw_rad).to_degrees(),
            ]
        });
        r.course_done = s.guidance.is_some_and(|g| g.done);
        r
    }
}
