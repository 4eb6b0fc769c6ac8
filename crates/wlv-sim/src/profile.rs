//! The runs that `cargo bench -p wlv-sim` and `docs/benchmarks.md`'s profile time: the thesis
//! vehicle under `skyhook-robust` driving at 1.0 m/s, on flat ground or on a long terrain 2.

use crate::{Signal, SimConfig, Terrain};

/// The bundled `skyhook-robust` (kpz 30000, kdz 2000, the inertial estimator, the world height
/// 0.435 m) driving at 573 deg/s (1.0 m/s) from 0.7 s on `terrain`, for 200 s.
pub fn driving(terrain: Terrain) -> SimConfig {
    let mut c = SimConfig {
        terrain,
        duration_s: 200.0,
        ..SimConfig::default()
    };
    c.controller.mode = wlv_ctrl::Mode::Skyhook;
    c.controller.skyhook.kpz = 30000.0;
    c.controller.skyhook.kdz = 2000.0;
    c.controller.estimator.source = wlv_ctrl::VerticalSource::Inertial;
    c.setpoint.height_reference = wlv_ctrl::HeightReference::World;
    c.setpoint.height_m = Signal::constant(0.435);
    c.setpoint.wheel_speed_deg_s = Signal(vec![[0.2, 0.0], [0.7, 573.0]]);
    c
}

/// Terrain 2's waves (0.4 m, 80 mm peak to peak) for 500 periods: 200 m from 0.8 m on.
pub fn long_terrain_2() -> Terrain {
    Terrain::Sinewave {
        wavelength_m: 0.4,
        amplitude_m: 0.04,
        periods: 500,
        start_x_m: 0.8,
        left_lead_periods: 0.0,
    }
}
