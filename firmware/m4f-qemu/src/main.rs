//! wlv-ctrl on a Cortex-M4F, unchanged: the robot's whole software of a recorded run (its
//! controller in any mode, its supervisor, its course with guidance and dead reckoning: all in
//! the trace's header) runs over the run's records (what the robot measured and its operator
//! asked, one control period each), and every command is printed as f32 bits through
//! semihosting, for `wlv replay --trace TRACE --compare OUTPUT` to check bit for bit against the
//! host.
//!
//! The trace is read from the host, a record at a time, through semihosting (`SYS_OPEN`,
//! `SYS_READ`): its path is the image's command line (`qemu ... -semihosting-config
//! enable=on,target=native,arg=TRACE`), so one image replays any trace, however long.
//!
//! Built with `--features policy`, the image takes a second path on the command line
//! (`arg=TRACE,arg=POLICY`): a learned policy's file (`wlv replay LOG --export-trace TRACE
//! --export-policy POLICY`), read once into RAM, that runs on top of the trace's controller
//! (`wlv_ctrl::policy::Learned` over an `Mlp`), for `wlv replay --trace TRACE --policy POLICY
//! --compare OUTPUT`. It is a build of its own so that the other modes' images hold one
//! software type, as a robot's firmware does: with two, the controller's step is no longer
//! inlined into the robot's, and every mode's step costs 30 to 200 instructions more.
//!
//! Output lines: `C <step> <30 hex words>` (the words of `wlv_ctrl::trace::encode_output`), then
//! `I <key> <value>` lines: steps, SysTick ticks per step (under `qemu -icount shift=0` one tick
//! is 40 instructions at the MPS2's 25 MHz), the stack's high-water mark and the software's size.

#![no_std]
#![no_main]

use core::fmt::Write;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use panic_semihosting as _;
#[cfg(feature = "policy")]
use wlv_ctrl::policy::{Learned, Mlp};
use wlv_ctrl::trace::{
    decode_robot_input, encode_output, trace_count, trace_robot, ROBOT_INPUT_WORDS,
    TRACE_HEADER_BYTES,
};
#[cfg(feature = "policy")]
use wlv_ctrl::trace::{trace_robot_with, PolicyHeader, POLICY_HEADER_WORDS};
use wlv_ctrl::{Controller, Robot, RobotInput, RobotOutput, VehicleController};

mod host;
mod line;
mod stack;
use line::Line;

fn emit(out: &mut hio::HostStream, args: core::fmt::Arguments<'_>) {
    let mut line = Line {
        buf: [0; 400],
        len: 0,
    };
    if line.write_fmt(args).is_ok() {
        let _ = out.write_all(line.buf.get(..line.len).unwrap_or(&[]));
    }
}

fn fail(out: &mut hio::HostStream, why: &str) -> ! {
    emit(out, format_args!("E {why}\n"));
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

#[entry]
fn main() -> ! {
    let Ok(mut out) = hio::hstdout() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {
            cortex_m::asm::wfi();
        }
    };
    let (bottom, sp) = stack::paint_stack();
    let mut line = [0u8; 256];
    let Some(line) = host::command_line(&mut line) else {
        fail(
            &mut out,
            "no trace: give its path as the command line (-semihosting-config ...,arg=TRACE)",
        );
    };
    // `TRACE` or `TRACE POLICY`
    let (trace_path, policy_path) = match line.iter().position(|&b| b == b' ') {
        Some(i) => (&line[..i], line.get(i + 1..).filter(|p| !p.is_empty())),
        None => (line, None),
    };
    let (trace, count, header) = open_trace(&mut out, trace_path);
    match policy_path {
        None => match trace_robot(&header) {
            Ok(robot) => replay_and_report(out, trace, count, robot, bottom, sp),
            Err(_) => fail(
                &mut out,
                "the trace's software is refused (its words or ranges)",
            ),
        },
        #[cfg(not(feature = "policy"))]
        Some(_) => fail(
            &mut out,
            "this image has no policy mode (build it with `--features policy`)",
        ),
        #[cfg(feature = "policy")]
        Some(path) => {
            let (policy, params) = read_policy(&mut out, path);
            let Ok(mlp) = Mlp::new(policy.widths(), policy.activation, params) else {
                fail(
                    &mut out,
                    "the policy's network is refused (its shape or values)",
                );
            };
            let wrap = |c: Controller<f32>, v| {
                Learned::new(c, mlp, policy.kind, policy.scale, policy.every, v)
            };
            match trace_robot_with(&header, wrap) {
                Ok(robot) => replay_and_report(out, trace, count, robot, bottom, sp),
                Err(_) => fail(
                    &mut out,
                    "the trace's software is refused (its words or ranges)",
                ),
            }
        }
    }
}

