//! The report's text, its notes, and the timing-free results.json.

use super::{Check, Experiment};
use std::fmt::Write as _;

pub(super) fn notes(id: &str) -> Vec<String> {
    let n: &[&str] = match id {
        "pitch-test" => &["`position` mode: each joint follows the IK angle of the set posture through a stiff PID servo (2000 N m/rad, 50 N m s/rad, 20000 N m/(rad s)); the thesis's Simscape joints were driven by motion, i.e. exactly. The integral removes the 1 deg sag a PD alone leaves under the legs' load (before it was added the pitch test missed Table 5-2 by 1 deg). The short spikes at the ramp's corners are the servo's acceleration lag."],
        "roll-test" => &["Two findings. (1) The thesis's leg-vector method drops the sideways component a planar leg cannot produce; that also lowers the roll actually reached to atan(sin r): 9.85 deg of 10, a 0.15 deg error in the hold, measured here before wlv-kin was changed to place the wheel where the leg's plane meets the nominal point's horizontal (see ARCHITECTURE.md); the hold error is now 0.01 deg. (2) After each corner of the ramp the body sways sideways at about 6 Hz, lightly damped, for about a second. With ball wheels (wlv before 0.2) the sway was larger: a ball's contact lies under its centre, so it cambers freely as the body rolls. The default tyre carries its load at its lower edge when cambered (the camber moment of its 60 mm width): after the last corner the sway falls from 3.0 to 2.0 mm peak to peak and the roll error 0.3 s after the corners from 0.11 to 0.09 deg, while the hold error at 10 deg rises from 0.03 to 0.07 deg (the tyres' camber moment against the position servos). Raising the joint servo's damping makes the sway worse (kd 50/100/150: 0.25/0.32/0.45 deg including the corners, measured with balls), so it is the wheels, not the servo; the target is read once that transient has passed."],
        "drop-test" => &["Overshoot is how far the stand height dips below its settled value after the impact. Critical damping of one leg's vertical mode is 2 sqrt(kPZ m) = 560 N s/m (15.6 kg a leg), so Table 5-3's kDZ = 1500 is overdamped and has no overshoot left to lose; the kDZ order is therefore shown with 150, 300 and 500 N s/m. The large knee torques of the stiffer dampers are the impact of a 50 mm drop (1 m/s) on a 1500 N s/m damper.", "The sag is measured from the stand height (centre of mass above the mean of the wheel centres) once settled. The springs carry the body and the thighs and calves, not the wheels: 62.4 kg. Our kPZ 5000 N/m is Table 5-3's; the thesis's 0.1905 m sag came from a softer spring in its Fig 5-10 study."],
        "accel-test" => &["The wheels ramp from 0 to 360 deg/s between 1 s and 2.5 s. Lag: the largest excess of the wheel centres' speed over the body's; oscillation: the rms difference after the ramp."],
        "terrain-1" => &["The thesis does not give its obstacles; ours are 30 seeded raised-cosine bumps 10 to 40 mm high and 0.12 to 0.25 m in radius over 2 m, crossed at 100 deg/s with `vmc-ik` (Table 5-3's gains). Torques are what the controller asked, before the motor limits."],
        "step-test" => &["With Table 6-1's IK compensation gain the pitch ends further from 10 deg than with VMC alone: the compensation pulls each leg toward its IK angles, which lifts the body (height error 30 -> 20 mm) but not evenly, because a front leg (knee backward) and a rear leg (knee forward) turn the same joint-angle error into different vertical forces. A sweep of the gain (0, 2, 5, 10, 20, 40 N m/deg: pitch 10.12, 10.19, 10.22, 10.20, 10.14, 10.09 deg) shows the error peaks near 5 and falls below VMC's only at 40 N m/deg, where the legs are nearly position-controlled (the knees then need 44 N m). The `vmc-ik-tuned` variant uses 40.", "An independent model's note (docs/vehicle.md): under a symmetric load the VMC springs sag all four legs alike, so the body sinks rather than tilts, and a VMC-only leg reaches the commanded 10 deg pitch almost exactly in our physics: the pitch is set by the leg vectors' geometry, and the springs' sag is nearly the same at front and rear. The thesis's 9 deg for VMC alone is not reproduced; the most likely cause is something its model had and does not describe (e.g. joint friction or a different load distribution)."],
        "terrain-2" => &["With the thesis's gains (Table 6-1: P 8, I 10, D 10, D filtered at 4 Hz) the pitch loop misses 0.5 deg (an independent model of this vehicle also saw about 0.6 deg, docs/vehicle.md). A `wlv sweep` over the pitch PID (kp 8..32, ki 10..40, kd 5..20) showed max |pitch| falling steadily with kp and kd, with no instability in that range and no torque increase (knee peaks 39-41 N m); the tuned variant uses P 16, I 10, D 20 on pitch and roll, well inside the range that was stable.", "The surge: at 100 deg/s the body's speed swings from -0.13 to +0.57 m/s over each period (set point 0.17) and the front hips reach 78 N m. It is the road's geometry, not the contact model: the sine's troughs curve with a radius of 0.101 m, the wheel's radius is 0.100 m, so a wheel turning at a constant speed moves its centre at (rho - r) / rho of its rolling speed through a trough (almost nothing: it pivots through the trough while the contact's direction swings) and at (rho + r) / rho over a crest (twice); the front and rear wheels are 1.56 wavelengths apart, so they push and pull the body through the legs' forward springs. Measured with the log at 1 kHz: the same -0.13..+0.57 m/s and 78 N m with ball wheels or tyres and with the contact at 50, 100 or 300 Hz; a stiffer wheel speed loop (kp 40, ki 200) narrows it to -0.09..+0.49 m/s, a softer one (2, 10) widens it to -0.17..+0.73; stiffer forward springs (kpx 10000, kdx 1000) narrow it (-0.11..+0.53) but raise the hip peak to 90 N m, softer ones (1000, 200) the reverse (-0.18..+0.65, 71 N m). The hip load is not a one-sample spike: its 99.9th percentile is 75 N m."],
        "terrain-3" => &["The height loop holds the centre of mass's world height (`height_reference = \"world\"`, from the IMU's vertical velocity, as the thesis's 6.6); holding the stand height instead lets the body follow the mean terrain. Wheels leave the ground for short moments even with control (as an independent model found, docs/vehicle.md); the lift-offs are counted from the contact force and logged as events. The tuned roll gains (P 16, I 10, D 20) came from a sweep of roll kp 8..32 and kd 10..30: roll fell with both; knee peaks rise to the 150 N m limit at the highest gains, so the middle of the range was taken."],
        _ => &[],
    };
    n.iter().map(|s| (*s).to_string()).collect()
}

