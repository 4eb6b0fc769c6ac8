//! A run for a profiler: `skyhook-robust` at 1.0 m/s on terrain 2's waves for N control periods
//! (default 5,000) after a second of warm-up, the steps in `control_period` (out of line, so
//! that callgrind's `--toggle-collect` can count them alone). docs/benchmarks.md's profile by
//! stage comes from it:
//!
//! ```text
//! cargo build --release -p wlv-sim --example profile_step
//! valgrind --tool=callgrind --toggle-collect='*control_period*' \
//!     target/release/examples/profile_step 5000
//! ```

use wlv_sim::profile::{driving, long_terrain_2};
use wlv_sim::Simulation;

/// One control period: its physics steps, the software's step among them.
#[inline(never)]
fn control_period(sim: &mut Simulation, every: u64) -> bool {
    (0..every).all(|_| sim.step())
}

fn main() {
    let periods: u64 = std::env::args()
        .nth(1)
        .and_then(|a| a.parse().ok())
        .unwrap_or(5000);
    let cfg = driving(long_terrain_2());
    let every = cfg.control_every();
    let mut sim = match Simulation::new(cfg) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("profile_step: {e}");
            std::process::exit(2);
        }
    };
    for _ in 0..1000 * every {
        sim.step();
    }
    for _ in 0..periods {
        if !control_period(&mut sim, every) {
            eprintln!("profile_step: the state is no longer finite");
            std::process::exit(1);
        }
    }
    let s = sim.sample();
    println!("{periods} periods; at x = {:.2} m", s.position_m.x);
}
