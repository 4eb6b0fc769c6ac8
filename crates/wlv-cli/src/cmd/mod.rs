//! One module per verb.

pub mod check;
pub mod pose;
pub mod run;
pub mod scenarios;
