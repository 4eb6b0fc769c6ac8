//! The MCAP log of one run, laid out as `docs/logging.md` describes: JSON messages with
//! JSON Schemas on every channel, Foxglove's schemas for the 3D scene, `wlv.*` types for plots.

mod messages;

use super::events::Event;
use super::live::LiveView;
use super::trace::{leg_name, CONTACT_N};
use anyhow::{Context, Result};
use mcap::records::{MessageHeader, Metadata};
use mcap::{Attachment, Compression, WriteOptions};
use messages::*;
use serde::Serialize;
use serde_json::{json, Map, Value};
use std::borrow::Cow;
use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use wlv_kin::{LegId, VehicleGeometry};
use wlv_sim::{Course, Ground, Plant, Region, Sample};

const FRAME_TRANSFORMS: &str = include_str!("../../../assets/schemas/FrameTransforms.json");
const SCENE_UPDATE: &str = include_str!("../../../assets/schemas/SceneUpdate.json");
const POSE_IN_FRAME: &str = include_str!("../../../assets/schemas/PoseInFrame.json");
const LOG: &str = include_str!("../../../assets/schemas/Log.json");

/// wlv's own schemas, written by hand (`assets/schemas/wlv/`): types, bounds, every field.
const WLV_SCHEMAS: [(&str, &str); 7] = [
    (
        "wlv.Attitude",
        include_str!("../../../assets/schemas/wlv/Attitude.json"),
    ),
    (
        "wlv.Joints",
        include_str!("../../../assets/schemas/wlv/Joints.json"),
    ),
    (
        "wlv.Imu",
        include_str!("../../../assets/schemas/wlv/Imu.json"),
    ),
    (
        "wlv.Vmc",
        include_str!("../../../assets/schemas/wlv/Vmc.json"),
    ),
    (
        "wlv.Wheels",
        include_str!("../../../assets/schemas/wlv/Wheels.json"),
    ),
    (
        "wlv.Guidance",
        include_str!("../../../assets/schemas/wlv/Guidance.json"),
    ),
    (
        "wlv.ControllerIo",
        include_str!("../../../assets/schemas/wlv/ControllerIo.json"),
    ),
];

/// Every topic with its schema name; the `wlv.*` channels are added with their first message
/// (so a log without controller I/O has no `/controller/io` channel).
pub const TOPICS: [(&str, &str); 15] = [
    ("/tf", "foxglove.FrameTransforms"),
    ("/scene", "foxglove.SceneUpdate"),
    ("/terrain", "foxglove.SceneUpdate"),
    ("/intent", "foxglove.SceneUpdate"),
    ("/course", "foxglove.SceneUpdate"),
    ("/trail", "foxglove.SceneUpdate"),
    ("/body/pose", "foxglove.PoseInFrame"),
    ("/attitude", "wlv.Attitude"),
    ("/joints", "wlv.Joints"),
    ("/imu", "wlv.Imu"),
    ("/vmc", "wlv.Vmc"),
    ("/wheels", "wlv.Wheels"),
    ("/guidance", "wlv.Guidance"),
    ("/events", "foxglove.Log"),
    ("/controller/io", "wlv.ControllerIo"),
];

/// The JSON Schema of a Foxglove type this log uses.
fn foxglove_schema(name: &str) -> Option<&'static str> {
    match name {
        "foxglove.FrameTransforms" => Some(FRAME_TRANSFORMS),
        "foxglove.SceneUpdate" => Some(SCENE_UPDATE),
        "foxglove.PoseInFrame" => Some(POSE_IN_FRAME),
        "foxglove.Log" => Some(LOG),
        _ => None,
    }
}

/// A topic's schema: its name and its JSON Schema.
fn schema_of(topic: &str) -> Result<(&'static str, &'static str)> {
    let name = TOPICS
        .iter()
        .find(|(t, _)| *t == topic)
        .map(|(_, s)| *s)
        .ok_or_else(|| anyhow::anyhow!("no channel {topic} in the log's layout"))?;
    foxglove_schema(name)
        .or_else(|| {
            WLV_SCHEMAS
                .iter()
                .find(|(n, _)| *n == name)
                .map(|(_, s)| *s)
        })
        .map(|s| (name, s))
        .ok_or_else(|| anyhow::anyhow!("no schema for {topic}"))
}

