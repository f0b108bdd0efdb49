//! [`Params`]: every parameter of the method, with the paper's defaults and their units.

use crate::binning::BinningRule;
use crate::error::DataError;

/// How Hardy's multiquadric constant `c` is chosen for each local RBF.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum HardyConstant {
    /// One `c` for every node, unit-cube units (the paper: 0.025).
    Fixed(f64),
    /// Per node, `factor ×` the mean nearest-neighbour distance of the node's points
    /// (Hardy's rule: factor 0.815).
    NearestNeighbour(f64),
}

/// The parameters of the method. Lengths are in unit-cube units (the data's longest side is
/// 1, see [`Normalization`](crate::Normalization)) unless a field says otherwise.
///
/// [`Params::paper`] gives the paper's values where the paper gives one; `Params::default()` the same
/// except a tighter Newton tolerance (`newton_tol` 1e-5: the paper's 0.01 is 1 % of the domain).
///
/// # Examples
/// ```
/// let mut p = isoscatter_core::Params::default();
/// p.max_rbf_points = 60;
/// p.validate()?;
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct Params {
    /// Sphere-of-influence radius of an interpolation node, as a multiple of the node's cell
    /// diagonal (paper and MPU: 0.75).
    pub alpha: f64,
    /// Hardy's multiquadric constant (paper: fixed 0.025).
    pub hardy_c: HardyConstant,
    /// N: an interpolation node whose sphere holds more points is subdivided (paper: 100).
    pub max_rbf_points: usize,
    /// A node whose sphere holds fewer points grows its radius until it holds this many
    /// (MPU: 15).
    pub min_rbf_points: usize,
    /// Newton projection stops when the next step would move less than this: every emitted
    /// point `x` satisfies `|F(x) - iso| <= newton_tol * |grad F(x)|` (paper: 0.01, coarse;
    /// default 1e-5, see the contouring crate's `DEFAULT_TOLERANCE`).
    pub newton_tol: f64,
    /// Newton projection gives up (and drops the sample) after this many steps.
    pub newton_max_iterations: u32,
    /// The binning grid level rule (paper: the median rule).
    pub binning: BinningRule,
    /// Width of a stencil in cells (paper: 3, stencils at stride `width - 1`).
    pub stencil_width: usize,
    /// The step of the lattice the surface is meshed on, unit-cube units; `None` ties it to
    /// the binning cell size (see the contouring crate for the rule).
    pub spacing: Option<f64>,
    /// Where the surface is emitted: by default only inside the data's bounding box.
    pub domain: Domain,
}

/// Where the surface is emitted.
///
/// The stencils cover a box `T` half a cell to a cell larger than the data's bounding box on
/// every side (the paper's surrounding layer); there the interpolant is extrapolated, and its
/// error is about ten times its error inside (measured on the analogs), so by default the
/// surface stops at the data's box.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[non_exhaustive]
pub enum Domain {
    /// The data's bounding box (the default): no surface beyond the data's extent.
    #[default]
    DataBox,
    /// The whole covered box `T` (the paper's extent, with the extrapolated layer).
    CoveredBox,
}

impl Default for Params {
    /// The paper's parameters, except a tighter Newton tolerance (1e-5 instead of 0.01) and
    /// Hardy's c from the local point spacing (`NearestNeighbour(3.0)` instead of `Fixed(0.025)`).
    fn default() -> Self {
        Self {
            newton_tol: 1e-5,
            // Measured in isoscatter-interp (crate docs): lower RMS error than Fixed(0.025) and
            // than Hardy's 0.815 on uniform and clustered data, and no failed local solves.
            hardy_c: HardyConstant::NearestNeighbour(3.0),
            ..Self::paper()
        }
    }
}

impl Params {
    /// The paper's parameters.
    pub fn paper() -> Self {
        Self {
            alpha: 0.75,
            hardy_c: HardyConstant::Fixed(0.025),
            max_rbf_points: 100,
            min_rbf_points: 15,
            newton_tol: 0.01,
            newton_max_iterations: 20,
            binning: BinningRule::default(),
            stencil_width: 3,
            spacing: None,
            domain: Domain::DataBox,
        }
    }

    /// Checks every parameter's range.
    ///
    /// # Errors
    /// [`DataError::InvalidParameter`] naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), DataError> {
        let bad = |name, value, reason| {
            Err(DataError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if !(self.alpha.is_finite() && self.alpha > 0.0) {
            return bad("alpha", self.alpha, "a positive number");
        }
        match self.hardy_c {
            HardyConstant::Fixed(c) | HardyConstant::NearestNeighbour(c)
                if !(c.is_finite() && c > 0.0) =>
            {
                return bad("hardy_c", c, "a positive number")
            }
            _ => {}
        }
        if self.max_rbf_points < 1 {
            return bad("max_rbf_points", self.max_rbf_points as f64, "at least 1");
        }
        if self.min_rbf_points > self.max_rbf_points {
            return bad(
                "min_rbf_points",
                self.min_rbf_points as f64,
                "at most max_rbf_points",
            );
        }
        if !(self.newton_tol.is_finite() && self.newton_tol > 0.0) {
            return bad("newton_tol", self.newton_tol, "a positive number");
        }
        if self.stencil_width < 2 {
            return bad("stencil_width", self.stencil_width as f64, "at least 2");
        }
        if let Some(h) = self.spacing {
            if !(h.is_finite() && h > 0.0) {
                return bad("spacing", h, "a positive number");
            }
        }
        Ok(())
    }
}
