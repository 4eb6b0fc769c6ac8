//! Faults and disturbances scheduled in a scenario (`[[event]]`): pushes on the body, motor
//! faults, IMU faults and payloads, each from `t_s` for `duration_s` (0: to the end of the run).

use crate::SimError;
use wlv_ctrl::{Imu, Sensors};
use wlv_kin::LegId;

/// What an event does.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum EventKind {
    /// A force on the body (`force_n`, world frame) at a point (`point_m`, body frame from its
    /// centre of mass) for `duration_s` (> 0).
    #[default]
    Push,
    /// A motor fault on `joint` (`FL.hip`, `RR.knee`, `FR.wheel`, ...): `fault` is `limp`,
    /// `stuck`, `derate` (by `factor`) or `encoder-loss`.
    Motor,
    /// An IMU fault: `fault` is `freeze`, `dropout` or `saturate`.
    Imu,
    /// A mass `mass_kg` fixed to the body at `point_m` (body frame), removed after
    /// `duration_s` if that is not 0.
    Payload,
}

/// How a motor or the IMU fails.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(rename_all = "kebab-case"))]
pub enum Fault {
    /// Motor: no torque at all (a driver cut out).
    Limp,
    /// Motor: the joint locks where it is (a seized gearbox: held by a stiff spring and damper,
    /// whatever the motor's limits).
    Stuck,
    /// Motor: its peak and continuous torque scaled by `factor` (overheating, a low supply).
    Derate,
    /// Motor: its encoder reads NaN (angle and speed), as a driver reports a lost sensor.
    EncoderLoss,
    /// IMU: every reading stays at its value when the fault began.
    Freeze,
    /// IMU: every reading is NaN.
    Dropout,
    /// IMU: the gyro clipped at `gyro_limit_deg_s`, the accelerometer at `accel_limit_m_s2`.
    Saturate,
}

impl Fault {
    fn name(self) -> &'static str {
        match self {
            Fault::Limp => "limp",
            Fault::Stuck => "stuck",
            Fault::Derate => "derate",
            Fault::EncoderLoss => "encoder-loss",
            Fault::Freeze => "freeze",
            Fault::Dropout => "dropout",
            Fault::Saturate => "saturate",
        }
    }
}

/// One scheduled event.
#[derive(Clone, Debug, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[cfg_attr(feature = "serde", serde(default, deny_unknown_fields))]
pub struct Event {
    /// When it starts, s.
    pub t_s: f64,
    /// What it is.
    pub kind: EventKind,
    /// How long it lasts, s; 0: to the end of the run (a push needs a duration).
    pub duration_s: f64,
    /// Push: the force, world frame, N.
    pub force_n: [f64; 3],
    /// Push, payload: where, body frame from the centre of mass, m.
    pub point_m: [f64; 3],
    /// Motor: which joint, `FL.hip` ... `RR.wheel`.
    pub joint: String,
    /// Motor, IMU: how it fails.
    pub fault: Option<Fault>,
    /// Motor `derate`: the torque factor, 0..1. Default 0.5.
    pub factor: f64,
    /// IMU `saturate`: the gyro's range, deg/s. Default 250.
    pub gyro_limit_deg_s: f64,
    /// IMU `saturate`: the accelerometer's range, m/s^2. Default 19.6 (2 g).
    pub accel_limit_m_s2: f64,
    /// Payload: its mass, kg.
    pub mass_kg: f64,
}

impl Default for Event {
    fn default() -> Self {
        Self {
            t_s: 0.0,
            kind: EventKind::Push,
            duration_s: 0.0,
            force_n: [0.0; 3],
            point_m: [0.0; 3],
            joint: String::new(),
            fault: None,
            factor: 0.5,
            gyro_limit_deg_s: 250.0,
            accel_limit_m_s2: 19.6,
            mass_kg: 0.0,
        }
    }
}

/// A motor: leg and joint (0 hip, 1 knee, 2 wheel), from `FL.knee`.
pub fn parse_joint(name: &str) -> Option<(LegId, usize)> {
    let (leg, joint) = name.split_once('.')?;
    let leg = LegId::ALL
        .into_iter()
        .find(|l| l.name().eq_ignore_ascii_case(leg))?;
    let j = match joint.to_ascii_lowercase().as_str() {
        "hip" => 0,
        "knee" => 1,
        "wheel" => 2,
        _ => return None,
    };
    Some((leg, j))
}

impl Event {
    /// Whether it acts at `t_s`.
    pub fn active_at(&self, t_s: f64) -> bool {
        t_s >= self.t_s && (self.duration_s == 0.0 || t_s < self.t_s + self.duration_s)
    }