/// Simulated seconds to nanoseconds.
pub fn ns(t_s: f64) -> u64 {
    (t_s * 1e9).round().max(0.0) as u64
}

fn stamp(t_ns: u64) -> Value {
    json!({"sec": t_ns / 1_000_000_000, "nsec": t_ns % 1_000_000_000})
}

fn v3(x: f64, y: f64, z: f64) -> Value {
    json!({"x": x, "y": y, "z": z})
}

fn identity() -> Value {
    json!({"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0})
}

fn pose(p: Value, q: Value) -> Value {
    json!({"position": p, "orientation": q})
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({"r": r, "g": g, "b": b, "a": a})
}

/// A scene entity with every field present (Foxglove's schemas require them all).
fn entity(t_ns: u64, frame: &str, id: &str, frame_locked: bool) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("timestamp".into(), stamp(t_ns));
    m.insert("frame_id".into(), json!(frame));
    m.insert("id".into(), json!(id));
    m.insert("lifetime".into(), json!({"sec": 0, "nsec": 0}));
    m.insert("frame_locked".into(), json!(frame_locked));
    m.insert("metadata".into(), json!([]));
    for k in [
        "arrows",
        "cubes",
        "spheres",
        "cylinders",
        "lines",
        "triangles",
        "texts",
        "models",
    ] {
        m.insert(k.into(), json!([]));
    }
    m
}

fn push(e: &mut Map<String, Value>, key: &str, item: Value) {
    if let Some(Value::Array(a)) = e.get_mut(key) {
        a.push(item);
    }
}

/// How much of the ground `/terrain` shows.
#[derive(Clone, Copy, Debug)]
pub enum TerrainView {
    /// A strip along x (from, to, m), as wide as the vehicle needs: runs that drive straight.
    Along((f64, f64)),
    /// The plane over a region: runs that turn.
    Plane(Region),
}

/// The driven trail: a point every [`TRAIL_DT_S`], the whole trail on `/trail` every
/// [`TRAIL_PUBLISH_S`] (a seek shows only the latest message, so each carries all of it).
const TRAIL_DT_S: f64 = 0.05;
const TRAIL_PUBLISH_S: f64 = 0.5;

/// With a course: the path for the true cross-track error, the trail so far.
struct CourseLog {
    path: wlv_ctrl::guidance::Path<f64>,
    trail: Vec<Value>,
    next_point_s: f64,
    next_publish_s: f64,
}

/// The log being written, to a temporary file until [`McapLog::finish`].
pub struct McapLog {
    writer: mcap::Writer<BufWriter<File>>,
    tmp: PathBuf,
    path: PathBuf,
    channels: BTreeMap<&'static str, u16>,
    sequence: BTreeMap<u16, u32>,
    geometry: VehicleGeometry<f64>,
    buf: Vec<u8>,
    course: Option<CourseLog>,
    live: Option<Arc<LiveView>>,
}

/// What the header records of a run need.
pub struct RunInfo<'a> {
    /// Scenario name.
    pub scenario: &'a str,
    /// Variant name.
    pub variant: &'a str,
    /// The scenario file's text.
    pub scenario_toml: &'a str,
    /// The run's full configuration as TOML.
    pub config_toml: &'a str,
    /// Seeds, in words.
    pub seeds: &'a str,
}

