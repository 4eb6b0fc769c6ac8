//! The simulation against physics: statics, drive, terrain, determinism, energy.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_ctrl::{Mode, Params};
use wlv_sim::{
    run, Outcome, SetpointSchedule, Signal, SimConfig, Simulation, Terrain, VecRecorder,
    VelocityTerms,
};

fn config(mode: Mode) -> SimConfig {
    SimConfig {
        controller: Params {
            mode,
            ..Params::default()
        },
        ..SimConfig::default()
    }
}

fn tail(r: &VecRecorder, from_s: f64) -> impl Iterator<Item = &wlv_sim::Sample> {
    r.samples.iter().filter(move |s| s.t_s >= from_s)
}

/// The assembled legs are where wlv-kin's forward kinematics puts them.
#[test]
fn assembly_matches_forward_kinematics() {
    let sim = Simulation::new(config(Mode::Vmc)).unwrap();
    let s = sim.sample();
    let g = wlv_kin::VehicleGeometry::<f64>::default();
    for leg in wlv_kin::LegId::ALL {
        let q = g.default_angles(leg);
        let expect = s.position_m + g.wheel_in_body(leg, q);
        let got = s.wheel_centre_m[leg.index()];
        assert!((got - expect).norm() < 1e-5, "{leg}: {got:?} vs {expect:?}");
        let hip = s.joints[3 * leg.index()].angle_rad;
        assert!((hip - q.hip_rad).abs() < 1e-6, "{leg} hip {hip}");
    }
}

/// Dropped on flat ground with VMC only, the body settles at the sag the springs predict,
/// `m g / (4 kPZ)`, with `m` between the body's 60 kg (if the legs' links rested wholly on the
/// wheels) and the 62.4 kg of body, thighs and calves (if the springs carried them wholly):
/// 29.4..30.6 mm, 1 % margin either side. Measured 29.85 mm: the springs carry the body and
/// part of the links.
#[test]
fn drop_test_vmc_sags_by_the_spring_prediction() {
    let mut cfg = config(Mode::Vmc);
    cfg.duration_s = 3.0;
    let mut rec = VecRecorder::default();
    let summary = run(cfg, &mut rec).unwrap();
    assert_eq!(summary.outcome, Outcome::Completed);
    let last: Vec<_> = tail(&rec, 2.5).collect();
    let z = last.iter().map(|s| s.position_m.z).sum::<f64>() / last.len() as f64;
    let stand = z - 0.1;
    let sag = 0.335 - stand;
    let (lo, hi) = (
        60.0 * 9.80665 / (4.0 * 5000.0),
        62.4 * 9.80665 / (4.0 * 5000.0),
    );
    println!("sag {sag} between {lo} and {hi}");
    assert!(
        sag > 0.99 * lo && sag < 1.01 * hi,
        "sag {sag} m, not within {lo}..{hi} m"
    );
}

#[test]
fn drop_test_attitude_holds_the_height() {
    let mut cfg = config(Mode::Attitude);
    cfg.duration_s = 5.0;
    let mut rec = VecRecorder::default();
    let summary = run(cfg, &mut rec).unwrap();
    assert_eq!(summary.outcome, Outcome::Completed);
    for s in tail(&rec, 4.0) {
        assert!(
            (s.position_m.z - 0.435).abs() < 2e-3,
            "t {} z {}",
            s.t_s,
            s.position_m.z
        );
    }
}

/// Driving on flat ground at 100 deg/s: body speed = wheel speed x radius within 2 %, pitch
/// and roll below 0.05 deg.
#[test]
fn flat_drive_speed_matches_the_wheels() {
    let mut cfg = config(Mode::Attitude);
    cfg.duration_s = 6.0;
    cfg.setpoint.wheel_speed_deg_s = Signal(vec![[0.5, 0.0], [1.5, 100.0]]);
    let mut rec = VecRecorder::default();
    run(cfg, &mut rec).unwrap();
    let v_expect = 100f64.to_radians() * 0.1;
    let pts: Vec<_> = tail(&rec, 4.0).collect();
    let v = (pts.last().unwrap().position_m.x - pts[0].position_m.x)
        / (pts.last().unwrap().t_s - pts[0].t_s);
    assert!(
        (v - v_expect).abs() < 0.02 * v_expect,
        "v {v} vs {v_expect}"
    );
    for s in &pts {
        assert!(
            s.attitude.pitch_rad.to_degrees().abs() < 0.05
                && s.attitude.roll_rad.to_degrees().abs() < 0.05,
            "t {} {:?}",
            s.t_s,
            s.attitude
        );
    }
}

