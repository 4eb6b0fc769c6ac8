//! `wlv validate`: every case of the plant against its formula passes, the committed report
//! (docs/validation) is what the plant gives now, and an unknown case is refused.

use crate::common::{text, wlv};

#[test]
fn the_plant_meets_every_known_answer_and_the_report_is_current() {
    let dir = tempfile::tempdir().unwrap();
    let o = wlv(&["validate", "--out", dir.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o));
    let cases: serde_json::Value =
        serde_json::from_slice(&std::fs::read(dir.path().join("cases.json")).unwrap()).unwrap();
    let cases = cases.as_array().unwrap();
    assert!(cases.len() >= 10, "{cases:?}");
    for c in cases {
        let (e, m, tol) = (
            c["expected"].as_f64().unwrap(),
            c["measured"].as_f64().unwrap(),
            c["tolerance"].as_f64().unwrap(),
        );
        assert!(tol > 0.0 && (m - e).abs() <= tol, "{c}");
        assert_eq!(c["pass"], true, "{c}");
    }
    let fresh = std::fs::read_to_string(dir.path().join("REPORT.md")).unwrap();
    let committed = std::fs::read_to_string("../../docs/validation/REPORT.md").unwrap();
    assert!(
        fresh == committed,
        "docs/validation/REPORT.md is not what the plant gives now: regenerate it with \
         `cargo run --release -p wlv-cli -- validate --out docs/validation`"
    );
    let o = wlv(&[
        "validate",
        "--only",
        "nonsense",
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("free-fall"), "{}", text(&o));
}
