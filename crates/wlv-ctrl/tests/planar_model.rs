//! Closed-loop tests of the controller on a simple planar plant, integrated here: a rigid body
//! (x, z, pitch) on four massless two-joint legs whose wheels stand still on flat ground.
//!
//! Massless legs transmit the ground's reaction rigidly: the joint torques `tau` make the leg
//! push on the ground with `F = J^-T tau`, and the body feels `-F` applied at the wheel centre.
//! The joint angles follow from the body pose by inverse kinematics, their rates from `J^-1`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_ctrl::{Controller, Mode, Params, Sensors, Setpoint};
use wlv_kin::{Attitude, JointAngles, LegId, Vec2, Vec3, VehicleGeometry};

const G: f64 = 9.80665;
const MASS_KG: f64 = 60.0;
/// The 0.80 x 0.30 x 0.10 m, 60 kg brick about its y axis.
const INERTIA_YY: f64 = MASS_KG * (0.8 * 0.8 + 0.1 * 0.1) / 12.0;

struct Plant {
    geometry: VehicleGeometry<f64>,
    /// Wheel centres in the world (they stay put).
    wheels: [Vec3<f64>; 4],
    x: f64,
    z: f64,
    pitch: f64,
    vx: f64,
    vz: f64,
    pitch_rate: f64,
}

struct LegState {
    q: JointAngles<f64>,
    q_dot: JointAngles<f64>,
    /// Wheel centre relative to the centre of mass, world frame.
    r_world: Vec3<f64>,
}

impl Plant {
    /// The vehicle in its default posture on flat ground (wheel centres at z = r).
    fn new() -> Self {
        let geometry = VehicleGeometry::default();
        let h = geometry.stand_height_m + geometry.wheel_radius_m;
        let wheels = geometry
            .nominal_wheel_points()
            .map(|p| Vec3::new(p.x, p.y, geometry.wheel_radius_m));
        Self {
            geometry,
            wheels,
            x: 0.0,
            z: h,
            pitch: 0.0,
            vx: 0.0,
            vz: 0.0,
            pitch_rate: 0.0,
        }
    }

    fn legs(&self) -> [LegState; 4] {
        let g = &self.geometry;
        let r = Attitude::new(0.0, self.pitch, 0.0).world_from_body();
        let rt = r.transpose();
        let com = Vec3::new(self.x, 0.0, self.z);
        let v_com = Vec3::new(self.vx, 0.0, self.vz);
        let w = Vec3::new(0.0, self.pitch_rate, 0.0);
        LegId::ALL.map(|leg| {
            let o = g.hip_frame_origin_in_body(leg);
            let wheel = self.wheels[leg.index()];
            let b = rt * (wheel - com - r * o);
            let p = Vec2::new(b.x, -b.z);
            let q = g
                .links()
                .ik_geometric(leg.branch(), p)
                .expect("the plant's legs stay in reach");
            // wheel velocity relative to the hip, in the (rotating) body frame
            let v_hip = v_com + w.cross(&(r * o));
            let w_body = rt * w;
            let vb = rt * (-v_hip) - w_body.cross(&b);
            let j = g.links().jacobian(q);
            let det = j.determinant();
            let (vx, vy) = (vb.x, -vb.z);
            let q_dot = JointAngles::new(
                (j.m22 * vx - j.m12 * vy) / det,
                (-j.m21 * vx + j.m11 * vy) / det,
            );
            LegState {
                q,
                q_dot,
                r_world: wheel - com,
            }
        })
    }

    fn sensors(&self, legs: &[LegState; 4], dt: f64) -> Sensors<f64> {
        let mut s = Sensors {
            dt_s: dt,
            ..Sensors::default()
        };
        s.imu.attitude = Attitude::new(0.0, self.pitch, 0.0);
        s.imu.angular_velocity_rad_s = Vec3::new(0.0, self.pitch_rate, 0.0);
        s.imu.velocity_m_s = Vec3::new(self.vx, 0.0, self.vz);
        s.imu.has_velocity = true;
        for (l, st) in s.legs.iter_mut().zip(legs) {
            l.hip_rad = st.q.hip_rad;
            l.knee_rad = st.q.knee_rad;
            l.hip_rad_s = st.q_dot.hip_rad;
            l.knee_rad_s = st.q_dot.knee_rad;
        }
        s
    }

