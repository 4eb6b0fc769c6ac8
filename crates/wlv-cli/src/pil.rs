//! Processor-in-the-loop: the robot's whole software on the Cortex-M4F image under QEMU
//! (`firmware/m4f-qemu/src/bin/pil.rs`), in lockstep with the simulated plant. Each control
//! period the plant sends the robot's input in one frame over a named pipe and waits for the
//! command frame (`wlv_ctrl::trace::lockstep`); the torques the plant applies are the MCU's.
//!
//! The host keeps a mirror of the same software, built from the same description the MCU got:
//! each MCU command must equal the mirror's bit for bit, or the run stops there with the word
//! that differs. The logs' report and controller internals (the virtual posture, the
//! estimates) are the mirror's, which is the MCU's exactly while the commands agree.

use crate::Error;
use anyhow::anyhow;
use std::fs::File;
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::sync::mpsc::{channel, Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::{Duration, Instant};
use wlv_ctrl::trace::lockstep::{
    bytes_to_words, words_to_bytes, Answer, LinkError, SensorFrame, ANSWER_FRAME_WORDS, END_MAGIC,
    LOCKSTEP_VERSION, SENSOR_FRAME_WORDS, SENSOR_MAGIC,
};
use wlv_ctrl::trace::{encode_output, encode_robot_input, trace_header, trace_robot, OUTPUT_NAMES};
use wlv_ctrl::{Diagnostics, OnBoard, Robot, RobotInput, RobotOutput};
use wlv_sim::SimConfig;

/// How long the MCU may take to start, and to answer a frame, before the run stops.
const START_TIMEOUT: Duration = Duration::from_secs(60);
const ANSWER_TIMEOUT: Duration = Duration::from_secs(20);
/// One SysTick tick of the MPS2 under `-icount shift=0`, instructions.
pub const INSTRUCTIONS_PER_TICK: u64 = 40;
/// The clock a real board's figures are stated at (an STM32F4's), Hz.
pub const MCU_CLOCK_HZ: f64 = 168e6;

/// Where the image and QEMU are.
#[derive(Clone, Debug)]
pub struct PilOptions {
    /// The firmware image; `None`: build it (`cargo build --release --bin pil` in the
    /// repository's `firmware/m4f-qemu`).
    pub image: Option<PathBuf>,
    /// The QEMU binary.
    pub qemu: String,
}

/// What the MCU said of its run (its last frame), and the link's own figures.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct PilReport {
    /// The image run.
    pub image: String,
    /// Control steps the MCU ran.
    pub steps: u64,
    /// Instructions a step on the MCU, the mean (SysTick counts in 40s).
    pub mean_instructions: f64,
    /// The worst step's instructions.
    pub max_instructions: u64,
    /// The step's share of a control period at [`MCU_CLOCK_HZ`], at one instruction a cycle.
    pub load_at_168_mhz: f64,
    /// The stack's high-water mark, bytes.
    pub stack_bytes: u64,
    /// The software's state, bytes.
    pub robot_bytes: u64,
    /// Control steps a second of wall time, the plant and the MCU together.
    pub lockstep_steps_per_s: f64,
}

/// The repository's firmware folder, where this binary was built from.
fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../firmware/m4f-qemu")
}

/// The image to run: the one given, or the repository's, built now (a no-op when current).
pub fn image(opts: &PilOptions) -> Result<PathBuf, Error> {
    if let Some(p) = &opts.image {
        return if p.is_file() {
            Ok(p.clone())
        } else {
            Err(Error::input(anyhow!(
                "--pil {}: no such firmware image",
                p.display()
            )))
        };
    }
    let dir = firmware_dir();
    if !dir.join("Cargo.toml").is_file() {
        return Err(Error::input(anyhow!(
            "--pil: no firmware folder at {} to build the image from; give the image's path \
             (--pil IMAGE, built by `cargo build --release --bin pil` in firmware/m4f-qemu)",
            dir.display()
        )));
    }
    // (its own target folder, whatever CARGO_TARGET_DIR the caller has)
    let target = dir.join("target");
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .args([
            "build",
            "--release",
            "--quiet",
            "--bin",
            "pil",
            "--target-dir",
        ])
        .arg(&target)
        .current_dir(&dir)
        .output()
        .map_err(|e| Error::input(anyhow!("--pil: cannot run cargo to build the image: {e}")))?;
    if !out.status.success() {
        return Err(Error::input(anyhow!(
            "--pil: building the image failed (is the thumbv7em-none-eabihf target installed? \
             `rustup target add thumbv7em-none-eabihf`):\n{}",
            String::from_utf8_lossy(&out.stderr)
        )));
    }
    Ok(target.join("thumbv7em-none-eabihf/release/pil"))
}