    /// The motor (`motor_index`) of a motor event.
    pub fn motor_index(&self) -> Option<usize> {
        parse_joint(&self.joint).map(|(leg, j)| wlv_ctrl::motor_index(leg, j))
    }

    /// A line for the log: what, when, how long.
    pub fn describe(&self) -> String {
        let how_long = if self.duration_s > 0.0 {
            format!("for {:.3} s", self.duration_s)
        } else {
            "to the end".to_string()
        };
        let what = match self.kind {
            EventKind::Push => {
                let [x, y, z] = self.force_n;
                let [px, py, pz] = self.point_m;
                format!("push ({x:.0}, {y:.0}, {z:.0}) N at ({px:.2}, {py:.2}, {pz:.2}) m")
            }
            EventKind::Motor => {
                let fault = self.fault.map_or("?", Fault::name);
                if self.fault == Some(Fault::Derate) {
                    format!("motor {} {fault} to {:.2}", self.joint, self.factor)
                } else {
                    format!("motor {} {fault}", self.joint)
                }
            }
            EventKind::Imu => format!("IMU {}", self.fault.map_or("?", Fault::name)),
            EventKind::Payload => {
                let [px, py, pz] = self.point_m;
                format!(
                    "payload {:.1} kg at ({px:.2}, {py:.2}, {pz:.2}) m",
                    self.mass_kg
                )
            }
        };
        format!("{what} {how_long}")
    }

    /// Checks the fields its kind uses; the error names them as `event[i].field`.
    pub fn validate(&self, i: usize) -> Result<(), SimError> {
        check_field(i, "t_s", self.t_s, self.t_s >= 0.0, ">= 0 s")?;
        check_field(
            i,
            "duration_s",
            self.duration_s,
            self.duration_s >= 0.0,
            ">= 0 s (0: to the end)",
        )?;
        match self.kind {
            EventKind::Push => self.validate_push(i),
            EventKind::Motor => self.validate_motor(i),
            EventKind::Imu => self.validate_imu(i),
            EventKind::Payload => {
                check_field(
                    i,
                    "mass_kg",
                    self.mass_kg,
                    self.mass_kg > 0.0 && self.mass_kg <= 500.0,
                    "0 < mass <= 500 kg",
                )?;
                self.check_point(i)
            }
        }
    }

    /// Checks a push's duration, force and point.
    fn validate_push(&self, i: usize) -> Result<(), SimError> {
        check_field(
            i,
            "duration_s",
            self.duration_s,
            self.duration_s > 0.0,
            "> 0 s for a push",
        )?;
        for (k, v) in self.force_n.iter().enumerate() {
            check_field(
                i,
                &format!("force_n[{k}]"),
                *v,
                v.abs() <= 1e5,
                "|F| <= 1e5 N",
            )?;
        }
        self.check_point(i)
    }

    /// Checks a motor fault's joint, fault and factor.
    fn validate_motor(&self, i: usize) -> Result<(), SimError> {
        if self.motor_index().is_none() {
            return Err(SimError::invalid(
                format!("event[{i}].joint"),
                format!("{:?}", self.joint),
                "FL, FR, RL or RR, a dot, then hip, knee or wheel (e.g. FL.knee)",
            ));
        }
        self.check_fault(
            i,
            &[Fault::Limp, Fault::Stuck, Fault::Derate, Fault::EncoderLoss],
            "limp, stuck, derate or encoder-loss",
        )?;
        check_field(
            i,
            "factor",
            self.factor,
            self.factor > 0.0 && self.factor <= 1.0,
            "0 < factor <= 1",
        )
    }

    /// Checks an IMU fault's fault and its limits.
    fn validate_imu(&self, i: usize) -> Result<(), SimError> {
        self.check_fault(
            i,
            &[Fault::Freeze, Fault::Dropout, Fault::Saturate],
            "freeze, dropout or saturate",
        )?;
        check_field(
            i,
            "gyro_limit_deg_s",
            self.gyro_limit_deg_s,
            self.gyro_limit_deg_s > 0.0,
            "> 0 deg/s",
        )?;
        check_field(
            i,
            "accel_limit_m_s2",
            self.accel_limit_m_s2,
            self.accel_limit_m_s2 > 0.0,
            "> 0 m/s^2",
        )
    }

    /// Checks that the fault is one of `allowed` (`names` lists them for the error).
    fn check_fault(&self, i: usize, allowed: &[Fault], names: &str) -> Result<(), SimError> {
        match self.fault {
            Some(f) if allowed.contains(&f) => Ok(()),
            other => Err(SimError::invalid(
                format!("event[{i}].fault"),
                other.map_or("none", Fault::name),
                names,
            )),
        }
    }

