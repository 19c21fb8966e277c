//! Errors of the network loaders: every one names the file, and the line where there is one.

use std::fmt;
use std::path::PathBuf;

/// A failure to load a network or profile. `Display` reads `FILE:LINE: what was expected`.
#[derive(Debug)]
pub struct LoadError {
    /// File the problem is in (empty for built-in networks or specs).
    pub path: PathBuf,
    /// 1-based line number, when the problem is on one line.
    pub line: Option<usize>,
    /// What was wrong and what was expected.
    pub message: String,
}

impl LoadError {
    /// An error in `path`, at `line` if there is one.
    pub fn new(path: impl Into<PathBuf>, line: Option<usize>, message: impl Into<String>) -> Self {
        LoadError {
            path: path.into(),
            line,
            message: message.into(),
        }
    }

    /// An error on one line of `path` (1-based).
    pub fn at_line(path: impl Into<PathBuf>, line: usize, message: impl Into<String>) -> Self {
        Self::new(path, Some(line), message)
    }

    /// An error of the whole file (unreadable, empty, counts that do not add up).
    pub fn file(path: impl Into<PathBuf>, message: impl Into<String>) -> Self {
        Self::new(path, None, message)
    }

    /// `path` could not be read.
    pub fn io(path: impl Into<PathBuf>, err: &std::io::Error) -> Self {
        Self::new(path, None, format!("cannot read: {err}"))
    }
}

impl fmt::Display for LoadError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        if !self.path.as_os_str().is_empty() {
            write!(f, "{}", self.path.display())?;
            if let Some(line) = self.line {
                write!(f, ":{line}")?;
            }
            write!(f, ": ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for LoadError {}
