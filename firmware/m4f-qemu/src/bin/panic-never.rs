//! The proof that the controller cannot panic: this image runs the whole controller (building
//! it from parameter words, checking them, decoding a step's input words, the step, encoding
//! its output) under the supervisor, and the guidance with its dead reckoning (a path from
//! waypoints, pure pursuit or Stanley, odometry) on inputs the compiler cannot see (volatile reads), and
//! its panic handler calls
//! a function that exists nowhere. If any panic were reachable from that code (an index out of
//! range, an `unwrap`, an overflow check, a division by zero in integers), the optimised,
//! link-time-optimised image would keep the call and the link would fail with
//! `undefined symbol: wlv_ctrl_can_panic`. `run.sh` builds it; it is never run.

#![no_std]
#![no_main]

use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};
use cortex_m_rt::entry;
use wlv_ctrl::guidance::{
    FollowLaw, Guidance, GuidanceParams, Odometry, Path, Pose2, MAX_WAYPOINTS,
};
use wlv_ctrl::trace::{
    decode_input, decode_params, encode_output, INPUT_WORDS, OUTPUT_WORDS, PARAM_WORDS,
};
use wlv_ctrl::{Controller, Request, Supervisor, SupervisorParams};

/// Where a real firmware's drivers would put the parameters, the sensors and the set point,
/// and take the command from.
static mut PARAMS: [u32; PARAM_WORDS] = [0; PARAM_WORDS];
static mut INPUT: [u32; INPUT_WORDS] = [0; INPUT_WORDS];
static mut OUTPUT: [u32; OUTPUT_WORDS] = [0; OUTPUT_WORDS];
/// A course: waypoint count, closed flag, waypoints (x, y), guidance's speed and laps.
static mut COURSE: (u32, u32, [[f32; 2]; MAX_WAYPOINTS], f32, u32) =
    (0, 0, [[0.0; 2]; MAX_WAYPOINTS], 0.0, 0);
/// Guidance's law: 0 pure pursuit, otherwise Stanley.
static mut LAW: u32 = 0;
/// Guidance's asks.
static mut GUIDED: (f32, f32, u32) = (0.0, 0.0, 0);
/// The operator's request to the supervisor (0 none .. 4 reset), and its state.
static mut REQUEST: u32 = 0;
static mut STATE: u32 = 0;
/// Set when the parameters or the course are refused.
static mut REFUSED: u32 = 0;

#[entry]
fn main() -> ! {
    // SAFETY: single-threaded; volatile so that nothing is known of the values
    let words = unsafe { read_volatile(addr_of!(PARAMS)) };
    let controller = decode_params(&words).and_then(|p| Controller::new(p).ok());
    let Some(mut controller) = controller else {
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(REFUSED), 1) };
        loop {
            cortex_m::asm::wfi();
        }
    };
    // SAFETY: as above
    let (n, closed, points, speed, laps) = unsafe { read_volatile(addr_of!(COURSE)) };
    // SAFETY: as above
    let law = match unsafe { read_volatile(addr_of!(LAW)) } {
        0 => FollowLaw::PurePursuit,
        _ => FollowLaw::Stanley,
    };
    let params = GuidanceParams {
        speed_m_s: speed,
        laps,
        law,
        ..GuidanceParams::default()
    };
    let waypoints = points.get(..n as usize).unwrap_or(&[]);
    let guidance = Path::new(waypoints, closed != 0).and_then(|p| Guidance::new(p, params));
    let Ok(mut guidance) = guidance else {
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(REFUSED), 2) };
        loop {
            cortex_m::asm::wfi();
        }
    };
    let mut odometry = Odometry::new(guidance.start_pose());
    let geometry = controller.params().geometry;
    let mut supervisor = Supervisor::new(SupervisorParams::<f32>::default());
    loop {
        // SAFETY: as above
        let input = unsafe { read_volatile(addr_of!(INPUT)) };
        let (sensors, mut setpoint) = decode_input(&input);
        let pose: Pose2<f32> = odometry.update(&geometry, &sensors);
        let ask = guidance.step(&pose, sensors.dt_s);
        setpoint.speed_m_s = ask.speed_m_s;
        setpoint.yaw_rate_rad_s = ask.yaw_rate_rad_s;
        // SAFETY: as above
        let request = match unsafe { read_volatile(addr_of!(REQUEST)) } {
            1 => Request::StandUp,
            2 => Request::SitDown,
            3 => Request::Stop,
            4 => Request::Reset,
            _ => Request::None,
        };
        let (command, report) = supervisor.step(&mut controller, &sensors, &setpoint, request);
        // SAFETY: as above
        unsafe {
            write_volatile(addr_of_mut!(STATE), report.state as u32);
            write_volatile(addr_of_mut!(OUTPUT), encode_output(&command));
            write_volatile(
                addr_of_mut!(GUIDED),
                (ask.target_m.x, ask.cross_track_m, ask.segment as u32),
            );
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
