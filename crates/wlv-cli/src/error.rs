//! The library's error: what went wrong, and whether it was the input's fault.

use std::fmt;

/// Whether an error is the caller's input (a bad file, field or flag) or a run that failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// Bad input: nothing ran (the `wlv` command exits 2).
    Input,
    /// Something ran and failed or could not write its results (exit 1).
    Run,
}

/// An error with its kind.
#[derive(Debug)]
pub struct Error {
    /// Whose fault.
    pub kind: ErrorKind,
    /// What went wrong.
    pub error: anyhow::Error,
}

impl Error {
    /// Bad input.
    pub fn input(error: impl Into<anyhow::Error>) -> Self {
        Self {
            kind: ErrorKind::Input,
            error: error.into(),
        }
    }

    /// A run or a write that failed.
    pub fn run(error: impl Into<anyhow::Error>) -> Self {
        Self {
            kind: ErrorKind::Run,
            error: error.into(),
        }
    }
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:#}", self.error)
    }
}

impl std::error::Error for Error {}
