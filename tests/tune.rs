//! `wlv tune` on the bundled `light-robot` (a 30 kg vehicle with other legs and wheels, on an
//! ISO class D road with the robot's sensors): the gains copied from terrain 2 chatter, the
//! tuned ones hold the body within 0.5 deg without, and the file written runs them.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::{Command, Output};

fn wlv(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wlv"))
        .args(args)
        .output()
        .unwrap()
}

fn json(path: &std::path::Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// `wlv tune light-robot --variant skyhook-robust` on 2 threads into `dir` with this budget
/// and further arguments: its report.
fn tune_light_robot(dir: &std::path::Path, budget: &str, more: &[&str]) -> serde_json::Value {
    let mut args = vec!["tune", "light-robot", "--variant", "skyhook-robust"];
    args.extend(["--budget", budget, "--jobs", "2", "--quiet"]);
    args.extend(more);
    args.extend(["--out", dir.to_str().unwrap()]);
    let o = wlv(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    json(&dir.join("light-robot-tune.json"))
}

#[test]
fn tune_fixes_the_copied_gains_of_a_lighter_robot() {
    let out = tempfile::tempdir().unwrap();
    let r = tune_light_robot(out.path(), "25", &[]);
    let (initial, best) = (&r["initial"], &r["best"]);
    let f = |v: &serde_json::Value, k: &str| v[k].as_f64().unwrap();
    // the copied gains chatter: wheels leave the road, the knees sit at their peak torque
    assert!(f(initial, "liftoffs") > 100.0, "{initial}");
    assert!(f(initial, "time_at_peak_torque_s") > 1.0, "{initial}");
    // the tuned ones: level within 0.5 deg, the wheels on the ground, no motor at its peak
    assert_eq!(best["outcome"], "completed", "{best}");
    assert_eq!(best["terrain_crossed"], true, "{best}");
    assert!(f(best, "max_abs_pitch_deg") <= 0.5, "{best}");
    assert!(f(best, "max_abs_roll_deg") <= 0.5, "{best}");
    assert!(f(best, "liftoffs") <= 20.0, "{best}");
    assert!(f(best, "time_at_peak_torque_s") < 0.01, "{best}");
    assert!(f(best, "cost") < f(initial, "cost"));
    // the budget is kept: the start gains' run and three generations of eight
    assert_eq!(r["runs"].as_u64().unwrap(), 25, "{}", r["runs"]);

    // the file written runs the tuned variant to the same result
    let tuned = out.path().join("light-robot-tuned.toml");
    let run_dir = out.path().join("run");
    let o = wlv(&[
        "run",
        tuned.to_str().unwrap(),
        "--variant",
        "skyhook-robust-tuned",
        "--quiet",
        "--out",
        run_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = json(&run_dir.join("summary.json"));
    let m = &s["runs"][0]["metrics"];
    for k in ["max_abs_pitch_deg", "max_abs_roll_deg", "liftoffs"] {
        assert_eq!(m[k].as_f64(), best[k].as_f64(), "{k}: {m} vs {best}");
    }
    // and its gains are the report's, as numbers: the tuned variant is the file's last, so each
    // key's last line
    let text = std::fs::read_to_string(&tuned).unwrap();
    for p in r["params"].as_array().unwrap() {
        let key = p["key"].as_str().unwrap().rsplit('.').next().unwrap();
        let v = p["tuned"].as_f64().unwrap();
        let written: f64 = text
            .lines()
            .rev()
            .find_map(|l| l.strip_prefix(&format!("{key} = ")))
            .unwrap_or_else(|| panic!("{key} not in {text}"))
            .parse()
            .unwrap();
        // (serde_json, without its float_roundtrip feature, reads the report's value to within
        // an ulp)
        assert!(
            (written - v).abs() <= 4.0 * f64::EPSILON * v.abs(),
            "{key} = {v} in {text}"
        );
    }
}

#[test]
fn tune_rejects_what_it_cannot_tune() {
    let out = tempfile::tempdir().unwrap();
    let dir = out.path().to_str().unwrap();
    for (args, says) in [
        (vec!["--variant", "nope"], "nope"),
        (
            vec![
                "--variant",
                "skyhook-robust",
                "--param",
                "controller.skyhook.ki",
            ],
            "controller.skyhook.ki: starts at 0",
        ),
        (
            vec![
                "--variant",
                "skyhook-robust",
                "--param",
                "controller.skyhook.nothing",
            ],
            "controller.skyhook.nothing: not a number",
        ),
        (
            vec!["--variant", "skyhook-robust", "--budget", "1"],
            "--budget 1",
        ),
        (
            vec!["--variant", "skyhook-robust", "--also", "step-test"],
            "step-test: field `--variant`: no variant `skyhook-robust`",
        ),
    ] {
        let mut a = vec!["tune", "light-robot", "--quiet", "--out", dir];
        a.extend(args);
        let o = wlv(&a);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{a:?}: {err}");
        assert!(err.contains(says), "{a:?}: {err}");
    }
    assert!(
        std::fs::read_dir(out.path()).unwrap().next().is_none(),
        "something was written"
    );
}

/// With `--also`, a candidate is scored in every scenario and costs the worst of them.
#[test]
fn tune_over_several_scenarios_scores_each_and_keeps_the_worst() {
    let out = tempfile::tempdir().unwrap();
    // the same robot at twice the speed on another road
    let shown = wlv(&["scenarios", "--show", "light-robot"]);
    assert!(shown.status.success());
    let text = String::from_utf8_lossy(&shown.stdout)
        .replace("seed = 1\n", "seed = 2\n")
        .replace("[[0.3, 0.0], [0.8, 358.1]]", "[[0.3, 0.0], [0.8, 716.2]]");
    assert!(
        text.contains("seed = 2") && text.contains("716.2"),
        "{text}"
    );
    let fast = out.path().join("light-robot-fast.toml");
    std::fs::write(&fast, text).unwrap();
    let r = tune_light_robot(out.path(), "9", &["--also", fast.to_str().unwrap()]);
    assert_eq!(r["also"], serde_json::json!(["light-robot-fast"]));
    for e in [&r["initial"], &r["best"]] {
        let scores = e["scenarios"].as_array().unwrap();
        assert_eq!(scores.len(), 2, "{e}");
        assert_eq!(scores[0]["scenario"], "light-robot");
        assert_eq!(scores[1]["scenario"], "light-robot-fast");
        let costs: Vec<f64> = scores.iter().map(|s| s["cost"].as_f64().unwrap()).collect();
        // the cost is the worst scenario's; the metrics are the tuned scenario's
        assert_eq!(e["cost"].as_f64().unwrap(), costs[0].max(costs[1]), "{e}");
        assert_eq!(
            scores[0]["max_abs_pitch_deg"], e["max_abs_pitch_deg"],
            "{e}"
        );
        // the two scenarios are different runs
        assert_ne!(
            scores[0]["max_abs_pitch_deg"], scores[1]["max_abs_pitch_deg"],
            "{e}"
        );
    }
    // the tuned file is the tuned scenario's, not the other's
    let tuned = std::fs::read_to_string(out.path().join("light-robot-tuned.toml")).unwrap();
    assert!(tuned.contains("358.1") && !tuned.contains("716.2"));
}

/// A suspension given as a natural frequency and a damping ratio (the form for one's own
/// robot) is tuned in that form; asked of a scenario that gives kpz and kdz, those names are
/// refused, saying which to tune.
#[test]
fn tune_takes_the_natural_frequency_form() {
    let out = tempfile::tempdir().unwrap();
    let file = out.path().join("sky-f.toml");
    std::fs::write(
        &file,
        "description = \"a light robot's skyhook by its natural frequency\"\n\
         duration_s = 3.0\n\
         [plant]\nbody_mass_kg = 30.0\n\
         [setpoint]\nwheel_speed_deg_s = [[0.3, 0.0], [0.8, 358.1]]\n\
         [[variant]]\nname = \"sky\"\ncontroller.mode = \"skyhook\"\n\
         controller.skyhook = { natural_frequency_hz = 3.0, damping_ratio = 0.7 }\n",
    )
    .unwrap();
    let dir = out.path().to_str().unwrap();
    let o = wlv(&[
        "tune",
        file.to_str().unwrap(),
        "--variant",
        "sky",
        "--budget",
        "9",
        "--jobs",
        "2",
        "--quiet",
        "--out",
        dir,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = json(&out.path().join("sky-f-tune.json"));
    let keys: Vec<&str> = r["params"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| p["key"].as_str().unwrap())
        .collect();
    assert!(
        keys.contains(&"controller.skyhook.natural_frequency_hz"),
        "{keys:?}"
    );
    assert!(
        keys.contains(&"controller.skyhook.damping_ratio"),
        "{keys:?}"
    );
    assert!(!keys.contains(&"controller.skyhook.kpz"), "{keys:?}");
    assert_eq!(r["runs"].as_u64().unwrap(), 9, "{}", r["runs"]);
    // every candidate ran: none was rejected as written beside its frequency
    assert_eq!(r["best"]["outcome"], "completed", "{}", r["best"]);
    let o = wlv(&[
        "tune",
        "light-robot",
        "--variant",
        "skyhook-robust",
        "--param",
        "controller.skyhook.natural_frequency_hz",
        "--quiet",
        "--out",
        dir,
    ]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        String::from_utf8_lossy(&o.stderr).contains("as kpz and kdz"),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
}
