//! [`Format`]: the file formats the readers understand, chosen by name, extension or content.

use std::path::Path;

use super::{InputError, Source};

/// A file format the readers understand.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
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
    /// VTK XML PolyData (`.vtp`): points and a one-component point-data array.
    Vtp,
    /// VTK XML UnstructuredGrid (`.vtu`): points and a one-component point-data array.
    Vtu,
    /// NumPy `.npy`: an N×4 array (x, y, z, value) or a structured array with named fields.
    Npy,
}

impl Format {
    /// Every format, in the order of [`names`](Self::name).
    pub const ALL: [Format; 8] = [
        Format::Csv,
        Format::Tsv,
        Format::Xyz,
        Format::Ply,
        Format::Vtk,
        Format::Vtp,
        Format::Vtu,
        Format::Npy,
    ];

    /// The format's short name (its usual extension): `csv`, `tsv`, `xyz`, `ply`, `vtk`,
    /// `vtp`, `vtu`, `npy`.
    pub fn name(self) -> &'static str {
        match self {
            Format::Csv => "csv",
            Format::Tsv => "tsv",
            Format::Xyz => "xyz",
            Format::Ply => "ply",
            Format::Vtk => "vtk",
            Format::Vtp => "vtp",
            Format::Vtu => "vtu",
            Format::Npy => "npy",
        }
    }

    /// The format named by a file's extension (case-insensitive), if known.
    ///
    /// # Examples
    /// ```
    /// use isoscatter::io::Format;
    /// assert_eq!(Format::from_path("run/surface.VTP".as_ref()), Some(Format::Vtp));
    /// assert_eq!(Format::from_path("notes.doc".as_ref()), None);
    /// ```
    pub fn from_path(path: &Path) -> Option<Self> {
        let ext = path.extension()?.to_str()?.to_ascii_lowercase();
        Self::from_name(&ext)
    }

    /// The format of `src`: `explicit` if given, else by the extension of its name, else by
    /// its first bytes (`ply`, `# vtk`, `<?xml` or `<VTKFile`, `\x93NUMPY`).
    ///
    /// # Errors
    /// [`InputError::Unsupported`] when none of these tells.
    pub fn of(src: &mut Source<'_>, explicit: Option<Format>) -> Result<Self, InputError> {
        if let Some(f) = explicit.or_else(|| Format::from_path(src.name())) {
            return Ok(f);
        }
        let head = src.peek(256)?;
        if head.starts_with(b"ply\n") || head.starts_with(b"ply\r\n") {
            return Ok(Format::Ply);
        }
        if head.to_ascii_lowercase().starts_with(b"# vtk") {
            return Ok(Format::Vtk);
        }
        if head.starts_with(b"\x93NUMPY") {
            return Ok(Format::Npy);
        }
        let text = String::from_utf8_lossy(head);
        if text.contains("<VTKFile") {
            if text.contains("\"UnstructuredGrid\"") {
                return Ok(Format::Vtu);
            }
            return Ok(Format::Vtp);
        }
        Err(InputError::unsupported(
            src.name(),
            "unknown format: use a .csv, .tsv, .xyz, .ply, .vtk, .vtp, .vtu or .npy file, or \
             --format (needed for CSV, TSV and XYZ on standard input)",
        ))
    }

    /// The format of a name as given to `--format` (`csv`, `tsv`, `xyz`, `txt`, `ply`, `vtk`,
    /// `vtp`, `vtu`, `npy`).
    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "csv" => Format::Csv,
            "tsv" | "tab" => Format::Tsv,
            "xyz" | "txt" | "pts" => Format::Xyz,
            "ply" => Format::Ply,
            "vtk" => Format::Vtk,
            "vtp" => Format::Vtp,
            "vtu" => Format::Vtu,
            "npy" => Format::Npy,
            _ => return None,
        })
    }
}
