//! Reading scattered data files: CSV/TSV, whitespace `.xyz`, PLY (ascii and binary), legacy
//! VTK, VTK XML (`.vtp` PolyData, `.vtu` UnstructuredGrid) and NumPy `.npy`, chosen by
//! extension or by [`Format`]; and the surfaces and meshes written by this crate, read back
//! ([`SurfaceCloud`], [`read_ply_faces`], [`read_vtp_faces`]).
//!
//! Every reader returns a [`PointTable`] (positions, values and the name of the value column)
//! or an [`InputError`] naming the file, the line or byte where it broke, and what was wrong.
//! Non-finite numbers are refused by the readers themselves, so the error names the line.

mod delimited;
mod error;
mod format;
mod npy;
mod part;
mod plane;
mod ply;
mod ply_faces;
mod source;
mod surface;
mod text;
mod vtk;
mod vtk_xml;
mod xyz;

use std::path::Path;

use isoscatter_core::Point;

pub(crate) use self::delimited::separator_hint;
pub use self::error::{InputError, Location};
pub use self::format::Format;
pub use self::part::{read_points_part, PointPart};
pub use self::plane::{is_2d, read_delimited_2d, read_xyz_2d, PointTable2};
pub use self::ply::{read_ply_columns, read_ply_columns_from, PlyColumns};
pub use self::ply_faces::read_ply_faces;
pub(crate) use self::source::fix_line_error;
pub use self::source::{Source, MAX_LINE};
pub use self::surface::SurfaceCloud;
pub(crate) use self::text::{check_finite, parse_finite};
pub use self::vtk_xml::{read_vtk_xml, read_vtp_faces, VtkXml};

/// Options of the readers.
#[derive(Clone, Debug, Default)]
pub struct ReadOptions {
    /// The format; `None` chooses by extension.
    pub format: Option<Format>,
    /// CSV/TSV: the names of the x, y, z and value columns (default `x,y,z,value`).
    pub columns: Option<[String; 4]>,
    /// PLY, VTK, VTP, VTU, NPY: the name of the scalar property, array or field holding the
    /// values. CSV/TSV: the value column (x, y and z keep their default names); with
    /// `columns` it must be the same name as their fourth.
    pub value: Option<String>,
}

/// Points and values as read from a file, before validation (`PointTable2`, in the plane, is
/// `PointTable<2>`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PointTable<const D: usize = 3> {
    /// Positions, in the file's coordinates.
    pub positions: Vec<Point<D>>,
    /// One value per position.
    pub values: Vec<f64>,
    /// The name of the value column, property or array.
    pub value_name: String,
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
    let value = opts.value.as_deref();
    let table = match format {
        Format::Csv | Format::Tsv => {
            let d = if format == Format::Csv { b',' } else { b'\t' };
            let columns = delimited::columns_3d(src.name(), opts.columns.as_ref(), value)?;
            delimited::read(src, d, columns.as_ref())?
        }
        Format::Xyz => xyz::read(src)?,
        Format::Ply => ply::read_points(src, value)?,
        Format::Vtk => vtk::read(src, value)?,
        Format::Vtp | Format::Vtu => vtk_xml::read_points(src, format, value)?,
        Format::Npy => npy::read(src, value)?,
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
