//! The supervisor around a controller: `WlvSupervisor`.

use crate::controller::controller;
use crate::{describe, report, WlvCommand, WlvController, WlvError, WlvSensors, WlvSetpoint};
use crate::{
    INITIALISED, WLV_ERR_NOT_INITIALISED, WLV_ERR_NULL, WLV_ERR_PARAMS, WLV_ERR_PARAM_WORDS,
    WLV_INPUT_REJECTED, WLV_OK, WLV_SUPERVISOR_WORDS,
};
use core::mem::{align_of, size_of};
use wlv_ctrl::trace::{
    decode_supervisor_params, encode_supervisor_params, request_from_word, SUPERVISOR_PARAM_WORDS,
};
use wlv_ctrl::{Supervisor, SupervisorParams};

/// The supervisor's limits and timings (the Rust docs of `wlv_ctrl::SupervisorParams` give each
/// field's meaning, default and range). Fill it with `wlv_supervisor_params_default`, change
/// what differs, hand it to `wlv_supervisor_init`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WlvSupervisorParams {
    /// Stand-up: the height ramp's time, s.
    pub stand_up_s: f32,
    /// Sit-down: the height ramp's time, s.
    pub sit_down_s: f32,
    /// The stand height asked at the end of sitting down, m.
    pub sit_stand_height_m: f32,
    /// Tip-over: the largest |roll| or |pitch|, rad.
    pub max_tilt_rad: f32,
    /// Control periods of an unchanged IMU reading that make it stale.
    pub stale_imu_steps: u32,
    /// Control periods of rejected input before the fault.
    pub rejected_steps: u32,
    /// How far past its domain a joint may go, rad.
    pub joint_margin_rad: f32,
    /// A motor's heat budget at which it is derated, s at twice the continuous torque.
    pub overload_derate_s: f32,
    /// ... and at which the vehicle stops.
    pub overload_stop_s: f32,
    /// A derated motor's torque factor.
    pub derate_factor: f32,
    /// A wheel this far from the others' median speed is spinning free, rad/s.
    pub wheel_spin_rad_s: f32,
    /// ... for this long, s.
    pub wheel_spin_s: f32,
    /// A leg this much shorter than asked is collapsing, m.
    pub collapse_m: f32,
    /// ... for this long, s.
    pub collapse_s: f32,
    /// A hip or knee at its peak torque this long stops the vehicle, s.
    pub saturated_s: f32,
    /// A wheel this far from where the controller wants it is astray, m.
    pub astray_m: f32,
    /// ... for this long, s.
    pub astray_s: f32,
    /// Damping: joint damping, N m s/rad.
    pub joint_damping_nm_s_per_rad: f32,
    /// Damping: wheel brake, N m s/rad.
    pub wheel_damping_nm_s_per_rad: f32,
    /// After a transition, the largest change of a hip or knee torque per period, N m.
    pub max_joint_step_nm: f32,
    /// ... of a wheel torque, N m.
    pub max_wheel_step_nm: f32,
    /// How long after a transition the steps are limited, s.
    pub blend_s: f32,
}

// The struct is the trace's supervisor parameter words, field for field.
const _: () = assert!(size_of::<WlvSupervisorParams>() == 4 * SUPERVISOR_PARAM_WORDS);

impl WlvSupervisorParams {
    /// The struct as the trace's words.
    pub fn to_words(self) -> [u32; SUPERVISOR_PARAM_WORDS] {
        // SAFETY: `repr(C)`, 22 four-byte fields (asserted above), no padding.
        unsafe { core::mem::transmute::<Self, [u32; SUPERVISOR_PARAM_WORDS]>(self) }
    }

    /// The struct from the trace's words.
    pub fn from_words(w: [u32; SUPERVISOR_PARAM_WORDS]) -> Self {
        // SAFETY: as in `to_words`; every bit pattern is a valid f32 or u32.
        unsafe { core::mem::transmute::<[u32; SUPERVISOR_PARAM_WORDS], Self>(w) }
    }

    /// The Rust parameters.
    pub fn to_params(self) -> SupervisorParams<f32> {
        decode_supervisor_params(&self.to_words())
    }

    /// The C struct of the Rust parameters.
    pub fn from_params(p: &SupervisorParams<f32>) -> Self {
        Self::from_words(encode_supervisor_params(p))
    }
}

/// Storage for one supervisor (wlv-ctrl's: start-up, shut-down, fault checks), statically
/// allocatable by C; opaque like [`WlvController`].
#[repr(C)]
pub struct WlvSupervisor {
    /// The supervisor (parameters, state), opaque.
    pub storage: [u64; WLV_SUPERVISOR_WORDS],
    /// Set by the init functions.
    pub initialised: u32,
}

