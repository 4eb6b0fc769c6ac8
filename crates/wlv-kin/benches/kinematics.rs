//! Leg vectors + inverse kinematics for all four legs, in f32 and f64.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use wlv_kin::{Posture, Real, VehicleGeometry};

fn bench_posture<T: Real>(c: &mut Criterion, name: &str) {
    let g = VehicleGeometry::<T>::default();
    let p = Posture {
        roll_rad: T::from_f64(0.05),
        pitch_rad: T::from_f64(0.12),
        stand_height_m: T::from_f64(0.33),
    };
    c.bench_function(name, |b| b.iter(|| g.joint_angles_for(black_box(p))));
}

fn benches(c: &mut Criterion) {
    bench_posture::<f32>(c, "leg_vectors_and_ik_4_legs_f32");
    bench_posture::<f64>(c, "leg_vectors_and_ik_4_legs_f64");
}

criterion_group!(kinematics, benches);
criterion_main!(kinematics);
