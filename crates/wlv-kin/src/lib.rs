//! # wlv-kin
//!
//! Kinematics of a four-legged wheel-legged vehicle (two joints and a driven wheel per leg, in
//! the front-elbow-rear-knee layout): frames and attitude, the leg-vector calculator, forward
//! and inverse kinematics, and the leg Jacobian, after the thesis "Attitude Stability Control
//! Scheme and Simulation of Wheel-Legged Vehicles" (equation numbers in the docs are its own).
//!
//! `#![no_std]`, no allocation, no panics: every function returns a value or a [`KinError`]
//! that names what failed. Generic over [`Real`] (`f32` for a motor MCU, `f64` for the
//! simulation). In f32 the sine, cosine, arctangent and hypotenuse are wlv-kin's own, in f32
//! arithmetic alone (libm's work in f64, soft-float on a Cortex-M4F), the square root IEEE
//! 754's correctly rounded one, and libm takes the arguments they leave to it (huge angles, NaN,
//! zeros and infinities); in f64 all of them are libm's. Either way an f32 build gives the same
//! bits on every target.
//!
//! ## Frames and units
//! - SI units and radians everywhere; degrees only where a name says `_deg`.
//! - World and body frames: x forward, y left, z up; the body frame at the body's centre of
//!   mass. Attitude is roll-pitch-yaw, `world_from_body = Rz(yaw) Ry(pitch) Rx(roll)`
//!   (Eq 2-6); positive pitch is nose down, positive roll left side up.
//! - Hip frame (one per leg, planar): x along the body's x, y along the body's -z (down),
//!   origin on the hip axis in the wheel's plane. Joint angles are measured in it.
//! - Legs in the order FL, FR, RL, RR ([`LegId::ALL`]).
//!
//! ```
//! use wlv_kin::{Posture, VehicleGeometry};
//! let geometry = VehicleGeometry::<f32>::default();
//! let angles = geometry
//!     .joint_angles_for(Posture { roll_rad: 0.0, pitch_rad: 0.1, stand_height_m: 0.3 })?;
//! let wheel = geometry.links().wheel_in_hip(angles[0]);
//! assert!(wheel.y > 0.2);
//! # Ok::<(), wlv_kin::KinError<f32>>(())
//! ```
#![no_std]
#![deny(missing_docs)]

mod attitude;
mod error;
mod fk;
mod geometry;
mod ik;
mod jacobian;
mod leg;
mod leg_vector;
mod linalg;
pub mod nalgebra;
mod real;

pub use attitude::{Attitude, Tilt};
pub use error::KinError;
pub use fk::LegLinks;
pub use geometry::VehicleGeometry;
pub use ik::{ClampedIk, ClampedReach, IkLimits};
pub use jacobian::JointTorques;
pub use leg::{Branch, Joint, JointAngles, LegId};
pub use leg_vector::{LegVector, Posture};
pub use linalg::{Mat2, Mat3, MatrixExt, Vec2, Vec3, VectorExt};
pub use real::Real;
