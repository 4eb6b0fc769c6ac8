//! Scenario errors, and where in the virtual source (file, defaults, `--set`s) a span lies.

use std::fmt;
use std::ops::Range;
use std::path::{Path, PathBuf};

/// Where an error is.
#[derive(Clone, Debug, PartialEq)]
pub enum Location {
    /// In the file.
    File {
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The line's text.
        text: String,
    },
    /// In a `--set` argument.
    Set(String),
    /// Nowhere written: a default value.
    Default,
}

/// A scenario that cannot be used.
#[derive(Debug)]
pub struct ScenarioError {
    /// The file.
    pub file: PathBuf,
    /// The variant, if the error is in one.
    pub variant: Option<String>,
    /// Where.
    pub location: Option<Location>,
    /// The field's path, when known.
    pub field: Option<String>,
    /// What is wrong, with the allowed range or choices.
    pub message: String,
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file.display())?;
        if let Some(Location::File { line, column, .. }) = &self.location {
            write!(f, ":{line}:{column}")?;
        }
        write!(f, ": ")?;
        if let Some(v) = &self.variant {
            write!(f, "variant `{v}`: ")?;
        }
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)?;
        match &self.location {
            Some(Location::File { line, column, text }) => {
                write!(f, "\n  {line:>4} | {text}\n       | {:>1$}", "^", column)?
            }
            Some(Location::Set(s)) => write!(f, " (from --set {s})")?,
            Some(Location::Default) => write!(f, " (a default value)")?,
            None => {}
        }
        Ok(())
    }
}

impl std::error::Error for ScenarioError {}

/// Where each piece of the virtual source came from.
pub(super) struct Sources<'a> {
    pub(super) file: &'a str,
    pub(super) defaults_at: usize,
    pub(super) sets: Vec<(usize, &'a str)>,
}

impl Sources<'_> {
    pub(super) fn locate(&self, span: &Range<usize>) -> Location {
        if span.start < self.defaults_at {
            let start = span.start.min(self.file.len());
            let line_start = self.file[..start].rfind('\n').map_or(0, |i| i + 1);
            let line = self.file[..start].matches('\n').count() + 1;
            let text = self.file[line_start..]
                .lines()
                .next()
                .unwrap_or("")
                .to_string();
            let column = self.file[line_start..start].chars().count() + 1;
            Location::File { line, column, text }
        } else {
            match self.sets.iter().rev().find(|(at, _)| span.start >= *at) {
                Some((_, s)) => Location::Set((*s).to_string()),
                None => Location::Default,
            }
        }
    }
}

pub(super) fn read_error(file: &Path, message: String) -> ScenarioError {
    ScenarioError {
        file: file.to_path_buf(),
        variant: None,
        location: None,
        field: None,
        message,
    }
}