impl McapLog {
    /// Opens `path`'s temporary sibling and writes the static records and the scene; with
    /// `live`, every message also goes to that live view (in a session of its own).
    pub fn create(
        path: &Path,
        info: &RunInfo<'_>,
        plant: &Plant,
        ground: &Ground,
        view: TerrainView,
        live: Option<Arc<LiveView>>,
    ) -> Result<Self> {
        if let Some(l) = &live {
            l.new_session(&format!("{}/{}", info.scenario, info.variant));
        }
        let tmp = crate::output::temp_path(path);
        let file =
            File::create(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        let mut writer = WriteOptions::new()
            .compression(Some(Compression::Zstd))
            .chunk_size(Some(WriteOptions::DEFAULT_CHUNK_SIZE))
            .profile("")
            .library(format!(
                "wlv/{} {}",
                env!("CARGO_PKG_VERSION"),
                mcap::LIBRARY_IDENTIFIER
            ))
            .create(BufWriter::new(file))?;
        let mut metadata = BTreeMap::new();
        metadata.insert("scenario".to_string(), info.scenario.to_string());
        metadata.insert("variant".to_string(), info.variant.to_string());
        metadata.insert("seed".to_string(), info.seeds.to_string());
        metadata.insert(
            "wlv_version".to_string(),
            env!("CARGO_PKG_VERSION").to_string(),
        );
        metadata.insert("scenario_toml".to_string(), info.scenario_toml.to_string());
        metadata.insert("config_toml".to_string(), info.config_toml.to_string());
        writer.write_metadata(&Metadata {
            name: "wlv.run".into(),
            metadata,
        })?;
        writer.attach(&Attachment {
            log_time: 0,
            create_time: 0,
            name: "scenario.toml".into(),
            media_type: "application/toml".into(),
            data: Cow::Borrowed(info.scenario_toml.as_bytes()),
        })?;
        let mut log = Self {
            writer,
            tmp,
            path: path.to_path_buf(),
            channels: BTreeMap::new(),
            sequence: BTreeMap::new(),
            geometry: plant.geometry,
            buf: Vec::with_capacity(8192),
            course: None,
            live,
        };
        for (topic, schema) in TOPICS {
            if let Some(d) = foxglove_schema(schema) {
                let sid = log.writer.add_schema(schema, "jsonschema", d.as_bytes())?;
                let cid = log
                    .writer
                    .add_channel(sid, topic, "json", &BTreeMap::new())?;
                log.channels.insert(topic, cid);
            }
        }
        log.write_scene(plant)?;
        log.write_terrain(ground, view)?;
        Ok(log)
    }

    fn write<M: Serialize>(&mut self, topic: &'static str, t_ns: u64, msg: &M) -> Result<()> {
        let channel_id = match self.channels.get(topic) {
            Some(&c) => c,
            None => {
                // a wlv.* channel, added with its first message
                let (name, schema) = schema_of(topic)?;
                let sid = self
                    .writer
                    .add_schema(name, "jsonschema", schema.as_bytes())?;
                let cid = self
                    .writer
                    .add_channel(sid, topic, "json", &BTreeMap::new())?;
                self.channels.insert(topic, cid);
                cid
            }
        };
        self.buf.clear();
        serde_json::to_writer(&mut self.buf, msg)?;
        if let Some(live) = &self.live {
            let (name, schema) = schema_of(topic)?;
            live.log(topic, name, schema, t_ns, &self.buf)?;
        }
        let seq = self.sequence.entry(channel_id).or_insert(0);
        *seq += 1;
        self.writer.write_to_known_channel(
            &MessageHeader {
                channel_id,
                sequence: *seq,
                log_time: t_ns,
                publish_time: t_ns,
            },
            &self.buf,
        )?;
        Ok(())
    }

    /// The vehicle's parts, frame-locked to their frames, once.
    fn write_scene(&mut self, plant: &Plant) -> Result<()> {
        let g = plant.geometry;
        let [bx, by, bz] = plant.body_size_m;
        let mut entities = Vec::new();
        let mut body = entity(0, "base_link", "body", true);
        push(
            &mut body,
            "cubes",
            json!({"pose": pose(v3(0.0, 0.0, 0.0), identity()), "size": v3(bx, by, bz),
                   "color": color(0.55, 0.6, 0.7, 0.9)}),
        );
        entities.push(Value::Object(body));
        for leg in LegId::ALL {
            let n = leg_name(leg);
            for (part, len) in [("thigh", g.thigh_length_m), ("calf", g.calf_length_m)] {
                let mut e = entity(0, &format!("{n}_{part}"), &format!("{n}_{part}"), true);
                push(
                    &mut e,
                    "cubes",
                    json!({"pose": pose(v3(len / 2.0, 0.0, 0.0), identity()),
                           "size": v3(len, 0.03, 0.03), "color": color(0.2, 0.3, 0.8, 1.0)}),
                );
                entities.push(Value::Object(e));
            }
            let mut w = entity(0, &format!("{n}_wheel"), &format!("{n}_wheel"), true);
            // a cylinder's flat faces are normal to its z: turn it 90 deg about x
            let (s, c) = (
                std::f64::consts::FRAC_PI_4.sin(),
                std::f64::consts::FRAC_PI_4.cos(),
            );
            push(
                &mut w,
                "cylinders",
                json!({"pose": pose(v3(0.0, 0.0, 0.0), json!({"x": s, "y": 0.0, "z": 0.0, "w": c})),
                       "size": v3(2.0 * g.wheel_radius_m, 2.0 * g.wheel_radius_m, g.wheel_width_m),
                       "bottom_scale": 1.0, "top_scale": 1.0, "color": color(0.1, 0.1, 0.1, 1.0)}),
            );
            // a spoke, so the wheel's turning shows
            push(
                &mut w,
                "cubes",
                json!({"pose": pose(v3(g.wheel_radius_m / 2.0, 0.0, 0.0), identity()),
                       "size": v3(g.wheel_radius_m, g.wheel_width_m + 0.004, 0.01),
                       "color": color(0.9, 0.8, 0.1, 1.0)}),
            );
            entities.push(Value::Object(w));
        }
        self.write("/scene", 0, &json!({"deletions": [], "entities": entities}))
    }

    /// The terrain as a triangle list in `world`, once (coarser than the physics mesh; in the
    /// plane at most about 40,000 vertices).
    fn write_terrain(&mut self, ground: &Ground, view: TerrainView) -> Result<()> {
        let mesh = match view {
            TerrainView::Along((x0, x1)) => ground.mesh_sampled(x0, x1, 0.6, 0.02, 0.05),
            TerrainView::Plane(r) => {
                let area = (r.x_m.1 - r.x_m.0) * (r.y_m.1 - r.y_m.0);
                ground.mesh_grid(r.x_m, r.y_m, (area / 40_000.0).sqrt().max(0.05))
            }
        };
        let points: Vec<Value> = mesh.vertices.iter().map(|v| v3(v[0], v[1], v[2])).collect();
        let indices: Vec<u32> = mesh.triangles.iter().flatten().copied().collect();
        let mut e = entity(0, "world", "terrain", false);
        push(
            &mut e,
            "triangles",
            json!({"pose": pose(v3(0.0, 0.0, 0.0), identity()), "points": points,
                   "color": color(0.45, 0.55, 0.4, 1.0), "colors": [], "indices": indices}),
        );
        self.write(
            "/terrain",
            0,
            &json!({"deletions": [], "entities": [Value::Object(e)]}),
        )
    }

    /// The course on `/course` (a line 2 cm above the ground, closed when the course is,
    /// the waypoints as spheres), once; from now on the samples also carry `/guidance` and
    /// the trail.
    pub fn write_course(&mut self, course: &Course, ground: &Ground) -> Result<()> {
        let path = course.path()?;
        let above = |x: f64, y: f64| v3(x, y, ground.height_at(x, y) + 0.02);
        // the line follows the ground: points every 0.1 m along each segment
        let mut points = Vec::new();
        let corners = course.outline();
        for w in corners.windows(2) {
            let (a, b) = (w[0], w[1]);
            let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.1).ceil().max(1.0) as usize;
            for i in 0..n {
                let f = i as f64 / n as f64;
                points.push(above(a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])));
            }
        }
        if let Some(last) = corners.last() {
            points.push(above(last[0], last[1]));
        }
        let mut e = entity(0, "world", "course", false);
        push(
            &mut e,
            "lines",
            json!({"type": 0, "pose": pose(v3(0.0, 0.0, 0.0), identity()), "thickness": 0.03,
                   "scale_invariant": false, "points": points,
                   "color": color(0.1, 0.4, 1.0, 1.0), "colors": [], "indices": []}),
        );
        for w in course.waypoints().iter() {
            push(
                &mut e,
                "spheres",
                json!({"pose": pose(above(w[0], w[1]), identity()), "size": v3(0.08, 0.08, 0.08),
                       "color": color(0.1, 0.4, 1.0, 1.0)}),
            );
        }
        self.write(
            "/course",
            0,
            &json!({"deletions": [], "entities": [Value::Object(e)]}),
        )?;
        self.course = Some(CourseLog {
            path,
            trail: Vec::new(),
            next_point_s: 0.0,
            next_publish_s: 0.0,
        });
        Ok(())
    }

    /// Every per-tick topic for one sample.
    pub fn write_sample(&mut self, s: &Sample, setpoint: &wlv_ctrl::Setpoint<f32>) -> Result<()> {
        let t = ns(s.t_s);
        self.write_frames(s, t)?;
        self.write_attitude(s, setpoint, t)?;
        self.write_joints(s, t)?;
        self.write_imu(s, t)?;
        self.write_legs(s, t)?;
        self.write_intent(s)?;
        if self.course.is_some() {
            self.write_guidance(s, t)?;
            self.write_trail(s, t)?;
        }
        Ok(())
    }

    /// `/guidance`: cross-track error (true and as guidance saw it), set points, target and
    /// both poses.
    fn write_guidance(&mut self, s: &Sample, t: u64) -> Result<()> {
        let Some(c) = &self.course else {
            return Ok(());
        };
        let p = s.position_m;
        let cross_track_m = c.path.cross_track_m(wlv_kin::Vec2::new(p.x, p.y));
        let g = s.guidance.unwrap_or_default();
        let est = s.pose_estimate.unwrap_or_default();
        let (ex, ey) = (f64::from(est.x_m), f64::from(est.y_m));
        let msg = GuidanceMsg {
            timestamp: Time::of(t),
            cross_track_m,
            estimated_cross_track_m: f64::from(g.cross_track_m),
            speed_set_m_s: f64::from(s.setpoint.speed_m_s),
            speed_m_s: s.velocity_m_s.x.hypot(s.velocity_m_s.y),
            yaw_rate_set_deg_s: f64::from(s.setpoint.yaw_rate_rad_s).to_degrees(),
            yaw_rate_deg_s: wlv_ctrl::world_yaw_rate(&s.attitude, &s.angular_velocity_rad_s)
                .to_degrees(),
            target_x_m: f64::from(g.target_m.x),
            target_y_m: f64::from(g.target_m.y),
            x_m: p.x,
            y_m: p.y,
            yaw_deg: s.attitude.yaw_rad.to_degrees(),
            estimated_x_m: ex,
            estimated_y_m: ey,
            estimated_yaw_deg: f64::from(est.yaw_rad).to_degrees(),
            position_error_m: (ex - p.x).hypot(ey - p.y),
            lap: g.lap,
            done: g.done,
        };
        self.write("/guidance", t, &msg)
    }

    /// `/trail`: the body's path over the ground so far.
    fn write_trail(&mut self, s: &Sample, t: u64) -> Result<()> {
        let Some(c) = &mut self.course else {
            return Ok(());
        };
        if s.t_s + 1e-9 >= c.next_point_s {
            c.next_point_s = s.t_s + TRAIL_DT_S;
            let wheels_z = s.wheel_centre_m.iter().map(|w| w.z).sum::<f64>() / 4.0;
            let ground_z = wheels_z - self.geometry.wheel_radius_m;
            c.trail
                .push(v3(s.position_m.x, s.position_m.y, ground_z + 0.03));
        }
        if s.t_s + 1e-9 < c.next_publish_s || c.trail.len() < 2 {
            return Ok(());
        }
        c.next_publish_s = s.t_s + TRAIL_PUBLISH_S;
        let mut e = entity(t, "world", "trail", false);
        push(
            &mut e,
            "lines",
            json!({"type": 0, "pose": pose(v3(0.0, 0.0, 0.0), identity()), "thickness": 0.02,
                   "scale_invariant": false, "points": c.trail,
                   "color": color(0.9, 0.1, 0.1, 1.0), "colors": [], "indices": []}),
        );
        self.write(
            "/trail",
            t,
            &json!({"deletions": [], "entities": [Value::Object(e)]}),
        )
    }

    /// The body's orientation as a quaternion message.
    fn body_rotation(s: &Sample) -> Quat {
        let [x, y, z, w] = s.orientation_xyzw;
        Quat { x, y, z, w }
    }

    /// `/tf` (the whole tree: world -> base_link -> hip -> thigh -> calf -> wheel per leg) and
    /// `/body/pose`.
    fn write_frames(&mut self, s: &Sample, t: u64) -> Result<()> {
        let ts = Time::of(t);
        let g = self.geometry;
        let body_q = Self::body_rotation(s);
        let p3 = V3::from(s.position_m);
        let mut transforms = Vec::with_capacity(17);
        transforms.push(Tf {
            timestamp: ts,
            parent_frame_id: "world",
            child_frame_id: "base_link",
            translation: p3,
            rotation: body_q,
        });
        for leg in LegId::ALL {
            let k = 3 * leg.index();
            let f = &FRAMES[leg.index()];
            let out = if leg.is_left() {
                g.wheel_outboard_m
            } else {
                -g.wheel_outboard_m
            };
            let thigh = V3 {
                x: g.thigh_length_m,
                y: 0.0,
                z: 0.0,
            };
            let calf = V3 {
                x: g.calf_length_m,
                y: out,
                z: 0.0,
            };
            let links = [
                (
                    "base_link",
                    f[0],
                    V3::from(g.hip_in_body(leg)),
                    Quat::IDENTITY,
                ),
                (f[0], f[1], V3::ZERO, Quat::about_y(s.joints[k].angle_rad)),
                (f[1], f[2], thigh, Quat::about_y(s.joints[k + 1].angle_rad)),
                (f[2], f[3], calf, Quat::about_y(s.joints[k + 2].angle_rad)),
            ];
            for (parent, child, translation, rotation) in links {
                transforms.push(Tf {
                    timestamp: ts,
                    parent_frame_id: parent,
                    child_frame_id: child,
                    translation,
                    rotation,
                });
            }
        }
        self.write("/tf", t, &TfMsg { transforms })?;
        self.write(
            "/body/pose",
            t,
            &PoseMsg {
                timestamp: ts,
                frame_id: "world",
                pose: Pose {
                    position: p3,
                    orientation: body_q,
                },
            },
        )
    }

    /// `/attitude`: the truth, the set point, the virtual posture and the estimates.
    fn write_attitude(
        &mut self,
        s: &Sample,
        setpoint: &wlv_ctrl::Setpoint<f32>,
        t: u64,
    ) -> Result<()> {
        let d = &s.diagnostics;
        let deg = |r: f32| f64::from(r).to_degrees();
        self.write(
            "/attitude",
            t,
            &AttitudeMsg {
                timestamp: Time::of(t),
                roll_deg: s.attitude.roll_rad.to_degrees(),
                pitch_deg: s.attitude.pitch_rad.to_degrees(),
                yaw_deg: s.attitude.yaw_rad.to_degrees(),
                height_m: s.position_m.z,
                stand_height_m: f64::from(d.measured_stand_height_m),
                estimated_height_m: f64::from(d.world_height_estimate_m),
                vertical_speed_m_s: s.velocity_m_s.z,
                estimated_vertical_speed_m_s: f64::from(d.vertical_velocity_estimate_m_s),
                estimated_roll_deg: deg(d.attitude.roll_rad),
                estimated_pitch_deg: deg(d.attitude.pitch_rad),
                desired_roll_deg: deg(setpoint.roll_rad),
                desired_pitch_deg: deg(setpoint.pitch_rad),
                desired_height_m: f64::from(setpoint.height_m),
                virtual_roll_deg: deg(d.virtual_posture.roll_rad),
                virtual_pitch_deg: deg(d.virtual_posture.pitch_rad),
                virtual_stand_height_m: f64::from(d.virtual_posture.stand_height_m),
                speed_m_s: s.velocity_m_s.x,
            },
        )
    }

    /// `/joints`: every joint keyed by name.
    fn write_joints(&mut self, s: &Sample, t: u64) -> Result<()> {
        let joints: Vec<(&'static str, JointMsg)> = s
            .joints
            .iter()
            .enumerate()
            .map(|(k, j)| {
                (
                    JOINT_NAMES[k % 12],
                    JointMsg {
                        angle_deg: j.angle_rad.to_degrees(),
                        velocity_deg_s: j.speed_rad_s.to_degrees(),
                        commanded_torque_nm: j.commanded_nm,
                        applied_torque_nm: j.applied_nm,
                    },
                )
            })
            .collect();
        self.write(
            "/joints",
            t,
            &Keyed {
                timestamp: Time::of(t),
                items: &joints,
            },
        )
    }

    /// `/imu`: what the controller read.
    fn write_imu(&mut self, s: &Sample, t: u64) -> Result<()> {
        let imu = &s.sensors.imu;
        let deg = |r: f32| f64::from(r).to_degrees();
        let (w, a) = (imu.angular_velocity_rad_s, imu.linear_acceleration_m_s2);
        self.write(
            "/imu",
            t,
            &ImuMsg {
                timestamp: Time::of(t),
                roll_deg: deg(imu.attitude.roll_rad),
                pitch_deg: deg(imu.attitude.pitch_rad),
                yaw_deg: deg(imu.attitude.yaw_rad),
                angular_velocity_deg_s: V3 {
                    x: deg(w.x),
                    y: deg(w.y),
                    z: deg(w.z),
                },
                linear_acceleration_m_s2: V3 {
                    x: f64::from(a.x),
                    y: f64::from(a.y),
                    z: f64::from(a.z),
                },
            },
        )
    }

    /// `/vmc` (each leg's virtual force and targets) and `/wheels` (speed and contact).
    fn write_legs(&mut self, s: &Sample, t: u64) -> Result<()> {
        let d = &s.diagnostics;
        let mut vmc = Vec::with_capacity(4);
        let mut wheels = Vec::with_capacity(4);
        for leg in LegId::ALL {
            let i = leg.index();
            let l = &d.legs[i];
            vmc.push((
                leg_name(leg),
                VmcMsg {
                    force_x_n: f64::from(l.virtual_force_n.x),
                    force_z_n: f64::from(l.virtual_force_n.y),
                    desired_x_m: f64::from(l.desired_m.x),
                    desired_down_m: f64::from(l.desired_m.y),
                    measured_x_m: f64::from(l.measured_m.x),
                    measured_down_m: f64::from(l.measured_m.y),
                },
            ));
            let f = s.contact_force_n[i];
            wheels.push((
                leg_name(leg),
                WheelMsg {
                    speed_deg_s: s.joints[3 * i + 2].speed_rad_s.to_degrees(),
                    contact_force_n: V3::from(f),
                    in_contact: f.z > CONTACT_N,
                },
            ));
        }
        let ts = Time::of(t);
        self.write(
            "/vmc",
            t,
            &Keyed {
                timestamp: ts,
                items: &vmc,
            },
        )?;
        self.write(
            "/wheels",
            t,
            &Keyed {
                timestamp: ts,
                items: &wheels,
            },
        )
    }

    /// The controller's intent beside the physics: each leg's virtual spring from the hip to
    /// the wheel centre it wants, and the virtual desired posture as a ghost body.
    fn write_intent(&mut self, s: &Sample) -> Result<()> {
        let t = ns(s.t_s);
        let ts = Time::of(t);
        let (lines, spheres) = virtual_springs(&self.geometry, s);
        let ghost = [ghost_body(s)];
        let (target, estimate) = guidance_markers(self.geometry.wheel_radius_m, s);
        let entities = [
            EntityMsg {
                timestamp: ts,
                frame_id: "world",
                id: "guidance",
                frame_locked: false,
                spheres: &target,
                arrows: &estimate,
                ..EntityMsg::EMPTY
            },
            EntityMsg {
                timestamp: ts,
                frame_id: "base_link",
                id: "virtual_springs",
                frame_locked: true,
                lines: &lines,
                spheres: &spheres,
                cubes: &[],
                ..EntityMsg::EMPTY
            },
            EntityMsg {
                timestamp: ts,
                frame_id: "world",
                id: "virtual_posture",
                frame_locked: false,
                lines: &[],
                spheres: &[],
                cubes: &ghost,
                ..EntityMsg::EMPTY
            },
        ];
        self.write(
            "/intent",
            t,
            &SceneMsg {
                deletions: [],
                entities: &entities,
            },
        )
    }

    /// One control step's exact input and output on `/controller/io` (the words of
    /// `wlv_ctrl::trace`: f32 as bits), for `wlv replay`: the controller's input (the sensors
    /// and the set point it was given), what the operator gave the robot (its set point, the
    /// request, a pose fix), and the command.
    pub fn write_control(
        &mut self,
        t_s: f64,
        input: &[u32],
        operator: &[u32],
        output: &[u32],
    ) -> Result<()> {
        #[derive(Serialize)]
        struct Io<'a> {
            timestamp: Time,
            layout_version: u32,
            input: &'a [u32],
            operator: &'a [u32],
            output: &'a [u32],
        }
        let t = ns(t_s);
        self.write(
            "/controller/io",
            t,
            &Io {
                timestamp: Time::of(t),
                layout_version: wlv_ctrl::trace::TRACE_VERSION,
                input,
                operator,
                output,
            },
        )
    }

    /// One event on `/events`.
    pub fn write_event(&mut self, e: &Event) -> Result<()> {
        let t = ns(e.t_s);
        self.write(
            "/events",
            t,
            &json!({"timestamp": stamp(t), "level": e.level, "message": e.message, "name": "wlv",
                    "file": "", "line": 0}),
        )
    }

    /// Closes the log (summary, indexes, footer) and moves it to its final name.
    pub fn finish(mut self) -> Result<PathBuf> {
        self.writer.finish()?;
        let file =
            self.writer.into_inner().into_inner().map_err(|e| {
                anyhow::anyhow!("cannot flush {}: {}", self.tmp.display(), e.error())
            })?;
        file.sync_all()?;
        std::fs::rename(&self.tmp, &self.path)?;
        Ok(self.path)
    }
}