    /// Advances by `dt` under the given joint torques; returns the vertical ground forces.
    fn advance(&mut self, legs: &[LegState; 4], torques: &[(f64, f64); 4], dt: f64) -> [f64; 4] {
        let r = Attitude::new(0.0, self.pitch, 0.0).world_from_body();
        let (mut fx, mut fz, mut my) = (0.0, -MASS_KG * G, 0.0);
        let mut normal = [0.0; 4];
        for (i, (st, &(hip, knee))) in legs.iter().zip(torques).enumerate() {
            let j = self.geometry.links().jacobian(st.q);
            // F = J^-T tau: solve J^T F = tau
            let jt = j.transpose();
            let det = jt.determinant();
            let f_hip = Vec2::new(
                (jt.m22 * hip - jt.m12 * knee) / det,
                (-jt.m21 * hip + jt.m11 * knee) / det,
            );
            // the leg pushes the ground with F; the ground pushes back on the body
            let f_body = Vec3::new(f_hip.x, 0.0, -f_hip.y);
            let reaction = r * (-f_body);
            fx += reaction.x;
            fz += reaction.z;
            my += st.r_world.cross(&reaction).y;
            normal[i] = reaction.z;
        }
        // semi-implicit Euler
        self.vx += fx / MASS_KG * dt;
        self.vz += fz / MASS_KG * dt;
        self.pitch_rate += my / INERTIA_YY * dt;
        self.x += self.vx * dt;
        self.z += self.vz * dt;
        self.pitch += self.pitch_rate * dt;
        normal
    }

    /// Stand height: centre of mass above the plane of the wheel centres.
    fn stand_height(&self) -> f64 {
        self.z - self.geometry.wheel_radius_m
    }
}

struct Run {
    /// (t, pitch, stand height, smallest normal force)
    trace: Vec<(f64, f64, f64, f64)>,
    min_normal_n: f64,
}

/// Runs the controller at 1 kHz against the plant at 5 kHz (zero-order hold).
fn run(mode: Mode, setpoint: impl Fn(f64) -> Setpoint<f64>, duration_s: f64) -> Run {
    let params = Params {
        mode,
        ..Params::default()
    };
    let mut controller = Controller::new(params).unwrap();
    let mut plant = Plant::new();
    let (dt_ctrl, substeps) = (1e-3, 5);
    let dt = dt_ctrl / substeps as f64;
    let mut trace = Vec::new();
    let mut min_normal_n = f64::INFINITY;
    let steps = (duration_s / dt_ctrl).round() as usize;
    for k in 0..steps {
        let t = k as f64 * dt_ctrl;
        let legs = plant.legs();
        let cmd = controller.step(&plant.sensors(&legs, dt_ctrl), &setpoint(t));
        assert!(!cmd.status.input_rejected);
        let torques = cmd.legs.map(|l| (l.hip_nm, l.knee_nm));
        let mut step_min = f64::INFINITY;
        for _ in 0..substeps {
            let legs = plant.legs();
            let n = plant.advance(&legs, &torques, dt);
            step_min = n.iter().copied().fold(step_min, f64::min);
        }
        min_normal_n = min_normal_n.min(step_min);
        assert!(
            plant.z.is_finite() && plant.pitch.abs() < 0.7,
            "diverged at t = {t}"
        );
        trace.push((t, plant.pitch, plant.stand_height(), step_min));
    }
    Run {
        trace,
        min_normal_n,
    }
}

fn standing(_t: f64) -> Setpoint<f64> {
    Setpoint::standing(0.335)
}

fn pitch_step(t: f64) -> Setpoint<f64> {
    let mut s = Setpoint::standing(0.335);
    if t >= 0.5 {
        s.pitch_rad = 10f64.to_radians();
    }
    s
}

/// The mean of (pitch, height) over the last `window_s` of a run, and the largest deviation of
/// pitch from `pitch_ref` over it.
fn tail(run: &Run, window_s: f64, pitch_ref: f64) -> (f64, f64, f64) {
    let t_end = run.trace.last().unwrap().0;
    let pts: Vec<_> = run
        .trace
        .iter()
        .filter(|p| p.0 >= t_end - window_s)
        .collect();
    let n = pts.len() as f64;
    let pitch = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let height = pts.iter().map(|p| p.2).sum::<f64>() / n;
    let worst = pts
        .iter()
        .map(|p| (p.1 - pitch_ref).abs())
        .fold(0.0, f64::max);
    (pitch, height, worst)
}