fn terrain_2(mode: Mode) -> (wlv_sim::RunSummary, VecRecorder) {
    let mut cfg = config(mode);
    cfg.terrain = Terrain::terrain_2(0.8);
    cfg.setpoint = SetpointSchedule {
        wheel_speed_deg_s: Signal(vec![[0.3, 0.0], [0.8, 100.0]]),
        ..SetpointSchedule::default()
    };
    cfg.duration_s = 20.0;
    let mut rec = VecRecorder::default();
    let summary = run(cfg, &mut rec).unwrap();
    (summary, rec)
}

/// Terrain 2 without attitude control: the pitch comes from geometry, 6 to 9 deg (the thesis
/// saw nearly 8).
#[test]
fn terrain_2_without_control_pitches_6_to_9_deg() {
    let (summary, rec) = terrain_2(Mode::GroundRelative);
    assert_eq!(summary.outcome, Outcome::Completed);
    let max = rec
        .samples
        .iter()
        .map(|s| s.attitude.pitch_rad.to_degrees().abs())
        .fold(0.0, f64::max);
    println!("max pitch {max} deg, rtf {}", summary.real_time_factor);
    assert!((6.0..=9.0).contains(&max), "max |pitch| {max} deg");
}

/// Same configuration, same samples, bit for bit.
#[test]
fn runs_are_deterministic() {
    let go = |imperfect: bool| {
        let mut cfg = config(Mode::Attitude);
        cfg.terrain = Terrain::terrain_3(0.6);
        cfg.setpoint.wheel_speed_deg_s = Signal::constant(100.0);
        cfg.duration_s = 2.0;
        if imperfect {
            // every imperfection of the sensor model at once, seeded
            cfg.sensors = wlv_sim::SensorModel {
                seed: 7,
                latency_s: 0.002,
                attitude_noise_deg: 0.05,
                attitude_bias_deg: [0.1, -0.1, 0.0],
                gyro_noise_deg_s: 0.5,
                gyro_bias_deg_s: [0.2, 0.1, -0.1],
                accel_noise_m_s2: 0.05,
                accel_bias_m_s2: [0.1, 0.0, -0.1],
                velocity_noise_m_s: 0.01,
                encoder_noise_deg: 0.01,
                encoder_resolution_deg: 360.0 / 16384.0,
                joint_speed_noise_deg_s: 1.0,
                wheel_speed_noise_deg_s: 1.0,
                // a BMI088's counts, ranges and rates
                gyro_resolution_deg_s: 0.061,
                gyro_range_deg_s: 2000.0,
                gyro_rate_hz: 2000.0,
                accel_resolution_m_s2: 0.0018,
                accel_range_m_s2: 58.8,
                accel_rate_hz: 100.0,
            };
        }
        let mut rec = VecRecorder::default();
        run(cfg, &mut rec).unwrap();
        rec.samples
    };
    for imperfect in [false, true] {
        let (a, b) = (go(imperfect), go(imperfect));
        assert_eq!(a.len(), b.len());
        // whole samples: the plant's state, the sensor readings, the command, the internals
        for (x, y) in a.iter().zip(b.iter()) {
            assert_eq!(x, y, "imperfect sensors: {imperfect}");
        }
        if imperfect {
            // and the imperfections are on: the readings differ from the ideal run's
            let ideal = go(false);
            let differs = a
                .iter()
                .zip(&ideal)
                .any(|(x, y)| x.sensors.imu.attitude != y.sensors.imu.attitude);
            assert!(differs, "the sensor model changed nothing");
        }
    }
}

/// A passive drop (no motor torques, joints free) never gains energy: kinetic + potential
/// energy of all bodies may only fall (contacts and the solver dissipate), to within rounding
/// of the f32 state (1e-4 relative to the ~300 J of potential energy).
#[test]
fn passive_drop_does_not_gain_energy() {
    let mut cfg = config(Mode::Vmc);
    cfg.control_enabled = false;
    cfg.drop_height_m = 0.05;
    let mut sim = Simulation::new(cfg).unwrap();
    // rapier computes the bodies' mass properties in the first step
    assert!(sim.step());
    let e0 = sim.mechanical_energy_j();
    assert!(
        e0 > 250.0,
        "the potential energy of 60 kg at 0.49 m and 12 kg of legs lower: {e0}"
    );
    let mut e_max = e0;
    for _ in 0..1500 {
        assert!(sim.step(), "diverged");
        e_max = e_max.max(sim.mechanical_energy_j());
    }
    let e_end = sim.mechanical_energy_j();
    assert!(
        e_max <= e0 + 1e-4 * e0.abs(),
        "energy rose from {e0} J to {e_max} J"
    );
    assert!(
        e_end < e0 - 1.0,
        "the legs folded and the fall dissipated energy: {e0} -> {e_end}"
    );
}

