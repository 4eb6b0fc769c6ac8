//! The proof that the robot's software cannot panic: this image builds the whole software from
//! a trace header's words (the controller's parameters in any mode, the supervisor's, a course
//! with its guidance and dead reckoning: each checked as the MCU would), then steps it on
//! inputs decoded from words (the sensors, the operator's set point and request, a pose fix)
//! and encodes its output, all on values the compiler cannot see (volatile reads); then puts the
//! command on the motors' buses (wlv-drivers: MIT, ODrive and DJI frames through the joints'
//! maps), reads the motors' feedback into the sensors, and speaks the processor-in-the-loop
//! frames (`wlv_ctrl::trace::lockstep`); beside it, the same software with a learned policy on
//! top (`wlv_ctrl::policy::Learned` over an `Mlp` of a policy file's header and parameters,
//! as words too) steps on the same inputs. Its panic
//! handler calls a function that exists nowhere: if any panic were reachable from that code (an
//! index out of range, an `unwrap`, an overflow check, a division by zero in integers), the
//! optimised, link-time-optimised image would keep the call and the link would fail with
//! `undefined symbol: wlv_ctrl_can_panic`. `run.sh` builds it; it is never run.

#![no_std]
#![no_main]

use core::ptr::{addr_of, addr_of_mut, read_volatile, write_volatile};
use cortex_m_rt::entry;
use wlv_ctrl::policy::{Learned, Mlp};
use wlv_ctrl::trace::lockstep::{
    Answer, CommandFrame, SensorFrame, ANSWER_FRAME_WORDS, SENSOR_FRAME_WORDS,
};
use wlv_ctrl::trace::{
    decode_robot_input, encode_output, trace_robot, trace_robot_with, PolicyHeader,
    POLICY_HEADER_WORDS, ROBOT_INPUT_WORDS, TRACE_HEADER_BYTES,
};
use wlv_drivers::joints::{JointMap, Motors};
use wlv_drivers::mit::{MitRanges, MitReply};
use wlv_drivers::{dji, odrive, CanFrame};

