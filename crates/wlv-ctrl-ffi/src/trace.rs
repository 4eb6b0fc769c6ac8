//! Recorded traces: the software a trace was recorded with, and its records, for a replay on
//! the MCU.

use crate::robot::store;
use crate::{report, WlvError, WlvParams, WlvRobot, WlvRobotInput};
use crate::{
    WLV_ERR_INDEX, WLV_ERR_NOT_A_TRACE, WLV_ERR_NULL, WLV_ERR_PARAMS, WLV_ERR_PARAM_WORDS, WLV_OK,
};
use wlv_ctrl::trace::{
    trace_count, trace_params, trace_robot, TraceError, ROBOT_INPUT_WORDS, TRACE_HEADER_BYTES,
};

/// The bytes of a trace, from C's pointer and length.
///
/// # Safety
/// `bytes` NULL or valid for `len` bytes.
unsafe fn trace_bytes<'a>(bytes: *const u8, len: usize) -> Option<&'a [u8]> {
    if bytes.is_null() {
        return None;
    }
    // SAFETY: the caller's promise
    Some(unsafe { core::slice::from_raw_parts(bytes, len) })
}

/// How many records a trace file holds, from its header (`len` may be the header's alone).
/// Returns `WLV_OK` or `WLV_ERR_NOT_A_TRACE`.
///
/// # Safety
/// `bytes` NULL or valid for `len` bytes; `out` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_trace_count(bytes: *const u8, len: usize, out: *mut u32) -> i32 {
    // SAFETY: the caller's promise
    let (Some(b), Some(out)) = (unsafe { trace_bytes(bytes, len) }, unsafe { out.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    match trace_count(b).and_then(|n| u32::try_from(n).ok()) {
        Some(n) => {
            *out = n;
            WLV_OK
        }
        None => WLV_ERR_NOT_A_TRACE,
    }
}

/// A trace file's parameters (the recorded run's controller), for a replay on the MCU.
///
/// # Safety
/// `bytes` NULL or valid for `len` bytes; `out` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_trace_params(
    bytes: *const u8,
    len: usize,
    out: *mut WlvParams,
) -> i32 {
    // SAFETY: the caller's promise
    let (Some(b), Some(out)) = (unsafe { trace_bytes(bytes, len) }, unsafe { out.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    if trace_count(b).is_none() {
        return WLV_ERR_NOT_A_TRACE;
    }
    match trace_params(b) {
        Some(p) => {
            *out = WlvParams::from_params(&p);
            WLV_OK
        }
        None => WLV_ERR_PARAM_WORDS,
    }
}

/// Puts the software a trace file's header describes (the controller, and the supervisor and
/// course if the run had them), at its start, into `robot`. Only the header is read: `len` may
/// be the header's alone (`WLV_TRACE_HEADER_BYTES`), for a firmware that reads the records one
/// at a time. Returns `WLV_OK`, `WLV_ERR_NOT_A_TRACE`, `WLV_ERR_PARAM_WORDS` or
/// `WLV_ERR_PARAMS` (then `err`, may be NULL, says why).
///
/// # Safety
/// `robot` NULL or valid for writes; `bytes` NULL or valid for `len` bytes; `err` NULL or
/// valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_robot_init_trace(
    robot: *mut WlvRobot,
    bytes: *const u8,
    len: usize,
    err: *mut WlvError,
) -> i32 {
    // SAFETY: the caller's promise
    let (Some(storage), Some(b)) = (unsafe { robot.as_mut() }, unsafe {
        trace_bytes(bytes, len)
    }) else {
        return WLV_ERR_NULL;
    };
    storage.initialised = 0;
    match trace_robot(b) {
        Ok(r) => {
            store(storage, r);
            WLV_OK
        }
        Err(TraceError::NotATrace) => WLV_ERR_NOT_A_TRACE,
        Err(TraceError::BadWords) => {
            report(
                err,
                &["the trace's header holds an unknown mode, flag or law, or a course that is not a path"],
            );
            WLV_ERR_PARAM_WORDS
        }
        Err(TraceError::Refused(e)) => {
            report(err, &crate::describe(&e));
            WLV_ERR_PARAMS
        }
    }
}

/// Bytes of a trace file's header (the records follow it, `WLV_TRACE_RECORD_BYTES` each).
pub const WLV_TRACE_HEADER_BYTES: usize = 1056;
/// Bytes of one trace record (a `WlvRobotInput`).
pub const WLV_TRACE_RECORD_BYTES: usize = 196;
// literals above, for the C header; the trace layout's own figures here
const _: () = assert!(WLV_TRACE_HEADER_BYTES == TRACE_HEADER_BYTES);
const _: () = assert!(WLV_TRACE_RECORD_BYTES == 4 * ROBOT_INPUT_WORDS);

/// Record `index` of a trace file: the robot's input of that control period. Returns
/// `WLV_ERR_INDEX` past the end (of the header's count or of `len`).
///
/// # Safety
/// `bytes` NULL or valid for `len` bytes; `out` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_trace_record(
    bytes: *const u8,
    len: usize,
    index: u32,
    out: *mut WlvRobotInput,
) -> i32 {
    // SAFETY: the caller's promise
    let (Some(b), Some(out)) = (unsafe { trace_bytes(bytes, len) }, unsafe { out.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    let Some(count) = trace_count(b) else {
        return WLV_ERR_NOT_A_TRACE;
    };
    if index as usize >= count {
        return WLV_ERR_INDEX;
    }
    let at = TRACE_HEADER_BYTES + index as usize * WLV_TRACE_RECORD_BYTES;
    let Some(rec) = b.get(at..at + WLV_TRACE_RECORD_BYTES) else {
        return WLV_ERR_INDEX;
    };
    let mut w = [0u32; ROBOT_INPUT_WORDS];
    for (slot, c) in w.iter_mut().zip(rec.chunks_exact(4)) {
        *slot = u32::from_le_bytes([c[0], c[1], c[2], c[3]]);
    }
    *out = WlvRobotInput::from_words(w);
    WLV_OK
}
