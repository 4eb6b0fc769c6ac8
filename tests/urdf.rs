//! `wlv urdf`: the URDF read back (urdf-rs) matches the plant, link by link and joint by joint,
//! and the ROS tools' parser (`check_urdf`, Debian's liburdfdom-tools) accepts it.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};
use std::path::Path;
use wlv_kin::LegId;

fn close(a: f64, b: f64, what: &str) {
    assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
}

#[test]
fn the_urdf_is_the_plant() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("wlv.urdf");
    let sets = ["plant.geometry.thigh_length_m=0.31", "plant.payload_kg=5"];
    let mut args = vec!["urdf", "terrain-3", "--out", file.to_str().unwrap()];
    for s in &sets {
        args.extend(["--set", s]);
    }
    let o = wlv(&args);
    assert!(o.status.success(), "{}", text(&o));
    let robot = urdf_rs::read_file(&file).unwrap();
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let s = wlv_cli::scenario::load(Path::new("terrain-3"), &sets, None).unwrap();
    let plant = &s.runs[0].config.plant;
    let g = &plant.geometry;
    // every mass, and the total
    let link = |n: &str| {
        robot
            .links
            .iter()
            .find(|l| l.name == n)
            .unwrap_or_else(|| panic!("no link {n}"))
    };
    close(
        link("base_link").inertial.mass.value,
        plant.body_mass_kg,
        "body",
    );
    close(link("payload").inertial.mass.value, 5.0, "payload");
    let total: f64 = robot.links.iter().map(|l| l.inertial.mass.value).sum();
    close(total, plant.total_mass_kg(), "total mass");
    let joint = |n: &str| {
        robot
            .joints
            .iter()
            .find(|j| j.name == n)
            .unwrap_or_else(|| panic!("no joint {n}"))
    };
    for leg in LegId::ALL {
        let n = leg.frame_name();
        close(
            link(&format!("{n}_thigh")).inertial.mass.value,
            plant.thigh_mass_kg,
            "thigh",
        );
        close(
            link(&format!("{n}_calf")).inertial.mass.value,
            plant.calf_mass_kg,
            "calf",
        );
        let w = link(&format!("{n}_wheel"));
        close(w.inertial.mass.value, plant.wheel_mass_kg, "wheel");
        let r = g.wheel_radius_m;
        close(
            w.inertial.inertia.iyy,
            plant.wheel_mass_kg * r * r / 2.0,
            "wheel spin inertia",
        );
        // the thigh's centre of mass half way along it
        close(
            link(&format!("{n}_thigh")).inertial.origin.xyz.0[0],
            g.thigh_length_m / 2.0,
            "thigh com",
        );
        // joint origins, axes, limits
        let h = g.hip_in_body(leg);
        let mount = joint(&format!("{n}_hip_mount"));
        assert_eq!(mount.parent.link, "base_link");
        assert_eq!(mount.origin.xyz.0, [h.x, h.y, h.z]);
        let out = if leg.is_left() {
            g.wheel_outboard_m
        } else {
            -g.wheel_outboard_m
        };
        for (j, parent, child, xyz) in [
            ("hip", "hip", "thigh", [0.0, 0.0, 0.0]),
            ("knee", "thigh", "calf", [g.thigh_length_m, 0.0, 0.0]),
            ("wheel", "calf", "wheel", [g.calf_length_m, out, 0.0]),
        ] {
            let jt = joint(&format!("{n}_{j}"));
            assert_eq!(jt.parent.link, format!("{n}_{parent}"));
            assert_eq!(jt.child.link, format!("{n}_{child}"));
            assert_eq!(jt.origin.xyz.0, xyz, "{n}_{j} origin");
            assert_eq!(jt.axis.xyz.0, [0.0, 1.0, 0.0], "{n}_{j} axis");
            let motor = if j == "wheel" {
                &plant.wheel_motor
            } else {
                &plant.joint_motor
            };
            close(jt.limit.effort, motor.peak_torque_nm, "effort");
            close(jt.limit.velocity, motor.no_load_speed_rad_s, "velocity");
        }
        // the joint domains of the branch
        let (h0, h1) = leg.branch().hip_domain::<f64>();
        let hip = joint(&format!("{n}_hip"));
        close(hip.limit.lower, h0, "hip lower");
        close(hip.limit.upper, h1, "hip upper");
        let default = g.default_angles(leg);
        assert!(hip.limit.lower < default.hip_rad && default.hip_rad < hip.limit.upper);
    }
    // the ROS parser accepts it (CI installs it; elsewhere it is used when present)
    match std::process::Command::new("check_urdf").arg(&file).output() {
        Ok(o) => assert!(
            o.status.success()
                && String::from_utf8_lossy(&o.stdout).contains("Successfully Parsed"),
            "check_urdf: {}{}",
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        ),
        Err(e) => assert!(
            std::env::var_os("CI").is_none(),
            "check_urdf not found in CI: {e}"
        ),
    }
}

