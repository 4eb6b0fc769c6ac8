//! `wlv run --log-controller-io` and `wlv replay`: an unchanged controller replays a log with
//! zero difference, a changed one is caught, damaged or foreign logs are refused, and the
//! firmware parity check catches a single flipped bit.

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::{text, wlv};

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
    assert!(text(&o).contains("/controller/io"), "{}", text(&o));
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
