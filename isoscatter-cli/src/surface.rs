//! [`SurfaceCloud`]: a point-based surface read back from a PLY file (for `render`).

use std::path::Path;

use crate::input::{read_ply_columns_from, InputError, Source};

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
            (Some(a), Some(b), Some(c)) => Some(
                (0..a.len())
                    .map(|i| {
                        let n = [a[i], b[i], c[i]];
                        let l = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
                        if l > 0.0 {
                            n.map(|v| v / l)
                        } else {
                            n
                        }
                    })
                    .collect(),
            ),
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
