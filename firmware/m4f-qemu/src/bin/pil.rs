//! The robot's whole software in lockstep with a simulated plant (processor-in-the-loop): the
//! plant describes the software (a trace header), then each control period sends one sensor
//! frame and waits for the command frame this image answers, after one step of the robot
//! (`wlv_ctrl::trace::lockstep` has the frames). The two named pipes are the image's command
//! line, `IN OUT` (`qemu ... -semihosting-config enable=on,target=native,arg=IN,arg=OUT`):
//! semihosting opens them on the host, and a read blocks the whole machine until the plant
//! answers, so under `-icount shift=0` the MCU's time, and its instruction counts, do not
//! depend on the host.
//!
//! `wlv run SCENARIO --pil` starts it; it is built by `cargo build --release --bin pil` here.

#![no_std]
#![no_main]

use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use panic_semihosting as _;
use wlv_ctrl::trace::lockstep::{
    bytes_to_words, words_to_bytes, Answer, CommandFrame, EndFrame, ErrorFrame, LinkError,
    ReadyFrame, SensorFrame, ANSWER_FRAME_WORDS, END_MAGIC, LOCKSTEP_VERSION, SENSOR_FRAME_WORDS,
    SENSOR_MAGIC,
};
use wlv_ctrl::trace::{decode_robot_input, encode_output, trace_robot, TRACE_HEADER_BYTES};
use wlv_ctrl::{Robot, RobotInput, RobotOutput};

#[path = "../host.rs"]
mod host;
#[path = "../stack.rs"]
mod stack;

/// The link's two pipes.
struct Link {
    from_plant: host::File,
    to_plant: host::Output,
}

impl Link {
    /// Sends one answer; false if the plant is gone.
    fn answer(&mut self, a: Answer) -> bool {
        let mut bytes = [0u8; 4 * ANSWER_FRAME_WORDS];
        words_to_bytes(&a.encode(), &mut bytes);
        self.to_plant.write_all(&bytes)
    }

    /// Refuses and stops.
    fn refuse(&mut self, counter: u32, why: LinkError) -> ! {
        let _ = self.answer(Answer::Error(ErrorFrame {
            counter,
            code: why as u32,
        }));
        stop(false)
    }
}

fn stop(ok: bool) -> ! {
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// The two pipes named on the command line, `IN OUT`.
fn open_link() -> Link {
    let mut line = [0u8; 520];
    let Some(line) = host::command_line(&mut line) else {
        stop(false)
    };
    let mut parts = line.split(|&b| b == b' ').filter(|p| !p.is_empty());
    let (Some(input), Some(output)) = (parts.next(), parts.next()) else {
        stop(false)
    };
    // the plant opens them in this order too: a pipe's open waits for its other end
    let Some(from_plant) = host::File::open(input) else {
        stop(false)
    };
    let Some(to_plant) = host::Output::create(output) else {
        stop(false)
    };
    Link {
        from_plant,
        to_plant,
    }
}

#[entry]
fn main() -> ! {
    let (bottom, sp) = stack::paint_stack();
    let mut link = open_link();
    let mut header = [0u8; TRACE_HEADER_BYTES];
    if !link.from_plant.read_exact(&mut header) {
        link.refuse(0, LinkError::Closed);
    }
    let Ok(mut robot) = trace_robot(&header) else {
        link.refuse(0, LinkError::Refused);
    };
    let ready = ReadyFrame {
        version: LOCKSTEP_VERSION,
        robot_bytes: core::mem::size_of::<Robot<f32>>() as u32,
    };
    if !link.answer(Answer::Ready(ready)) {
        stop(false);
    }
    let Some(mut peripherals) = cortex_m::Peripherals::take() else {
        stop(false)
    };
    let syst = &mut peripherals.SYST;
    syst.set_clock_source(SystClkSource::Core);
    syst.set_reload(0x00FF_FFFF);
    syst.clear_current();
    syst.enable_counter();
    let mut end = EndFrame {
        steps: 0,
        total_ticks: 0,
        worst_ticks: 0,
        stack_bytes: 0,
    };
    let mut bytes = [0u8; 4 * SENSOR_FRAME_WORDS];
    let mut words = [0u32; SENSOR_FRAME_WORDS];
    loop {
        if !link.from_plant.read_exact(&mut bytes) {
            link.refuse(end.steps, LinkError::Closed);
        }
        bytes_to_words(&bytes, &mut words);
        let frame = SensorFrame::decode(&words);
        match frame.magic {
            SENSOR_MAGIC => {}
            END_MAGIC => break,
            _ => link.refuse(end.steps, LinkError::Magic),
        }
        if frame.counter != end.steps {
            link.refuse(end.steps, LinkError::Counter);
        }
        let Some(input) = decode_robot_input(&frame.input) else {
            link.refuse(frame.counter, LinkError::Input);
        };
        let before = cortex_m::peripheral::SYST::get_current();
        let output = robot_step(&mut robot, core::hint::black_box(&input));
        let after = cortex_m::peripheral::SYST::get_current();
        let ticks = before.wrapping_sub(after) & 0x00FF_FFFF;
        end.total_ticks += u64::from(ticks);
        end.worst_ticks = end.worst_ticks.max(ticks);
        let command = CommandFrame {
            counter: frame.counter,
            ticks,
            output: encode_output(&output.command),
        };
        if !link.answer(Answer::Command(command)) {
            stop(false);
        }
        end.steps = end.steps.wrapping_add(1);
    }
    end.stack_bytes = stack::stack_used(bottom, sp) as u32;
    let ok = link.answer(Answer::End(end));
    stop(ok)
}

/// One step of the robot's software, out of line as in the replay image (the same code is
/// timed).
#[inline(never)]
fn robot_step<'a>(robot: &'a mut Robot<f32>, input: &RobotInput<f32>) -> &'a RobotOutput<f32> {
    robot.step(input)
}