/// Whether `python3` has the `mujoco` package. `.ci/run` installs it and sets
/// `WLV_REQUIRE_MUJOCO`, so there a missing package fails the test instead of skipping it.
fn has_mujoco() -> bool {
    let ok = std::process::Command::new("python3")
        .args(["-c", "import mujoco"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("WLV_REQUIRE_MUJOCO").is_none(),
            "WLV_REQUIRE_MUJOCO is set but python3 cannot import mujoco (pip install mujoco)"
        );
        eprintln!("skipped: python3 has no `mujoco` package (pip install mujoco)");
    }
    ok
}

/// A second tool that reads URDF builds the vehicle, and `wlv bench --mujoco`'s baseline is
/// that vehicle: MuJoCo makes 13 bodies besides the world and 18 degrees of freedom of the file
/// (the free base,
/// two joints and a wheel a leg), and under its position servos at the scenario's posture the
/// base settles where the kinematics puts it (hip height + the wheel centre's depth below the
/// hip + the wheel's radius; within 10 mm: the servos' sag and the contacts' softness) and
/// then stays (within 0.1 mm over the timed steps).
#[test]
fn mujoco_builds_the_urdf_and_the_vehicle_stands_on_it() {
    if !has_mujoco() {
        return;
    }
    // a longer calf than the thesis's, so that the height below follows the plant
    let sets = ["plant.geometry.calf_length_m=0.32".to_string()];
    let s = wlv_cli::scenario::load(Path::new("step-test"), &sets, None).unwrap();
    let g = &s.runs[0].config.plant.geometry;
    let m =
        wlv_cli::experiment::bench::mujoco_baseline("python3", Path::new("step-test"), &sets, 1)
            .unwrap();
    assert_eq!((m.bodies, m.dofs), (13, 18), "{m:?}");
    assert!(m.steps_per_s > 0.0, "{m:?}");
    let depth = g.links().wheel_in_hip(g.front_default).y;
    let want = -g.hip_z_m + depth + g.wheel_radius_m;
    assert!(
        (m.base_height_m - want).abs() < 0.010,
        "settled at {} m, the kinematics says {want} m",
        m.base_height_m
    );
    assert!(
        (m.final_base_height_m - m.base_height_m).abs() < 1e-4,
        "{m:?}"
    );
}

/// MuJoCo loads the file as it is (no free joint added by hand) with the body free: 14 bodies
/// with the world, 18 degrees of freedom, the plant's whole mass (the floating joint of the
/// `world` root; without it MuJoCo welds the body to the world and loses its mass).
#[test]
fn mujoco_loads_the_urdf_with_a_free_base() {
    if !has_mujoco() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("v.urdf");
    let o = wlv(&["urdf", "light-robot", "--out", file.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let script = format!(
        "import mujoco\nm = mujoco.MjModel.from_xml_path({:?})\n\
         print(m.nbody, m.nv, sum(m.body_mass), int(m.jnt_type[0]))",
        file.to_str().unwrap()
    );
    let o = std::process::Command::new("python3")
        .args(["-c", &script])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let out = String::from_utf8_lossy(&o.stdout);
    let v: Vec<f64> = out.split_whitespace().map(|x| x.parse().unwrap()).collect();
    let plant = &wlv_cli::scenario::load(Path::new("light-robot"), &[], None)
        .unwrap()
        .runs[0]
        .config
        .plant;
    assert_eq!((v[0], v[1]), (14.0, 18.0), "{out}");
    close(v[2], plant.total_mass_kg(), "MuJoCo's total mass");
    // the first joint is MuJoCo's free joint (mjJNT_FREE = 0)
    assert_eq!(v[3], 0.0, "{out}");
}

/// `wlv bench --mujoco` times MuJoCo and wlv's own loop alternately: one MuJoCo run and one
/// wlv run a repetition, MuJoCo's best kept with the median of the pairs' ratio, which is wlv's
/// rate over MuJoCo's (both positive; a short scenario of wlv's default plant).
#[test]
fn mujoco_is_timed_alternately_with_the_loop() {
    if !has_mujoco() {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("short.toml");
    std::fs::write(&scenario, "duration_s = 0.3\n").unwrap();
    let m = wlv_cli::experiment::bench::mujoco_paired("python3", &scenario, 3).unwrap();
    assert_eq!((m.bodies, m.dofs), (13, 18), "{m:?}");
    let r = m.paired_ratio.expect("a paired ratio");
    assert!(r.is_finite() && r > 0.0 && m.steps_per_s > 0.0, "{m:?}");
}
