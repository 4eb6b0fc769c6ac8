//! One module per verb.

pub mod pose;