/// Bad configurations are errors that name the field.
#[test]
fn bad_config_names_the_field() {
    let mut cfg = config(Mode::Attitude);
    cfg.physics_dt_s = 0.0;
    let e = Simulation::new(cfg).err().expect("rejected");
    assert!(e.to_string().contains("physics_dt_s"), "{e}");
    let mut cfg = config(Mode::Attitude);
    cfg.control_dt_s = 0.0015;
    let e = Simulation::new(cfg).err().expect("rejected");
    assert!(e.to_string().contains("control_dt_s"), "{e}");
    let mut cfg = config(Mode::Attitude);
    cfg.controller.vmc.kpz = -1.0;
    let e = Simulation::new(cfg).err().expect("rejected");
    assert!(e.to_string().contains("vmc.kpz"), "{e}");
}

/// A run that tips over ends as Failed, with what was recorded kept: a sideways push rolls the
/// body past a tilt limit set low for the test.
#[test]
fn tipping_over_is_a_failure_with_the_record_kept() {
    let mut cfg = config(Mode::Attitude);
    cfg.max_tilt_deg = 1.0;
    cfg.duration_s = 4.0;
    cfg.event = vec![wlv_sim::Event {
        t_s: 1.0,
        duration_s: 0.3,
        force_n: [0.0, 400.0, 0.0],
        point_m: [0.0, 0.0, 0.05],
        ..wlv_sim::Event::default()
    }];
    let mut rec = VecRecorder::default();
    let summary = run(cfg, &mut rec).unwrap();
    match summary.outcome {
        Outcome::Failed { reason, time_s } => {
            assert!(reason.contains("tipped"), "{reason}");
            assert!(time_s > 1.0 && time_s < 4.0 && !rec.samples.is_empty());
            assert!(rec.samples.last().unwrap().t_s <= time_s);
        }
        Outcome::Completed => panic!("the push should have rolled the body past 1 deg"),
    }
}

/// Standing still, the ground pushes the wheels up with the vehicle's weight, shared by the
/// four wheels; driving over terrain 3 the wheels leave the ground for moments (docs/vehicle.md),
/// which the contact force shows as zero.
#[test]
fn contact_forces_carry_the_weight() {
    let mut cfg = config(Mode::Attitude);
    cfg.duration_s = 2.0;
    let mut rec = VecRecorder::default();
    run(cfg.clone(), &mut rec).unwrap();
    let weight = cfg.plant.total_mass_kg() * 9.80665;
    let last: Vec<_> = tail(&rec, 1.5).collect();
    for s in &last {
        let total: f64 = s.contact_force_n.iter().map(|f| f.z).sum();
        assert!(
            (total - weight).abs() < 0.02 * weight,
            "sum {total} N vs weight {weight} N"
        );
        for f in &s.contact_force_n {
            assert!(
                (f.z - weight / 4.0).abs() < 0.1 * weight / 4.0,
                "wheel {f:?}"
            );
            // standing, each wheel's friction holds only the legs' preload against the others
            // (the legs' virtual springs press the front and rear pairs apart by a few N)
            assert!(f.x.abs() < 15.0 && f.y.abs() < 5.0, "wheel {f:?}");
        }
        // ... and they cancel: no traction
        let (fx, fy): (f64, f64) = s
            .contact_force_n
            .iter()
            .fold((0.0, 0.0), |(x, y), f| (x + f.x, y + f.y));
        assert!(fx.abs() < 1.0 && fy.abs() < 1.0, "net {fx} N, {fy} N");
    }
}