/// The colour of the controller's intent.
const INTENT_ORANGE: Rgba = Rgba {
    r: 1.0,
    g: 0.5,
    b: 0.0,
    a: 1.0,
};

/// Each leg's virtual spring, in the body frame: a line from the hip to the wheel centre the
/// controller wants, and a sphere at that centre.
fn virtual_springs(g: &VehicleGeometry<f64>, s: &Sample) -> (Vec<LineMsg>, Vec<ShapeMsg>) {
    let d = &s.diagnostics;
    let orange = INTENT_ORANGE;
    let mut lines = Vec::with_capacity(4);
    let mut spheres = Vec::with_capacity(4);
    for leg in LegId::ALL {
        let o = g.hip_frame_origin_in_body(leg);
        let want = d.legs[leg.index()].desired_m;
        let w = g.hip_to_body(
            leg,
            wlv_kin::Vec2::new(f64::from(want.x), f64::from(want.y)),
        );
        let w3 = V3::from(w);
        lines.push(LineMsg {
            r#type: 0,
            pose: Pose::IDENTITY,
            thickness: 0.01,
            scale_invariant: false,
            points: [V3::from(o), w3],
            color: orange,
            colors: [],
            indices: [],
        });
        spheres.push(ShapeMsg {
            pose: Pose {
                position: w3,
                orientation: Quat::IDENTITY,
            },
            size: V3 {
                x: 0.03,
                y: 0.03,
                z: 0.03,
            },
            color: orange,
        });
    }
    (lines, spheres)
}

