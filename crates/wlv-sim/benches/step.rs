//! One control period of the plant and the robot's software (its physics substeps included),
//! on flat ground and on terrain 2, driving at 1.0 m/s under `skyhook-robust`, after a second of
//! warm-up; and simulations batched over 1 and 2 threads. No logging: what `wlv run` adds on
//! top is `wlv bench`'s.

use criterion::{criterion_group, criterion_main, Criterion};
use wlv_sim::profile::{driving, long_terrain_2};
use wlv_sim::{Simulation, Terrain};

fn step(c: &mut Criterion) {
    for (name, terrain) in [("flat", Terrain::Flat {}), ("terrain-2", long_terrain_2())] {
        let cfg = driving(terrain);
        let every = cfg.control_every();
        let Ok(mut sim) = Simulation::new(cfg) else {
            return;
        };
        // a second of warm-up: standing, then driving
        for _ in 0..1000 * every {
            sim.step();
        }
        c.bench_function(&format!("control period ({name})"), |b| {
            b.iter(|| {
                for _ in 0..every {
                    sim.step();
                }
            })
        });
    }
}

/// Simulations stepped side by side, one a thread, 1,000 control periods each an iteration: the
/// cost of an environment step batched over threads, and how it scales from 1 to 2 (on flat
/// ground, so that no run leaves its terrain).
fn batched(c: &mut Criterion) {
    const PERIODS: u64 = 1000;
    let mut group = c.benchmark_group("batched control periods (flat)");
    for threads in [1usize, 2] {
        let cfg = driving(Terrain::Flat {});
        let every = cfg.control_every();
        let mut sims: Vec<Simulation> = (0..threads)
            .filter_map(|_| Simulation::new(cfg.clone()).ok())
            .collect();
        for sim in &mut sims {
            for _ in 0..1000 * every {
                sim.step();
            }
        }
        group.throughput(criterion::Throughput::Elements(PERIODS * threads as u64));
        group.bench_function(format!("{threads} thread(s)"), |b| {
            b.iter(|| {
                std::thread::scope(|scope| {
                    for sim in &mut sims {
                        scope.spawn(move || {
                            for _ in 0..PERIODS * every {
                                sim.step();
                            }
                        });
                    }
                });
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // a second of warm-up and two of measurement: at 15-25 us a period, at most 200,000
    // periods, 200 m at 1.0 m/s; the waves last 200 m
    config = Criterion::default()
        .sample_size(20)
        .warm_up_time(std::time::Duration::from_secs(1))
        .measurement_time(std::time::Duration::from_secs(2));
    targets = step, batched
}
criterion_main!(benches);