/// Four VMC legs carry 60 kg with the sag of their springs: the quasi-static balance
/// `4 kPZ s = m g` gives s = 60 * 9.80665 / (4 * 5000) = 29.42 mm.
#[test]
fn vmc_legs_sag_by_weight_over_four_spring_stiffnesses() {
    let r = run(Mode::Vmc, standing, 4.0);
    let (pitch, height, _) = tail(&r, 0.5, 0.0);
    let predicted = MASS_KG * G / (4.0 * 5000.0);
    let sag = 0.335 - height;
    assert!(
        (sag - predicted).abs() < 0.005 * predicted,
        "sag {sag} vs {predicted}"
    );
    assert!(pitch.abs() < 1e-6, "pitch {pitch}");
    // (zero at the start, when the springs are still relaxed)
    assert!(
        r.min_normal_n > -1e-9,
        "a wheel would lift: {}",
        r.min_normal_n
    );
}

/// The height loop's integrator removes the sag.
#[test]
fn attitude_mode_removes_the_sag() {
    let r = run(Mode::Attitude, standing, 6.0);
    let (_, height, _) = tail(&r, 0.5, 0.0);
    assert!((height - 0.335).abs() < 0.5e-3, "height {height}");
}

/// A 10 deg pitch step settles within 0.1 deg in attitude mode (and stays there).
///
/// With the thesis's gains the loop is slow. If the legs followed the virtual posture at once,
/// the measured pitch m would obey `kd m'' + (1 + kp) m' + ki m = ...`, i.e. with Table 6-1
/// (P 8, I 10, D 10, degrees) `10 s^2 + 9 s + 10 = 0`: poles at -0.45 +- 0.89j, a 1.1 deg
/// overshoot that decays with a 2.2 s time constant. So the last 2 s of a 14 s run are checked.
#[test]
fn attitude_mode_settles_a_10_deg_pitch_step_within_0_1_deg() {
    let r = run(Mode::Attitude, pitch_step, 14.0);
    let target = 10f64.to_radians();
    let (_, height, worst) = tail(&r, 2.0, target);
    assert!(
        worst.to_degrees() < 0.1,
        "worst pitch error {} deg",
        worst.to_degrees()
    );
    assert!((height - 0.335).abs() < 2e-3, "height {height}");
    // The plant's contacts are bilateral: at the step the legs pull on the ground for a moment
    // (a real wheel would lift); once settled every wheel must be pressed down.
    let t_end = r.trace.last().unwrap().0;
    let settled_min = r
        .trace
        .iter()
        .filter(|p| p.0 > t_end - 2.0)
        .map(|p| p.3)
        .fold(f64::INFINITY, f64::min);
    assert!(settled_min > 100.0, "settled normal force {settled_min} N");
}

/// How far the body is from the set posture: the largest distance of a hip from where the set
/// posture (pitch, stand height, same x) would put it, m.
fn posture_error_m(pitch: f64, height: f64, pitch_set: f64, height_set: f64) -> f64 {
    let g = VehicleGeometry::<f64>::default();
    let at = |p: f64, h: f64| {
        let r = Attitude::new(0.0, p, 0.0).world_from_body();
        LegId::ALL.map(|leg| Vec3::new(0.0, 0.0, h) + r * g.hip_in_body(leg))
    };
    let (a, b) = (at(pitch, height), at(pitch_set, height_set));
    a.iter()
        .zip(b.iter())
        .map(|(x, y)| (*x - *y).norm())
        .fold(0.0, f64::max)
}

/// IK compensation holds the set posture at least as closely as VMC alone. (It does so by
/// stiffening the legs against the sag; it makes the pitch itself slightly worse, since the
/// bent front and straighter rear legs get different stiffness from the same joint gain.)
#[test]
fn vmc_ik_holds_the_setpoint_at_least_as_closely_as_vmc() {
    let target = 10f64.to_radians();
    let vmc = tail(&run(Mode::Vmc, pitch_step, 4.0), 0.5, target);
    let ik = tail(&run(Mode::VmcIk, pitch_step, 4.0), 0.5, target);
    let e_vmc = posture_error_m(vmc.0, vmc.1, target, 0.335);
    let e_ik = posture_error_m(ik.0, ik.1, target, 0.335);
    assert!(
        e_ik <= e_vmc,
        "posture error vmc-ik {e_ik} m vs vmc {e_vmc} m"
    );
    assert!((ik.1 - 0.335).abs() < (vmc.1 - 0.335).abs());
}

/// Position mode puts the body where the IK says, to within the PD's static error.
#[test]
fn position_mode_tracks_the_pose() {
    let r = run(Mode::Position, pitch_step, 3.0);
    let (pitch, _, _) = tail(&r, 0.5, 0.0);
    assert!(
        (pitch.to_degrees() - 10.0).abs() < 0.5,
        "pitch {}",
        pitch.to_degrees()
    );
}
