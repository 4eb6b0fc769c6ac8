//! The wheel's contact against physics: a cambered tyre's centre of pressure and moment,
//! Coulomb friction at full slip, rolling resistance while coasting, and the contact stiffness
//! over the legs' postures.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_ctrl::{Command, Controller, Mode, Params, Sensors, Setpoint};
use wlv_kin::Vec3;
use wlv_sim::{
    run_with, Outcome, Sample, Signal, SimConfig, Simulation, VecRecorder, VehicleController,
    WheelModel,
};

const G: f64 = 9.80665;

fn standing(mode: Mode, wheel: WheelModel) -> SimConfig {
    let mut cfg = SimConfig {
        controller: Params {
            mode,
            ..Params::default()
        },
        ..SimConfig::default()
    };
    cfg.plant.wheel.model = wheel;
    cfg
}

/// The wheel's axle (its body's y) from the sample's wheel centres is not logged, so the test
/// takes it from the body's attitude: the legs turn about the body's y, so every axle is the
/// body's y.
fn axle(s: &Sample) -> Vec3<f64> {
    s.attitude.world_from_body() * Vec3::new(0.0, 1.0, 0.0)
}

/// Rolled 5 deg by the legs (position mode, so the wheels camber 5 deg with the body), each
/// tyre carries its load at its lower edge: the centre of pressure is between the flat tread's
/// end and the tyre's side, `w/2 - crown + crown sin 5 deg` from the mid-plane, and the load's
/// moment about the wheel's centre is the load times its lever arm there. A ball's contact is
/// under its centre: no moment.
#[test]
fn a_tyre_cambered_5_deg_carries_its_load_at_its_lower_edge() {
    let camber = 5f64.to_radians();
    let mut moments = Vec::new();
    for model in [WheelModel::Tyre, WheelModel::Ball] {
        let mut cfg = standing(Mode::Position, model);
        cfg.duration_s = 3.0;
        cfg.setpoint.roll_deg = Signal(vec![[0.5, 0.0], [1.5, 5.0]]);
        let mut sim = Simulation::new(cfg.clone()).unwrap();
        while sim.time_s() < 2.5 {
            assert!(sim.step());
        }
        let s = sim.sample();
        assert!((s.attitude.roll_rad - camber).abs() < 0.3f64.to_radians());
        let a = axle(&s);
        let (half, crown) = (
            cfg.plant.geometry.wheel_width_m / 2.0,
            cfg.plant.wheel.crown_radius_m,
        );
        let (mut total, mut predicted) = (0.0, 0.0);
        for i in 0..4 {
            let c = s.wheel_centre_m[i];
            let p = s.contact_point_m[i];
            let f = s.contact_force_n[i];
            assert!(f.z > 50.0, "wheel {i} carries {} N", f.z);
            // from the mid-plane along the axle; rolled left side up, the right (-y) edges are
            // lower
            let lateral = (p - c).dot(&a);
            let arm = (p - c).cross(&f).dot(&Vec3::new(1.0, 0.0, 0.0));
            total += arm;
            // the lower shoulder's lowest point lies (R - crown) sin g - (w/2 - crown) cos g
            // across from the centre (negative: toward -y)
            let r = cfg.plant.geometry.wheel_radius_m;
            predicted += f.z * ((r - crown) * camber.sin() - (half - crown) * camber.cos());
            match model {
                WheelModel::Tyre => {
                    let want = -(half - crown + crown * camber.sin());
                    assert!(
                        (lateral - want).abs() < 1e-3,
                        "wheel {i}: {lateral} vs {want}"
                    );
                    assert!(lateral.abs() <= half);
                }
                _ => {
                    // under the centre: R sin 5 deg off the mid-plane, toward the lower side
                    let want = -0.1 * camber.sin();
                    assert!(
                        (lateral - want).abs() < 1e-3,
                        "wheel {i}: {lateral} vs {want}"
                    );
                }
            }
        }
        moments.push((total, predicted));
    }
    // the tyres' loads act about 17 mm across from the centres, on the lower side: a moment
    // about -x, righting the body (its roll is positive, about +x); none for balls
    let ((tyre, want), (ball, _)) = (moments[0], moments[1]);
    println!("moment about x of the loads about the wheel centres: tyre {tyre:.2} N m (geometry {want:.2}), ball {ball:.3} N m");
    assert!(tyre < -5.0, "tyre {tyre}");
    assert!(
        (tyre - want).abs() < 0.05 * want.abs(),
        "tyre {tyre} vs {want}"
    );
    assert!(ball.abs() < 0.5, "ball {ball}");
}

