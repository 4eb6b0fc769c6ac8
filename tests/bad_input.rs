//! What a fuzzer would try on wlv's readers, as property tests: damaged scenario text gives a
//! configuration or an error, never a panic (and a configuration that loads validates or is
//! refused with an error); a damaged log gives records or an error, never a panic.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common::{text, wlv};
use proptest::prelude::*;
use std::path::Path;
use wlv_cli::scenario::{self, bundled::BUNDLED};

/// A bundled scenario with one damage: bytes replaced, a span deleted, or a span repeated.
fn damaged() -> impl Strategy<Value = String> {
    (
        0..BUNDLED.len(),
        any::<prop::sample::Index>(),
        0usize..40,
        prop_oneof![
            Just(None),
            prop::sample::select(vec![
                '=', '[', ']', '"', '-', '1', '9', 'e', '.', '\n', '{', 'x'
            ])
            .prop_map(Some),
        ],
    )
        .prop_map(|(i, at, len, with)| {
            let t = BUNDLED[i].1.as_bytes();
            let a = at.index(t.len());
            let b = (a + len).min(t.len());
            let mut out = t[..a].to_vec();
            match with {
                Some(c) => {
                    out.push(c as u8);
                    out.extend_from_slice(&t[b..]);
                }
                None if len % 2 == 0 => out.extend_from_slice(&t[b..]),
                None => {
                    out.extend_from_slice(&t[a..b]);
                    out.extend_from_slice(&t[a..]);
                }
            }
            String::from_utf8_lossy(&out).into_owned()
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn damaged_scenarios_load_or_are_refused(text in damaged()) {
        if let Ok(s) = scenario::from_text(Path::new("fuzz.toml"), text, &[], None) {
            for run in &s.runs {
                let _ = run.config.validate();
            }
        }
    }
}

#[test]
fn damaged_logs_read_or_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let o = wlv(&[
        "run",
        "../../scenarios/step-test.toml",
        "--variant",
        "vmc",
        "--set",
        "duration_s=0.3",
        "--set",
        "metrics.from_s=0",
        "--log-controller-io",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let log = std::fs::read(out.join("vmc.mcap")).unwrap();
    let path = dir.path().join("damaged.mcap");
    let mut runner = proptest::test_runner::TestRunner::new(ProptestConfig::with_cases(150));
    runner
        .run(
            &(any::<prop::sample::Index>(), any::<u8>(), any::<bool>()),
            |(at, byte, truncate)| {
                let i = at.index(log.len());
                let damaged = if truncate {
                    log[..i].to_vec()
                } else {
                    let mut d = log.clone();
                    d[i] ^= byte | 1;
                    d
                };
                std::fs::write(&path, &damaged).unwrap();
                let _ = wlv_cli::replay::read_log(&path);
                Ok(())
            },
        )
        .unwrap();
}
