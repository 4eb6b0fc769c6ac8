//! ODrive's CANSimple protocol: the 11-bit identifier is `node_id << 5 | command` (node ids 0
//! to 0x3F, commands 0 to 0x1F), the data little-endian. ODrive's own example: node `0x01`
//! and command `0x0C` are identifier `0x2C`.
//!
//! Here: set the axis state, the torque and the velocity (with a torque feed-forward) to the
//! motor, and from it the heartbeat (its error and state) and the encoder estimates
//! (position in turns, velocity in turns/s, as ODrive reports them).

use crate::CanFrame;

/// Heartbeat (from the axis, cyclic).
pub const HEARTBEAT: u8 = 0x01;
/// Emergency stop.
pub const ESTOP: u8 = 0x02;
/// Set the axis's requested state.
pub const SET_AXIS_STATE: u8 = 0x07;
/// Encoder estimates (from the axis, cyclic).
pub const GET_ENCODER_ESTIMATES: u8 = 0x09;
/// Set the controller's control and input modes.
pub const SET_CONTROLLER_MODE: u8 = 0x0B;
/// Set the input velocity (and a torque feed-forward).
pub const SET_INPUT_VEL: u8 = 0x0D;
/// Set the input torque.
pub const SET_INPUT_TORQUE: u8 = 0x0E;
/// Clear the errors.
pub const CLEAR_ERRORS: u8 = 0x18;

/// The axis state "closed-loop control".
pub const AXIS_STATE_CLOSED_LOOP: u32 = 8;
/// The axis state "idle".
pub const AXIS_STATE_IDLE: u32 = 1;
/// The control mode "torque control" (for [`SET_CONTROLLER_MODE`]).
pub const CONTROL_MODE_TORQUE: u32 = 1;
/// The input mode "passthrough".
pub const INPUT_MODE_PASSTHROUGH: u32 = 1;

/// The identifier of a node's command; `None` past a node id of 0x3F or a command of 0x1F.
pub fn arbitration_id(node: u8, command: u8) -> Option<u16> {
    (node <= 0x3F && command <= 0x1F).then(|| (u16::from(node) << 5) | u16::from(command))
}

/// The node and the command of an identifier.
pub fn split_id(id: u16) -> (u8, u8) {
    (((id >> 5) & 0x3F) as u8, (id & 0x1F) as u8)
}

fn frame(node: u8, command: u8, bytes: &[u8]) -> Option<CanFrame> {
    Some(CanFrame::new(arbitration_id(node, command)?, bytes))
}

fn two_words(a: [u8; 4], b: [u8; 4]) -> [u8; 8] {
    [a[0], a[1], a[2], a[3], b[0], b[1], b[2], b[3]]
}

/// Set Input Torque: the torque, N m (on the motor's shaft).
pub fn set_input_torque(node: u8, torque_nm: f32) -> Option<CanFrame> {
    frame(node, SET_INPUT_TORQUE, &torque_nm.to_le_bytes())
}

/// Set Input Vel: the velocity, turns/s, and a torque feed-forward, N m.
pub fn set_input_vel(node: u8, velocity_turns_s: f32, torque_ff_nm: f32) -> Option<CanFrame> {
    let data = two_words(velocity_turns_s.to_le_bytes(), torque_ff_nm.to_le_bytes());
    frame(node, SET_INPUT_VEL, &data)
}

/// Set Axis State.
pub fn set_axis_state(node: u8, state: u32) -> Option<CanFrame> {
    frame(node, SET_AXIS_STATE, &state.to_le_bytes())
}

/// Set Controller Mode: the control mode and the input mode.
pub fn set_controller_mode(node: u8, control: u32, input: u32) -> Option<CanFrame> {
    let data = two_words(control.to_le_bytes(), input.to_le_bytes());
    frame(node, SET_CONTROLLER_MODE, &data)
}

/// A request (remote frame) for a node's command, e.g. [`GET_ENCODER_ESTIMATES`].
pub fn request(node: u8, command: u8) -> Option<CanFrame> {
    let mut f = frame(node, command, &[])?;
    f.remote = true;
    // a request's length is that of the answer it asks for
    f.len = 8;
    Some(f)
}

fn word(b: &[u8], at: usize) -> Option<[u8; 4]> {
    b.get(at..at + 4)?.try_into().ok()
}

/// The encoder estimates of an axis.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EncoderEstimates {
    /// The node that sent them.
    pub node: u8,
    /// Position, turns.
    pub position_turns: f32,
    /// Velocity, turns/s.
    pub velocity_turns_s: f32,
}

impl EncoderEstimates {
    /// The estimates of a frame; `None` for another command or fewer than 8 bytes.
    pub fn decode(f: &CanFrame) -> Option<Self> {
        let (node, command) = split_id(f.id);
        if command != GET_ENCODER_ESTIMATES || f.remote {
            return None;
        }
        let b = f.bytes();
        Some(Self {
            node,
            position_turns: f32::from_le_bytes(word(b, 0)?),
            velocity_turns_s: f32::from_le_bytes(word(b, 4)?),
        })
    }

    /// Their frame (what an axis sends: for tests and emulators).
    pub fn encode(&self) -> Option<CanFrame> {
        let data = two_words(
            self.position_turns.to_le_bytes(),
            self.velocity_turns_s.to_le_bytes(),
        );
        frame(self.node, GET_ENCODER_ESTIMATES, &data)
    }
}

/// An axis's heartbeat: its error bits and its state (the fields common to ODrive's firmware
/// 0.5 and 0.6; the bytes after the state differ between them).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Heartbeat {
    /// The node that sent it.
    pub node: u8,
    /// The axis's error bits (0: none).
    pub axis_error: u32,
    /// The axis's state ([`AXIS_STATE_CLOSED_LOOP`] ...).
    pub axis_state: u8,
}

impl Heartbeat {
    /// The heartbeat of a frame; `None` for another command or fewer than 5 bytes.
    pub fn decode(f: &CanFrame) -> Option<Self> {
        let (node, command) = split_id(f.id);
        if command != HEARTBEAT || f.remote {
            return None;
        }
        let b = f.bytes();
        Some(Self {
            node,
            axis_error: u32::from_le_bytes(word(b, 0)?),
            axis_state: *b.get(4)?,
        })
    }
}
