//! Scheduled events act on the plant and the sensors as they say, only while they last: a limp
//! motor gives nothing, a stuck joint holds its angle, a derated motor stays under its share,
//! a lost encoder and an IMU dropout make the controller reject its input, a frozen IMU repeats
//! itself, a saturated gyro is clipped, a payload loads the wheels.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_sim::{run, Event, EventKind, Fault, Sample, SimConfig, VecRecorder};

/// 2 s standing (thesis controller, ideal sensors), logged every step, with `events`.
fn record(events: Vec<Event>) -> Vec<Sample> {
    let cfg = SimConfig {
        duration_s: 2.0,
        log_rate_hz: 1000.0,
        event: events,
        ..SimConfig::default()
    };
    let mut rec = VecRecorder::default();
    run(cfg, &mut rec).unwrap();
    rec.samples
}

fn motor(joint: &str, fault: Fault) -> Event {
    Event {
        t_s: 1.0,
        duration_s: 0.5,
        kind: EventKind::Motor,
        joint: joint.into(),
        fault: Some(fault),
        ..Event::default()
    }
}

fn during(s: &Sample) -> bool {
    s.t_s > 1.002 && s.t_s < 1.499
}

#[test]
fn a_limp_motor_gives_no_torque_while_it_lasts() {
    // FL knee is motor 1
    let s = record(vec![motor("FL.knee", Fault::Limp)]);
    for x in s.iter().filter(|s| during(s)) {
        assert_eq!(x.joints[1].applied_nm, 0.0, "t {}", x.t_s);
        assert_eq!(x.active_events, 1);
    }
    let after = s.iter().find(|s| s.t_s > 1.6).unwrap();
    assert!(
        after.joints[1].applied_nm.abs() > 1.0,
        "the knee back: {after:?}"
    );
    assert_eq!(after.active_events, 0);
}

#[test]
fn a_stuck_joint_holds_its_angle() {
    // RR hip is motor 9; ask it to move (a pitch set point would; here the controller's own
    // torque pushes against the lock as the body sags on the other legs)
    let s = record(vec![motor("RR.hip", Fault::Stuck)]);
    let start = s.iter().find(|s| s.t_s >= 1.0).unwrap().joints[9].angle_rad;
    for x in s.iter().filter(|s| during(s)) {
        assert!(
            (x.joints[9].angle_rad - start).abs() < 0.5f64.to_radians(),
            "t {}: {} vs {start}",
            x.t_s,
            x.joints[9].angle_rad
        );
    }
}

#[test]
fn a_derated_motor_stays_within_its_share() {
    let e = Event {
        factor: 0.1,
        ..motor("FR.knee", Fault::Derate)
    };
    let s = record(vec![e]);
    // FR knee is motor 4: 10 % of 150 N m
    let mut limited = false;
    for x in s.iter().filter(|s| during(s)) {
        assert!(x.joints[4].applied_nm.abs() <= 15.0 + 1e-9, "t {}", x.t_s);
        limited |= x.joints[4].applied_nm.abs() > 14.9;
    }
    assert!(limited, "the knee never needed more than 15 N m: no test");
}

#[test]
fn a_lost_encoder_and_an_imu_dropout_are_rejected_input() {
    // 50 ms: within the 0.1 s the controller holds its joints on rejected input (longer, with
    // every torque then zero, the body falls)
    for e in [
        motor("RL.knee", Fault::EncoderLoss),
        Event {
            kind: EventKind::Imu,
            fault: Some(Fault::Dropout),
            ..motor("", Fault::Dropout)
        },
    ] {
        let e = Event {
            duration_s: 0.05,
            ..e
        };
        let s = record(vec![e.clone()]);
        for x in s.iter().filter(|s| s.t_s > 1.002 && s.t_s < 1.049) {
            assert!(x.command.status.input_rejected, "{e:?} at {}", x.t_s);
        }
        let after = s.iter().find(|s| s.t_s > 1.2).unwrap();
        assert!(
            !after.command.status.input_rejected,
            "{e:?}: still rejected"
        );
    }
}

#[test]
fn a_frozen_imu_repeats_itself_and_a_saturated_gyro_is_clipped() {
    let freeze = Event {
        kind: EventKind::Imu,
        fault: Some(Fault::Freeze),
        ..motor("", Fault::Freeze)
    };
    let s = record(vec![freeze]);
    let frozen: Vec<_> = s
        .iter()
        .filter(|s| during(s))
        .map(|s| s.sensors.imu)
        .collect();
    assert!(frozen.windows(2).all(|w| w[0] == w[1]));
    // it was moving before (the standing body sways a little)
    let before: Vec<_> = s
        .iter()
        .filter(|s| s.t_s > 0.5 && s.t_s < 0.9)
        .map(|s| s.sensors.imu)
        .collect();
    assert!(before.windows(2).any(|w| w[0] != w[1]));

    let clip = Event {
        kind: EventKind::Imu,
        fault: Some(Fault::Saturate),
        accel_limit_m_s2: 5.0,
        ..motor("", Fault::Saturate)
    };
    let s = record(vec![clip]);
    for x in s.iter().filter(|s| during(s)) {
        // gravity alone is 9.8 m/s^2 along z
        assert_eq!(x.sensors.imu.linear_acceleration_m_s2.z, 5.0, "t {}", x.t_s);
    }
}

#[test]
fn a_payload_loads_the_wheels_by_its_weight() {
    let e = Event {
        t_s: 0.5,
        kind: EventKind::Payload,
        mass_kg: 20.0,
        point_m: [0.1, 0.0, 0.05],
        ..Event::default()
    };
    let s = record(vec![e]);
    let load = |from: f64, to: f64| {
        let v: Vec<f64> = s
            .iter()
            .filter(|x| x.t_s >= from && x.t_s < to)
            .map(|x| x.contact_force_n.iter().map(|f| f.z).sum::<f64>())
            .collect();
        v.iter().sum::<f64>() / v.len() as f64
    };
    let gained = load(1.5, 2.0) - load(0.3, 0.5);
    // 20 kg x 9.81 = 196 N, once the body has settled (5 %: its remaining bounce)
    assert!(
        (gained - 196.1).abs() < 10.0,
        "the wheels gained {gained} N"
    );
}
