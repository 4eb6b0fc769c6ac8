//! `wlv run`, `wlv check`, `wlv scenarios` end to end: the files exist, the MCAP reads back and
//! follows its schemas, the CSV and summary.json have their promised names, bad input is exit
//! status 2 with the field named and nothing written.

#![allow(clippy::unwrap_used, clippy::expect_used)]

use crate::common;

use crate::common::{distance_to_closed, wlv};

use serde_json::Value;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn scenario(name: &str) -> String {
    format!("../../scenarios/{name}.toml")
}

/// Every field the schema requires is in the message, recursively.
fn check_required(schema: &Value, msg: &Value, path: &str) {
    if let Some(req) = schema.get("required").and_then(Value::as_array) {
        let obj = msg
            .as_object()
            .unwrap_or_else(|| panic!("{path}: not an object"));
        for r in req {
            let k = r.as_str().unwrap();
            assert!(obj.contains_key(k), "{path}: missing required field `{k}`");
        }
    }
    if let (Some(props), Some(obj)) = (
        schema.get("properties").and_then(Value::as_object),
        msg.as_object(),
    ) {
        for (k, sub) in props {
            if let Some(v) = obj.get(k) {
                check_required(sub, v, &format!("{path}.{k}"));
            }
        }
    }
    if let (Some(items), Some(arr)) = (schema.get("items"), msg.as_array()) {
        for (i, v) in arr.iter().enumerate() {
            check_required(items, v, &format!("{path}[{i}]"));
        }
    }
    let ty = schema.get("type").and_then(Value::as_str);
    match ty {
        Some("number") => assert!(msg.is_number(), "{path}: expected a number, got {msg}"),
        Some("integer") => assert!(msg.is_i64() || msg.is_u64(), "{path}: expected an integer"),
        Some("boolean") => assert!(msg.is_boolean(), "{path}: expected a boolean"),
        Some("string") => assert!(msg.is_string(), "{path}: expected a string"),
        _ => {}
    }
}

fn read_mcap(path: &Path) -> (mcap::read::Summary, Vec<(String, u64, Value)>) {
    let bytes = std::fs::read(path).unwrap();
    let summary = mcap::read::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let mut messages = Vec::new();
    let mut last_time: HashMap<String, u64> = HashMap::new();
    let mut validators: HashMap<String, jsonschema::Validator> = HashMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.unwrap();
        let topic = m.channel.topic.clone();
        assert_eq!(m.channel.message_encoding, "json", "{topic}");
        let schema = m
            .channel
            .schema
            .as_ref()
            .unwrap_or_else(|| panic!("{topic}: no schema"));
        assert_eq!(schema.encoding, "jsonschema", "{topic}");
        let schema: Value = serde_json::from_slice(&schema.data).unwrap();
        let msg: Value = serde_json::from_slice(&m.data)
            .unwrap_or_else(|e| panic!("{topic}: message is not JSON: {e}"));
        check_required(&schema, &msg, &topic);
        // a real validator: types, bounds (nsec below 1e9, angles), no unknown fields
        let validator = validators.entry(topic.clone()).or_insert_with(|| {
            jsonschema::validator_for(&schema)
                .unwrap_or_else(|e| panic!("{topic}: bad schema: {e}"))
        });
        if let Err(e) = validator.validate(&msg) {
            panic!("{topic}: message does not follow its schema: {e}\n{msg}");
        }
        assert_eq!(m.log_time, m.publish_time, "{topic}");
        let prev = last_time.insert(topic.clone(), m.log_time).unwrap_or(0);
        assert!(m.log_time >= prev, "{topic}: log time went back");
        if let Some(ts) = msg.get("timestamp") {
            let t = ts["sec"].as_u64().unwrap() * 1_000_000_000 + ts["nsec"].as_u64().unwrap();
            assert_eq!(t, m.log_time, "{topic}: timestamp != log time");
        }
        messages.push((topic, m.log_time, msg));
    }
    (summary, messages)
}

fn run_terrain_2(out: &Path) -> Output {
    wlv(&[
        "run",
        &scenario("terrain-2"),
        "--out",
        out.to_str().unwrap(),
        "--set",
        "duration_s=4",
        "--set",
        "log_rate_hz=50",
        "--quiet",
    ])
}

