//! Reading scattered data files: CSV/TSV, whitespace `.xyz`, PLY (ascii and binary) and legacy
//! VTK, chosen by extension or by [`Format`].
//!
//! Every reader returns a [`PointTable`] (positions, values and the name of the value column)
//! or an [`InputError`] naming the file, the line or byte where it broke, and what was wrong.
//! Non-finite numbers are refused by the readers themselves, so the error names the line.

mod delimited;
mod ply;
mod ply_faces;
mod vtk;
mod xyz;

use std::path::{Path, PathBuf};

use isoscatter::core::Point3;

pub use self::ply::{read_ply_columns, PlyColumns};
pub use self::ply_faces::read_ply_faces;

/// A file format the readers understand.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Comma-separated values with a header line.
    Csv,
    /// Tab-separated values with a header line.
    Tsv,
    /// Whitespace-separated `x y z value` lines; `#` starts a comment.
    Xyz,
    /// PLY, ascii or binary, a `vertex` element with `x`, `y`, `z` and a scalar property.
    Ply,
    /// Legacy VTK (`.vtk`), ascii or binary, point data.
    Vtk,
}

impl Format {
    /// The format named by a file's extension (case-insensitive), if known.
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::from_name(&ext)
    }

    /// The format of a name as given to `--format` (`csv`, `tsv`, `xyz`, `txt`, `ply`, `vtk`).
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "csv" => Format::Csv,
            "tsv" | "tab" => Format::Tsv,
            "xyz" | "txt" | "pts" => Format::Xyz,
            "ply" => Format::Ply,
            "vtk" => Format::Vtk,
            _ => return None,
        })
    }
}

/// Options of the readers.
#[derive(Clone, Debug, Default)]
pub struct ReadOptions {
    /// The format; `None` chooses by extension.
    pub format: Option<Format>,
    /// CSV/TSV: the names of the x, y, z and value columns (default `x,y,z,value`).
    pub columns: Option<[String; 4]>,
    /// PLY and VTK: the name of the scalar property or array holding the values.
    pub value: Option<String>,
}

/// Points and values as read from a file, before validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointTable {
    /// Positions, in the file's coordinates.
    pub positions: Vec<Point3>,
    /// One value per position.
    pub values: Vec<f64>,
    /// The name of the value column, property or array.
    pub value_name: String,
}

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
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match *self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Field(l, c) => write!(f, "line {l}, field {c}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::Element(b, e) => write!(f, "byte {b} (point {e})"),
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

/// Reads the points and values of `path` by `opts`.
///
/// # Errors
/// [`InputError`] naming the file and, where it applies, the line or byte.
pub fn read_points(path: &Path, opts: &ReadOptions) -> Result<PointTable, InputError> {
    let format = match opts.format.or_else(|| Format::from_path(path)) {
        Some(f) => f,
        None => {
            return Err(InputError::unsupported(
                path,
                "unknown format: use a .csv, .tsv, .xyz, .ply or .vtk file, or --format",
            ))
        }
    };
    let table = match format {
        Format::Csv => delimited::read(path, b',', opts.columns.as_ref())?,
        Format::Tsv => delimited::read(path, b'\t', opts.columns.as_ref())?,
        Format::Xyz => xyz::read(path)?,
        Format::Ply => ply::read_points(path, opts.value.as_deref())?,
        Format::Vtk => vtk::read(path, opts.value.as_deref())?,
    };
    Ok(table)
}

/// Parses a number of a text format, refusing NaN and infinities.
pub(crate) fn parse_finite(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(v) => Err(format!("`{s}` is not finite ({v})")),
        Err(_) if s.trim().is_empty() => Err("empty field where a number is expected".into()),
        Err(_) => Err(format!("`{s}` is not a number")),
    }
}

/// Validates a value read from a binary file.
pub(crate) fn check_finite(v: f64, what: &str) -> Result<f64, String> {
    if v.is_finite() {
        Ok(v)
    } else {
        Err(format!("{what} is not finite ({v})"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_by_extension() {
        assert_eq!(Format::from_path(Path::new("a/b.CSV")), Some(Format::Csv));
        assert_eq!(Format::from_path(Path::new("b.tsv")), Some(Format::Tsv));
        assert_eq!(Format::from_path(Path::new("b.xyz")), Some(Format::Xyz));
        assert_eq!(Format::from_path(Path::new("b.ply")), Some(Format::Ply));
        assert_eq!(Format::from_path(Path::new("b.vtk")), Some(Format::Vtk));
        assert_eq!(Format::from_path(Path::new("b.dat")), None);
        assert_eq!(Format::from_path(Path::new("noext")), None);
    }

    #[test]
    fn numbers_must_be_finite() {
        assert_eq!(parse_finite(" 1.5e3 "), Ok(1500.0));
        assert!(parse_finite("nan").unwrap_err().contains("not finite"));
        assert!(parse_finite("inf").unwrap_err().contains("not finite"));
        assert!(parse_finite("1,5").unwrap_err().contains("not a number"));
        assert!(parse_finite("").unwrap_err().contains("empty"));
    }
}
