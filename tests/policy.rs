//! A learned policy as a controller mode (`[policy] file`): a policy of zero weights is exactly
//! the controller under it, one that acts changes the run; a policy run's log replays exactly,
//! and its trace with its policy file (what the MCU reads) is what the host runs; bad policy
//! files are refused with the file and the field named.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};
use std::path::Path;

/// A leg-torques policy file: observations 31 + 8, one hidden layer of 8, every 10 periods;
/// the weights `w`, the output biases `bias`.
fn policy_file(path: &Path, w: f32, bias: f32, widths: &[usize]) {
    let mut params = Vec::new();
    for (l, pair) in widths.windows(2).enumerate() {
        let last = l == widths.len() - 2;
        params.extend(std::iter::repeat_n(w, pair[0] * pair[1]));
        params.extend(std::iter::repeat_n(if last { bias } else { 0.0 }, pair[1]));
    }
    let doc = serde_json::json!({
        "format": "wlv-policy",
        "version": 1,
        "action": "leg-torques",
        "every": 10,
        "activation": "tanh",
        "widths": widths,
        "params": params,
        "trained": { "by": "tests/policy.rs" },
    });
    std::fs::write(path, doc.to_string()).unwrap();
}

const WIDTHS: [usize; 3] = [39, 8, 8];

/// Runs learn-level's skyhook-robust for 1.5 s (with `sets`) and returns its CSV log.
fn run_csv(out: &Path, sets: &[String], io: bool) -> String {
    let mut args = vec![
        "run",
        "../../scenarios/learn-level.toml",
        "--variant",
        "skyhook-robust",
        "--set",
        "duration_s=1.5",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    for s in sets {
        args.push("--set");
        args.push(s);
    }
    if io {
        args.push("--log-controller-io");
    }
    let o = wlv(&args);
    assert!(o.status.success(), "{}", text(&o));
    std::fs::read_to_string(out.join("skyhook-robust.csv")).unwrap()
}

fn set_file(path: &Path) -> String {
    format!("policy.file=\"{}\"", path.display())
}

#[test]
fn a_zero_policy_is_its_controller_and_one_that_acts_is_not() {
    let dir = tempfile::tempdir().unwrap();
    let base = run_csv(&dir.path().join("base"), &[], false);
    let zero = dir.path().join("zero.json");
    policy_file(&zero, 0.0, 0.0, &WIDTHS);
    let with_zero = run_csv(&dir.path().join("zero"), &[set_file(&zero)], false);
    // the same log, line for line: a zero residual adds nothing, bit for bit
    assert_eq!(base, with_zero);
    // a residual of 0.3 x 20 N m on every hip and knee from the first policy step: the run
    // differs (the CSV holds the joint torques)
    let acts = dir.path().join("acts.json");
    policy_file(&acts, 0.0, 0.3, &WIDTHS);
    let with_acts = run_csv(&dir.path().join("acts"), &[set_file(&acts)], false);
    assert_ne!(base, with_acts);
}

#[test]
fn a_policy_run_replays_exactly_and_its_trace_runs_the_policy() {
    let dir = tempfile::tempdir().unwrap();
    let policy = dir.path().join("p.json");
    // weights that read the observation: the action follows what the robot measures
    policy_file(&policy, 0.01, 0.1, &WIDTHS);
    let out = dir.path().join("r");
    run_csv(&out, &[set_file(&policy)], true);
    let log = out.join("skyhook-robust.mcap");
    // the log's configuration holds the policy inline: the replay is the run's own software
    let o = wlv(&["replay", log.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("1500 steps x 30 outputs compared: 0 output(s) differ"),
        "{}",
        text(&o)
    );
    let (trace, words) = (dir.path().join("t.bin"), dir.path().join("t.policy"));
    let o = wlv(&[
        "replay",
        log.to_str().unwrap(),
        "--export-trace",
        trace.to_str().unwrap(),
        "--export-policy",
        words.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // the policy's words: the header (15 words) and 39 x 8 + 8 + 8 x 8 + 8 parameters
    assert_eq!(std::fs::metadata(&words).unwrap().len(), 4 * (15 + 392));
    let commands = |policy: Option<&Path>| {
        let mut args = vec!["replay", "--trace", trace.to_str().unwrap()];
        if let Some(p) = policy {
            args.extend(["--policy", p.to_str().unwrap()]);
        }
        args.push("--print-commands");
        let o = wlv(&args);
        assert!(o.status.success(), "{}", text(&o));
        String::from_utf8(o.stdout).unwrap()
    };
    let (with, without) = (commands(Some(&words)), commands(None));
    assert_eq!(with.lines().count(), 1500);
    assert_ne!(with, without, "the trace's policy must act");
    // the firmware's output format, compared against the host with the policy: identical
    let fw = dir.path().join("fw.out");
    std::fs::write(&fw, &with).unwrap();
    let args = |policy: bool| {
        let mut a = vec!["replay", "--trace", trace.to_str().unwrap()];
        if policy {
            a.extend(["--policy", words.to_str().unwrap()]);
        }
        a.extend(["--compare", fw.to_str().unwrap()]);
        a
    };
    assert!(wlv(&args(true)).status.success());
    // ... and without it the host's commands differ: the parity check sees the policy
    let o = wlv(&args(false));
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    // a run without a policy has none to export
    let plain = dir.path().join("plain");
    run_csv(&plain, &[], true);
    let o = wlv(&[
        "replay",
        plain.join("skyhook-robust.mcap").to_str().unwrap(),
        "--export-trace",
        trace.to_str().unwrap(),
        "--export-policy",
        words.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no learned policy"), "{}", text(&o));
}

#[test]
fn bad_policy_files_are_refused_naming_the_file_and_the_field() {
    let dir = tempfile::tempdir().unwrap();
    let check = |sets: &[String], wants: &[&str]| {
        let mut args = vec!["check", "../../scenarios/learn-level.toml"];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = wlv(&args);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o));
        for w in wants {
            assert!(text(&o).contains(w), "wants `{w}` in: {}", text(&o));
        }
    };
    let missing = dir.path().join("missing.json");
    check(
        &[set_file(&missing)],
        &[
            "learn-level.toml",
            "policy.file",
            "missing.json",
            "cannot read",
        ],
    );
    // a network whose input is not the observation's
    let narrow = dir.path().join("narrow.json");
    policy_file(&narrow, 0.0, 0.0, &[30, 8, 8]);
    check(
        &[set_file(&narrow)],
        &["policy.file", "narrow.json", "input 39 and output 8"],
    );
    // not a policy file at all
    let other = dir.path().join("other.json");
    std::fs::write(&other, r#"{"format": "onnx", "version": 1}"#).unwrap();
    check(
        &[set_file(&other)],
        &["policy.file", "other.json", "not a wlv policy file"],
    );
    // parameters written inline take the file's place: checked against their shape
    check(
        &[
            set_file(&narrow),
            "policy.params=[1.0]".into(),
            "policy.widths=[39, 8]".into(),
        ],
        &["policy.params", "the shape needs 320"],
    );
}

#[test]
fn the_processor_in_the_loop_refuses_a_policy_before_it_starts() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o = wlv(&[
        "run",
        "learn-level",
        "--variant",
        "policy",
        "--pil",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("remove `[policy]`"), "{}", text(&o));
    // nothing was written
    assert!(!out.join("summary.json").exists());
}
