//! The sensor model: latency delays readings by exactly its length, noise has its stated
//! spread, bias its offset, and the default is ideal.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use wlv_ctrl::{Mode, Params};
use wlv_sim::{run, SensorModel, SimConfig, VecRecorder};

fn record(sensors: SensorModel) -> VecRecorder {
    let cfg = SimConfig {
        controller: Params {
            mode: Mode::Attitude,
            ..Params::default()
        },
        sensors,
        duration_s: 1.5,
        log_rate_hz: 1000.0,
        ..SimConfig::default()
    };
    let mut rec = VecRecorder::default();
    run(cfg, &mut rec).unwrap();
    rec
}

/// A sample at step k carries the reading taken before step k's physics (k - 1), so with
/// latency L (in steps) the controller sees the truth of step k - 1 - L.
#[test]
fn latency_delays_readings_by_its_length() {
    for (latency_s, lag) in [(0.0, 1), (0.01, 11)] {
        let rec = record(SensorModel {
            latency_s,
            ..SensorModel::default()
        });
        let s = &rec.samples;
        for k in 100..s.len() {
            let truth = s[k - lag].joints[3].angle_rad as f32; // FR hip
            assert_eq!(
                s[k].sensors.legs[1].hip_rad, truth,
                "latency {latency_s}, k {k}"
            );
        }
    }
}

/// Noise has the asked standard deviation and bias the asked mean (within sampling error).
#[test]
fn noise_and_bias_have_their_stated_size() {
    let rec = record(SensorModel {
        seed: 42,
        attitude_noise_deg: 0.2,
        attitude_bias_deg: [0.5, -0.3, 0.0],
        encoder_noise_deg: 0.1,
        ..SensorModel::default()
    });
    let s = &rec.samples;
    let (mut roll, mut pitch, mut knee) = (Vec::new(), Vec::new(), Vec::new());
    for k in 1..s.len() {
        let (now, then) = (&s[k].sensors, &s[k - 1]);
        roll.push(
            f64::from(now.imu.attitude.roll_rad).to_degrees() - then.attitude.roll_rad.to_degrees(),
        );
        pitch.push(
            f64::from(now.imu.attitude.pitch_rad).to_degrees()
                - then.attitude.pitch_rad.to_degrees(),
        );
        knee.push((f64::from(now.legs[2].knee_rad) - then.joints[7].angle_rad).to_degrees());
    }
    let stats = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        let sd = (v.iter().map(|x| (x - m).powi(2)).sum::<f64>() / v.len() as f64).sqrt();
        (m, sd)
    };
    // 1500 samples: the mean is good to 0.2/sqrt(1500) = 0.005 deg, the SD to ~2 %
    let (m, sd) = stats(&roll);
    assert!(
        (m - 0.5).abs() < 0.02 && (sd - 0.2).abs() < 0.02,
        "roll {m} {sd}"
    );
    let (m, sd) = stats(&pitch);
    assert!(
        (m + 0.3).abs() < 0.02 && (sd - 0.2).abs() < 0.02,
        "pitch {m} {sd}"
    );
    let (m, sd) = stats(&knee);
    assert!(m.abs() < 0.01 && (sd - 0.1).abs() < 0.01, "knee {m} {sd}");
}

/// The same seed gives the same noise; the default model adds none.
#[test]
fn noise_is_seeded_and_off_by_default() {
    let noisy = |seed| SensorModel {
        seed,
        gyro_noise_deg_s: 1.0,
        ..SensorModel::default()
    };
    let (a, b, c) = (record(noisy(1)), record(noisy(1)), record(noisy(2)));
    assert_eq!(a.samples, b.samples);
    assert_ne!(a.samples, c.samples);
    let ideal = record(SensorModel::default());
    for k in 1..ideal.samples.len() {
        let (now, then) = (&ideal.samples[k].sensors, &ideal.samples[k - 1]);
        assert_eq!(now.legs[0].knee_rad, then.joints[1].angle_rad as f32);
    }
}

/// Bad figures name the field.
#[test]
fn bad_sensor_models_name_the_field() {
    let e = SensorModel {
        encoder_noise_deg: -1.0,
        ..SensorModel::default()
    }
    .validate()
    .expect_err("rejected");
    assert!(e.to_string().contains("sensors.encoder_noise_deg"), "{e}");
}

