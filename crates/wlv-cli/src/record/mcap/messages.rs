//! The typed messages of the per-tick topics: serialized straight to JSON (building
//! `serde_json::Value`s at the log rate cost a third of the loop).

use serde::ser::{SerializeMap, Serializer};
use serde::Serialize;
use wlv_kin::Vec3;

/// Frame names per leg: hip, thigh, calf, wheel.
pub(super) const FRAMES: [[&str; 4]; 4] = [
    ["fl_hip", "fl_thigh", "fl_calf", "fl_wheel"],
    ["fr_hip", "fr_thigh", "fr_calf", "fr_wheel"],
    ["rl_hip", "rl_thigh", "rl_calf", "rl_wheel"],
    ["rr_hip", "rr_thigh", "rr_calf", "rr_wheel"],
];

/// Joint names in `motor_index` order.
pub(super) const JOINT_NAMES: [&str; 12] = [
    "fl_hip", "fl_knee", "fl_wheel", "fr_hip", "fr_knee", "fr_wheel", "rl_hip", "rl_knee",
    "rl_wheel", "rr_hip", "rr_knee", "rr_wheel",
];

#[derive(Serialize, Clone, Copy)]
pub(super) struct Time {
    pub(super) sec: u64,
    pub(super) nsec: u64,
}

impl Time {
    pub(super) fn of(t_ns: u64) -> Self {
        Self {
            sec: t_ns / 1_000_000_000,
            nsec: t_ns % 1_000_000_000,
        }
    }
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct V3 {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
}

impl V3 {
    pub(super) const ZERO: V3 = V3 {
        x: 0.0,
        y: 0.0,
        z: 0.0,
    };
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Quat {
    pub(super) x: f64,
    pub(super) y: f64,
    pub(super) z: f64,
    pub(super) w: f64,
}

impl Quat {
    pub(super) const IDENTITY: Quat = Quat {
        x: 0.0,
        y: 0.0,
        z: 0.0,
        w: 1.0,
    };

    pub(super) fn about_y(angle: f64) -> Self {
        Quat {
            x: 0.0,
            y: (angle / 2.0).sin(),
            z: 0.0,
            w: (angle / 2.0).cos(),
        }
    }

    /// From roll, pitch, yaw (`Rz Ry Rx`).
    pub(super) fn rpy(roll: f64, pitch: f64, yaw: f64) -> Self {
        let (sr, cr) = (roll / 2.0).sin_cos();
        let (sp, cp) = (pitch / 2.0).sin_cos();
        let (sy, cy) = (yaw / 2.0).sin_cos();
        Quat {
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
            w: cr * cp * cy + sr * sp * sy,
        }
    }
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Pose {
    pub(super) position: V3,
    pub(super) orientation: Quat,
}

impl Pose {
    pub(super) const IDENTITY: Pose = Pose {
        position: V3::ZERO,
        orientation: Quat::IDENTITY,
    };
}

#[derive(Serialize, Clone, Copy)]
pub(super) struct Rgba {
    pub(super) r: f64,
    pub(super) g: f64,
    pub(super) b: f64,
    pub(super) a: f64,
}

#[derive(Serialize)]
pub(super) struct Tf {
    pub(super) timestamp: Time,
    pub(super) parent_frame_id: &'static str,
    pub(super) child_frame_id: &'static str,
    pub(super) translation: V3,
    pub(super) rotation: Quat,
}

#[derive(Serialize)]
pub(super) struct TfMsg {
    pub(super) transforms: Vec<Tf>,
}

#[derive(Serialize)]
pub(super) struct PoseMsg {
    pub(super) timestamp: Time,
    pub(super) frame_id: &'static str,
    pub(super) pose: Pose,
}

#[derive(Serialize)]
pub(super) struct AttitudeMsg {
    pub(super) timestamp: Time,
    pub(super) roll_deg: f64,
    pub(super) pitch_deg: f64,
    pub(super) yaw_deg: f64,
    pub(super) height_m: f64,
    pub(super) stand_height_m: f64,
    /// The controller's estimate of `height_m` (`controller.estimator`).
    pub(super) estimated_height_m: f64,
    pub(super) vertical_speed_m_s: f64,
    pub(super) estimated_vertical_speed_m_s: f64,
    /// The roll and pitch the controller acted on (the IMU's, or its AHRS's).
    pub(super) estimated_roll_deg: f64,
    pub(super) estimated_pitch_deg: f64,
    pub(super) desired_roll_deg: f64,
    pub(super) desired_pitch_deg: f64,
    pub(super) desired_height_m: f64,
    pub(super) virtual_roll_deg: f64,
    pub(super) virtual_pitch_deg: f64,
    pub(super) virtual_stand_height_m: f64,
    pub(super) speed_m_s: f64,
}

/// `/guidance`: the course follower's view and the truth beside it.
#[derive(Serialize)]
pub(super) struct GuidanceMsg {
    pub(super) timestamp: Time,
    /// The body's true distance from the course, positive left of it.
    pub(super) cross_track_m: f64,
    /// The same from the pose guidance was given (odometry's unless the course asks truth).
    pub(super) estimated_cross_track_m: f64,
    pub(super) speed_set_m_s: f64,
    pub(super) speed_m_s: f64,
    pub(super) yaw_rate_set_deg_s: f64,
    pub(super) yaw_rate_deg_s: f64,
    pub(super) target_x_m: f64,
    pub(super) target_y_m: f64,
    pub(super) x_m: f64,
    pub(super) y_m: f64,
    pub(super) yaw_deg: f64,
    pub(super) estimated_x_m: f64,
    pub(super) estimated_y_m: f64,
    pub(super) estimated_yaw_deg: f64,
    pub(super) position_error_m: f64,
    pub(super) lap: u32,
    pub(super) done: bool,
}

#[derive(Serialize)]
pub(super) struct JointMsg {
    pub(super) angle_deg: f64,
    pub(super) velocity_deg_s: f64,
    pub(super) commanded_torque_nm: f64,
    pub(super) applied_torque_nm: f64,
}

#[derive(Serialize)]
pub(super) struct ImuMsg {
    pub(super) timestamp: Time,
    pub(super) roll_deg: f64,
    pub(super) pitch_deg: f64,
    pub(super) yaw_deg: f64,
    pub(super) angular_velocity_deg_s: V3,
    pub(super) linear_acceleration_m_s2: V3,
}

#[derive(Serialize)]
pub(super) struct VmcMsg {
    pub(super) force_x_n: f64,
    pub(super) force_z_n: f64,
    pub(super) desired_x_m: f64,
    pub(super) desired_down_m: f64,
    pub(super) measured_x_m: f64,
    pub(super) measured_down_m: f64,
}

#[derive(Serialize)]
pub(super) struct WheelMsg {
    pub(super) speed_deg_s: f64,
    pub(super) contact_force_n: V3,
    pub(super) in_contact: bool,
}

/// `{"timestamp": .., "fl": .., "fr": ..}`: objects keyed by leg or joint keep plot paths short.
pub(super) struct Keyed<'a, T> {
    pub(super) timestamp: Time,
    pub(super) items: &'a [(&'static str, T)],
}

