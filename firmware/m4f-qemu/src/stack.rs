//! The stack's high-water mark: the stack below the live frame painted at the start, the
//! lowest overwritten word found at the end.

/// The pattern painted below the stack to find its high-water mark.
const PAINT: u32 = 0xDEAD_BEEF;
/// How much of the stack is painted, bytes.
const PAINT_BYTES: usize = 64 * 1024;

/// Paints the stack below the current frame; returns the painted bottom and the frame's top.
pub fn paint_stack() -> (usize, usize) {
    let sp = cortex_m::register::msp::read() as usize;
    let bottom = sp - PAINT_BYTES;
    let mut a = bottom;
    while a < sp - 256 {
        // SAFETY: RAM between the painted bottom and 256 bytes below the live frame is unused
        // stack (RAM is 4 MiB; .data/.bss sit at its start, far below)
        unsafe { core::ptr::write_volatile(a as *mut u32, PAINT) };
        a += 4;
    }
    (bottom, sp)
}

/// The stack's high-water mark: the bytes from the top down to the lowest overwritten paint.
pub fn stack_used(bottom: usize, sp: usize) -> usize {
    let mut a = bottom;
    // SAFETY: reads of the region `paint_stack` painted
    while a < sp && unsafe { core::ptr::read_volatile(a as *const u32) } == PAINT {
        a += 4;
    }
    cortex_m_rt_stack_top() - a
}

/// The top of the stack (cortex-m-rt's `_stack_start`).
fn cortex_m_rt_stack_top() -> usize {
    extern "C" {
        static _stack_start: u32;
    }
    // a linker symbol: only its address is taken
    core::ptr::addr_of!(_stack_start) as usize
}