/// The on-board vertical estimator (accelerometer and legs) against the body's true heave:
/// on flat ground, where legs and accelerometer agree, a 60 mm rise of the stand height in
/// 0.2 s is followed in height and speed. This checks the simulated accelerometer (frame,
/// sign, gravity) and the controller's use of it, in the closed loop.
#[test]
fn the_inertial_estimator_follows_the_true_heave() {
    use wlv_ctrl::{VerticalEstimator, VerticalSource};
    use wlv_sim::{SetpointSchedule, Signal};
    let cfg = SimConfig {
        controller: Params {
            mode: Mode::GroundRelative,
            estimator: VerticalEstimator {
                source: VerticalSource::Inertial,
                ..VerticalEstimator::default()
            },
            ..Params::default()
        },
        setpoint: SetpointSchedule {
            height_m: Signal(vec![[0.5, 0.335], [0.7, 0.395]]),
            ..SetpointSchedule::default()
        },
        duration_s: 2.0,
        log_rate_hz: 1000.0,
        ..SimConfig::default()
    };
    let mut rec = VecRecorder::default();
    run(cfg, &mut rec).unwrap();
    let (mut worst_v, mut peak_v, mut worst_h, mut rise) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    let z0 = rec.samples[400].position_m.z;
    for s in &rec.samples[400..] {
        let d = &s.diagnostics;
        // the estimate is the height above the ground (z = 0 here) of the centre of mass
        worst_h = worst_h.max((f64::from(d.world_height_estimate_m) - s.position_m.z).abs());
        worst_v =
            worst_v.max((f64::from(d.vertical_velocity_estimate_m_s) - s.velocity_m_s.z).abs());
        peak_v = peak_v.max(s.velocity_m_s.z.abs());
        rise = rise.max(s.position_m.z - z0);
    }
    assert!(rise > 0.05, "the body rose only {rise} m");
    assert!(worst_h < 2e-3, "height off by {worst_h} m");
    assert!(
        worst_v < 0.05 * peak_v,
        "speed off by {worst_v} m/s of {peak_v}"
    );
}

/// An accelerometer bias offsets the reading by exactly the bias; the thesis's modes do not read
/// the accelerometer, so the run is otherwise the same.
#[test]
fn accelerometer_bias_offsets_the_reading() {
    let ideal = record(SensorModel::default());
    let biased = record(SensorModel {
        accel_bias_m_s2: [0.2, -0.1, 0.3],
        ..SensorModel::default()
    });
    let mut at_rest = 0.0;
    for (a, b) in ideal.samples.iter().zip(&biased.samples).skip(1) {
        let (fa, fb) = (
            a.sensors.imu.linear_acceleration_m_s2,
            b.sensors.imu.linear_acceleration_m_s2,
        );
        for (d, want) in [(fb.x - fa.x, 0.2), (fb.y - fa.y, -0.1), (fb.z - fa.z, 0.3)] {
            assert!((f64::from(d) - want).abs() < 1e-5, "{d} vs {want}");
        }
        at_rest = f64::from(fa.z);
    }
    // standing still at the end: the accelerometer reads one g up
    assert!((at_rest - 9.80665).abs() < 0.05, "{at_rest}");
}

/// With quantised encoders the joints' speeds are the quantised angles' differences over a
/// control period: whole multiples of one count per period, and on average the true speed
/// (here a pitch step makes the joints move).
#[test]
fn quantised_encoders_give_speeds_by_differences() {
    let q_deg = 0.022;
    let cfg = SimConfig {
        controller: Params {
            mode: Mode::Attitude,
            ..Params::default()
        },
        sensors: SensorModel {
            encoder_resolution_deg: q_deg,
            ..SensorModel::default()
        },
        setpoint: wlv_sim::SetpointSchedule {
            pitch_deg: wlv_sim::Signal(vec![[0.0, 0.0], [0.5, 0.0], [1.0, 8.0]]),
            ..wlv_sim::SetpointSchedule::default()
        },
        duration_s: 1.5,
        log_rate_hz: 1000.0,
        ..SimConfig::default()
    };
    let mut rec = VecRecorder::default();
    run(cfg, &mut rec).unwrap();
    let step = q_deg.to_radians() / 0.001;
    // the FL hip and knee (joints 0 and 1)
    for joint in [0, 1] {
        let (mut measured, mut truth) = (0.0, 0.0);
        for s in rec.samples.iter().skip(5) {
            let l = &s.sensors.legs[0];
            let v = f64::from(if joint == 0 {
                l.hip_rad_s
            } else {
                l.knee_rad_s
            });
            let counts = v / step;
            assert!(
                (counts - counts.round()).abs() < 1e-3,
                "joint {joint}: {v} rad/s is {counts} counts"
            );
            if s.t_s > 0.5 && s.t_s < 1.0 {
                measured += v;
                truth += s.joints[joint].speed_rad_s;
            }
        }
        // the differences sum to the angle moved: their mean is the true mean speed
        assert!(truth.abs() > 10.0, "joint {joint} hardly moved: {truth}");
        assert!(
            (measured - truth).abs() < 0.05 * truth.abs(),
            "joint {joint}: {measured} vs {truth}"
        );
    }
}

