//! The tyre against rapier's exact round cylinder of the same width and crown, on terrain 3
//! without attitude control (where the wheels' camber matters most: the body rolls +-7 deg).
//!
//! The tyre is a ball's contact with its force moved to the tread's centre of pressure; the
//! round cylinder is the real shape in rapier's collision detection, at half the speed. They
//! agree on the roll within 3 %, and both differ from the ball, which cambers freely.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use wlv_cli::experiment::run::{run_variant, RunOptions};
use wlv_cli::scenario;

fn max_roll(model: &str, crown_m: f64) -> (f64, f64) {
    let sets = [
        format!("plant.wheel.model={model}"),
        format!("plant.wheel.crown_radius_m={crown_m}"),
    ];
    let s = scenario::load(Path::new("terrain-3"), &sets, Some("ground-relative")).unwrap();
    let out = run_variant(&s, &s.runs[0], &RunOptions::default()).unwrap();
    assert_eq!(out.result.outcome, "completed");
    let m = out.result.metrics;
    println!(
        "{model} crown {crown_m}: max |roll| {:.3} deg, knee peak {:.1} / p99.9 {:.1} N m",
        m.max_abs_roll_deg, m.peak_knee_torque_nm, m.p999_knee_torque_nm
    );
    (m.max_abs_roll_deg, m.p999_knee_torque_nm)
}

#[test]
fn the_tyre_rolls_like_the_round_cylinder_on_terrain_3() {
    let (ball, _) = max_roll("ball", 0.005);
    for crown in [0.002, 0.01] {
        let (tyre, _) = max_roll("tyre", crown);
        let (cylinder, _) = max_roll("cylinder", crown);
        assert!(
            (tyre - cylinder).abs() < 0.03 * cylinder,
            "crown {crown}: tyre {tyre} vs cylinder {cylinder}"
        );
        // the width is what moves it: the ball rolls more than either
        assert!(ball > cylinder + 0.5, "ball {ball} vs cylinder {cylinder}");
    }
}
