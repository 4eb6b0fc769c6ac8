//! The attitude controller alone: `WlvController`.

use crate::{describe, report, WlvCommand, WlvError, WlvParams, WlvSensors, WlvSetpoint};
use crate::{
    INITIALISED, WLV_CONTROLLER_WORDS, WLV_ERR_NOT_INITIALISED, WLV_ERR_NULL, WLV_ERR_PARAMS,
    WLV_ERR_PARAM_WORDS, WLV_INPUT_REJECTED, WLV_OK,
};
use core::mem::{align_of, size_of};
use wlv_ctrl::{Controller, Params};

/// A controller's storage, for the caller to place (a `static`, typically); its fields are
/// the library's: read or write them only through the functions.
#[repr(C)]
pub struct WlvController {
    /// The controller (parameters, state), opaque.
    pub storage: [u64; WLV_CONTROLLER_WORDS],
    /// Set by `wlv_controller_init`.
    pub initialised: u32,
}

// The storage holds a controller.
const _: () = assert!(
    size_of::<Controller<f32>>() <= 8 * WLV_CONTROLLER_WORDS && align_of::<Controller<f32>>() <= 8
);

/// Fills `out` with the defaults (the thesis's vehicle and gains, `attitude` mode).
///
/// # Safety
/// `out` is NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_params_default(out: *mut WlvParams) -> i32 {
    // SAFETY: the caller's promise
    match unsafe { out.as_mut() } {
        Some(out) => {
            *out = WlvParams::from_params(&Params::default());
            WLV_OK
        }
        None => WLV_ERR_NULL,
    }
}

/// Checks the parameters and puts a controller in its initial state into `ctrl`. On
/// `WLV_ERR_PARAMS` or `WLV_ERR_PARAM_WORDS`, `err` (may be NULL) says why, and `ctrl` is left
/// uninitialised.
///
/// # Safety
/// `ctrl` is NULL or valid for writes; `params` NULL or valid for reads; `err` NULL or valid
/// for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_controller_init(
    ctrl: *mut WlvController,
    params: *const WlvParams,
    err: *mut WlvError,
) -> i32 {
    // SAFETY: the caller's promise
    let (Some(ctrl), Some(params)) = (unsafe { ctrl.as_mut() }, unsafe { params.as_ref() }) else {
        return WLV_ERR_NULL;
    };
    ctrl.initialised = 0;
    let Some(p) = params.to_params() else {
        report(
            err,
            &["mode, estimator_source, attitude_source or a *_enabled flag is not one of its values"],
        );
        return WLV_ERR_PARAM_WORDS;
    };
    match Controller::new(p) {
        Ok(c) => {
            // SAFETY: the storage is large and aligned enough (asserted above) and owned
            // by `ctrl`; a controller is plain data (no Drop), so overwriting one is fine.
            unsafe { core::ptr::write(ctrl.storage.as_mut_ptr().cast::<Controller<f32>>(), c) };
            ctrl.initialised = INITIALISED;
            WLV_OK
        }
        Err(e) => {
            report(err, &describe(&e));
            WLV_ERR_PARAMS
        }
    }
}

/// The controller in `ctrl`, if it was initialised.
pub(crate) fn controller<'a>(ctrl: *mut WlvController) -> Result<&'a mut Controller<f32>, i32> {
    // SAFETY: the callers' promise: NULL or valid; an initialised one holds a controller
    let ctrl = unsafe { ctrl.as_mut() }.ok_or(WLV_ERR_NULL)?;
    if ctrl.initialised != INITIALISED {
        return Err(WLV_ERR_NOT_INITIALISED);
    }
    // SAFETY: written by `wlv_controller_init` (the marker says so)
    Ok(unsafe { &mut *ctrl.storage.as_mut_ptr().cast::<Controller<f32>>() })
}

/// One control step: the sensors and the set point in, the motors' command out. Returns
/// `WLV_OK`, or `WLV_INPUT_REJECTED` when the input was refused (the command is then the safe
/// output), or an error (then `out` is untouched).
///
/// # Safety
/// Each pointer NULL or valid (`out` for writes); `ctrl` not used by another call at the
/// same time.
#[no_mangle]
pub unsafe extern "C" fn wlv_controller_step(
    ctrl: *mut WlvController,
    sensors: *const WlvSensors,
    setpoint: *const WlvSetpoint,
    out: *mut WlvCommand,
) -> i32 {
    let c = match controller(ctrl) {
        Ok(c) => c,
        Err(code) => return code,
    };
    // SAFETY: the caller's promise
    let (Some(s), Some(sp), Some(out)) = (
        unsafe { sensors.as_ref() },
        unsafe { setpoint.as_ref() },
        unsafe { out.as_mut() },
    ) else {
        return WLV_ERR_NULL;
    };
    let cmd = c.step(&s.to_sensors(), &sp.to_setpoint());
    *out = WlvCommand::from_command(&cmd);
    if cmd.status.input_rejected {
        WLV_INPUT_REJECTED
    } else {
        WLV_OK
    }
}

/// Back to the initial state (integrators and filters cleared), the parameters kept.
///
/// # Safety
/// `ctrl` NULL or valid.
#[no_mangle]
pub unsafe extern "C" fn wlv_controller_reset(ctrl: *mut WlvController) -> i32 {
    match controller(ctrl) {
        Ok(c) => {
            c.reset();
            WLV_OK
        }
        Err(code) => code,
    }
}