#[test]
fn run_writes_every_output_and_the_mcap_follows_its_schemas() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("t2");
    let o = run_terrain_2(&out);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(
        stdout.contains("ground-relative") && stdout.contains("attitude"),
        "{stdout}"
    );
    for f in [
        "summary.json",
        "overlay.png",
        "ground-relative.mcap",
        "ground-relative.csv",
        "ground-relative.png",
        "attitude.mcap",
        "attitude.csv",
        "attitude.png",
    ] {
        let p = out.join(f);
        assert!(
            p.metadata().map(|m| m.len() > 0).unwrap_or(false),
            "{f} missing"
        );
    }
    // no temporary file left behind
    for e in std::fs::read_dir(&out).unwrap() {
        let name = e.unwrap().file_name().to_string_lossy().into_owned();
        assert!(!name.starts_with(".partial"), "left over: {name}");
    }

    let (summary, messages) = read_mcap(&out.join("attitude.mcap"));
    let stats = summary.stats.as_ref().expect("statistics");
    assert_eq!(stats.message_count as usize, messages.len());
    let mut counts: BTreeMap<String, u64> = BTreeMap::new();
    for (t, _, _) in &messages {
        *counts.entry(t.clone()).or_default() += 1;
    }
    for (id, n) in &stats.channel_message_counts {
        let topic = &summary.channels[id].topic;
        assert_eq!(counts.get(topic).copied().unwrap_or(0), *n, "{topic}");
    }
    assert!(!summary.chunk_indexes.is_empty(), "chunk indexes");
    assert_eq!(summary.metadata_indexes.len(), 1);
    assert_eq!(summary.attachment_indexes.len(), 1);
    for topic in [
        "/tf",
        "/scene",
        "/terrain",
        "/intent",
        "/body/pose",
        "/attitude",
        "/joints",
        "/imu",
        "/vmc",
        "/wheels",
        "/events",
    ] {
        assert!(counts.contains_key(topic), "no messages on {topic}");
    }
    // 4 s at 50 Hz plus the first sample
    assert_eq!(counts["/tf"], 201);
    assert_eq!(counts["/scene"], 1);
    assert_eq!(counts["/terrain"], 1);
    // the frame tree: 17 transforms, one root
    let tf = &messages.iter().find(|(t, _, _)| t == "/tf").unwrap().2;
    let transforms = tf["transforms"].as_array().unwrap();
    assert_eq!(transforms.len(), 17);
    // world -> base_link -> hip -> thigh -> calf -> wheel for each leg, in every message
    for (_, _, tf) in messages.iter().filter(|(t, _, _)| t == "/tf") {
        let parent: HashMap<&str, &str> = tf["transforms"]
            .as_array()
            .unwrap()
            .iter()
            .map(|t| {
                (
                    t["child_frame_id"].as_str().unwrap(),
                    t["parent_frame_id"].as_str().unwrap(),
                )
            })
            .collect();
        assert_eq!(parent.len(), 17, "each frame once");
        assert_eq!(parent["base_link"], "world");
        for leg in ["fl", "fr", "rl", "rr"] {
            let chain = ["base_link", "hip", "thigh", "calf", "wheel"];
            for w in chain.windows(2) {
                let child = format!("{leg}_{}", w[1]);
                let want = if w[0] == "base_link" {
                    "base_link".to_string()
                } else {
                    format!("{leg}_{}", w[0])
                };
                assert_eq!(parent[child.as_str()], want, "parent of {child}");
            }
        }
    }
    // the schema names are Foxglove's where they fit, ours otherwise
    let names: BTreeMap<&str, &str> = summary
        .channels
        .values()
        .map(|c| (c.topic.as_str(), c.schema.as_ref().unwrap().name.as_str()))
        .collect();
    assert_eq!(names["/tf"], "foxglove.FrameTransforms");
    assert_eq!(names["/scene"], "foxglove.SceneUpdate");
    assert_eq!(names["/events"], "foxglove.Log");
    assert_eq!(names["/attitude"], "wlv.Attitude");

    // the CSV: promised columns, one row per sample
    let mut rdr = csv::Reader::from_path(out.join("attitude.csv")).unwrap();
    let header: Vec<String> = rdr.headers().unwrap().iter().map(str::to_string).collect();
    for col in [
        "t_s",
        "pitch_deg",
        "roll_deg",
        "z_m",
        "fl_hip_torque_nm",
        "rr_knee_angle_deg",
        "fl_contact_fz_n",
    ] {
        assert!(header.iter().any(|h| h == col), "no column {col}");
    }
    let rows = rdr.records().count();
    assert_eq!(rows, 201);

    // summary.json: the names other tools read
    let s: Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["scenario"], "terrain-2");
    let runs = s["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 5); // ground-relative, attitude, attitude-tuned, skyhook, skyhook-robust
    for r in runs {
        assert!(r["variant"].is_string());
        assert_eq!(r["outcome"], "completed");
        assert!(r["failure"].is_null());
        for k in [
            "max_abs_pitch_deg",
            "pitch_ptp_deg",
            "max_abs_roll_deg",
            "roll_ptp_deg",
            "height_range_m",
            "height_rise_m",
            "peak_hip_torque_nm",
            "peak_knee_torque_nm",
            "peak_wheel_torque_nm",
            "time_over_continuous_torque_s",
            "mean_speed_mps",
            "sim_time_s",
            "wall_time_s",
            "real_time_factor",
        ] {
            assert!(r["metrics"][k].is_number(), "metric {k}");
        }
        assert!((r["metrics"]["sim_time_s"].as_f64().unwrap() - 4.0).abs() < 1e-6);
    }
    // what ran: the overrides as given, each variant's resolved configuration, the version
    assert_eq!(
        s["overrides"],
        serde_json::json!(["duration_s=4", "log_rate_hz=50"])
    );
    assert_eq!(s["wlv_version"], env!("CARGO_PKG_VERSION"));
    let resolved = s["resolved"].as_array().unwrap();
    let names = |v: &[Value], k: &str| -> Vec<String> {
        v.iter()
            .map(|r| r[k].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(names(resolved, "variant"), names(runs, "variant"));
    for r in resolved {
        assert_eq!(r["config"]["duration_s"], 4.0);
        assert_eq!(r["config"]["log_rate_hz"], 50.0);
    }
    let mode = |v: &str| {
        let r = resolved.iter().find(|r| r["variant"] == v).unwrap();
        r["config"]["controller"]["mode"]
            .as_str()
            .unwrap()
            .to_string()
    };
    assert_eq!(mode("attitude"), "attitude");
    assert_eq!(mode("skyhook-robust"), "skyhook");
}

/// The committed Foxglove layout names only topics a real log has.
#[test]
fn the_foxglove_layout_names_real_topics() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("l");
    // a course run: it has every topic, the course's too
    let o = wlv(&[
        "run",
        &scenario("course-figure-eight"),
        "--out",
        out.to_str().unwrap(),
        "--variant",
        "skyhook-robust",
        "--set",
        "duration_s=3",
        "--set",
        "log_rate_hz=50",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(out.join("skyhook-robust-top.png").metadata().unwrap().len() > 0);
    let (_, messages) = read_mcap(&out.join("skyhook-robust.mcap"));
    check_course_topics(&messages);
    let layout: Value =
        serde_json::from_str(&std::fs::read_to_string("../../foxglove/wlv.json").unwrap()).unwrap();
    let configs = layout["configById"].as_object().unwrap();
    let find = |topic: &str| messages.iter().find(|(t, _, _)| t == topic).map(|m| &m.2);
    for (id, cfg) in configs {
        if let Some(topics) = cfg.get("topics").and_then(Value::as_object) {
            for t in topics.keys() {
                assert!(find(t).is_some(), "{id}: topic {t} not in the log");
            }
        }
        for p in cfg
            .get("paths")
            .and_then(Value::as_array)
            .into_iter()
            .flatten()
        {
            let path = p["value"].as_str().unwrap();
            let (topic, field) = path.split_once('.').unwrap();
            let msg = find(topic).unwrap_or_else(|| panic!("{id}: no topic {topic}"));
            let mut v = msg;
            for part in field.split('.') {
                v = v
                    .get(part)
                    .unwrap_or_else(|| panic!("{id}: {path}: no `{part}`"));
            }
            assert!(v.is_number(), "{id}: {path} is not a number");
        }
        if let Some(t) = cfg.get("topicToRender").and_then(Value::as_str) {
            assert!(find(t).is_some(), "{id}: {t}");
        }
    }
    assert_eq!(layout["configById"]["3D!main"]["followTf"], "base_link");
}

/// The course's line passes through every waypoint; `/guidance`'s true cross-track error is
/// the distance of its true position from the course; the trail ends where the body is.
fn check_course_topics(messages: &[(String, u64, Value)]) {
    let on = |topic: &'static str| messages.iter().filter(move |(t, _, _)| t == topic);
    let course = &on("/course").next().expect("/course").2;
    let entity = &course["entities"][0];
    let line: Vec<[f64; 2]> = entity["lines"][0]["points"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()])
        .collect();
    let waypoints: Vec<[f64; 2]> = entity["spheres"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| {
            let p = &s["pose"]["position"];
            [p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()]
        })
        .collect();
    assert!(waypoints.len() > 40, "{} waypoints", waypoints.len());
    for w in &waypoints {
        let near = line
            .iter()
            .map(|p| (p[0] - w[0]).hypot(p[1] - w[1]))
            .fold(f64::MAX, f64::min);
        assert!(near < 1e-9, "waypoint {w:?} not on the line ({near} m)");
    }
    // closed: the line comes back to its start
    assert_eq!(line.first(), line.last());
    let mut n = 0;
    let mut moved = 0.0_f64;
    for (_, _, g) in on("/guidance") {
        let p = [g["x_m"].as_f64().unwrap(), g["y_m"].as_f64().unwrap()];
        let want = distance_to_closed(&waypoints, p);
        let got = g["cross_track_m"].as_f64().unwrap().abs();
        assert!(
            (got - want).abs() < 1e-6,
            "cross-track {got} m, distance {want} m"
        );
        moved = moved.max(p[0].hypot(p[1]));
        n += 1;
    }
    assert!(n > 100, "{n} guidance messages");
    assert!(moved > 0.3, "the vehicle drove only {moved} m");
    let (_, t_trail, trail) = on("/trail").next_back().expect("/trail");
    let last = trail["entities"][0]["lines"][0]["points"]
        .as_array()
        .unwrap()
        .last()
        .unwrap();
    let (_, _, g) = on("/guidance").rfind(|(_, t, _)| t <= t_trail).unwrap();
    let d = (last["x"].as_f64().unwrap() - g["x_m"].as_f64().unwrap())
        .hypot(last["y"].as_f64().unwrap() - g["y_m"].as_f64().unwrap());
    assert!(d < 0.1, "the trail ends {d} m from the body");
}

fn expect_input_error(file: &Path, contains: &[&str], out: &Path) {
    let o = wlv(&[
        "run",
        file.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{}: {err}", file.display());
    for c in contains {
        assert!(err.contains(c), "{}: `{c}` not in: {err}", file.display());
    }
    assert!(!out.exists(), "{}: output written", file.display());
    let o = wlv(&["check", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn bad_scenarios_are_exit_2_naming_the_field_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "unknown",
            "duration_s = 2.0\n[terrain]\nkind = \"flat\"\nbumpiness = 3\n",
            &["unknown.toml:4:1", "terrain.bumpiness", "unknown field"],
        ),
        (
            "wrong-type",
            "duration_s = \"long\"\n",
            &["wrong-type.toml:1:14", "duration_s", "expected f64"],
        ),
        (
            "negative",
            "[plant.geometry]\nthigh_length_m = -0.29\n",
            &[
                "negative.toml:2:18",
                "plant.geometry.thigh_length_m",
                "0 < value < 10 m",
            ],
        ),
        (
            "unreachable",
            "[plant.geometry]\nstand_height_m = 0.9\n",
            &["unreachable.toml:2:18", "plant.geometry.stand_height_m"],
        ),
        (
            "empty-variants",
            "duration_s = 1.0\nvariant = []\n",
            &["empty-variants.toml:2:11", "variant", "empty"],
        ),
        (
            "bad-mode",
            "[[variant]]\nname = \"x\"\ncontroller.mode = \"fast\"\n",
            &["bad-mode.toml:3:19", "controller.mode", "attitude"],
        ),
    ];
    for (name, text, contains) in cases {
        let f = dir.path().join(format!("{name}.toml"));
        std::fs::write(&f, text).unwrap();
        expect_input_error(&f, contains, &dir.path().join(format!("out-{name}")));
    }
    expect_input_error(
        &dir.path().join("missing.toml"),
        &["missing.toml", "cannot read"],
        &dir.path().join("out-missing"),
    );
    // --set is checked the same way
    let o = wlv(&[
        "check",
        &scenario("terrain-2"),
        "--set",
        "terrain.wavelength_m=0.01",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("terrain.wavelength_m") && err.contains("--set"),
        "{err}"
    );
}

/// Every file in scenarios/ is bundled, valid, and listed.
#[test]
fn every_bundled_scenario_is_valid_and_listed() {
    let o = wlv(&["scenarios"]);
    assert!(o.status.success());
    let listed = String::from_utf8_lossy(&o.stdout);
    let mut n = 0;
    for e in std::fs::read_dir("../../scenarios").unwrap() {
        let p: PathBuf = e.unwrap().path();
        if p.extension().is_some_and(|x| x == "toml") {
            n += 1;
            let stem = p.file_stem().unwrap().to_string_lossy().into_owned();
            assert!(listed.contains(&stem), "{stem} not listed");
            let o = wlv(&["check", p.to_str().unwrap()]);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        }
    }
    for must in [
        "pitch-test",
        "roll-test",
        "drop-test",
        "accel-test",
        "terrain-1",
        "step-test",
        "terrain-2",
        "terrain-3",
    ] {
        assert!(listed.contains(must), "{must}");
    }
    assert!(n >= 9);
}

/// Ctrl-C ends the run with the MCAP written so far closed and valid.
/// `wlv run` of terrain 2's `attitude` for 600 s into `out`: a run that is stopped, not finished.
fn long_run(out: &Path) -> Vec<String> {
    let sc = scenario("terrain-2");
    let out = out.to_str().unwrap();
    [
        "run",
        &sc,
        "--out",
        out,
        "--variant",
        "attitude",
        "--set",
        "duration_s=600",
        "--quiet",
    ]
    .map(String::from)
    .to_vec()
}

#[test]
fn ctrl_c_keeps_a_valid_log() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("int");
    let child = Command::new(env!("CARGO_BIN_EXE_wlv"))
        .args(long_run(&out))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .spawn()
        .unwrap();
    // interrupt once the log holds samples: its file has grown past what its start wrote
    // (the header and schemas), that is, a chunk of messages is on disk
    let partial = out.join(".partial-attitude.mcap");
    let size = || std::fs::metadata(&partial).map(|m| m.len()).ok();
    let deadline = std::time::Instant::now() + std::time::Duration::from_secs(120);
    let wait_until = |done: &dyn Fn() -> bool| {
        while !done() {
            assert!(
                std::time::Instant::now() < deadline,
                "the run wrote no samples in 120 s"
            );
            // a poll of the condition, not a wait for it
            std::thread::sleep(std::time::Duration::from_millis(5));
        }
    };
    wait_until(&|| size().is_some_and(|n| n > 0));
    let started = size().unwrap_or(0);
    wait_until(&|| size().is_some_and(|n| n > started));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let o = child.wait_with_output().unwrap();
    assert_eq!(o.status.code(), Some(1));
    let (summary, messages) = read_mcap(&out.join("attitude.mcap"));
    assert!(!messages.is_empty());
    let last = messages
        .iter()
        .rev()
        .find(|(t, _, _)| t == "/events")
        .unwrap();
    assert!(
        last.2["message"].as_str().unwrap().contains("interrupted"),
        "{:?}",
        last.2
    );
    assert_eq!(
        summary.stats.unwrap().message_count as usize,
        messages.len()
    );
    assert!(out.join("summary.json").exists());
}

/// A log that cannot be written any more (its reader went away: a full disk, a lost share)
/// stops the run at once with the file named, and the other log is closed readable.
#[cfg(unix)]
#[test]
fn a_write_error_stops_the_run_naming_the_file() {
    use std::io::Read;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("broken");
    std::fs::create_dir_all(&out).unwrap();
    // the CSV's temporary file is a pipe whose reader leaves after 64 kB
    let fifo = out.join(".partial-attitude.csv");
    assert!(Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .unwrap()
        .success());
    let reader = std::thread::spawn(move || {
        let mut f = std::fs::File::open(&fifo).unwrap();
        let mut buf = vec![0u8; 64 * 1024];
        f.read_exact(&mut buf).unwrap();
    });
    let started = std::time::Instant::now();
    let args = long_run(&out);
    let o = common::wlv(&args.iter().map(String::as_str).collect::<Vec<_>>());
    reader.join().unwrap();
    let text = common::text(&o);
    assert_eq!(o.status.code(), Some(1), "{text}");
    assert!(
        text.contains("cannot write")
            && text.contains("attitude.csv")
            && text.contains("Broken pipe"),
        "{text}"
    );
    // 64 kB of CSV is a few seconds of the run: it stopped long before its 600 s
    assert!(started.elapsed().as_secs() < 60, "{:?}", started.elapsed());
    let (summary, messages) = read_mcap(&out.join("attitude.mcap"));
    assert!(!messages.is_empty());
    assert_eq!(
        summary.stats.unwrap().message_count as usize,
        messages.len()
    );
}

/// A sweep runs every point; two shards merged give the same rows as the whole.
#[test]
fn sweep_shards_merge_to_the_whole() {
    let dir = tempfile::tempdir().unwrap();
    let sweep = dir.path().join("s.toml");
    let scen = std::fs::canonicalize("../../scenarios/terrain-2.toml").unwrap();
    std::fs::write(
        &sweep,
        format!(
            "scenario = {:?}\nvariants = [\"attitude\"]\n[set]\nduration_s = 0.6\n[grid]\n\"setpoint.wheel_speed_deg_s\" = [50.0, 100.0, 150.0]\n\"controller.vmc.kpz\" = [4000.0, 6000.0]\n",
            scen.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = dir.path().join("o");
    let o_str = out.to_str().unwrap();
    let run = |extra: &[&str]| {
        let mut args = vec![
            "sweep",
            sweep.to_str().unwrap(),
            "--out",
            o_str,
            "--quiet",
            "--jobs",
            "2",
        ];
        args.extend_from_slice(extra);
        let o = wlv(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    };
    run(&[]);
    run(&["--shard", "1/2"]);
    run(&["--shard", "2/2"]);
    let shard = |k| out.join(format!("runs-shard-{k}-of-2.csv"));
    let merged = out.join("merged.csv");
    let o = wlv(&[
        "sweep",
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shard(1).to_str().unwrap(),
        shard(2).to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let rows = |p: &Path| -> Vec<Vec<String>> {
        let mut r = csv::Reader::from_path(p).unwrap();
        // drop the wall-clock columns, which differ run to run
        let h: Vec<String> = r.headers().unwrap().iter().map(str::to_string).collect();
        let keep: Vec<usize> = (0..h.len())
            .filter(|&i| !h[i].contains("wall_time") && !h[i].contains("real_time"))
            .collect();
        r.records()
            .map(|rec| {
                let rec = rec.unwrap();
                keep.iter().map(|&i| rec[i].to_string()).collect()
            })
            .collect()
    };
    let whole = rows(&out.join("runs.csv"));
    assert_eq!(whole.len(), 6);
    assert_eq!(whole, rows(&merged));
    // the swept values are in the rows, grid order (last field fastest)
    assert_eq!(whole[0][2], "4000.0");
    assert_eq!(whole[1][2], "4000.0");
    assert_eq!(whole[0][3], "50.0");
    assert_eq!(whole[1][3], "100.0");
    assert!(out
        .join("max_abs_pitch_deg_vs_controller-vmc-kpz.png")
        .exists());
    // merging a shard twice is an error
    let o = wlv(&[
        "sweep",
        "merge",
        "--out",
        merged.to_str().unwrap(),
        shard(1).to_str().unwrap(),
        shard(1).to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}
