//! Processor-in-the-loop (`wlv run --pil`): the robot's software on the Cortex-M4F image under
//! QEMU drives the simulated plant in lockstep. Needs qemu-system-arm and the
//! thumbv7em-none-eabihf target: without them each test says so and is skipped, unless
//! `WLV_REQUIRE_QEMU` is set (CI sets it), where it fails instead.

use crate::common::{text, wlv};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use wlv_cli::pil::{image, qemu_found, PilOptions};

/// The image, built now; `None` (and a message) where it cannot be run here.
fn pil_image() -> Option<PathBuf> {
    let require = std::env::var_os("WLV_REQUIRE_QEMU").is_some();
    let skip = |why: String| {
        assert!(!require, "WLV_REQUIRE_QEMU is set but {why}");
        eprintln!("skipped: {why}");
        None
    };
    if !qemu_found("qemu-system-arm") {
        return skip("qemu-system-arm is not installed".into());
    }
    match image(&PilOptions {
        image: None,
        qemu: "qemu-system-arm".into(),
    }) {
        Ok(p) => Some(p),
        Err(e) => skip(format!("the image cannot be built: {e}")),
    }
}

/// `wlv run SCENARIO --variant V` into `dir`, with `extra` arguments.
fn run(scenario: &str, variant: &str, dir: &Path, extra: &[&str]) -> std::process::Output {
    let mut args = vec!["run", scenario, "--variant", variant, "--quiet", "--out"];
    args.push(dir.to_str().unwrap());
    args.extend_from_slice(extra);
    wlv(&args)
}

fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(dir.join("summary.json")).unwrap()).unwrap()
}

/// Terrain 2 (`skyhook-robust`) and the figure-eight course from rest (dead reckoning,
/// guidance and controller: the whole stack) on the MCU give the host run's logs bit for bit:
/// the MCAP and the CSV are the same bytes. The MCU's figures are in summary.json.
#[test]
fn the_mcu_in_the_loop_drives_the_plant_as_the_host_does() {
    let Some(image) = pil_image() else { return };
    let dir = tempfile::tempdir().unwrap();
    for (scenario, steps) in [("terrain-2", 20_000), ("course-figure-eight", 38_670)] {
        let (host, pil) = (dir.path().join("host"), dir.path().join("pil"));
        let o = run(scenario, "skyhook-robust", &host, &[]);
        assert!(o.status.success(), "{}", text(&o));
        let flag = format!("--pil={}", image.display());
        let o = run(scenario, "skyhook-robust", &pil, &[&flag]);
        assert!(o.status.success(), "{}", text(&o));
        assert!(text(&o).contains("processor in the loop"), "{}", text(&o));
        for file in ["skyhook-robust.mcap", "skyhook-robust.csv"] {
            let (a, b) = (
                std::fs::read(host.join(file)).unwrap(),
                std::fs::read(pil.join(file)).unwrap(),
            );
            assert!(
                a == b,
                "{scenario}: {file} differs between the host and the MCU"
            );
        }
        let s = summary(&pil);
        let p = &s["runs"][0]["pil"];
        assert_eq!(p["steps"], steps, "{scenario}: {p}");
        let mean = p["mean_instructions"].as_f64().unwrap();
        let max = p["max_instructions"].as_f64().unwrap();
        assert!(
            mean > 1000.0 && mean <= max && max < 10_000.0,
            "{scenario}: {p}"
        );
        assert!(p["lockstep_steps_per_s"].as_f64().unwrap() > 0.0, "{p}");
        assert!(summary(&host)["runs"][0].get("pil").is_none());
    }
}

