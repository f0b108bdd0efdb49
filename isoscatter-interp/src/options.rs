//! [`MpuOptions`]: the choices of the blended field that `isoscatter_core::Params` does not
//! hold (the paper's constants alpha, c, N and the minimum of 15 points are in `Params`).

use crate::hardy::Polynomial;
use crate::kernel::Kernel;
use crate::solve::Factorization;
use isoscatter_core::Aabb;

/// The local interpolant placed at each interpolation node.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum LocalMethod {
    /// Hardy's multiquadric RBF (the paper).
    #[default]
    Hardy,
    /// The local modified Shepard method (Franke & Nielson 1980) of the node's points with
    /// support radius twice the node's radius: no solve, interpolating, C¹ away from the
    /// data, flat at the data points.
    ModifiedShepard,
}

/// The largest [`MpuOptions::max_level`]. A cell of level `l` has side `2^-l` in unit-cube
/// coordinates, which are rounded to `2^-53` relative: a point's offset from a cell centre
/// carries a relative error of about `2^(l - 52)`, so deep cells lose the geometry the
/// weights are computed from (at level 60 with coincident points the weight sum fell to
/// 2e-27). At 30 the error is below 1e-6 of the cell, and every point of the domain keeps a
/// weight sum of at least `b(3 / (4 alpha))` (1/8 at the default alpha 0.75: the point lies
/// in a leaf cell, at most half a diagonal from its centre; tested).
pub const MAX_LEVEL: u8 = 30;

/// Options of [`MpuField`](crate::MpuField) beyond [`Params`](isoscatter_core::Params).
#[derive(Clone, Debug, PartialEq)]
pub struct MpuOptions {
    /// The local interpolant.
    pub local: LocalMethod,
    /// The polynomial term of each local multiquadric ([`Polynomial`]; the crate docs give
    /// the measurements behind the default).
    pub polynomial: Polynomial,
    /// The dense factorization of the local systems.
    pub factorization: Factorization,
    /// A local solve is accepted when its residual is at most this times the value spread of
    /// its points; otherwise refined, rescued, or replaced by the Shepard fallback.
    pub solve_tolerance: f64,
    /// The box (unit-cube coordinates) the interpolation nodes must cover. `None`: the box of
    /// the binning grid (`Params::binning`), which extends one cell beyond the data's bounding
    /// box on every side.
    pub domain: Option<Aabb>,
    /// The deepest level of an interpolation node's cell, at most [`MAX_LEVEL`] (30). A node
    /// still holding more than `max_rbf_points` at this level is fitted with all its points
    /// (and counted as oversized): only points closer than about `2^-max_level` get there.
    pub max_level: u8,
    /// The instructions that sum the multiquadric terms at evaluation. Default
    /// [`Kernel::Auto`]: the fastest this CPU runs; [`Kernel::Portable`] gives the same
    /// results on every machine running the same binary.
    pub kernel: Kernel,
}

impl Default for MpuOptions {
    fn default() -> Self {
        Self {
            local: LocalMethod::Hardy,
            polynomial: Polynomial::Linear,
            factorization: Factorization::NullSpace,
            solve_tolerance: 1e-9,
            domain: None,
            max_level: MAX_LEVEL,
            kernel: Kernel::Auto,
        }
    }
}

impl MpuOptions {
    /// Checks the options' ranges.
    ///
    /// # Errors
    /// [`InterpError::Data`](crate::InterpError::Data) naming `max_level` above
    /// [`MAX_LEVEL`] or a `solve_tolerance` that is not a positive number.
    pub fn validate(&self) -> Result<(), crate::InterpError> {
        let bad = |name, value, reason| {
            Err(crate::InterpError::Data(
                isoscatter_core::DataError::InvalidParameter {
                    name,
                    value,
                    reason,
                },
            ))
        };
        if self.max_level > MAX_LEVEL {
            return bad("max_level", f64::from(self.max_level), "at most 30");
        }
        if !(self.solve_tolerance.is_finite() && self.solve_tolerance > 0.0) {
            return bad("solve_tolerance", self.solve_tolerance, "a positive number");
        }
        Ok(())
    }
}
