//! One module per verb: its clap arguments and their mapping onto the library's calls.

pub mod bench;
pub mod check;
pub mod compare;
pub mod faults;
pub mod pose;
pub mod replay;
pub mod reproduce;
pub mod run;
pub mod scenarios;
pub mod study;
pub mod sweep;
pub mod tune;
pub mod urdf;
pub mod validate;
