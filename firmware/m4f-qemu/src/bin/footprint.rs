//! What the robot's whole software takes in flash on its own, without the replay harness
//! (trace reader, semihosting, formatting): the image a robot's firmware would start from.
//! It builds the software from parameters it cannot see (volatile reads of statics the start-up
//! fills with the defaults, so that every check of `Controller::new`, the supervisor's and the
//! course's stays in), the controller under the supervisor, driving a course of 64 waypoints,
//! then steps it on inputs it cannot see and writes the command out. `run.sh` builds it and
//! reports its code and constants (.text + .data); it is never run.

#![no_std]
#![no_main]

use core::mem::MaybeUninit;
use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};
use cortex_m_rt::entry;
use panic_semihosting as _;
use wlv_ctrl::guidance::{Guidance, GuidanceParams, OdometryTuning, Path, Pose2, MAX_WAYPOINTS};
use wlv_ctrl::{CoursePlan, Params, Robot, RobotInput, SupervisorParams};

/// The software's description, as a firmware would hold it (filled below, read volatile).
static mut PARAMS: MaybeUninit<Params<f32>> = MaybeUninit::uninit();
static mut SUPERVISOR: MaybeUninit<SupervisorParams<f32>> = MaybeUninit::uninit();
static mut GUIDANCE: MaybeUninit<GuidanceParams<f32>> = MaybeUninit::uninit();
static mut WAYPOINTS: [[f32; 2]; MAX_WAYPOINTS] = [[0.0; 2]; MAX_WAYPOINTS];
/// The robot's input each period, and where its command goes.
static mut INPUT: MaybeUninit<RobotInput<f32>> = MaybeUninit::uninit();
static mut TORQUES: [f32; 12] = [0.0; 12];

#[entry]
fn main() -> ! {
    // SAFETY: single-threaded; the statics are written before they are read, and volatile so
    // that the compiler knows nothing of their values
    let (params, supervisor, guidance, waypoints) = unsafe {
        write_volatile(addr_of_mut!(PARAMS), MaybeUninit::new(Params::default()));
        write_volatile(
            addr_of_mut!(SUPERVISOR),
            MaybeUninit::new(SupervisorParams::default()),
        );
        write_volatile(
            addr_of_mut!(GUIDANCE),
            MaybeUninit::new(GuidanceParams::default()),
        );
        write_volatile(addr_of_mut!(INPUT), MaybeUninit::new(RobotInput::default()));
        (
            read_volatile(addr_of!(PARAMS)).assume_init(),
            read_volatile(addr_of!(SUPERVISOR)).assume_init(),
            read_volatile(addr_of!(GUIDANCE)).assume_init(),
            read_volatile(addr_of!(WAYPOINTS)),
        )
    };
    let built = Robot::new(params)
        .ok()
        .and_then(|r| r.supervised(supervisor).ok())
        .and_then(|r| {
            let path = Path::new(&waypoints, true).ok()?;
            let plan = CoursePlan {
                guidance: Guidance::new(path, guidance).ok()?,
                odometry: OdometryTuning::default(),
                start_pose: Pose2::default(),
                start_step: 0,
            };
            Some(r.driving(plan))
        });
    let Some(mut robot) = built else {
        loop {
            cortex_m::asm::wfi();
        }
    };
    loop {
        // SAFETY: as above
        let input = unsafe { read_volatile(addr_of!(INPUT)).assume_init() };
        let torques = robot.step(&input).command.torques();
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(TORQUES), torques) };
    }
}