/// Where a real firmware would find the software's description (a trace header's bytes), the
/// robot's input words, and put the command.
static mut HEADER: [u8; TRACE_HEADER_BYTES] = [0; TRACE_HEADER_BYTES];
static mut INPUT: [u32; ROBOT_INPUT_WORDS] = [0; ROBOT_INPUT_WORDS];
static mut OUTPUT: [u32; 30] = [0; 30];
/// What the software reported: the supervisor's state, guidance's segment.
static mut REPORT: (u32, u32) = (0, 0);
/// Set when the description or an input is refused.
static mut REFUSED: u32 = 0;
/// The motors: their maps and ids, the MIT ranges, the bus of the C620s.
static mut MOTORS: Motors = Motors {
    joints: [JointMap {
        gear_ratio: 1.0,
        reversed: false,
        zero_offset_rad: 0.0,
    }; 12],
    ids: [0; 12],
};
static mut RANGES: [MitRanges; 12] = [MitRanges::MINI_CHEETAH; 12];
static mut DJI_BUS: u16 = 0;
/// The frames out, and one frame in (a motor's feedback).
static mut FRAMES: [CanFrame; 26] = [CanFrame {
    id: 0,
    len: 0,
    data: [0; 8],
    remote: false,
}; 26];
static mut FEEDBACK: CanFrame = CanFrame {
    id: 0,
    len: 0,
    data: [0; 8],
    remote: false,
};
/// A policy file's header and parameters, and the output of the software with it.
static mut POLICY: [u32; POLICY_HEADER_WORDS] = [0; POLICY_HEADER_WORDS];
static mut PARAMS: [f32; 8192] = [0.0; 8192];
static mut POLICY_OUTPUT: [u32; 30] = [0; 30];
/// The lockstep link's frames, in and out.
static mut LINK_IN: [u32; SENSOR_FRAME_WORDS] = [0; SENSOR_FRAME_WORDS];
static mut LINK_OUT: [u32; ANSWER_FRAME_WORDS] = [0; ANSWER_FRAME_WORDS];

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
    // the policy's network over parameters the compiler cannot see either
    // SAFETY: as above
    let words = unsafe { read_volatile(addr_of!(POLICY)) };
    // SAFETY: only read, by this one thread
    let params: &'static [f32; 8192] = unsafe { &*addr_of!(PARAMS) };
    let Some((policy, mlp)) = PolicyHeader::decode(&words).and_then(|p| {
        let mlp = Mlp::new(p.widths(), p.activation, params.get(..p.params())?).ok()?;
        Some((p, mlp))
    }) else {
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(REFUSED), 3) };
        loop {
            cortex_m::asm::wfi();
        }
    };
    let wrap = |c, v| Learned::new(c, mlp, policy.kind, policy.scale, policy.every, v);
    let Ok(mut learned) = trace_robot_with(&header, wrap) else {
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(REFUSED), 4) };
        loop {
            cortex_m::asm::wfi();
        }
    };
    loop {
        // SAFETY: as above
        let frame = SensorFrame::decode(&unsafe { read_volatile(addr_of!(LINK_IN)) });
        // SAFETY: as above
        let mut words = unsafe { read_volatile(addr_of!(INPUT)) };
        if frame.counter & 1 == 1 {
            words = frame.input;
        }
        let Some(mut input) = decode_robot_input(&words) else {
            // SAFETY: as above
            unsafe { write_volatile(addr_of_mut!(REFUSED), 2) };
            continue;
        };
        // the motors' feedback into the sensors, by the frame's kind
        // SAFETY: as above
        let (motors, ranges, bus) = unsafe {
            (
                read_volatile(addr_of!(MOTORS)),
                read_volatile(addr_of!(RANGES)),
                read_volatile(addr_of!(DJI_BUS)),
            )
        };
        // SAFETY: as above
        let fb = unsafe { read_volatile(addr_of!(FEEDBACK)) };
        if let Some(r) = MitReply::decode(fb.bytes(), &ranges[0]) {
            if let Some(m) = motors.motor_of(r.id) {
                motors.apply(&mut input.sensors, m, r.position_rad, r.velocity_rad_s);
            }
        }
        if let Some(e) = odrive::EncoderEstimates::decode(&fb) {
            let turn = core::f32::consts::TAU;
            if let Some(m) = motors.motor_of(e.node) {
                let (p, v) = (e.position_turns * turn, e.velocity_turns_s * turn);
                motors.apply(&mut input.sensors, m, p, v);
            }
        }
        if let Some(d) = dji::Feedback::decode(&fb) {
            if let Some(m) = motors.motor_of(d.esc_id) {
                motors.apply(
                    &mut input.sensors,
                    m,
                    d.rotor_angle_rad,
                    d.rotor_speed_rad_s,
                );
            }
        }
        let heartbeat = odrive::Heartbeat::decode(&fb).map_or(0, |h| h.axis_error);
        let with_policy = encode_output(&learned.step(&input).command);
        // SAFETY: as above
        unsafe { write_volatile(addr_of_mut!(POLICY_OUTPUT), with_policy) };
        let out = robot.step(&input);
        let (mit_frames, limited) = motors.mit_frames(&out.command, &ranges);
        let od = motors.odrive_frames(&out.command).unwrap_or(mit_frames);
        let (dj, dj_limited) = motors.dji_frames(&out.command, bus);
        let mut frames = [CanFrame::default(); 26];
        for (slot, f) in frames
            .iter_mut()
            .zip(mit_frames.iter().chain(&od).chain(&dj))
        {
            *slot = *f;
        }
        let answer = Answer::Command(CommandFrame {
            counter: frame.counter,
            ticks: u32::from(limited | dj_limited) ^ heartbeat,
            output: encode_output(&out.command),
        });
        // SAFETY: as above
        unsafe {
            write_volatile(addr_of_mut!(FRAMES), frames);
            write_volatile(addr_of_mut!(LINK_OUT), answer.encode());
        }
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
