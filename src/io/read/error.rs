//! [`InputError`] and [`Location`]: what went wrong reading a file, and where.

use std::path::{Path, PathBuf};

/// Where in a file something went wrong.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// A line (1-based).
    Line(u64),
    /// A line (1-based) and a field or column in it (1-based).
    Field(u64, usize),
    /// A byte offset (0-based).
    Byte(u64),
    /// A byte offset and the element (vertex, point) being read there (0-based).
    Element(u64, u64),
    /// A point (0-based), where the byte offset means little (compressed or encoded data).
    Point(u64),
    /// A cell or polygon (0-based).
    Cell(u64),
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Field(l, c) => write!(f, "line {l}, field {c}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Element(b, e) => write!(f, "byte {b} (point {e})"),
            Location::Point(p) => write!(f, "point {p}"),
            Location::Cell(c) => write!(f, "cell {c}"),
        }
    }
}

/// What went wrong reading a file.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum InputError {
    /// The file could not be opened or read.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file is malformed at a known place.
    #[error("{}: {at}: {what}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// Where.
        at: Location,
        /// What is wrong.
        what: String,
    },
    /// The file is well formed but does not hold what is needed (a column, a property), or
    /// its format is unknown.
    #[error("{}: {what}", path.display())]
    Unsupported {
        /// The file.
        path: PathBuf,
        /// What is missing or unsupported.
        what: String,
    },
}

impl InputError {
    /// Where in the file the error is, when known.
    pub fn location(&self) -> Option<Location> {
        match self {
            InputError::Malformed { at, .. } => Some(*at),
            _ => None,
        }
    }

    pub(crate) fn malformed(path: &Path, at: Location, what: impl Into<String>) -> Self {
        InputError::Malformed {
            path: path.to_path_buf(),
            at,
            what: what.into(),
        }
    }

    pub(crate) fn unsupported(path: &Path, what: impl Into<String>) -> Self {
        InputError::Unsupported {
            path: path.to_path_buf(),
            what: what.into(),
        }
    }

    pub(crate) fn io(path: &Path, source: std::io::Error) -> Self {
        InputError::Io {
            path: path.to_path_buf(),
            source,
        }
    }
}