/// The two joint models on terrain 2 without attitude control: the multibody's joints are exact;
/// impulse joints (4 iterations) drift (measured with tyres: anchors 7.2 mm apart, axes 18 deg apart, a
/// 2.8 deg roll a symmetric terrain cannot cause, the knee at its 150 N m peak), which is why
/// the multibody is the default. Both agree on the geometry-driven pitch.
#[test]
fn impulse_joints_against_the_multibody_on_terrain_2() {
    let mut out = Vec::new();
    for joints in [wlv_sim::JointModel::Multibody, wlv_sim::JointModel::Impulse] {
        let mut cfg = config(Mode::GroundRelative);
        cfg.joints = joints;
        cfg.terrain = Terrain::terrain_2(0.8);
        cfg.setpoint.wheel_speed_deg_s = Signal(vec![[0.3, 0.0], [0.8, 100.0]]);
        cfg.duration_s = 20.0;
        let mut sim = Simulation::new(cfg).unwrap();
        let (mut pitch, mut roll, mut gap, mut tilt, mut knee) =
            (0.0f64, 0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for _ in 0..20_000 {
            assert!(sim.step());
            let s = sim.sample();
            pitch = pitch.max(s.attitude.pitch_rad.to_degrees().abs());
            roll = roll.max(s.attitude.roll_rad.to_degrees().abs());
            let (g, t) = sim.joint_constraint_error();
            gap = gap.max(g);
            tilt = tilt.max(t.to_degrees());
            knee = knee.max(
                s.joints
                    .iter()
                    .skip(1)
                    .step_by(3)
                    .map(|j| j.applied_nm.abs())
                    .fold(0.0, f64::max),
            );
        }
        println!("{joints:?}: max |pitch| {pitch:.3} deg, |roll| {roll:.3} deg, anchor gap {:.3} mm, axis tilt {tilt:.3} deg, knee peak {knee:.1} N m", gap * 1e3);
        out.push((pitch, roll, gap, tilt));
    }
    let (mb, ij) = (out[0], out[1]);
    // the multibody's joints are exact up to f32 rounding of the bodies' poses; the impulse
    // joints' drift is thousands of times larger
    assert!(
        mb.2 < 1e-5 && mb.3 < 0.01,
        "the multibody's joints are exact: gap {} m, tilt {} deg",
        mb.2,
        mb.3
    );
    assert!(
        ij.2 > 100.0 * mb.2.max(1e-7) && ij.3 > 1.0,
        "impulse drift {} m, {} deg",
        ij.2,
        ij.3
    );
    assert!(mb.1 < 0.05, "symmetric terrain, multibody roll {}", mb.1);
    // the two agree on the geometry-driven pitch within 10 %
    assert!(
        (ij.0 - mb.0).abs() < 0.1 * mb.0,
        "pitch {} vs {}",
        ij.0,
        mb.0
    );
}

/// With the end stops, weak motors let the legs fold onto their knee stops: the body comes to
/// rest on them at the folded stand height (0.15 m above the wheel centres on the thesis's
/// vehicle: the knees 20 deg from fully folded), not on the ground.
#[test]
fn weak_legs_fold_onto_their_end_stops() {
    let mut cfg = config(Mode::Attitude);
    cfg.controller.joint_motor.peak_torque_nm = 5.0;
    cfg.controller.joint_motor.continuous_torque_nm = 5.0;
    cfg.plant.joint_motor.peak_torque_nm = 5.0;
    cfg.plant.joint_motor.continuous_torque_nm = 5.0;
    cfg.duration_s = 3.0;
    let mut rec = VecRecorder::default();
    let summary = run(cfg.clone(), &mut rec).unwrap();
    assert_eq!(summary.outcome, Outcome::Completed);
    let last = rec.samples.last().unwrap();
    let fold = 160f64.to_radians();
    for (leg, k) in [(0, 1), (1, 4), (2, 7), (3, 10)] {
        // within 1 deg of the stop (front knees negative, rear positive)
        let q = last.joints[k].angle_rad.abs();
        assert!((q - fold).abs() < 1f64.to_radians(), "leg {leg}: knee {q}");
    }
    assert!(
        last.position_m.z > 0.15,
        "the body is down: {}",
        last.position_m.z
    );
}

/// The multibody's velocity-product forces explicit (the default) or semi-implicit (rapier's),
/// each at the 1 ms step, against a run at a fifth of it: terrain 2 without attitude control,
/// the body pitching 6 to 9 deg. Over 8 s the 1 ms runs are off the fine one by 0.025 deg of
/// pitch and 0.46 mm along x semi-implicit, 0.024 deg and 0.42 mm explicit (measured; over the
/// whole 20 s, 0.15 deg and 2.6 mm against 0.13 deg and 2.1 mm): explicit terms must be no
/// farther from the fine step, and both off it by less than a hundredth of the largest pitch.
#[test]
fn explicit_velocity_terms_are_no_farther_from_a_fine_step() {
    let run_with = |terms: VelocityTerms, dt: f64| {
        let mut cfg = config(Mode::GroundRelative);
        cfg.terrain = Terrain::terrain_2(0.8);
        cfg.setpoint = SetpointSchedule {
            wheel_speed_deg_s: Signal(vec![[0.3, 0.0], [0.8, 100.0]]),
            ..SetpointSchedule::default()
        };
        cfg.duration_s = 8.0;
        cfg.velocity_terms = terms;
        cfg.physics_dt_s = dt;
        let mut rec = VecRecorder::default();
        let summary = run(cfg, &mut rec).unwrap();
        assert_eq!(summary.outcome, Outcome::Completed);
        rec.samples
    };
    let fine = run_with(VelocityTerms::SemiImplicit, 0.0002);
    let off = |samples: &[wlv_sim::Sample]| {
        let (mut pitch, mut x) = (0.0_f64, 0.0_f64);
        for (a, b) in samples.iter().zip(&fine) {
            assert!((a.t_s - b.t_s).abs() < 1e-9);
            pitch = pitch.max(
                (a.attitude.pitch_rad - b.attitude.pitch_rad)
                    .abs()
                    .to_degrees(),
            );
            x = x.max((a.position_m.x - b.position_m.x).abs());
        }
        (pitch, x)
    };
    let semi = off(&run_with(VelocityTerms::SemiImplicit, 0.001));
    let explicit = off(&run_with(VelocityTerms::Explicit, 0.001));
    let max_pitch = fine
        .iter()
        .map(|s| s.attitude.pitch_rad.to_degrees().abs())
        .fold(0.0, f64::max);
    println!(
        "from the 0.2 ms run (max pitch {max_pitch} deg): semi-implicit {semi:?}, explicit \
         {explicit:?} (deg, m)"
    );
    assert!(max_pitch > 6.0, "{max_pitch} deg");
    assert!(explicit.0 <= 1.1 * semi.0 && explicit.1 <= 1.1 * semi.1);
    // and the fine step is a reference: the 1 ms runs are within a hundredth of the pitch
    assert!(semi.0 < max_pitch / 100.0 && explicit.0 < max_pitch / 100.0);
}

/// Continuous collision detection is off by default because it never acts on this vehicle at
/// the 1 ms step: driving terrain 2 at 300 deg/s after a 0.3 m drop (the fastest the links
/// move in the bundled runs: the fall and the wheels' spin), the run with it on is the run
/// without it, bit for bit. If rapier starts sweeping a body here, the two part.
#[test]
fn continuous_collision_never_acts_at_the_1_ms_step() {
    let run_with = |ccd: bool| {
        let mut cfg = config(Mode::Attitude);
        cfg.terrain = Terrain::terrain_2(0.8);
        cfg.drop_height_m = 0.3;
        cfg.setpoint = SetpointSchedule {
            wheel_speed_deg_s: Signal(vec![[0.5, 0.0], [1.0, 300.0]]),
            ..SetpointSchedule::default()
        };
        cfg.duration_s = 3.0;
        cfg.continuous_collision = ccd;
        let mut rec = VecRecorder::default();
        run(cfg, &mut rec).unwrap();
        rec.samples
    };
    let (off, on) = (run_with(false), run_with(true));
    let fall = off
        .iter()
        .map(|s| -s.velocity_m_s.z)
        .fold(0.0_f64, f64::max);
    assert!(fall > 2.0, "the body should fall at over 2 m/s: {fall}");
    assert_eq!(off.len(), on.len());
    for (a, b) in off.iter().zip(&on) {
        assert_eq!(
            (a.position_m, a.attitude.pitch_rad, a.attitude.roll_rad),
            (b.position_m, b.attitude.pitch_rad, b.attitude.roll_rad),
            "at {} s",
            a.t_s
        );
    }
}

/// A simulation can move to another thread (a vector of environments stepped in parallel, a
/// sweep's worker): its software is `Send`.
#[test]
fn a_simulation_is_send() {
    fn send<T: Send>(_: &T) {}
    let sim = Simulation::new(config(Mode::Vmc)).unwrap();
    send(&sim);
    let handle = std::thread::spawn(move || {
        let mut sim = sim;
        (0..10).all(|_| sim.step())
    });
    assert!(handle.join().unwrap());
}
