//! wlv-ctrl on a Cortex-M4F, unchanged: the controller of a recorded run (its parameters are
//! in the trace: any mode, estimator and steering) runs over the run's sensor trace (built into
//! the image: `WLV_TRACE`, default `trace.bin`, an `attitude` run of terrain 2), and every
//! command is printed as f32 bits through semihosting, for
//! `wlv replay --trace TRACE --compare OUTPUT` to check bit for bit against the host.
//!
//! Output lines: `C <step> <30 hex words>` (the words of `wlv_ctrl::trace::encode_output`), then
//! `I <key> <value>` lines: steps, SysTick ticks per step (under `qemu -icount shift=0` one tick
//! is 40 instructions at the MPS2's 25 MHz), and the stack's high-water mark.

#![no_std]
#![no_main]

use core::fmt::Write;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use panic_semihosting as _;
use wlv_ctrl::trace::{
    decode_input, encode_output, trace_params, trace_records, trace_supervisor, TraceController,
    OUTPUT_WORDS,
};
use wlv_ctrl::{Command, Controller, Sensors, Setpoint};

/// The trace, written by `wlv replay LOG --export-trace FILE` (build.rs names the file).
static TRACE: &[u8] = include_bytes!(env!("WLV_TRACE_PATH"));

/// Most steps the image holds results for (2.5 s at 1 kHz, with room).
const MAX_STEPS: usize = 4000;

/// Every command, filled before anything is printed so printing does not disturb the timing.
static mut RESULTS: [[u32; OUTPUT_WORDS]; MAX_STEPS] = [[0; OUTPUT_WORDS]; MAX_STEPS];

/// The pattern painted below the stack to find its high-water mark.
const PAINT: u32 = 0xDEAD_BEEF;
/// How much of the stack is painted, bytes.
const PAINT_BYTES: usize = 64 * 1024;

mod line;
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
    // paint the stack below the current frame
    let sp = cortex_m::register::msp::read() as usize;
    let bottom = sp - PAINT_BYTES;
    let mut a = bottom;
    while a < sp - 256 {
        // SAFETY: RAM between the painted bottom and 256 bytes below the live frame is unused
        // stack (RAM is 4 MiB; .data/.bss sit at its start, far below)
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }

    let Some(records) = trace_records(TRACE) else {
        fail(&mut out, "trace.bin is not a wlv trace");
    };
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        fail(&mut out, "no peripherals");
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();

    let Some(params) = trace_params(TRACE) else {
        fail(&mut out, "the trace's parameters are not valid words");
    };
    let Some(supervisor) = trace_supervisor(TRACE) else {
        fail(
            &mut out,
            "the trace's supervisor section is not valid words",
        );
    };
    let supervised = supervisor.is_some();
    // SAFETY: single-threaded, no interrupts touch RESULTS
    let results = unsafe { &mut *core::ptr::addr_of_mut!(RESULTS) };
    // the bare controller as a firmware would call it, or the trace's controller under its
    // supervisor (the same TraceController the host replays)
    let (steps, total, worst) = if supervised {
        let Ok(mut c) = TraceController::new(params, supervisor) else {
            fail(&mut out, "the trace's parameters are out of range");
        };
        replay(results, records, |s, sp| supervised_step(&mut c, s, sp))
    } else {
        let Ok(mut c) = Controller::new(params) else {
            fail(&mut out, "the trace's parameters are out of range");
        };
        replay(results, records, |s, sp| control_step(&mut c, s, sp))
    };
    // the stack's high-water mark
    let mut a = bottom;
    // SAFETY: reads of the region painted above
    while a < sp && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    let stack_used = cortex_m_rt_stack_top() - a;

    for (i, r) in results.iter().take(steps).enumerate() {
        let mut line = Line {
            buf: [0; 400],
            len: 0,
        };
        let _ = write!(line, "C {i}");
        for w in r {
            let _ = write!(line, " {w:08x}");
        }
        let _ = line.write_str("\n");
        let _ = out.write_all(line.buf.get(..line.len).unwrap_or(&[]));
    }
    emit(&mut out, format_args!("I mode {}\n", params.mode.name()));
    emit(
        &mut out,
        format_args!("I supervised {}\n", u8::from(supervised)),
    );
    emit(&mut out, format_args!("I steps {steps}\n"));
    emit(&mut out, format_args!("I systick_ticks_total {total}\n"));
    emit(&mut out, format_args!("I systick_ticks_max_step {worst}\n"));
    emit(
        &mut out,
        format_args!("I stack_high_water_bytes {stack_used}\n"),
    );
    emit(
        &mut out,
        format_args!(
            "I controller_state_bytes {}\n",
            core::mem::size_of::<Controller<f32>>()
        ),
    );
    emit(&mut out, format_args!("I trace_bytes {}\n", TRACE.len()));
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

/// Runs `step` over the records, timing each call by SysTick; the commands go to `results`.
/// Returns the steps, the ticks in all and the most ticks of one step.
fn replay(
    results: &mut [[u32; OUTPUT_WORDS]],
    records: impl Iterator<Item = [u32; wlv_ctrl::trace::INPUT_WORDS]>,
    mut step: impl FnMut(&Sensors<f32>, &Setpoint<f32>) -> Command<f32>,
) -> (usize, u64, u32) {
    let (mut steps, mut total, mut worst) = (0usize, 0u64, 0u32);
    for (slot, rec) in results.iter_mut().zip(records) {
        let (sensors, setpoint) = decode_input(core::hint::black_box(&rec));
        let before = cortex_m::peripheral::SYST::get_current();
        let command = step(&sensors, &setpoint);
        let after = cortex_m::peripheral::SYST::get_current();
        let ticks = before.wrapping_sub(after) & 0x00FF_FFFF;
        *slot = encode_output(&command);
        total += u64::from(ticks);
        worst = worst.max(ticks);
        steps += 1;
    }
    (steps, total, worst)
}

/// One controller step, kept out of line so that a profile (QEMU's `-d exec`) can tell the
/// step's instructions from the replay loop's.
#[inline(never)]
fn control_step(
    controller: &mut Controller<f32>,
    sensors: &Sensors<f32>,
    setpoint: &Setpoint<f32>,
) -> Command<f32> {
    controller.step(sensors, setpoint)
}

/// One step of the controller under its supervisor, with the request of this record.
#[inline(never)]
fn supervised_step(
    controller: &mut TraceController,
    sensors: &Sensors<f32>,
    setpoint: &Setpoint<f32>,
) -> Command<f32> {
    controller.step(sensors, setpoint)
}

/// The top of the stack (cortex-m-rt's `_stack_start`).
fn cortex_m_rt_stack_top() -> usize {
    extern "C" {
        static _stack_start: u32;
    }
    // a linker symbol: only its address is taken
    core::ptr::addr_of!(_stack_start) as usize
}
