//! Processor-in-the-loop in lockstep: the frames between a simulated plant and the robot's
//! software running on its own processor (in the manner of PX4's lockstep and ArduPilot's
//! SITL frames). All little-endian 32-bit words, fixed sizes, each frame led by a magic word
//! and a frame counter, so that a lost or repeated frame is seen and never used.
//!
//! The exchange:
//! 1. The plant sends the software's description: a trace header ([`super::trace_header`],
//!    record count 0), [`super::TRACE_HEADER_BYTES`] bytes.
//! 2. The processor answers [`ReadyFrame`] (or [`ErrorFrame`]).
//! 3. Each control period the plant sends a [`SensorFrame`] (counter 0, 1, 2, ...: the robot's
//!    input and the time) and waits; the processor steps the robot once and answers a
//!    [`CommandFrame`] of the same counter: the command's words ([`super::encode_output`]) and
//!    the step's cost in SysTick ticks.
//! 4. The plant ends with a [`SensorFrame`] of magic [`END_MAGIC`]; the processor answers an
//!    [`EndFrame`] with its totals and stops.
//!
//! An answer of the wrong magic, the wrong counter or the wrong length stops the run: the
//! processor answers [`ErrorFrame`] to what it cannot take, the plant refuses what it did not
//! ask for.

use super::{OUTPUT_WORDS, ROBOT_INPUT_WORDS};

/// The layout's version (in [`ReadyFrame`]).
pub const LOCKSTEP_VERSION: u32 = 1;
/// A sensor frame's magic, "WLVS" as a little-endian word.
pub const SENSOR_MAGIC: u32 = u32::from_le_bytes(*b"WLVS");
/// The plant's last frame's magic, "WLVE".
pub const END_MAGIC: u32 = u32::from_le_bytes(*b"WLVE");
/// A command frame's magic, "WLVC".
pub const COMMAND_MAGIC: u32 = u32::from_le_bytes(*b"WLVC");
/// The processor's first answer's magic, "WLVR".
pub const READY_MAGIC: u32 = u32::from_le_bytes(*b"WLVR");
/// The processor's refusal's magic, "WLVX".
pub const ERROR_MAGIC: u32 = u32::from_le_bytes(*b"WLVX");

/// Words of a frame from the plant: magic, counter, time (ns, low and high word), the robot's
/// input ([`super::encode_robot_input`]).
pub const SENSOR_FRAME_WORDS: usize = 4 + ROBOT_INPUT_WORDS;
/// Words of every frame from the processor: magic, counter, then the frame's own words (a
/// command frame's: the step's SysTick ticks and the command), zero-padded.
pub const ANSWER_FRAME_WORDS: usize = 3 + OUTPUT_WORDS;

/// What the processor could not take ([`ErrorFrame::code`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum LinkError {
    /// The description of the software is refused (its words or ranges).
    Refused = 1,
    /// A frame's magic is neither a sensor frame's nor the end's.
    Magic = 2,
    /// A frame's counter is not the next one (a frame lost or repeated).
    Counter = 3,
    /// The robot's input holds an unknown request or pose-fix flag.
    Input = 4,
    /// The link closed before a whole frame came.
    Closed = 5,
}

impl LinkError {
    /// The error of a code.
    pub const fn from_code(code: u32) -> Option<Self> {
        Some(match code {
            1 => Self::Refused,
            2 => Self::Magic,
            3 => Self::Counter,
            4 => Self::Input,
            5 => Self::Closed,
            _ => return None,
        })
    }

    /// In words.
    pub const fn describe(self) -> &'static str {
        match self {
            Self::Refused => "the software's description was refused (its words or ranges)",
            Self::Magic => "a frame's magic word was not a sensor frame's",
            Self::Counter => "a frame's counter was not the next (a frame lost or repeated)",
            Self::Input => "a frame's input held an unknown request or pose-fix flag",
            Self::Closed => "the link closed inside a frame",
        }
    }
}

/// A frame from the plant.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SensorFrame {
    /// [`SENSOR_MAGIC`], or [`END_MAGIC`] for the last.
    pub magic: u32,
    /// 0 for the first period, one more each period.
    pub counter: u32,
    /// The simulation's time, ns.
    pub t_ns: u64,
    /// The robot's input's words.
    pub input: [u32; ROBOT_INPUT_WORDS],
}