/// Whether QEMU can be run.
pub fn qemu_found(qemu: &str) -> bool {
    Command::new(qemu)
        .arg("--version")
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

/// QEMU running `image` on the MPS2-AN386 (a Cortex-M4F) with `-icount shift=0`, its
/// semihosting command line the two pipes' paths: from the plant, to the plant.
pub fn qemu_command(qemu: &str, image: &Path, to_mcu: &Path, from_mcu: &Path) -> Command {
    let mut c = Command::new(qemu);
    c.args(["-M", "mps2-an386", "-cpu", "cortex-m4", "-display", "none"])
        .args(["-serial", "null", "-monitor", "none", "-icount", "shift=0"])
        .arg("-semihosting-config")
        .arg(format!(
            "enable=on,target=native,arg={},arg={}",
            to_mcu.display(),
            from_mcu.display()
        ))
        .arg("-kernel")
        .arg(image);
    c
}

/// What the run and the plant share: why the link failed, and the MCU's report at the end.
#[derive(Debug, Default)]
pub struct PilShared {
    /// Set once, when the link fails: the run stops with it.
    pub failure: Arc<OnceLock<String>>,
    /// The MCU's figures, written when the link closes.
    pub report: Mutex<Option<PilReport>>,
}

/// The robot's software on the MCU, as the plant sees it.
pub struct Pil {
    mirror: Robot<f32>,
    output: RobotOutput<f32>,
    to_mcu: File,
    answers: Receiver<Result<[u32; ANSWER_FRAME_WORDS], String>>,
    child: Child,
    counter: u32,
    dt_ns: f64,
    ticks: (u64, u64),
    started: Instant,
    image: String,
    robot_bytes: u64,
    shared: Arc<PilShared>,
    _dir: tempfile::TempDir,
}

/// Makes a named pipe (with coreutils' `mkfifo`: the workspace has no unsafe code for
/// libc's).
pub fn fifo(path: &Path) -> anyhow::Result<()> {
    let out = Command::new("mkfifo")
        .arg("-m")
        .arg("600")
        .arg(path)
        .output()
        .map_err(|e| anyhow!("cannot run mkfifo: {e}"))?;
    if !out.status.success() {
        return Err(anyhow!(
            "cannot make the pipe {}: {}",
            path.display(),
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    Ok(())
}

/// QEMU stopped (or is stopped now): what happened, its exit status and its error output.
fn gone(child: &mut Child, what: &str) -> String {
    let _ = child.kill();
    let status = child.wait().map(|s| s.to_string()).unwrap_or_default();
    let mut err = String::new();
    if let Some(mut e) = child.stderr.take() {
        let _ = e.read_to_string(&mut err);
    }
    let err = err.trim();
    if err.is_empty() {
        format!("QEMU {what} ({status})")
    } else {
        format!("QEMU {what} ({status}): {err}")
    }
}

impl Pil {
    /// Starts the image under QEMU for `config`'s software and waits until it runs it.
    pub fn start(config: &SimConfig, opts: &PilOptions) -> Result<(Self, Arc<PilShared>), Error> {
        if config.policy.is_some() {
            return Err(Error::input(anyhow!(
                "--pil: the firmware in the loop runs the scenario's controller without a \
                 learned policy; remove `[policy]` (firmware/m4f-qemu/run.sh's policy mode \
                 replays one on the MCU)"
            )));
        }
        if !qemu_found(&opts.qemu) {
            return Err(Error::input(anyhow!(
                "--pil: {} not found (apt-get install qemu-system-arm)",
                opts.qemu
            )));
        }
        let image = image(opts)?;
        let run = |e: anyhow::Error| Error::run(e.context("processor in the loop"));
        let course = wlv_sim::course_plan(config).map_err(|e| Error::input(anyhow!("{e}")))?;
        let supervisor = config.supervisor.as_ref().map(|s| s.params);
        let header = trace_header(0, &config.controller, supervisor.as_ref(), course.as_ref());
        let mirror = trace_robot(&header).map_err(|e| {
            Error::input(anyhow!(
                "the robot's software cannot be described to the MCU: {e:?}"
            ))
        })?;
        let dir = tempfile::tempdir().map_err(|e| run(e.into()))?;
        let (to_mcu_path, from_mcu_path) = (dir.path().join("in"), dir.path().join("out"));
        fifo(&to_mcu_path).map_err(run)?;
        fifo(&from_mcu_path).map_err(run)?;
        let child = qemu_command(&opts.qemu, &image, &to_mcu_path, &from_mcu_path)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .map_err(|e| run(anyhow!("cannot start {}: {e}", opts.qemu)))?;
        // each pipe's open waits for its other end: in threads, so that a QEMU that never
        // opens them shows as a timeout, not a hang
        let (opened_tx, opened) = channel();
        let path = to_mcu_path.clone();
        std::thread::spawn(move || {
            let _ = opened_tx.send(File::options().write(true).open(path));
        });
        let (answers_tx, answers) = channel();
        let path = from_mcu_path.clone();
        std::thread::spawn(move || {
            let mut f = match File::open(&path) {
                Ok(f) => f,
                Err(e) => {
                    let _ = answers_tx.send(Err(format!("cannot open the MCU's pipe: {e}")));
                    return;
                }
            };
            let mut bytes = [0u8; 4 * ANSWER_FRAME_WORDS];
            loop {
                let frame = match f.read_exact(&mut bytes) {
                    Ok(()) => {
                        let mut w = [0u32; ANSWER_FRAME_WORDS];
                        bytes_to_words(&bytes, &mut w);
                        Ok(w)
                    }
                    Err(_) => Err("the MCU closed its pipe".to_string()),
                };
                let end = frame.is_err();
                if answers_tx.send(frame).is_err() || end {
                    return;
                }
            }
        });
        let mut child = child;
        let deadline = Instant::now() + START_TIMEOUT;
        let to_mcu = loop {
            match opened.recv_timeout(Duration::from_millis(50)) {
                Ok(Ok(f)) => break f,
                Ok(Err(e)) => return Err(run(anyhow!("cannot open the pipe to the MCU: {e}"))),
                Err(_) if Instant::now() > deadline => {
                    return Err(run(anyhow!(
                        "{}",
                        gone(&mut child, "did not start in time")
                    )))
                }
                Err(_) => {
                    if let Ok(Some(_)) = child.try_wait() {
                        return Err(run(anyhow!(
                            "{}",
                            gone(&mut child, "stopped before it ran")
                        )));
                    }
                }
            }
        };
        let mut pil = Self {
            // before the first step, the software's report at its start (the course's pose)
            output: *OnBoard::output(&mirror),
            mirror,
            to_mcu,
            answers,
            child,
            counter: 0,
            dt_ns: config.control_dt_s * 1e9,
            ticks: (0, 0),
            started: Instant::now(),
            image: image.display().to_string(),
            robot_bytes: 0,
            shared: Arc::new(PilShared::default()),
            _dir: dir,
        };
        pil.send(&header).map_err(|e| run(anyhow!("{e}")))?;
        match pil
            .receive(START_TIMEOUT)
            .map_err(|e| run(anyhow!("{e}")))?
        {
            Answer::Ready(r) if r.version == LOCKSTEP_VERSION => {
                pil.robot_bytes = u64::from(r.robot_bytes);
            }
            Answer::Ready(r) => {
                return Err(run(anyhow!(
                    "the image speaks lockstep version {}, this wlv {LOCKSTEP_VERSION}: rebuild it",
                    r.version
                )))
            }
            other => return Err(run(anyhow!("{}", pil.refused(&other)))),
        }
        pil.started = Instant::now();
        let shared = pil.shared.clone();
        Ok((pil, shared))
    }

    /// QEMU's end in words, with its error output.
    fn gone(&mut self, what: &str) -> String {
        gone(&mut self.child, what)
    }

    /// An answer that was not the one asked for, in words.
    fn refused(&self, a: &Answer) -> String {
        match a {
            Answer::Error(e) => format!(
                "the MCU refused frame {}: {}",
                e.counter,
                LinkError::from_code(e.code).map_or("an unknown error", LinkError::describe)
            ),
            other => format!("the MCU answered out of turn: {other:?}"),
        }
    }

    fn send(&mut self, bytes: &[u8]) -> Result<(), String> {
        match self.to_mcu.write_all(bytes) {
            Ok(()) => Ok(()),
            // (a QEMU that died leaves the pipe without a reader: say what became of it)
            Err(e) => Err(self.gone(&format!("stopped reading its pipe ({e})"))),
        }
    }

    fn receive(&mut self, timeout: Duration) -> Result<Answer, String> {
        match self.answers.recv_timeout(timeout) {
            Ok(Ok(w)) => Answer::decode(&w)
                .ok_or_else(|| format!("the MCU sent a frame of unknown magic {:#010x}", w[0])),
            Ok(Err(e)) => Err(self.gone(&format!("stopped answering: {e}"))),
            Err(RecvTimeoutError::Timeout) => {
                Err(self.gone(&format!("did not answer within {} s", timeout.as_secs())))
            }
            Err(RecvTimeoutError::Disconnected) => Err(self.gone("closed its pipe")),
        }
    }

    /// One period over the link: the MCU's command, checked against the mirror's.
    fn exchange(&mut self, input: &RobotInput<f32>) -> Result<(), String> {
        let want = *self.mirror.step(input);
        let frame = SensorFrame {
            magic: SENSOR_MAGIC,
            counter: self.counter,
            t_ns: (f64::from(self.counter) * self.dt_ns).round() as u64,
            input: encode_robot_input(input),
        };
        let mut bytes = [0u8; 4 * SENSOR_FRAME_WORDS];
        words_to_bytes(&frame.encode(), &mut bytes);
        self.send(&bytes)?;
        let command = match self.receive(ANSWER_TIMEOUT)? {
            Answer::Command(c) if c.counter == self.counter => c,
            Answer::Command(c) => {
                return Err(format!(
                    "the MCU answered frame {} to frame {} (a frame lost or repeated)",
                    c.counter, self.counter
                ))
            }
            other => return Err(self.refused(&other)),
        };
        let host = encode_output(&want.command);
        if let Some(k) = (0..host.len()).find(|&k| host[k] != command.output[k]) {
            return Err(format!(
                "the MCU's command at step {} differs from the host's: {} is {:#010x} on the MCU, \
                 {:#010x} on the host",
                self.counter, OUTPUT_NAMES[k], command.output[k], host[k]
            ));
        }
        self.output = want;
        self.ticks.0 += u64::from(command.ticks);
        self.ticks.1 = self.ticks.1.max(u64::from(command.ticks));
        self.counter = self.counter.wrapping_add(1);
        Ok(())
    }

    /// Ends the link: the MCU's totals, into the shared report.
    fn close(&mut self) {
        let wall = self.started.elapsed().as_secs_f64();
        let mut report = PilReport {
            image: self.image.clone(),
            steps: u64::from(self.counter),
            robot_bytes: self.robot_bytes,
            lockstep_steps_per_s: f64::from(self.counter) / wall.max(f64::MIN_POSITIVE),
            ..PilReport::default()
        };
        if self.shared.failure.get().is_none() {
            let end = SensorFrame {
                magic: END_MAGIC,
                counter: self.counter,
                t_ns: 0,
                input: [0; wlv_ctrl::trace::ROBOT_INPUT_WORDS],
            };
            let mut bytes = [0u8; 4 * SENSOR_FRAME_WORDS];
            words_to_bytes(&end.encode(), &mut bytes);
            if self.send(&bytes).is_ok() {
                if let Ok(Answer::End(e)) = self.receive(ANSWER_TIMEOUT) {
                    report.stack_bytes = u64::from(e.stack_bytes);
                    report.steps = u64::from(e.steps);
                }
            }
        }
        let steps = report.steps.max(1) as f64;
        report.mean_instructions = self.ticks.0 as f64 * INSTRUCTIONS_PER_TICK as f64 / steps;
        report.max_instructions = self.ticks.1 * INSTRUCTIONS_PER_TICK;
        report.load_at_168_mhz = report.mean_instructions / (MCU_CLOCK_HZ * self.dt_ns * 1e-9);
        if let Ok(mut r) = self.shared.report.lock() {
            *r = Some(report);
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

impl OnBoard<f32> for Pil {
    fn step(&mut self, input: &RobotInput<f32>) -> &RobotOutput<f32> {
        if self.shared.failure.get().is_some() {
            // stopped: nothing more goes to the motors until the run ends
            self.output = RobotOutput::default();
            return &self.output;
        }
        if let Err(e) = self.exchange(input) {
            let _ = self.shared.failure.set(e);
            self.output = RobotOutput::default();
        }
        &self.output
    }

    fn output(&self) -> &RobotOutput<f32> {
        &self.output
    }

    fn diagnostics(&self) -> Option<&Diagnostics<f32>> {
        OnBoard::diagnostics(&self.mirror)
    }

    fn odometry(&self) -> Option<&wlv_ctrl::guidance::Odometry<f32>> {
        OnBoard::odometry(&self.mirror)
    }
}

impl Drop for Pil {
    fn drop(&mut self) {
        self.close();
    }
}
