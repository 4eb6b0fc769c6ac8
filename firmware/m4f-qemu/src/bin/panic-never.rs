//! The proof that the robot's software cannot panic: this image builds the whole software from
//! a trace header's words (the controller's parameters in any mode, the supervisor's, a course
//! with its guidance and dead reckoning: each checked as the MCU would), then steps it on
//! inputs decoded from words (the sensors, the operator's set point and request, a pose fix)
//! and encodes its output, all on values the compiler cannot see (volatile reads). Its panic
//! handler calls a function that exists nowhere: if any panic were reachable from that code (an
//! index out of range, an `unwrap`, an overflow check, a division by zero in integers), the
//! optimised, link-time-optimised image would keep the call and the link would fail with
//! `undefined symbol: wlv_ctrl_can_panic`. `run.sh` builds it; it is never run.

#![no_std]
#![no_main]

use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};
use cortex_m_rt::entry;
use wlv_ctrl::trace::{
    decode_robot_input, encode_output, trace_robot, ROBOT_INPUT_WORDS, TRACE_HEADER_BYTES,
};

/// Where a real firmware would find the software's description (a trace header's bytes), the
/// robot's input words, and put the command.
static mut HEADER: [u8; TRACE_HEADER_BYTES] = [0; TRACE_HEADER_BYTES];
static mut INPUT: [u32; ROBOT_INPUT_WORDS] = [0; ROBOT_INPUT_WORDS];
static mut OUTPUT: [u32; 30] = [0; 30];
/// What the software reported: the supervisor's state, guidance's segment.
static mut REPORT: (u32, u32) = (0, 0);
/// Set when the description or an input is refused.
static mut REFUSED: u32 = 0;

#[entry]
fn main() -> ! {
    // SAFETY: single-threaded; volatile so that nothing is known of the values
    let header = unsafe { read_volatile(addr_of!(HEADER)) };
    let Ok(mut robot) = trace_robot(&header) else {
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(REFUSED), 1) };
        loop {
            cortex_m::asm::wfi();
        }
    };
    loop {
        // SAFETY: as above
        let words = unsafe { read_volatile(addr_of!(INPUT)) };
        let Some(input) = decode_robot_input(&words) else {
            // SAFETY: as above
            unsafe { write_volatile(addr_of_mut!(REFUSED), 2) };
            continue;
        };
        let out = robot.step(&input);
        let state = out.report.supervisor.map_or(0, |r| r.state as u32);
        let segment = out.report.guidance.map_or(0, |g| g.segment as u32);
        // SAFETY: as above
        unsafe {
            write_volatile(addr_of_mut!(OUTPUT), encode_output(&out.command));
            write_volatile(addr_of_mut!(REPORT), (state, segment));
        }
    }
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    extern "Rust" {
        /// Defined nowhere: a reachable panic fails the link.
        fn wlv_ctrl_can_panic() -> !;
    }
    // SAFETY: never linked, never called
    unsafe { wlv_ctrl_can_panic() }
}
