//! [`IsolineParams`]: the 3D contour parameters (spacing, Newton stop rule and limits) plus
//! the join distance of the polylines.

use crate::error::ContourError;
use crate::params::ContourParams;

/// The parameters of the 2D contouring. Lengths are unit-square units.
///
/// # Examples
/// ```
/// use isoscatter_contour::plane::IsolineParams;
/// let p = IsolineParams::for_cell_size(1.0 / 32.0);
/// assert!((p.contour.spacing - 1.0 / 96.0).abs() < 1e-15);
/// p.validate()?;
/// # Ok::<(), isoscatter_contour::ContourError>(())
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct IsolineParams {
    /// Sampling spacing `h` along the isolines, Newton tolerance and limits, batch size, as
    /// in 3D (its `triangles` flag is unused in 2D).
    pub contour: ContourParams,
    /// A piece's tail is joined to a head of a neighbouring stencil's piece at most this far
    /// away; default one binning cell. Where an isoline grazes
    /// a side of an owned box, the two stencils' approximations cross that side far apart
    /// along it (measured: a third of a cell on a circle of radius 42 cells), so the distance
    /// must be a good part of a cell.
    pub join_distance: f64,
}

/// The default sample spacing of the isolines as a fraction of the binning cell side.
pub const PLANE_SPACING_PER_CELL: f64 = 1.0 / 3.0;

impl IsolineParams {
    /// The defaults for a binning grid of cell side `cell`: [`ContourParams::for_cell_size`]
    /// with the plane's sample spacing `cell / 3` (the
    /// isolines are still sampled along the segments), tolerance 1e-5, 20 iterations, travel
    /// `2 cell`, and a join distance of one cell.
    pub fn for_cell_size(cell: f64) -> Self {
        let mut contour = ContourParams::for_cell_size(cell);
        contour.spacing = cell * PLANE_SPACING_PER_CELL;
        Self {
            contour,
            join_distance: cell,
        }
    }

    /// Checks every parameter's range.
    ///
    /// # Errors
    /// [`ContourError::InvalidParameter`] naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), ContourError> {
        self.contour.validate()?;
        if !(self.join_distance.is_finite() && self.join_distance > 0.0) {
            return Err(ContourError::InvalidParameter {
                name: "join_distance",
                value: self.join_distance,
                reason: "a positive number",
            });
        }
        Ok(())
    }
}