/// Pushed sideways past what friction holds, the vehicle slides: the ground's lateral force on
/// the wheels is mu times their load (Coulomb, rapier's one coefficient). Friction 0.2, so that
/// it slides (0.2 m g) before it tips (about 0.46 m g with this track and height).
#[test]
fn pushed_sideways_at_full_slip_the_wheels_carry_mu_n() {
    for model in [WheelModel::Tyre, WheelModel::Ball] {
        let mut cfg = standing(Mode::Attitude, model);
        cfg.plant.friction = 0.2;
        cfg.duration_s = 3.0;
        let mut sim = Simulation::new(cfg.clone()).unwrap();
        while sim.time_s() < 1.0 {
            sim.step();
        }
        let m = cfg.plant.total_mass_kg();
        sim.set_external_force(Vec3::new(0.0, 0.35 * m * G, 0.0));
        let (mut lateral, mut normal, mut n) = (0.0, 0.0, 0);
        while sim.time_s() < 2.0 {
            assert!(sim.step());
            if sim.time_s() > 1.3 {
                let s = sim.sample();
                lateral += s.contact_force_n.iter().map(|f| f.y).sum::<f64>();
                normal += s.contact_force_n.iter().map(|f| f.z).sum::<f64>();
                n += 1;
            }
        }
        let s = sim.sample();
        assert!(
            s.velocity_m_s.y > 0.5,
            "{model:?}: not sliding ({} m/s)",
            s.velocity_m_s.y
        );
        let ratio = -lateral / normal;
        println!("{model:?}: lateral / normal {ratio:.4} over {n} steps");
        assert!((ratio - 0.2).abs() < 0.01, "{model:?}: {ratio}");
    }
}

/// The thesis's controller, its wheel torques cut from `coast_from_s` on.
struct Coasting {
    inner: Controller<f32>,
    t_s: f64,
    coast_from_s: f64,
}

impl VehicleController<f32> for Coasting {
    fn step(&mut self, s: &Sensors<f32>, sp: &Setpoint<f32>) -> Command<f32> {
        let mut c = self.inner.step(s, sp);
        if self.t_s >= self.coast_from_s {
            for l in &mut c.legs {
                l.wheel_nm = 0.0;
            }
        }
        self.t_s += f64::from(s.dt_s);
        c
    }
}

/// The deceleration of the vehicle rolled up to 1 m/s on flat ground and left to coast (the
/// wheel torques cut at 2 s), over 2.5..4.5 s, with a rolling resistance coefficient `c`.
fn coasting_deceleration(c: f64) -> f64 {
    let mut cfg = standing(Mode::Attitude, WheelModel::Tyre);
    cfg.plant.wheel.rolling_resistance = c;
    cfg.duration_s = 5.0;
    cfg.setpoint.wheel_speed_deg_s = Signal(vec![[0.3, 0.0], [1.3, 573.0]]);
    let controller = Coasting {
        inner: Controller::new(cfg.controller).unwrap(),
        t_s: 0.0,
        coast_from_s: 2.0,
    };
    let mut rec = VecRecorder::default();
    let summary = run_with(cfg, Box::new(controller), &mut rec).unwrap();
    assert_eq!(summary.outcome, Outcome::Completed);
    let v = |t: f64| {
        let near: Vec<f64> = rec
            .samples
            .iter()
            .filter(|s| (s.t_s - t).abs() < 0.051)
            .map(|s| s.velocity_m_s.x)
            .collect();
        near.iter().sum::<f64>() / near.len() as f64
    };
    let (v0, v1) = (v(2.5), v(4.5));
    assert!(v1 > 0.3, "still rolling: {v1}");
    println!("coasting with c = {c}: from {v0:.3} to {v1:.3} m/s");
    (v0 - v1) / 2.0
}

/// Rolling resistance slows a coasting vehicle by `c m g / (m + 4 I / r^2)` more than the same
/// coast without it (the wheels' spin is part of the inertia), within 10 %. Without it the
/// vehicle does not keep its speed exactly either: the legs' springs and the pitch loop move
/// the body against the wheels after the run-up (measured +0.025 m/s^2), hence the difference.
#[test]
fn coasting_decelerates_at_the_rolling_resistance_rate() {
    let (a0, a) = (coasting_deceleration(0.0), coasting_deceleration(0.02));
    let p = wlv_sim::Plant::default();
    let r = p.geometry.wheel_radius_m;
    let inertia = p.wheel_mass_kg * r * r / 2.0;
    let m = p.total_mass_kg();
    let want = 0.02 * m * G / (m + 4.0 * inertia / (r * r));
    let measured = a - a0;
    println!("rolling resistance decelerates by {measured:.4} m/s^2, predicted {want:.4}");
    assert!((measured - want).abs() < 0.1 * want, "{measured} vs {want}");
}

/// The contact's stiffness is rapier's softness scaled by the effective mass it sees at the
/// contact, which changes with the legs' posture: measured from the static penetration under
/// the load, it stays within 20 % of the thesis's 1e6 N/m from a crouch to a tall stance.
#[test]
fn the_contact_stiffness_stays_near_the_thesis_value_over_the_postures() {
    let mut ks = Vec::new();
    for height in [0.25, 0.335, 0.42] {
        let mut cfg = standing(Mode::Attitude, WheelModel::Ball);
        cfg.duration_s = 2.5;
        cfg.setpoint.height_m = Signal::constant(height);
        let mut sim = Simulation::new(cfg.clone()).unwrap();
        while sim.time_s() < 2.0 {
            sim.step();
        }
        let s = sim.sample();
        for i in 0..4 {
            let penetration = cfg.plant.geometry.wheel_radius_m - s.wheel_centre_m[i].z;
            let k = s.contact_force_n[i].z / penetration;
            ks.push((height, k));
        }
    }
    println!("contact stiffness by stand height: {ks:?}");
    for (h, k) in ks {
        assert!((0.8e6..1.2e6).contains(&k), "stand height {h}: {k} N/m");
    }
}