// The storage holds a supervisor.
const _: () = assert!(
    size_of::<Supervisor<f32>>() <= 8 * WLV_SUPERVISOR_WORDS && align_of::<Supervisor<f32>>() <= 8
);

/// Puts a passive supervisor with `params` into `sup`.
fn supervisor_into(
    sup: &mut WlvSupervisor,
    params: SupervisorParams<f32>,
    err: *mut WlvError,
) -> i32 {
    sup.initialised = 0;
    if let Err(e) = params.validate() {
        report(err, &describe(&e));
        return WLV_ERR_PARAMS;
    }
    // SAFETY: the storage is large and aligned enough (asserted above) and owned by `sup`; a
    // supervisor is plain data (no Drop), so overwriting one is fine.
    unsafe {
        core::ptr::write(
            sup.storage.as_mut_ptr().cast::<Supervisor<f32>>(),
            Supervisor::new(params),
        )
    };
    sup.initialised = INITIALISED;
    WLV_OK
}

/// Puts a passive supervisor with the default limits and timings into `sup`.
///
/// # Safety
/// `sup` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_supervisor_init_default(sup: *mut WlvSupervisor) -> i32 {
    // SAFETY: the caller's promise
    match unsafe { sup.as_mut() } {
        Some(sup) => supervisor_into(sup, SupervisorParams::default(), core::ptr::null_mut()),
        None => WLV_ERR_NULL,
    }
}

/// Fills `out` with the supervisor's defaults.
///
/// # Safety
/// `out` NULL or valid for writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_supervisor_params_default(out: *mut WlvSupervisorParams) -> i32 {
    // SAFETY: the caller's promise
    match unsafe { out.as_mut() } {
        Some(out) => {
            *out = WlvSupervisorParams::from_params(&SupervisorParams::default());
            WLV_OK
        }
        None => WLV_ERR_NULL,
    }
}

/// Checks the parameters and puts a passive supervisor with them into `sup`. On
/// `WLV_ERR_PARAMS`, `err` (may be NULL) names the field and its range, and `sup` is left
/// uninitialised.
///
/// # Safety
/// `sup` NULL or valid for writes; `params` NULL or valid for reads; `err` NULL or valid for
/// writes.
#[no_mangle]
pub unsafe extern "C" fn wlv_supervisor_init(
    sup: *mut WlvSupervisor,
    params: *const WlvSupervisorParams,
    err: *mut WlvError,
) -> i32 {
    // SAFETY: the caller's promise
    match (unsafe { sup.as_mut() }, unsafe { params.as_ref() }) {
        (Some(sup), Some(p)) => supervisor_into(sup, p.to_params(), err),
        _ => WLV_ERR_NULL,
    }
}

/// One control step under the supervisor: the operator's `request` (`WLV_REQUEST_*`), the
/// sensors and the set point in, the motors' command out (the supervisor's: passive, the
/// stand-up and sit-down ramps, drive, damping, fault). Returns `WLV_OK`,
/// `WLV_INPUT_REJECTED`, or an error (then `out` is untouched; an unknown request is
/// `WLV_ERR_PARAM_WORDS`).
///
/// # Safety
/// Each pointer NULL or valid (`out` for writes); `sup` and `ctrl` not used by another call
/// at the same time.
#[no_mangle]
pub unsafe extern "C" fn wlv_supervisor_step(
    sup: *mut WlvSupervisor,
    ctrl: *mut WlvController,
    sensors: *const WlvSensors,
    setpoint: *const WlvSetpoint,
    request: u32,
    out: *mut WlvCommand,
) -> i32 {
    // SAFETY: the caller's promise: NULL or valid
    let Some(sup) = (unsafe { sup.as_mut() }) else {
        return WLV_ERR_NULL;
    };
    if sup.initialised != INITIALISED {
        return WLV_ERR_NOT_INITIALISED;
    }
    // SAFETY: written by an init function (the marker says so)
    let supervisor = unsafe { &mut *sup.storage.as_mut_ptr().cast::<Supervisor<f32>>() };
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
    let Some(request) = request_from_word(request) else {
        return WLV_ERR_PARAM_WORDS;
    };
    let vehicle = c.params().vehicle();
    let (cmd, _) = supervisor.step(c, &vehicle, &s.to_sensors(), &sp.to_setpoint(), request);
    *out = WlvCommand::from_command(&cmd);
    if cmd.status.input_rejected {
        WLV_INPUT_REJECTED
    } else {
        WLV_OK
    }
}