/// The virtual desired posture as a ghost body above the vehicle.
fn ghost_body(s: &Sample) -> ShapeMsg {
    let p = s.position_m;
    let v = s.diagnostics.virtual_posture;
    ShapeMsg {
        pose: Pose {
            position: V3 {
                x: p.x,
                y: p.y,
                z: p.z + 0.15,
            },
            orientation: Quat::rpy(
                f64::from(v.roll_rad),
                f64::from(v.pitch_rad),
                s.attitude.yaw_rad,
            ),
        },
        size: V3 {
            x: 0.8,
            y: 0.3,
            z: 0.02,
        },
        color: Rgba {
            a: 0.35,
            ..INTENT_ORANGE
        },
    }
}

/// With a course: the point pursued (a green sphere) and where odometry puts the body (a
/// purple arrow); none without.
fn guidance_markers(wheel_radius_m: f64, s: &Sample) -> (Vec<ShapeMsg>, Vec<ArrowMsg>) {
    let p = s.position_m;
    let (mut target, mut estimate) = (Vec::new(), Vec::new());
    if let (Some(g), Some(e)) = (s.guidance, s.pose_estimate) {
        let z = p.z - wheel_radius_m;
        target.push(ShapeMsg {
            pose: Pose {
                position: V3 {
                    x: f64::from(g.target_m.x),
                    y: f64::from(g.target_m.y),
                    z,
                },
                orientation: Quat::IDENTITY,
            },
            size: V3 {
                x: 0.08,
                y: 0.08,
                z: 0.08,
            },
            color: Rgba {
                r: 0.1,
                g: 0.8,
                b: 0.2,
                a: 1.0,
            },
        });
        estimate.push(ArrowMsg {
            pose: Pose {
                position: V3 {
                    x: f64::from(e.x_m),
                    y: f64::from(e.y_m),
                    z: p.z + 0.2,
                },
                orientation: Quat::rpy(0.0, 0.0, f64::from(e.yaw_rad)),
            },
            shaft_length: 0.35,
            shaft_diameter: 0.02,
            head_length: 0.1,
            head_diameter: 0.05,
            color: Rgba {
                r: 0.6,
                g: 0.2,
                b: 0.8,
                a: 1.0,
            },
        });
    }
    (target, estimate)
}