/// Replays the trace through `robot`, reports and exits.
fn replay_and_report<C: VehicleController<f32> + Mode>(
    mut out: hio::HostStream,
    mut trace: host::File,
    count: usize,
    mut robot: Robot<f32, C>,
    bottom: usize,
    sp: usize,
) -> ! {
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        fail(&mut out, "no peripherals");
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
    let timing = replay(&mut out, &mut trace, count, &mut robot);
    report(&mut out, &robot, &timing, stack::stack_used(bottom, sp));
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

/// The trace at `path`, opened at its first record, its record count and its header (the
/// software it describes).
fn open_trace(
    out: &mut hio::HostStream,
    path: &[u8],
) -> (host::File, usize, [u8; TRACE_HEADER_BYTES]) {
    let Some(mut trace) = host::File::open(path) else {
        fail(out, "cannot open the trace named on the command line");
    };
    let mut header = [0u8; TRACE_HEADER_BYTES];
    if !trace.read_exact(&mut header) {
        fail(out, "the trace is shorter than a header");
    }
    let Some(count) = trace_count(&header) else {
        fail(out, "the trace is not a wlv trace of this layout");
    };
    (trace, count, header)
}

/// The most parameters a policy here has (1 MiB of the 4 MiB of RAM).
#[cfg(feature = "policy")]
const MAX_PARAMS: usize = 1 << 18;

/// The policy file at `path`: its header, and its parameters read into RAM (once, before the
/// replay: they stay there, as a robot would keep them in flash).
#[cfg(feature = "policy")]
fn read_policy(out: &mut hio::HostStream, path: &[u8]) -> (PolicyHeader, &'static [f32]) {
    static mut PARAMS: [f32; MAX_PARAMS] = [0.0; MAX_PARAMS];
    let Some(mut file) = host::File::open(path) else {
        fail(out, "cannot open the policy named on the command line");
    };
    let mut bytes = [0u8; 4 * POLICY_HEADER_WORDS];
    let mut words = [0u32; POLICY_HEADER_WORDS];
    if !file.read_exact(&mut bytes) {
        fail(out, "the policy is shorter than a header");
    }
    for (w, b) in words.iter_mut().zip(bytes.chunks_exact(4)) {
        *w = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    }
    let Some(header) = PolicyHeader::decode(&words) else {
        fail(out, "the policy is not a wlv policy of this layout");
    };
    let n = header.params();
    // SAFETY: taken once, here, before anything else can see it (a single-threaded image
    // without interrupts that touch it)
    let params = unsafe { &mut *core::ptr::addr_of_mut!(PARAMS) };
    let Some(params) = params.get_mut(..n) else {
        fail(out, "the policy has more parameters than this image keeps");
    };
    let mut chunk = [0u8; 4 * 256];
    for block in params.chunks_mut(256) {
        let bytes = &mut chunk[..4 * block.len()];
        if !file.read_exact(bytes) {
            fail(out, "the policy ends before its header's parameter count");
        }
        for (p, b) in block.iter_mut().zip(bytes.chunks_exact(4)) {
            *p = f32::from_bits(u32::from_le_bytes([b[0], b[1], b[2], b[3]]));
        }
    }
    (header, params)
}

/// What the report calls the software's controller.
trait Mode {
    fn mode(&self) -> &'static str;
}

impl Mode for Controller<f32> {
    fn mode(&self) -> &'static str {
        self.params().mode.name()
    }
}