/// Without an encoder resolution the joints' speeds are the plant's, not differences (a
/// sample's reading was taken before its step: the previous sample's truth).
#[test]
fn ideal_encoders_read_the_true_joint_speeds() {
    let rec = record(SensorModel::default());
    let mut moving = 0;
    for w in rec.samples.windows(2).skip(5) {
        let (before, s) = (&w[0], &w[1]);
        for (l, leg) in s.sensors.legs.iter().enumerate() {
            for (j, v) in [leg.hip_rad_s, leg.knee_rad_s].into_iter().enumerate() {
                let truth = before.joints[3 * l + j].speed_rad_s as f32;
                assert_eq!(v, truth, "t {} leg {l} joint {j}", s.t_s);
                moving += usize::from(truth.abs() > 1e-3);
            }
        }
    }
    assert!(moving > 100, "the joints hardly moved: {moving}");
}

/// A chip's counts, range and output rate: an accelerometer at 100 Hz (a BMI088's reset
/// configuration) holds each reading for ten 1 kHz control periods, each a whole number of
/// its 1.8 mm/s^2 counts; a gyro of a 0.0005 deg/s range and 0.0001 deg/s counts (tiny, so
/// that a standing body's rates, up to 0.0016 deg/s, pass it) reads them cut to its range, in
/// whole counts. Off (the default), the readings change every period.
#[test]
fn the_imu_reads_in_its_chips_counts_range_and_rate() {
    let rec = record(SensorModel {
        accel_resolution_m_s2: 0.0018,
        accel_rate_hz: 100.0,
        gyro_resolution_deg_s: 0.0001,
        gyro_range_deg_s: 0.0005,
        ..SensorModel::default()
    });
    let s = &rec.samples;
    let accel: Vec<[f32; 3]> = s
        .iter()
        .map(|x| {
            let a = x.sensors.imu.linear_acceleration_m_s2;
            [a.x, a.y, a.z]
        })
        .collect();
    let changes: Vec<usize> = (1..accel.len())
        .filter(|&k| accel[k] != accel[k - 1])
        .collect();
    assert!(
        changes.len() > 20,
        "the reading hardly changed: {}",
        changes.len()
    );
    for w in changes.windows(2) {
        assert!(w[1] - w[0] >= 10, "changed at {} and {}", w[0], w[1]);
    }
    // (from the first control step: the start's sample is before any reading)
    for a in &accel[1..] {
        for c in a {
            let counts = f64::from(*c) / 0.0018;
            assert!((counts - counts.round()).abs() < 1e-3, "{c}");
        }
    }
    let (range, count) = (0.0005f64.to_radians(), 0.0001f64.to_radians());
    let mut cut = 0;
    for x in &s[1..] {
        let w = x.sensors.imu.angular_velocity_rad_s;
        for c in [w.x, w.y, w.z] {
            let c = f64::from(c);
            assert!(c.abs() <= range * (1.0 + 1e-6), "{c} beyond the range");
            let counts = c / count;
            assert!((counts - counts.round()).abs() < 1e-3, "{c}");
        }
        let truth = x.angular_velocity_rad_s;
        cut += usize::from(truth.x.abs().max(truth.y.abs()) > range + count);
    }
    let most = s
        .iter()
        .map(|x| x.angular_velocity_rad_s.abs().max())
        .fold(0.0, f64::max);
    assert!(
        cut > 0,
        "no rate beyond the range (at most {most}): the test did not test it"
    );
    // ideal: a fresh reading each period
    let ideal = record(SensorModel::default());
    let a = |k: usize| ideal.samples[k].sensors.imu.linear_acceleration_m_s2;
    let fresh = (1..ideal.samples.len())
        .filter(|&k| a(k) != a(k - 1))
        .count();
    assert!(fresh > ideal.samples.len() / 2, "{fresh}");
}