/// QEMU killed in the middle of the run (a wrapper that gives it two seconds): the run fails
/// with the reason, exit 1, and its MCAP is whole (closed, with its summary section), holding
/// what ran.
#[test]
fn a_qemu_that_dies_fails_the_run_and_keeps_its_logs() {
    let Some(image) = pil_image() else { return };
    let dir = tempfile::tempdir().unwrap();
    let wrapper = dir.path().join("qemu-for-two-seconds");
    std::fs::write(
        &wrapper,
        "#!/bin/sh\n[ \"$1\" = --version ] && exec qemu-system-arm --version\n\
         exec timeout -s KILL 2 qemu-system-arm \"$@\"\n",
    )
    .unwrap();
    std::process::Command::new("chmod")
        .arg("+x")
        .arg(&wrapper)
        .status()
        .unwrap();
    let out = dir.path().join("run");
    let flag = format!("--pil={}", image.display());
    let qemu = wrapper.to_str().unwrap();
    // long enough (5.5 s here) that two seconds of QEMU do not finish it
    let o = run(
        "course-figure-eight",
        "skyhook-robust",
        &out,
        &[&flag, "--qemu", qemu],
    );
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    let r = &summary(&out)["runs"][0];
    assert_eq!(r["outcome"], "failed", "{r}");
    let why = r["failure"].as_str().unwrap();
    assert!(
        why.contains("processor in the loop") && why.contains("QEMU"),
        "{why}"
    );
    let t = r["failure_time_s"].as_f64().unwrap();
    assert!(t > 0.0 && t < 44.0, "{r}");
    // the MCAP is whole: its footer's magic at the end, and the summary's statistics
    let mut bytes = Vec::new();
    std::fs::File::open(out.join("skyhook-robust.mcap"))
        .unwrap()
        .read_to_end(&mut bytes)
        .unwrap();
    assert!(bytes.ends_with(b"\x89MCAP0\r\n"), "the MCAP is not closed");
    let summary = mcap::Summary::read(&bytes)
        .unwrap()
        .expect("a summary section");
    let stats = summary.stats.expect("statistics");
    assert!(stats.message_count > 100, "{stats:?}");
}

/// The link's own checks, at the frame level against the image: a frame whose counter is not
/// the next (a repeated one) is refused with the counter error and the image stops; a frame of
/// another magic likewise.
#[test]
fn the_mcu_refuses_a_repeated_frame_and_a_foreign_one() {
    use wlv_ctrl::trace::lockstep::{
        bytes_to_words, words_to_bytes, Answer, LinkError, SensorFrame, ANSWER_FRAME_WORDS,
        SENSOR_FRAME_WORDS, SENSOR_MAGIC,
    };
    let Some(image) = pil_image() else { return };
    let header = wlv_ctrl::trace::trace_header(0, &wlv_ctrl::Params::default(), None, None);
    let input = wlv_ctrl::trace::encode_robot_input(&wlv_ctrl::RobotInput {
        sensors: wlv_ctrl::Sensors {
            dt_s: 0.001,
            ..Default::default()
        },
        setpoint: wlv_ctrl::Setpoint::standing(0.335),
        ..Default::default()
    });
    for (frames, refused, code) in [
        // 0, 1, then 1 again
        (
            vec![(SENSOR_MAGIC, 0), (SENSOR_MAGIC, 1), (SENSOR_MAGIC, 1)],
            2,
            LinkError::Counter,
        ),
        // 0, then a frame that is not a sensor frame
        (
            vec![(SENSOR_MAGIC, 0), (0x1234_5678, 1)],
            1,
            LinkError::Magic,
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let (to, from) = (dir.path().join("in"), dir.path().join("out"));
        for p in [&to, &from] {
            wlv_cli::pil::fifo(p).unwrap();
        }
        let mut qemu = wlv_cli::pil::qemu_command("qemu-system-arm", &image, &to, &from)
            .spawn()
            .unwrap();
        let mut tx = std::fs::File::options().write(true).open(&to).unwrap();
        let mut rx = std::fs::File::open(&from).unwrap();
        let mut answer = || {
            let mut b = [0u8; 4 * ANSWER_FRAME_WORDS];
            rx.read_exact(&mut b).unwrap();
            let mut w = [0u32; ANSWER_FRAME_WORDS];
            bytes_to_words(&b, &mut w);
            Answer::decode(&w).unwrap()
        };
        tx.write_all(&header).unwrap();
        assert!(matches!(answer(), Answer::Ready(_)));
        for (i, &(magic, counter)) in frames.iter().enumerate() {
            let f = SensorFrame {
                magic,
                counter,
                t_ns: u64::from(counter) * 1_000_000,
                input,
            };
            let mut b = [0u8; 4 * SENSOR_FRAME_WORDS];
            words_to_bytes(&f.encode(), &mut b);
            tx.write_all(&b).unwrap();
            match answer() {
                Answer::Command(c) if i < refused => assert_eq!(c.counter, counter),
                Answer::Error(e) if i == refused => {
                    assert_eq!(LinkError::from_code(e.code), Some(code), "{e:?}");
                    assert_eq!(e.counter, refused as u32, "the counter it expected");
                }
                other => panic!("frame {i}: {other:?}"),
            }
        }
        let status = qemu.wait().unwrap();
        assert!(!status.success(), "the image went on after refusing");
    }
}
