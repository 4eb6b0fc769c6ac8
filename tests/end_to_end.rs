//! The end-to-end tests, one module per file: the command line (`cli_*`), bad input, the
//! reproduction of the thesis, the design targets, the supervisor's day and the fault study,
//! tyres, URDF, tuning and the live view. One test binary, so that the program's world links
//! once (`fuzz_corpus` is its own: it counts the allocations of its process).

#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

mod bad_input;
mod cli_metrics;
mod cli_pose;
mod cli_replay;
mod cli_run;
mod cli_small;
mod cli_study;
mod cli_validate;
mod design_targets;
mod faults;
mod health;
mod live;
mod pil;
mod plant_validation;
mod policy;
mod reproduction;
mod supervisor;
mod tune;
mod tyre;
mod urdf;