    fn check_point(&self, i: usize) -> Result<(), SimError> {
        for (k, v) in self.point_m.iter().enumerate() {
            if !(v.is_finite() && v.abs() <= 5.0) {
                return Err(SimError::invalid(
                    format!("event[{i}].point_m[{k}]"),
                    v,
                    "|p| <= 5 m",
                ));
            }
        }
        Ok(())
    }
}

/// Checks that field `f` of event `i` is finite and `ok` (`allowed` says what is, for the
/// error).
fn check_field(i: usize, f: &str, v: f64, ok: bool, allowed: &str) -> Result<(), SimError> {
    if v.is_finite() && ok {
        Ok(())
    } else {
        Err(SimError::invalid(format!("event[{i}].{f}"), v, allowed))
    }
}

/// An IMU reading as an IMU fault leaves it: `frozen` is the reading when the fault began.
pub(crate) fn imu_fault(e: &Event, reading: &Imu<f32>, frozen: &Imu<f32>) -> Imu<f32> {
    match e.fault {
        Some(Fault::Freeze) => *frozen,
        Some(Fault::Dropout) => {
            let nan = f32::NAN;
            let mut r = *reading;
            r.attitude = wlv_kin::Attitude::new(nan, nan, nan);
            r.angular_velocity_rad_s = wlv_kin::Vec3::new(nan, nan, nan);
            r.linear_acceleration_m_s2 = wlv_kin::Vec3::new(nan, nan, nan);
            r
        }
        Some(Fault::Saturate) => {
            let g = e.gyro_limit_deg_s.to_radians() as f32;
            let a = e.accel_limit_m_s2 as f32;
            let clip = |v: wlv_kin::Vec3<f32>, l: f32| {
                wlv_kin::Vec3::new(v.x.clamp(-l, l), v.y.clamp(-l, l), v.z.clamp(-l, l))
            };
            let mut r = *reading;
            r.angular_velocity_rad_s = clip(r.angular_velocity_rad_s, g);
            r.linear_acceleration_m_s2 = clip(r.linear_acceleration_m_s2, a);
            r
        }
        _ => *reading,
    }
}

/// A motor's encoder lost: its angle and speed read NaN.
pub(crate) fn encoder_loss(s: &mut Sensors<f32>, motor: usize) {
    let (leg, joint) = (motor / 3, motor % 3);
    if let Some(l) = s.legs.get_mut(leg) {
        match joint {
            0 => (l.hip_rad, l.hip_rad_s) = (f32::NAN, f32::NAN),
            1 => (l.knee_rad, l.knee_rad_s) = (f32::NAN, f32::NAN),
            _ => l.wheel_rad_s = f32::NAN,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn joints_parse_by_leg_and_name() {
        assert_eq!(parse_joint("FL.knee"), Some((LegId::FrontLeft, 1)));
        assert_eq!(parse_joint("rr.Wheel"), Some((LegId::RearRight, 2)));
        assert_eq!(parse_joint("FL"), None);
        assert_eq!(parse_joint("XL.hip"), None);
        assert_eq!(parse_joint("FL.ankle"), None);
    }

    #[test]
    fn an_event_is_active_from_its_start_for_its_duration() {
        let e = Event {
            t_s: 1.0,
            duration_s: 0.5,
            ..Event::default()
        };
        assert!(!e.active_at(0.999) && e.active_at(1.0) && e.active_at(1.49));
        assert!(!e.active_at(1.5));
        let forever = Event {
            t_s: 1.0,
            ..Event::default()
        };
        assert!(forever.active_at(1e6));
    }

    #[test]
    fn each_kind_checks_its_fields() {
        let bad = |e: Event, field: &str| {
            let err = e.validate(3).expect_err("accepted");
            assert!(
                err.to_string().contains(&format!("event[3].{field}")),
                "{err}"
            );
        };
        bad(Event::default(), "duration_s");
        bad(
            Event {
                kind: EventKind::Motor,
                joint: "FL.elbow".into(),
                fault: Some(Fault::Limp),
                ..Event::default()
            },
            "joint",
        );
        bad(
            Event {
                kind: EventKind::Motor,
                joint: "FL.knee".into(),
                fault: Some(Fault::Freeze),
                ..Event::default()
            },
            "fault",
        );
        bad(
            Event {
                kind: EventKind::Imu,
                ..Event::default()
            },
            "fault",
        );
        bad(
            Event {
                kind: EventKind::Payload,
                ..Event::default()
            },
            "mass_kg",
        );
        let ok = Event {
            kind: EventKind::Motor,
            joint: "RR.hip".into(),
            fault: Some(Fault::Derate),
            factor: 0.3,
            ..Event::default()
        };
        assert!(ok.validate(0).is_ok());
        assert_eq!(ok.describe(), "motor RR.hip derate to 0.30 to the end");
    }
}
