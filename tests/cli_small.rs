//! The small conveniences: `scenarios --show`, `check --print-resolved`, repeated `--variant`.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};

#[test]
fn scenarios_show_prints_the_bundled_file() {
    let o = wlv(&["scenarios", "--show", "terrain-3"]);
    assert!(o.status.success(), "{}", text(&o));
    let shown = String::from_utf8(o.stdout).unwrap();
    let file = std::fs::read_to_string("../../scenarios/terrain-3.toml").unwrap();
    assert_eq!(shown, file);
    let o = wlv(&["scenarios", "--show", "terrain-9"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o).contains("terrain-3"), "{}", text(&o));
}

#[test]
fn check_prints_the_resolved_configuration_of_each_variant() {
    let o = wlv(&[
        "check",
        "step-test",
        "--print-resolved",
        "--set",
        "controller.vmc.kpz=6123",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8(o.stdout).unwrap();
    for v in ["vmc", "vmc-ik", "vmc-ik-tuned", "attitude"] {
        assert!(out.contains(&format!("# variant `{v}`")), "{out}");
    }
    // the set value in every variant, and the file's own fields
    assert_eq!(out.matches("kpz = 6123.0").count(), 4, "{out}");
    assert_eq!(out.matches("duration_s = 15.0").count(), 4);
}

#[test]
fn run_takes_several_variants() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let o = wlv(&[
        "run",
        "terrain-2",
        "--variant",
        "skyhook-robust",
        "--variant",
        "attitude",
        "--set",
        "duration_s=0.3",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let names: Vec<&str> = s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["variant"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["skyhook-robust", "attitude"]);
    assert!(out.join("overlay.png").exists());
}

/// A run whose controller reads what the simulation fills from ground truth (the IMU's
/// velocity, for a world height or the skyhook legs) says so in summary.json.
#[test]
fn runs_that_read_ground_truth_are_flagged() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("gt");
    let o = wlv(&[
        "run",
        "terrain-3",
        "--set",
        "duration_s=0.2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let s: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let flags: Vec<(String, bool)> = s["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| {
            (
                r["variant"].as_str().unwrap().to_string(),
                r["uses_ground_truth"].as_bool().unwrap(),
            )
        })
        .collect();
    let want = [
        ("ground-relative", false), // holds the height above the wheels
        ("attitude", true),         // a world height from the IMU's true velocity
        ("attitude-tuned", true),
        ("attitude-tuned-onboard", false), // its world height estimated on board
        ("skyhook", false),                // the on-board estimator
        ("skyhook-robust", false),
    ];
    assert_eq!(flags.len(), want.len(), "{flags:?}");
    for ((v, f), (wv, wf)) in flags.iter().zip(want) {
        assert_eq!((v.as_str(), *f), (wv, wf));
    }
}

/// `wlv bench` says when a run it timed failed: its rate is of a shorter run that broke.
#[test]
fn bench_names_a_timed_run_that_failed() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("tips.toml");
    // a pitch asked beyond the tilt limit: every case "tips over" within half a second
    std::fs::write(
        &scenario,
        "duration_s = 0.5\nmax_tilt_deg = 0.5\n[setpoint]\npitch_deg = 5.0\n",
    )
    .unwrap();
    let sc = scenario.to_str().unwrap();
    let o = wlv(&["bench", "--scenario", sc, "--repeat", "1"]);
    assert!(o.status.success(), "{}", text(&o));
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(out.contains("the timed run failed (tipped over"), "{out}");
    let o = wlv(&["bench", "--scenario", sc, "--repeat", "1", "--json"]);
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    for c in report["cases"].as_array().unwrap() {
        assert!(
            c["failure"].as_str().unwrap().contains("tipped over"),
            "{c}"
        );
    }
}

/// `wlv bench` times each case of a scenario (both joint models, bare and logged, the multibody
/// also with semi-implicit velocity terms and as rapier publishes it), writes JSON that
/// `--compare` reads back, and names a case missing from the old run.
#[test]
fn bench_json_and_compare() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = dir.path().join("short.toml");
    std::fs::write(
        &scenario,
        "duration_s = 0.3\n[[variant]]\nname = \"attitude\"\ncontroller.mode = \"attitude\"\n",
    )
    .unwrap();
    let sc = scenario.to_str().unwrap();
    let o = wlv(&["bench", "--scenario", sc, "--repeat", "1", "--json"]);
    assert!(o.status.success(), "{}", text(&o));
    let report: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    let cases = report["cases"].as_array().unwrap();
    let kinds: Vec<(String, bool, String, bool)> = cases
        .iter()
        .map(|c| {
            (
                c["joints"].as_str().unwrap().to_string(),
                c["published_arithmetic"].as_bool().unwrap(),
                c["velocity_terms"].as_str().unwrap().to_string(),
                c["logs"].as_bool().unwrap(),
            )
        })
        .collect();
    // (joints, rapier's published mass-matrix arithmetic, velocity terms, logs)
    let want = [
        ("multibody", false, "explicit", false),
        ("multibody", false, "semi-implicit", false),
        ("multibody", true, "semi-implicit", false),
        ("multibody", false, "explicit", true),
        ("impulse", false, "explicit", false),
        ("impulse", false, "explicit", true),
    ];
    assert_eq!(kinds.len(), want.len(), "{kinds:?}");
    for (k, w) in kinds.iter().zip(want) {
        assert_eq!((k.0.as_str(), k.1, k.2.as_str(), k.3), w);
    }
    // the two baselines carry the median of their paired ratios to the own case, no other
    for (i, c) in cases.iter().enumerate() {
        let paired = c["paired_ratio"].as_f64();
        assert_eq!(paired.is_some(), i == 1 || i == 2, "{c}");
        assert!(paired.is_none_or(|r| r.is_finite() && r > 0.0), "{c}");
    }
    for c in cases {
        let sps = c["steps_per_s"].as_f64().unwrap();
        let rtf = c["real_time_factor"].as_f64().unwrap();
        assert!(sps > 0.0 && (sps * 1e-3 - rtf).abs() < 1e-9 * sps, "{c}");
    }
    // drop one case from the old run: the comparison says so, the others get a ratio
    let mut old = report.clone();
    old["cases"].as_array_mut().unwrap().remove(5);
    let old_path = dir.path().join("old.json");
    std::fs::write(&old_path, old.to_string()).unwrap();
    let o = wlv(&[
        "bench",
        "--scenario",
        sc,
        "--repeat",
        "1",
        "--compare",
        old_path.to_str().unwrap(),
    ]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert_eq!(out.matches("x the old run").count(), 5, "{out}");
    assert_eq!(out.matches("(not in the old run)").count(), 1, "{out}");
    // the default's ratios to the two baselines, measured in this run
    assert_eq!(
        out.matches("x the steps/s of semi-implicit").count(),
        1,
        "{out}"
    );
    assert_eq!(
        out.matches("x the steps/s of rapier as published").count(),
        1,
        "{out}"
    );
    assert_eq!(
        out.matches("the median of each repetition's pair").count(),
        2,
        "{out}"
    );
    // not a bench report: a clear error naming the file
    let o = wlv(&["bench", "--scenario", sc, "--compare", sc]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("not the output of `wlv bench --json`"),
        "{}",
        text(&o)
    );
}

/// `wlv compare` puts two runs of different settings side by side: their metrics from
/// summary.json, the one configuration key that differs, an overlay plot from their CSVs; and
/// names what it cannot read.
#[test]
fn compare_shows_metrics_and_where_the_configurations_differ() {
    let dir = tempfile::tempdir().unwrap();
    let run = |name: &str, kpz: &str| {
        let out = dir.path().join(name);
        let o = wlv(&[
            "run",
            "../../scenarios/step-test.toml",
            "--variant",
            "vmc",
            "--set",
            "duration_s=1",
            "--set",
            "metrics.from_s=0",
            "--set",
            &format!("controller.vmc.kpz={kpz}"),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", text(&o));
        out
    };
    let (a, b) = (run("a", "5000"), run("b", "6000"));
    let png = dir.path().join("cmp.png");
    let o = wlv(&[
        "compare",
        a.to_str().unwrap(),
        b.join("summary.json").to_str().unwrap(),
        "--plot",
        png.to_str().unwrap(),
    ]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    let header = out.lines().next().unwrap();
    assert!(
        header.contains("a/vmc") && header.contains("b/vmc"),
        "{out}"
    );
    for m in [
        "outcome",
        "max_abs_pitch_deg",
        "peak_knee_torque_nm",
        "liftoffs",
    ] {
        assert!(out.lines().any(|l| l.starts_with(m)), "{m}: {out}");
    }
    // exactly one key differs, with both values
    let diffs: Vec<&str> = out
        .lines()
        .skip_while(|l| !l.starts_with("where the configurations differ"))
        .skip(1)
        .take_while(|l| !l.is_empty())
        .collect();
    assert_eq!(diffs.len(), 1, "{out}");
    let d: Vec<&str> = diffs[0].split_whitespace().collect();
    assert_eq!(d, ["controller.vmc.kpz", "5000", "6000"], "{out}");
    assert!(std::fs::metadata(&png).unwrap().len() > 10_000);
    // the same run twice: nothing differs
    let o = wlv(&["compare", a.to_str().unwrap(), a.to_str().unwrap()]);
    assert!(
        text(&o).contains("the configurations are the same"),
        "{}",
        text(&o)
    );
    // not a summary: exit 2 naming the file
    let bad = dir.path().join("bad.json");
    std::fs::write(&bad, "{}").unwrap();
    let o = wlv(&["compare", bad.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("bad.json"), "{}", text(&o));
}

/// `--set terrain.kind=...` replaces the terrain table, as a whole table with a `kind` does:
/// the sinewave's fields do not follow it into a flat ground.
#[test]
fn a_set_terrain_kind_replaces_the_terrain() {
    let o = wlv(&[
        "check",
        "../../scenarios/terrain-2.toml",
        "--set",
        "terrain.kind=flat",
        "--print-resolved",
    ]);
    let out = text(&o);
    assert!(o.status.success(), "{out}");
    assert!(out.contains("kind = \"flat\""), "{out}");
    assert!(!out.contains("amplitude_m"), "{out}");
    // the new kind's own fields can follow it
    let o = wlv(&[
        "check",
        "../../scenarios/terrain-2.toml",
        "--set",
        "terrain.kind=slope",
        "--set",
        "terrain.start_x_m=1",
        "--set",
        "terrain.angle_deg=5",
        "--set",
        "terrain.length_m=3",
    ]);
    assert!(o.status.success(), "{}", text(&o));
}

/// A sweep that names a variant its scenario does not have says which, and lists the names.
#[test]
fn a_sweep_names_an_unknown_variant_and_lists_the_variants() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../scenarios/terrain-2.toml")
        .canonicalize()
        .unwrap();
    let sweep = dir.path().join("s.toml");
    std::fs::write(
        &sweep,
        format!(
            "scenario = {:?}\nvariants = [\"attitude\", \"atitude-tuned\"]\n[grid]\nduration_s = [1.0]\n",
            scenario.to_str().unwrap()
        ),
    )
    .unwrap();
    let out_dir = dir.path().join("out");
    let o = wlv(&[
        "sweep",
        sweep.to_str().unwrap(),
        "--out",
        out_dir.to_str().unwrap(),
        "--quiet",
    ]);
    let out = text(&o);
    assert_eq!(o.status.code(), Some(2), "{out}");
    assert!(out.contains("`atitude-tuned`"), "{out}");
    assert!(
        out.contains("attitude-tuned, skyhook, skyhook-robust"),
        "{out}"
    );
    assert!(!out_dir.join("runs.csv").exists());
}

/// `--only` with a name that is no part of the study or experiment of the reproduction: exit 2,
/// the name and the allowed ones said, nothing run.
#[test]
fn only_an_unknown_part_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for (verb, known) in [("study", "terrain-2"), ("reproduce", "pitch-test")] {
        let out = dir.path().join(verb);
        let o = wlv(&[verb, "--only", "nonsense", "--out", out.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "{verb}: {}", text(&o));
        let t = text(&o);
        assert!(
            t.contains("--only nonsense") && t.contains(known),
            "{verb}: {t}"
        );
        assert!(!out.exists(), "{verb} wrote {}", out.display());
    }
}

/// scenarios/README.md, the reference of the scenario file, names every field and table that
/// `wlv scenarios --defaults` prints (its commented terrain kinds' fields too).
#[test]
fn the_scenario_reference_names_every_field() {
    let o = wlv(&["scenarios", "--defaults"]);
    assert!(o.status.success(), "{}", text(&o));
    let defaults = String::from_utf8(o.stdout).unwrap();
    let readme = std::fs::read_to_string("../../scenarios/README.md").unwrap();
    let word = |w: &str| {
        readme.match_indices(w).any(|(i, _)| {
            let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
            let before = readme[..i].chars().next_back().is_none_or(|c| !ident(c));
            let after = readme[i + w.len()..]
                .chars()
                .next()
                .is_none_or(|c| !ident(c));
            before && after
        })
    };
    let mut names = Vec::new();
    for line in defaults.lines() {
        let line = line.trim_start_matches(['#', ' ']);
        if let Some((key, _)) = line.split_once('=') {
            let key = key.trim();
            if !key.is_empty() && key.chars().all(|c| c.is_ascii_alphanumeric() || c == '_') {
                names.push(key.to_string());
            }
        } else if let Some(table) = line.strip_prefix('[') {
            let table = table.trim_matches(['[', ']']);
            names.extend(table.split('.').map(str::to_string));
        }
    }
    assert!(names.len() > 100, "{names:?}");
    let missing: Vec<&String> = names.iter().filter(|n| !word(n)).collect();
    assert!(
        missing.is_empty(),
        "not in scenarios/README.md: {missing:?}"
    );
}
