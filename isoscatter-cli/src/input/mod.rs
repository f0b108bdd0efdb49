//! Reading scattered data files: CSV/TSV, whitespace `.xyz`, PLY (ascii and binary) and legacy
//! VTK, chosen by extension or by [`Format`].
//!
//! Every reader returns a [`PointTable`] (positions, values and the name of the value column)
//! or an [`InputError`] naming the file, the line or byte where it broke, and what was wrong.
//! Non-finite numbers are refused by the readers themselves, so the error names the line.

mod delimited;
mod ply;
mod ply_faces;
mod source;
mod vtk;
mod xyz;

use std::path::{Path, PathBuf};

use isoscatter::core::Point3;

pub(crate) use self::delimited::separator_hint;
pub use self::ply::{read_ply_columns, read_ply_columns_from, PlyColumns};
pub use self::ply_faces::read_ply_faces;
pub(crate) use self::source::fix_line_error;
pub use self::source::{Source, MAX_LINE};
pub(crate) use self::xyz::field_hint;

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
    /// The format of `src`: `explicit` if given, else by the extension of its name, else by
    /// its first bytes (`ply`, `# vtk`).
    ///
    /// # Errors
    /// [`InputError::Unsupported`] when none of these tells.
    pub fn of(src: &mut Source<'_>, explicit: Option<Format>) -> Result<Self, InputError> {
        if let Some(f) = explicit.or_else(|| Format::from_path(src.name())) {
            return Ok(f);
        }
        let head = src.peek(16)?;
        if head.starts_with(b"ply\n") || head.starts_with(b"ply\r\n") {
            return Ok(Format::Ply);
        }
        if head.to_ascii_lowercase().starts_with(b"# vtk") {
            return Ok(Format::Vtk);
        }
        Err(InputError::unsupported(
            src.name(),
            "unknown format: use a .csv, .tsv, .xyz, .ply or .vtk file, or --format (needed for \
             CSV, TSV and XYZ on standard input)",
        ))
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

/// Reads the points and values of `path` (standard input for `-`) by `opts`.
///
/// # Errors
/// [`InputError`] naming the file and, where it applies, the line or byte.
pub fn read_points(path: &Path, opts: &ReadOptions) -> Result<PointTable, InputError> {
    read_points_from(&mut Source::open(path)?, opts)
}

/// Reads the points and values of an opened [`Source`] by `opts` (the format by
/// [`Format::of`]).
///
/// # Errors
/// [`InputError`] naming the source and, where it applies, the line or byte.
pub fn read_points_from(
    src: &mut Source<'_>,
    opts: &ReadOptions,
) -> Result<PointTable, InputError> {
    let format = Format::of(src, opts.format)?;
    if src.is_empty()? {
        return Err(InputError::unsupported(src.name(), "the file is empty"));
    }
    let table = match format {
        Format::Csv => delimited::read(src, b',', opts.columns.as_ref())?,
        Format::Tsv => delimited::read(src, b'\t', opts.columns.as_ref())?,
        Format::Xyz => xyz::read(src)?,
        Format::Ply => ply::read_points(src, opts.value.as_deref())?,
        Format::Vtk => vtk::read(src, opts.value.as_deref())?,
    };
    Ok(table)
}

/// Reads the points and values of `bytes` as `format` (named `name` in messages): the entry
/// point of the fuzz targets.
///
/// # Errors
/// As [`read_points_from`].
pub fn read_bytes(
    bytes: &[u8],
    name: &Path,
    format: Format,
    opts: &ReadOptions,
) -> Result<PointTable, InputError> {
    let size = Some(bytes.len() as u64);
    let mut src = Source::from_reader(name, Box::new(bytes), size)?;
    let opts = ReadOptions {
        format: Some(format),
        ..opts.clone()
    };
    read_points_from(&mut src, &opts)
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
