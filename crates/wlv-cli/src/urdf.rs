//! The vehicle of a scenario as URDF, for ROS, Gazebo, MuJoCo's importer, rapier's URDF loader
//! and Foxglove's URDF layer: links with masses, centres of mass and inertias, joints with the
//! motors' effort and speed limits and the joint domains, box and cylinder geometry. The frame
//! names are the MCAP's (`base_link`, `fl_hip`, `fl_thigh`, `fl_calf`, `fl_wheel`, ...), and a
//! joint's angle is the angle `/tf` gives that frame, so the URDF follows a log's transforms.

use std::f64::consts::FRAC_PI_2;
use std::fmt::Write as _;
use wlv_kin::LegId;
use wlv_sim::Plant;

/// An inertial block: mass at `com` with the principal moments `(ixx, iyy, izz)`.
fn inertial(out: &mut String, mass: f64, com: [f64; 3], i: [f64; 3]) {
    let _ = writeln!(
        out,
        "    <inertial>\n      <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>\n      <mass value=\"{mass}\"/>\n      <inertia ixx=\"{}\" ixy=\"0\" ixz=\"0\" iyy=\"{}\" iyz=\"0\" izz=\"{}\"/>\n    </inertial>",
        com[0], com[1], com[2], i[0], i[1], i[2]
    );
}

/// The same geometry as visual and collision.
fn shape(out: &mut String, xyz: [f64; 3], rpy: [f64; 3], geometry: &str, color: &str) {
    for tag in ["visual", "collision"] {
        let _ = writeln!(
            out,
            "    <{tag}>\n      <origin xyz=\"{} {} {}\" rpy=\"{} {} {}\"/>\n      <geometry>{geometry}</geometry>{}\n    </{tag}>",
            xyz[0],
            xyz[1],
            xyz[2],
            rpy[0],
            rpy[1],
            rpy[2],
            if tag == "visual" {
                format!("\n      <material name=\"{color}\"/>")
            } else {
                String::new()
            }
        );
    }
}

/// A joint between two links.
#[allow(clippy::too_many_arguments)]
fn joint(
    out: &mut String,
    name: &str,
    kind: &str,
    parent: &str,
    child: &str,
    xyz: [f64; 3],
    limit: Option<(f64, f64, f64, f64)>,
) {
    let _ = writeln!(
        out,
        "  <joint name=\"{name}\" type=\"{kind}\">\n    <parent link=\"{parent}\"/>\n    <child link=\"{child}\"/>\n    <origin xyz=\"{} {} {}\" rpy=\"0 0 0\"/>",
        xyz[0], xyz[1], xyz[2]
    );
    if kind != "fixed" {
        out.push_str("    <axis xyz=\"0 1 0\"/>\n");
    }
    if let Some((lower, upper, effort, velocity)) = limit {
        let _ = writeln!(
            out,
            "    <limit lower=\"{lower}\" upper=\"{upper}\" effort=\"{effort}\" velocity=\"{velocity}\"/>"
        );
    }
    out.push_str("  </joint>\n");
}

/// The plant as a URDF document named `name`.
///
/// Every joint turns about its parent's +y (the legs are planar), positive from forward toward
/// down, as wlv-kin measures it; at zero a link points along +x. Front legs' hips turn in
/// (90, 180) deg and knees in (-180, 0); rear legs' hips in (0, 90) and knees in (0, 180). Wheel
/// joints are continuous. Zero is outside the hips' ranges: a simulator importing it must set
/// the standing posture (`plant.geometry.front_default`, `rear_default`) before it steps.
pub fn urdf(plant: &Plant, name: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "<?xml version=\"1.0\"?>\n<robot name=\"{name}\">");
    materials(&mut out);
    free_base(&mut out);
    body_link(&mut out, plant);
    if plant.payload_kg > 0.0 {
        payload_link(&mut out, plant);
    }
    for leg in LegId::ALL {
        hip_mount(&mut out, plant, leg);
        segment_links(&mut out, plant, leg);
        wheel_link(&mut out, plant, leg);
        leg_joints(&mut out, plant, leg);
    }
    out.push_str("</robot>\n");
    out
}

/// The body free in the world: a `world` root link (the MCAP's fixed frame, the parent of
/// `base_link` in its `/tf`) and a floating joint to the body. Without it MuJoCo's importer
/// welds the root link to the world (the body's mass then lost into it); with it MuJoCo makes a
/// free joint (14 bodies with the world, 18 degrees of freedom), ROS's parser a floating joint,
/// and Foxglove takes the body's pose from `/tf`.
fn free_base(out: &mut String) {
    out.push_str(
        "  <link name=\"world\"/>\n  <joint name=\"base_free\" type=\"floating\">\n    <parent link=\"world\"/>\n    <child link=\"base_link\"/>\n  </joint>\n",
    );
}

/// The materials the links are drawn in.
fn materials(out: &mut String) {
    for (color, rgba) in [
        ("body", "0.6 0.6 0.65 1"),
        ("leg", "0.2 0.3 0.8 1"),
        ("wheel", "0.1 0.1 0.1 1"),
    ] {
        let _ = writeln!(
            out,
            "  <material name=\"{color}\"><color rgba=\"{rgba}\"/></material>"
        );
    }
}