impl SensorFrame {
    /// The frame's words.
    pub fn encode(&self) -> [u32; SENSOR_FRAME_WORDS] {
        let mut w = [0u32; SENSOR_FRAME_WORDS];
        w[0] = self.magic;
        w[1] = self.counter;
        // (the time split into its low and high word: truncation is the point)
        w[2] = self.t_ns as u32;
        w[3] = (self.t_ns >> 32) as u32;
        for (slot, v) in w[4..].iter_mut().zip(self.input) {
            *slot = v;
        }
        w
    }

    /// The frame of words.
    pub fn decode(w: &[u32; SENSOR_FRAME_WORDS]) -> Self {
        let mut input = [0u32; ROBOT_INPUT_WORDS];
        for (slot, v) in input.iter_mut().zip(&w[4..]) {
            *slot = *v;
        }
        Self {
            magic: w[0],
            counter: w[1],
            t_ns: u64::from(w[2]) | (u64::from(w[3]) << 32),
            input,
        }
    }
}

/// The processor's answer to a sensor frame.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct CommandFrame {
    /// The sensor frame's counter.
    pub counter: u32,
    /// The step's cost, SysTick ticks.
    pub ticks: u32,
    /// The command's words.
    pub output: [u32; OUTPUT_WORDS],
}

/// The processor's first answer: it runs the software it was described.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ReadyFrame {
    /// [`LOCKSTEP_VERSION`] of the processor's image.
    pub version: u32,
    /// The software's state, bytes.
    pub robot_bytes: u32,
}

/// The processor's answer to the end: its totals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct EndFrame {
    /// Steps run.
    pub steps: u32,
    /// SysTick ticks over them all.
    pub total_ticks: u64,
    /// The worst step's ticks.
    pub worst_ticks: u32,
    /// The stack's high-water mark, bytes.
    pub stack_bytes: u32,
}

/// The processor's refusal.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ErrorFrame {
    /// The counter of the frame refused (or the one expected).
    pub counter: u32,
    /// What was wrong ([`LinkError::from_code`]).
    pub code: u32,
}

/// A frame from the processor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    /// See [`ReadyFrame`].
    Ready(ReadyFrame),
    /// See [`CommandFrame`].
    Command(CommandFrame),
    /// See [`EndFrame`].
    End(EndFrame),
    /// See [`ErrorFrame`].
    Error(ErrorFrame),
}

impl Answer {
    /// The frame's words (zero-padded to [`ANSWER_FRAME_WORDS`]).
    pub fn encode(&self) -> [u32; ANSWER_FRAME_WORDS] {
        let mut w = [0u32; ANSWER_FRAME_WORDS];
        match *self {
            Self::Ready(r) => {
                w[0] = READY_MAGIC;
                w[2] = r.version;
                w[3] = r.robot_bytes;
            }
            Self::Command(c) => {
                w[0] = COMMAND_MAGIC;
                w[1] = c.counter;
                w[2] = c.ticks;
                for (slot, v) in w[3..].iter_mut().zip(c.output) {
                    *slot = v;
                }
            }
            Self::End(e) => {
                w[0] = END_MAGIC;
                w[1] = e.steps;
                w[2] = e.total_ticks as u32;
                w[3] = (e.total_ticks >> 32) as u32;
                w[4] = e.worst_ticks;
                w[5] = e.stack_bytes;
            }
            Self::Error(e) => {
                w[0] = ERROR_MAGIC;
                w[1] = e.counter;
                w[2] = e.code;
            }
        }
        w
    }

    /// The frame of words; `None` for an unknown magic.
    pub fn decode(w: &[u32; ANSWER_FRAME_WORDS]) -> Option<Self> {
        Some(match w[0] {
            READY_MAGIC => Self::Ready(ReadyFrame {
                version: w[2],
                robot_bytes: w[3],
            }),
            COMMAND_MAGIC => {
                let mut output = [0u32; OUTPUT_WORDS];
                for (slot, v) in output.iter_mut().zip(&w[3..]) {
                    *slot = *v;
                }
                Self::Command(CommandFrame {
                    counter: w[1],
                    ticks: w[2],
                    output,
                })
            }
            END_MAGIC => Self::End(EndFrame {
                steps: w[1],
                total_ticks: u64::from(w[2]) | (u64::from(w[3]) << 32),
                worst_ticks: w[4],
                stack_bytes: w[5],
            }),
            ERROR_MAGIC => Self::Error(ErrorFrame {
                counter: w[1],
                code: w[2],
            }),
            _ => return None,
        })
    }
}