fn fmt_value(c: &Check) -> String {
    let v = if c.value.abs() >= 100.0 {
        format!("{:.1}", c.value)
    } else {
        format!("{:.3}", c.value)
    };
    format!("{v} {}", c.unit)
}

/// Removes the wall-clock fields (`wall_time_s`, `real_time_factor`) everywhere in `v`.
pub(super) fn strip_timings(v: &mut serde_json::Value) {
    match v {
        serde_json::Value::Object(m) => {
            m.remove("wall_time_s");
            m.remove("real_time_factor");
            m.values_mut().for_each(strip_timings);
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(strip_timings),
        _ => {}
    }
}

pub(super) fn render(
    experiments: &[Experiment],
    motors: &[Check],
    wall: f64,
    jobs: usize,
) -> String {
    let mut s = String::new();
    write_overview(&mut s, experiments, motors, wall, jobs);
    for e in experiments {
        write_experiment(&mut s, e);
    }
    let _ = writeln!(s, "\n## Motor limits, over every run\n\n| measured | ours | target | | |\n|---|---|---|---|---|");
    for c in motors {
        write_check_row(&mut s, c);
    }
    s
}

/// The report's heading, the targets met and missed, and the table of experiments.
fn write_overview(
    s: &mut String,
    experiments: &[Experiment],
    motors: &[Check],
    wall: f64,
    jobs: usize,
) {
    let _ = writeln!(s, "# Reproduction of the thesis's experiments\n");
    let _ = writeln!(s, "Generated by `cargo run --release -p wlv-cli -- reproduce` (wlv {}; {wall:.0} s on {jobs} threads). Every number below comes from the bundled scenarios in `scenarios/`; rerun the command to regenerate this page and its plots. `results.json` has the same numbers for tools.\n", env!("CARGO_PKG_VERSION"));
    let (mut pass, mut missed) = (0, 0);
    for c in experiments
        .iter()
        .flat_map(|e| e.checks.iter())
        .chain(motors)
    {
        match c.pass {
            Some(true) => pass += 1,
            Some(false) => missed += 1,
            None => {}
        }
    }
    let _ = writeln!(s, "**{pass} targets met, {missed} missed.** Targets missed with the thesis's own gains are kept as they are and shown beside the tuned gains that meet them; no target was loosened.\n");
    let _ = writeln!(
        s,
        "| experiment | thesis | claim | verdict |\n|---|---|---|---|"
    );
    for e in experiments {
        let missed: Vec<&Check> = e.checks.iter().filter(|c| c.pass == Some(false)).collect();
        let verdict = if missed.is_empty() {
            "reproduced".to_string()
        } else {
            format!("{} target(s) missed", missed.len())
        };
        let _ = writeln!(
            s,
            "| [{}](#{}) | {} | {} | {verdict} |",
            e.id, e.id, e.thesis_ref, e.claim
        );
    }
}

/// One experiment's section: its plot, its checks, the variants that read ground truth, its
/// notes.
fn write_experiment(s: &mut String, e: &Experiment) {
    let _ = writeln!(
        s,
        "\n## {}\n\nThesis {}: {}.\n\n![{}]({})\n",
        e.id, e.thesis_ref, e.claim, e.id, e.plot
    );
    let _ = writeln!(
        s,
        "| measured | ours | target | thesis | |\n|---|---|---|---|---|"
    );
    for c in &e.checks {
        write_check_row(s, c);
    }
    let truth: Vec<&str> = e
        .runs
        .iter()
        .filter(|r| r.uses_ground_truth)
        .map(|r| r.variant.as_str())
        .collect();
    if !truth.is_empty() {
        let _ = writeln!(
            s,
            "\nGround truth: {} read the body's world height or vertical speed from the \
             simulation (as if from an external estimator: motion capture, visual-inertial \
             odometry); a robot without one gets what the on-board estimator gives.",
            truth
                .iter()
                .map(|v| format!("`{v}`"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    for n in &e.notes {
        let _ = writeln!(s, "\n{n}");
    }
}

/// A check's row of a table: name, value, target, the thesis's figure, pass or missed.
fn write_check_row(s: &mut String, c: &Check) {
    let mark = match c.pass {
        Some(true) => "pass",
        Some(false) => "**MISSED**",
        None => "",
    };
    let _ = writeln!(
        s,
        "| {} | {} | {} | {} | {mark} |",
        c.name,
        fmt_value(c),
        c.target,
        c.thesis
    );
}