/// The body's link, `base_link`.
fn body_link(out: &mut String, plant: &Plant) {
    // the body: a brick at its centre of mass
    let [bx, by, bz] = plant.body_size_m;
    let m = plant.body_mass_kg;
    out.push_str("  <link name=\"base_link\">\n");
    inertial(
        out,
        m,
        [0.0; 3],
        [
            m * (by * by + bz * bz) / 12.0,
            m * (bx * bx + bz * bz) / 12.0,
            m * (bx * bx + by * by) / 12.0,
        ],
    );
    shape(
        out,
        [0.0; 3],
        [0.0; 3],
        &format!("<box size=\"{bx} {by} {bz}\"/>"),
        "body",
    );
    out.push_str("  </link>\n");
}

/// The payload's link and the fixed joint that holds it to the body.
fn payload_link(out: &mut String, plant: &Plant) {
    let mp = plant.payload_kg;
    let i = mp * 0.02 / 12.0;
    out.push_str("  <link name=\"payload\">\n");
    inertial(out, mp, [0.0; 3], [i, i, i]);
    shape(
        out,
        [0.0; 3],
        [0.0; 3],
        "<box size=\"0.1 0.1 0.1\"/>",
        "body",
    );
    out.push_str("  </link>\n");
    joint(
        out,
        "payload_mount",
        "fixed",
        "base_link",
        "payload",
        plant.payload_position_m,
        None,
    );
}

/// A leg's hip mount: its link and the fixed joint on the body.
fn hip_mount(out: &mut String, plant: &Plant, leg: LegId) {
    let n = leg.frame_name();
    let h = plant.geometry.hip_in_body(leg);
    // the hip mount: a fixed frame on the body at the hip joint
    let _ = writeln!(out, "  <link name=\"{n}_hip\"/>");
    joint(
        out,
        &format!("{n}_hip_mount"),
        "fixed",
        "base_link",
        &format!("{n}_hip"),
        [h.x, h.y, h.z],
        None,
    );
}

/// A leg's thigh and calf links.
fn segment_links(out: &mut String, plant: &Plant, leg: LegId) {
    let n = leg.frame_name();
    let g = &plant.geometry;
    for (part, len, mass) in [
        ("thigh", g.thigh_length_m, plant.thigh_mass_kg),
        ("calf", g.calf_length_m, plant.calf_mass_kg),
    ] {
        let t = mass * len * len / 12.0;
        let _ = writeln!(out, "  <link name=\"{n}_{part}\">");
        inertial(out, mass, [len / 2.0, 0.0, 0.0], [1e-5, t, t]);
        shape(
            out,
            [len / 2.0, 0.0, 0.0],
            [0.0; 3],
            &format!("<box size=\"{len} 0.03 0.03\"/>"),
            "leg",
        );
        out.push_str("  </link>\n");
    }
}

/// A leg's wheel link.
fn wheel_link(out: &mut String, plant: &Plant, leg: LegId) {
    let n = leg.frame_name();
    let g = &plant.geometry;
    let (r, w, mw) = (g.wheel_radius_m, g.wheel_width_m, plant.wheel_mass_kg);
    let _ = writeln!(out, "  <link name=\"{n}_wheel\">");
    inertial(
        out,
        mw,
        [0.0; 3],
        [
            mw * (3.0 * r * r + w * w) / 12.0,
            mw * r * r / 2.0,
            mw * (3.0 * r * r + w * w) / 12.0,
        ],
    );
    // a URDF cylinder's axis is its z: turned 90 deg about x onto the axle (y)
    shape(
        out,
        [0.0; 3],
        [FRAC_PI_2, 0.0, 0.0],
        &format!("<cylinder radius=\"{r}\" length=\"{w}\"/>"),
        "wheel",
    );
    out.push_str("  </link>\n");
}

/// A leg's hip, knee and wheel joints, with the motors' limits and the joint domains.
fn leg_joints(out: &mut String, plant: &Plant, leg: LegId) {
    let n = leg.frame_name();
    let g = &plant.geometry;
    let jm = &plant.joint_motor;
    let wm = &plant.wheel_motor;
    let out_y = if leg.is_left() {
        g.wheel_outboard_m
    } else {
        -g.wheel_outboard_m
    };
    let branch = leg.branch();
    let (h0, h1) = branch.hip_domain::<f64>();
    let (k0, k1) = branch.knee_domain::<f64>();
    let speed = jm.no_load_speed_rad_s;
    joint(
        out,
        &format!("{n}_hip"),
        "revolute",
        &format!("{n}_hip"),
        &format!("{n}_thigh"),
        [0.0; 3],
        Some((h0, h1, jm.peak_torque_nm, speed)),
    );
    joint(
        out,
        &format!("{n}_knee"),
        "revolute",
        &format!("{n}_thigh"),
        &format!("{n}_calf"),
        [g.thigh_length_m, 0.0, 0.0],
        Some((k0, k1, jm.peak_torque_nm, speed)),
    );
    joint(
        out,
        &format!("{n}_wheel"),
        "continuous",
        &format!("{n}_calf"),
        &format!("{n}_wheel"),
        [g.calf_length_m, out_y, 0.0],
        Some((0.0, 0.0, wm.peak_torque_nm, wm.no_load_speed_rad_s)),
    );
}