/// Little-endian bytes of words, into `out` (as many as fit).
pub fn words_to_bytes(words: &[u32], out: &mut [u8]) {
    for (chunk, w) in out.chunks_exact_mut(4).zip(words) {
        chunk.copy_from_slice(&w.to_le_bytes());
    }
}

/// Words of little-endian bytes, into `out` (as many as fit).
pub fn bytes_to_words(bytes: &[u8], out: &mut [u32]) {
    for (w, chunk) in out.iter_mut().zip(bytes.chunks_exact(4)) {
        *w = u32::from_le_bytes([chunk[0], chunk[1], chunk[2], chunk[3]]);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every frame comes back from its words as it was, and an unknown magic is refused.
    #[test]
    fn frames_round_trip_through_their_words() {
        let mut input = [0u32; ROBOT_INPUT_WORDS];
        for (i, w) in input.iter_mut().enumerate() {
            *w = 0x9E37_79B9_u32.wrapping_mul(i as u32 + 1);
        }
        let s = SensorFrame {
            magic: SENSOR_MAGIC,
            counter: 0xFFFF_FFFE,
            t_ns: 0x1234_5678_9ABC_DEF0,
            input,
        };
        assert_eq!(SensorFrame::decode(&s.encode()), s);
        let mut output = [0u32; OUTPUT_WORDS];
        output[0] = 0x3F80_0000;
        output[OUTPUT_WORDS - 1] = 7;
        for a in [
            Answer::Ready(ReadyFrame {
                version: LOCKSTEP_VERSION,
                robot_bytes: 2860,
            }),
            Answer::Command(CommandFrame {
                counter: 41,
                ticks: 99,
                output,
            }),
            Answer::End(EndFrame {
                steps: 20_000,
                total_ticks: (1 << 40) + 5,
                worst_ticks: 147,
                stack_bytes: 12_000,
            }),
            Answer::Error(ErrorFrame {
                counter: 3,
                code: LinkError::Counter as u32,
            }),
        ] {
            assert_eq!(Answer::decode(&a.encode()), Some(a));
        }
        let mut w = Answer::Ready(ReadyFrame {
            version: 1,
            robot_bytes: 1,
        })
        .encode();
        w[0] = SENSOR_MAGIC;
        assert_eq!(Answer::decode(&w), None);
        for code in 1..=5 {
            assert_eq!(LinkError::from_code(code).map(|e| e as u32), Some(code));
        }
        assert_eq!(LinkError::from_code(0), None);
        let mut bytes = [0u8; 8];
        words_to_bytes(&[0x0403_0201, 0x0807_0605], &mut bytes);
        assert_eq!(bytes, [1, 2, 3, 4, 5, 6, 7, 8]);
        let mut back = [0u32; 2];
        bytes_to_words(&bytes, &mut back);
        assert_eq!(back, [0x0403_0201, 0x0807_0605]);
    }

    /// The frames' sizes as docs/embedded.md gives them: 53 words (212 bytes) from the plant,
    /// 33 (132 bytes) from the processor.
    #[test]
    fn the_frames_are_their_documented_sizes() {
        assert_eq!(SENSOR_FRAME_WORDS, 53);
        assert_eq!(ANSWER_FRAME_WORDS, 33);
    }

    /// Every refusal says something of its own.
    #[test]
    fn each_link_error_is_described_in_its_own_words() {
        let all = [1, 2, 3, 4, 5].map(|c| LinkError::from_code(c).map(LinkError::describe));
        for (i, a) in all.iter().enumerate() {
            let a = a.unwrap_or_default();
            assert!(a.len() > 20, "{a:?}");
            assert!(a.starts_with("the ") || a.starts_with("a "), "{a:?}");
            for b in &all[i + 1..] {
                assert_ne!(Some(a), *b);
            }
        }
        assert!(all[2].is_some_and(|d| d.contains("counter")));
        assert!(all[1].is_some_and(|d| d.contains("magic")));
    }
}
