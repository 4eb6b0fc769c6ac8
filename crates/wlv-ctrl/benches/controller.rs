//! One full controller step (four legs, `attitude` mode), f32 and f64.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wlv_ctrl::{sensors_at_rest, Controller, Params, Setpoint};
use wlv_kin::{Attitude, Posture, Real};

fn bench_step<T: Real>(c: &mut Criterion, name: &str) {
    let params = Params::<T>::default();
    let f = T::from_f64;
    let q = params
        .geometry
        .joint_angles_for(Posture {
            roll_rad: f(0.01),
            pitch_rad: f(0.03),
            stand_height_m: f(0.32),
        })
        .unwrap_or_default();
    let mut sensors = sensors_at_rest(&q, Attitude::new(f(0.01), f(0.03), f(0.0)), f(0.001));
    for l in sensors.legs.iter_mut() {
        l.hip_rad_s = f(0.1);
        l.knee_rad_s = f(-0.2);
        l.wheel_rad_s = f(1.7);
    }
    let mut setpoint = Setpoint::standing(f(0.335));
    setpoint.wheel_speed_rad_s = f(1.745);
    let Ok(mut controller) = Controller::new(params) else {
        return;
    };
    c.bench_function(name, |b| {
        b.iter(|| controller.step(black_box(&sensors), black_box(&setpoint)))
    });
}

fn benches(c: &mut Criterion) {
    bench_step::<f32>(c, "controller_step_attitude_f32");
    bench_step::<f64>(c, "controller_step_attitude_f64");
}

criterion_group!(controller, benches);
criterion_main!(controller);
