//! `wlv run --log-controller-io` and `wlv replay`: an unchanged controller replays a log with
//! zero difference, a changed one is caught, damaged or foreign logs are refused, and the
//! firmware parity check catches a single flipped bit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};

use std::path::Path;

fn record(out: &Path, io: bool) {
    let mut args = vec![
        "run",
        "../../scenarios/terrain-2.toml",
        "--variant",
        "attitude",
        "--set",
        "duration_s=1.2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    if io {
        args.push("--log-controller-io");
    }
    let o = wlv(&args);
    assert!(o.status.success(), "{}", text(&o));
}

/// The commands `wlv replay --trace TRACE --print-commands` computes, one line a step, without
/// the step's index and time.
fn trace_commands(trace: &Path) -> Vec<String> {
    let o = wlv(&[
        "replay",
        "--trace",
        trace.to_str().unwrap(),
        "--print-commands",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    String::from_utf8(o.stdout)
        .unwrap()
        .lines()
        .map(|l| l.splitn(3, ' ').nth(2).unwrap().to_string())
        .collect()
}

#[test]
fn replay_is_exact_and_catches_a_changed_controller() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    record(&out, true);
    let log = out.join("attitude.mcap");
    let o = wlv(&["replay", log.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(
        text(&o).contains("1200 steps x 30 outputs compared: 0 output(s) differ"),
        "{}",
        text(&o)
    );
    // a deliberate gain change shows, named per output, with exit status 1
    let o = wlv(&[
        "replay",
        log.to_str().unwrap(),
        "--set",
        "controller.vmc.kpz=5100",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("fl_knee_nm"), "{}", text(&o));

    // the firmware parity check: the host's own commands match; one flipped bit is caught
    let trace = dir.path().join("trace.bin");
    let o = wlv(&[
        "replay",
        log.to_str().unwrap(),
        "--export-trace",
        trace.to_str().unwrap(),
        "--from-s",
        "0.5",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let o = wlv(&[
        "replay",
        "--trace",
        trace.to_str().unwrap(),
        "--print-commands",
    ]);
    assert!(o.status.success());
    let lines = String::from_utf8(o.stdout).unwrap();
    assert_eq!(
        lines.lines().count(),
        700,
        "control steps at 0.5 .. 1.199 s, 1 kHz"
    );
    let fw = dir.path().join("fw.out");
    std::fs::write(&fw, format!("{lines}I steps 700\n")).unwrap();
    let o = wlv(&[
        "replay",
        "--trace",
        trace.to_str().unwrap(),
        "--compare",
        fw.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // a bit flipped in each output word in turn is reported under that word's name
    for (k, name) in wlv_ctrl::trace::OUTPUT_NAMES.iter().enumerate() {
        let mut flipped: Vec<String> = lines.lines().map(str::to_string).collect();
        let words: Vec<&str> = flipped[300].split(' ').collect();
        // `C <step> <word 0> ...`
        let w = u32::from_str_radix(words[2 + k], 16).unwrap() ^ 1;
        let mut new = words.iter().map(|s| s.to_string()).collect::<Vec<_>>();
        new[2 + k] = format!("{w:08x}");
        flipped[300] = new.join(" ");
        std::fs::write(&fw, flipped.join("\n") + "\n").unwrap();
        let o = wlv(&[
            "replay",
            "--trace",
            trace.to_str().unwrap(),
            "--compare",
            fw.to_str().unwrap(),
        ]);
        let t = text(&o);
        assert_eq!(o.status.code(), Some(1), "word {k}: {t}");
        assert!(t.contains("1 output(s) differ"), "word {k}: {t}");
        assert!(
            t.lines()
                .any(|l| l.trim_start().starts_with(&format!("{name} "))),
            "word {k} ({name}) not named: {t}"
        );
    }
}

#[test]
fn damaged_or_foreign_logs_are_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    record(&out, false);
    // no controller I/O recorded
    let o = wlv(&["replay", out.join("attitude.mcap").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(
        text(&o).contains("no /controller/io channel") && text(&o).contains("--log-controller-io"),
        "{}",
        text(&o)
    );
    // truncated
    let bytes = std::fs::read(out.join("attitude.mcap")).unwrap();
    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = wlv(&["replay", cut.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("cut.mcap"), "{}", text(&o));
    // foreign
    let o = wlv(&["replay", out.join("attitude.png").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let o = wlv(&["replay", dir.path().join("missing.mcap").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
}

/// A trace exported from a run carries the run's controller: the host's commands on the whole
/// run's trace (the controller starts fresh where a trace starts) are the outputs the run recorded (here `skyhook-robust` with its inertial estimator, whose gains and
/// mode differ from the defaults), and `--set` at export changes them.
#[test]
fn an_exported_trace_carries_the_runs_controller() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = wlv(&[
        "run",
        "../../scenarios/terrain-2.toml",
        "--variant",
        "skyhook-robust",
        "--set",
        "duration_s=0.6",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--log-controller-io",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let log = out.join("skyhook-robust.mcap");
    let (records, _) = wlv_cli::replay::read_log(&log).unwrap();
    let recorded: Vec<String> = records
        .iter()
        .map(|r| {
            r.output
                .iter()
                .map(|w| format!("{w:08x}"))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    let commands = |sets: &[&str]| {
        let trace = dir.path().join("trace.bin");
        let mut args = vec![
            "replay",
            log.to_str().unwrap(),
            "--export-trace",
            trace.to_str().unwrap(),
        ];
        args.extend_from_slice(sets);
        let o = wlv(&args);
        assert!(o.status.success(), "{}", text(&o));
        trace_commands(&trace)
    };
    let same = commands(&[]);
    assert_eq!(same.len(), recorded.len());
    assert!(same == recorded, "the trace's controller is not the run's");
    let changed = commands(&["--set", "controller.skyhook.kdz=1400"]);
    assert_eq!(changed.len(), recorded.len());
    assert!(changed != recorded, "--set at export changed nothing");
    // the AHRS's level calibration is carried too (the run's AHRS, held level for the first
    // second, answers otherwise)
    let calibrated = commands(&[
        "--set",
        "controller.attitude_source=\"ahrs\"",
        "--set",
        "controller.ahrs.level_calibration_s=1.0",
    ]);
    let plain = commands(&["--set", "controller.attitude_source=\"ahrs\""]);
    assert_eq!(calibrated.len(), recorded.len());
    assert!(calibrated != plain, "the level calibration was not carried");
}

/// Every controller parameter survives the trace's words: each number of the parameters (as
/// serde sees them, so a field the trace forgot shows) set to a value of its own, each flag
/// flipped, the enums off their defaults.
#[test]
fn every_controller_parameter_round_trips_through_a_trace() {
    use serde_json::Value;
    use wlv_ctrl::trace::{decode_params, encode_params};
    fn perturb(v: &mut Value, n: &mut f64) {
        match v {
            Value::Number(_) => {
                *n += 1.0;
                *v = serde_json::json!(*n * 0.5 + 0.25);
            }
            Value::Bool(b) => *b = !*b,
            Value::Object(m) => m.values_mut().for_each(|x| perturb(x, n)),
            Value::Array(a) => a.iter_mut().for_each(|x| perturb(x, n)),
            _ => {}
        }
    }
    let mut v = serde_json::to_value(wlv_ctrl::Params::<f32>::default()).unwrap();
    let mut n = 0.0;
    perturb(&mut v, &mut n);
    v["mode"] = "skyhook".into();
    v["estimator"]["source"] = "inertial".into();
    v["max_hold_steps"] = 77.into();
    let p: wlv_ctrl::Params<f32> = serde_json::from_value(v.clone()).unwrap();
    assert!(n > 60.0, "only {n} numbers");
    let back = decode_params(&encode_params(&p)).expect("valid words");
    assert_eq!(serde_json::to_value(back).unwrap(), v);
}

/// A supervised run (the day: passive, then standing up at 0.5 s) replays exactly with its
/// supervisor and its operator's requests, and a trace exported from 0 s carries both: the
/// host runs it to the recorded commands, and without the supervisor (the section cleared) it
/// would not. A trace that would start after a request is refused, naming it.
#[test]
fn a_supervised_run_replays_and_its_trace_carries_the_supervisor() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("day");
    let o = wlv(&[
        "run",
        "day",
        "--set",
        "duration_s=1.2",
        "--set",
        "metrics.from_s=0",
        "--set",
        "metrics.to_s=1.2",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
        "--log-controller-io",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let log = out.join("default.mcap");
    let o = wlv(&["replay", log.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    assert!(text(&o).contains("0 output(s) differ"), "{}", text(&o));

    let (records, _) = wlv_cli::replay::read_log(&log).unwrap();
    let recorded: Vec<String> = records
        .iter()
        .map(|r| {
            r.output
                .iter()
                .map(|w| format!("{w:08x}"))
                .collect::<Vec<_>>()
                .join(" ")
        })
        .collect();
    let trace = dir.path().join("day.bin");
    let o = wlv(&[
        "replay",
        log.to_str().unwrap(),
        "--export-trace",
        trace.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let commands = trace_commands;
    assert!(
        commands(&trace) == recorded,
        "the trace's supervisor is not the run's"
    );
    // the stand-up request (1 = stand-up) at the step of 0.5 s
    let bytes = std::fs::read(&trace).unwrap();
    assert!(wlv_ctrl::trace::trace_supervisor(&bytes).unwrap().is_some());
    let requests: Vec<(usize, wlv_ctrl::Request)> = (0..wlv_ctrl::trace::trace_count(&bytes)
        .unwrap())
        .filter_map(|i| {
            let input = wlv_ctrl::trace::trace_record(&bytes, i).unwrap();
            (input.request != wlv_ctrl::Request::None).then_some((i, input.request))
        })
        .collect();
    assert_eq!(requests, [(500, wlv_ctrl::Request::StandUp)]);
    // the section cleared: the bare controller, other commands
    let mut bare = bytes.clone();
    let at = 24 + 4 * wlv_ctrl::trace::PARAM_WORDS;
    bare[at..at + 4 * wlv_ctrl::trace::SUPERVISOR_WORDS].fill(0);
    let bare_path = dir.path().join("bare.bin");
    std::fs::write(&bare_path, &bare).unwrap();
    assert!(
        commands(&bare_path) != recorded,
        "the supervisor changed nothing"
    );

    let o = wlv(&[
        "replay",
        log.to_str().unwrap(),
        "--export-trace",
        trace.to_str().unwrap(),
        "--from-s",
        "0.6",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("request at 0.5 s"), "{}", text(&o));
}
