//! Experiments: one scenario run with every recorder, sweeps over its fields, the design study,
//! the reproduction of the thesis, and the loop's benchmark.

pub mod bench;
pub mod compare;
pub mod faults;
pub mod reproduce;
pub mod run;
pub mod study;
pub mod sweep;
pub mod tune;
pub mod validate;
