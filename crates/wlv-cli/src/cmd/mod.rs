//! One module per verb.

pub mod bench;
pub mod check;
pub mod pose;
pub mod replay;
pub mod reproduce;
pub mod run;
pub mod scenarios;
pub mod study;
pub mod sweep;