impl<T: Serialize> Serialize for Keyed<'_, T> {
    fn serialize<S: Serializer>(&self, s: S) -> std::result::Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.items.len() + 1))?;
        m.serialize_entry("timestamp", &self.timestamp)?;
        for (k, v) in self.items {
            m.serialize_entry(k, v)?;
        }
        m.end()
    }
}

#[derive(Serialize)]
pub(super) struct LineMsg {
    pub(super) r#type: u8,
    pub(super) pose: Pose,
    pub(super) thickness: f64,
    pub(super) scale_invariant: bool,
    pub(super) points: [V3; 2],
    pub(super) color: Rgba,
    pub(super) colors: [Rgba; 0],
    pub(super) indices: [u32; 0],
}

#[derive(Serialize)]
pub(super) struct ShapeMsg {
    pub(super) pose: Pose,
    pub(super) size: V3,
    pub(super) color: Rgba,
}

#[derive(Serialize)]
pub(super) struct ArrowMsg {
    pub(super) pose: Pose,
    pub(super) shaft_length: f64,
    pub(super) shaft_diameter: f64,
    pub(super) head_length: f64,
    pub(super) head_diameter: f64,
    pub(super) color: Rgba,
}

#[derive(Serialize)]
pub(super) struct KeyValue {
    pub(super) key: String,
    pub(super) value: String,
}

#[derive(Serialize)]
pub(super) struct EntityMsg<'a> {
    pub(super) timestamp: Time,
    pub(super) frame_id: &'static str,
    pub(super) id: &'static str,
    pub(super) lifetime: Time,
    pub(super) frame_locked: bool,
    pub(super) metadata: &'a [KeyValue],
    pub(super) arrows: &'a [ArrowMsg],
    pub(super) cubes: &'a [ShapeMsg],
    pub(super) spheres: &'a [ShapeMsg],
    pub(super) cylinders: &'a [ShapeMsg],
    pub(super) lines: &'a [LineMsg],
    pub(super) triangles: &'a [ShapeMsg],
    pub(super) texts: &'a [ShapeMsg],
    pub(super) models: &'a [ShapeMsg],
}

impl EntityMsg<'_> {
    pub(super) const EMPTY: EntityMsg<'static> = EntityMsg {
        timestamp: Time { sec: 0, nsec: 0 },
        frame_id: "",
        id: "",
        lifetime: Time { sec: 0, nsec: 0 },
        frame_locked: false,
        metadata: &[],
        arrows: &[],
        cubes: &[],
        spheres: &[],
        cylinders: &[],
        lines: &[],
        triangles: &[],
        texts: &[],
        models: &[],
    };
}

#[derive(Serialize)]
pub(super) struct SceneMsg<'a> {
    pub(super) deletions: [Time; 0],
    pub(super) entities: &'a [EntityMsg<'a>],
}

impl From<Vec3<f64>> for V3 {
    fn from(v: Vec3<f64>) -> Self {
        V3 {
            x: v.x,
            y: v.y,
            z: v.z,
        }
    }
}
