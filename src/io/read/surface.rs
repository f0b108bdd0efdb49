//! [`SurfaceCloud`]: a point-based surface read back from a PLY or VTP file (for rendering).

use std::path::Path;

use super::{read_ply_columns_from, read_vtk_xml, Format, InputError, Source};

/// Points with optional normals, splat radii and values.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SurfaceCloud {
    /// Positions.
    pub positions: Vec<[f64; 3]>,
    /// Unit normals, when the file has `nx ny nz`.
    pub normals: Option<Vec<[f64; 3]>>,
    /// Splat radii, when the file has `radius`.
    pub radii: Option<Vec<f64>>,
    /// Scalar values, when the file has the requested property.
    pub values: Option<Vec<f64>>,
}

impl SurfaceCloud {
    /// Number of points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Whether there are no points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// Reads a surface from a PLY or VTP file (by [`Format::of`]): see
    /// [`read_ply_from`](Self::read_ply_from) and [`read_vtp_from`](Self::read_vtp_from).
    ///
    /// # Errors
    /// [`InputError`] for unreadable files, files without positions, and other formats.
    pub fn read_from(src: &mut Source<'_>, value_name: &str) -> Result<Self, InputError> {
        match Format::of(src, None) {
            Ok(Format::Vtp) => Self::read_vtp_from(src, value_name),
            Ok(Format::Ply) | Err(_) => Self::read_ply_from(src, value_name),
            Ok(f) => Err(InputError::unsupported(
                src.name(),
                format!(
                    "a surface is read from a .ply or .vtp file, not .{}",
                    f.name()
                ),
            )),
        }
    }

    /// Reads the points of a `.vtp` file and, where present, its point-data arrays `Normals`
    /// (three components), `radius` and `value_name`.
    ///
    /// # Errors
    /// As [`read_vtk_xml`].
    pub fn read_vtp_from(src: &mut Source<'_>, value_name: &str) -> Result<Self, InputError> {
        let x = read_vtk_xml(src, Format::Vtp)?;
        let one = |name: &str| {
            x.array(name)
                .filter(|a| a.components == 1)
                .map(|a| a.values.clone())
        };
        let normals = x.array("Normals").filter(|a| a.components == 3).map(|a| {
            a.values
                .chunks_exact(3)
                .map(|n| unit([n[0], n[1], n[2]]))
                .collect()
        });
        Ok(Self {
            positions: x.points.iter().map(|p| [p.x, p.y, p.z]).collect(),
            normals,
            radii: one("radius"),
            values: one(value_name),
        })
    }

    /// Reads `x y z` and, where present, `nx ny nz`, `radius` and the property `value_name`
    /// from a PLY file's vertex element.
    ///
    /// # Errors
    /// [`InputError`] for unreadable files and files without `x`, `y` or `z`.
    pub fn read_ply(path: &Path, value_name: &str) -> Result<Self, InputError> {
        Self::read_ply_from(&mut Source::open(path)?, value_name)
    }

    /// [`read_ply`](Self::read_ply) of an opened [`Source`].
    ///
    /// # Errors
    /// As [`read_ply`](Self::read_ply).
    pub fn read_ply_from(src: &mut Source<'_>, value_name: &str) -> Result<Self, InputError> {
        let path = &src.name().to_path_buf();
        let c = read_ply_columns_from(
            src,
            &["x", "y", "z", "nx", "ny", "nz", "radius", value_name],
        )?;
        let mut cols = c.columns.into_iter();
        let mut next = || cols.next().flatten();
        let (x, y, z) = (next(), next(), next());
        let (Some(x), Some(y), Some(z)) = (x, y, z) else {
            return Err(InputError::Unsupported {
                path: path.to_path_buf(),
                what: format!(
                    "vertex needs x, y and z (properties: {})",
                    c.names.join(", ")
                ),
            });
        };
        let (nx, ny, nz) = (next(), next(), next());
        let normals = match (nx, ny, nz) {
            (Some(a), Some(b), Some(c)) => {
                Some((0..a.len()).map(|i| unit([a[i], b[i], c[i]])).collect())
            }
            _ => None,
        };
        let radii = next();
        let values = next();
        let positions = (0..x.len()).map(|i| [x[i], y[i], z[i]]).collect();
        Ok(Self {
            positions,
            normals,
            radii,
            values,
        })
    }
}

/// `n` scaled to unit length (unchanged when zero or not finite).
fn unit(n: [f64; 3]) -> [f64; 3] {
    let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
    if l > 0.0 && l.is_finite() {
        n.map(|v| v / l)
    } else {
        n
    }
}