#[cfg(feature = "policy")]
impl<P> Mode for Learned<Controller<f32>, P> {
    fn mode(&self) -> &'static str {
        "policy"
    }
}

/// SysTick ticks over the replay: steps, total, the worst step.
struct Timing {
    steps: usize,
    total: u64,
    worst: u32,
}

/// Steps the robot over the trace's records, printing each command and timing each step.
fn replay<C: VehicleController<f32>>(
    out: &mut hio::HostStream,
    trace: &mut host::File,
    count: usize,
    robot: &mut Robot<f32, C>,
) -> Timing {
    let mut t = Timing {
        steps: 0,
        total: 0,
        worst: 0,
    };
    let mut record = [0u8; 4 * ROBOT_INPUT_WORDS];
    while t.steps < count && trace.read_exact(&mut record) {
        let Some(input) = decode_robot_input(&words(&record)) else {
            fail(out, "a record holds an unknown request or pose-fix flag");
        };
        let before = cortex_m::peripheral::SYST::get_current();
        let output = robot_step(robot, core::hint::black_box(&input));
        let after = cortex_m::peripheral::SYST::get_current();
        let ticks = before.wrapping_sub(after) & 0x00FF_FFFF;
        t.total += u64::from(ticks);
        t.worst = t.worst.max(ticks);
        print_command(out, t.steps, output);
        t.steps += 1;
    }
    if t.steps < count {
        fail(out, "the trace ends before its header's record count");
    }
    t
}

/// The `I` lines: what ran, how long its steps took, the stack and the software's size.
fn report<C: VehicleController<f32> + Mode>(
    out: &mut hio::HostStream,
    robot: &Robot<f32, C>,
    t: &Timing,
    stack_used: usize,
) {
    let supervised = u8::from(robot.output().report.supervisor.is_some());
    emit(out, format_args!("I mode {}\n", robot.controller().mode()));
    emit(out, format_args!("I supervised {supervised}\n"));
    emit(
        out,
        format_args!("I course {}\n", u8::from(robot.guidance().is_some())),
    );
    emit(out, format_args!("I steps {}\n", t.steps));
    emit(out, format_args!("I systick_ticks_total {}\n", t.total));
    emit(out, format_args!("I systick_ticks_max_step {}\n", t.worst));
    emit(out, format_args!("I stack_high_water_bytes {stack_used}\n"));
    emit(
        out,
        format_args!("I robot_bytes {}\n", core::mem::size_of::<Robot<f32, C>>()),
    );
}

/// The little-endian words of a record.
fn words(bytes: &[u8; 4 * ROBOT_INPUT_WORDS]) -> [u32; ROBOT_INPUT_WORDS] {
    let mut w = [0u32; ROBOT_INPUT_WORDS];
    for (slot, b) in w.iter_mut().zip(bytes.chunks_exact(4)) {
        *slot = u32::from_le_bytes([b[0], b[1], b[2], b[3]]);
    }
    w
}

/// `C <step> <30 hex words>`.
fn print_command(out: &mut hio::HostStream, step: usize, output: &RobotOutput<f32>) {
    let mut line = Line {
        buf: [0; 400],
        len: 0,
    };
    let _ = write!(line, "C {step}");
    for w in encode_output(&output.command) {
        let _ = write!(line, " {w:08x}");
    }
    let _ = line.write_str("\n");
    let _ = out.write_all(line.buf.get(..line.len).unwrap_or(&[]));
}

/// One step of the robot's software, kept out of line so that a profile (QEMU's `-d exec`) can
/// tell the step's instructions from the replay loop's.
#[inline(never)]
fn robot_step<'a, C: VehicleController<f32>>(
    robot: &'a mut Robot<f32, C>,
    input: &RobotInput<f32>,
) -> &'a RobotOutput<f32> {
    robot.step(input)
}
