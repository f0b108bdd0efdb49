//! The plane: isolines of 2D scattered `(x, y, value)` data, end to end.
//!
//! The paper's method with squares for cubes (its Figure 3 is the 2D picture): the data
//! normalized into the unit square ([`Normalization2`]), a [`Quadtree`] and the
//! [`BinningGrid2`] by the median rule, the interpolant [`MpuField2`] (MPU-blended local 2D
//! Hardy multiquadrics), 3×3 [`Stencils2`] with their spade Delaunay triangulations, then
//! marching triangles, samples along the segments at spacing `h`, Newton projection onto
//! `F = iso` and polylines joined across stencils ([`isoscatter_contour::plane`]). The
//! isolines come back in the caller's coordinates.
//!
//! ## Entry points
//! - [`extract_isolines`]: data and isovalues in, [`Isolines`] (points with normals, and
//!   polylines) and a [`Report2`] out, with the method's [`Params`] (shared with 3D: `alpha`,
//!   `hardy_c`, `max_rbf_points`, `newton_tol`, `binning`, `stencil_width`, `spacing`).
//! - [`extract_isolines_with`]: the same with [`Options2`] (contour parameters, progress and
//!   cancellation).
//! - [`extract_isolines_with_field`]: your own [`ScalarField<2>`](crate::ScalarField) (in your coordinates)
//!   instead of the interpolant.
//!
//! ## Example
//! ```
//! use isoscatter::plane::{extract_isolines, ScatteredData2};
//! use isoscatter::core::plane::{analytic::Franke, datasets};
//! use isoscatter::core::ScalarField;
//! use isoscatter::Params;
//!
//! let pts = datasets::uniform_square(4000, 1);
//! let vals = pts.iter().map(|p| Franke.value(p)).collect();
//! let data = ScatteredData2::new(pts, vals)?;
//! let (lines, report) = extract_isolines(&data, &[0.5], &Params::default())?;
//! assert!(lines.len() > 50 && !lines.polylines.is_empty());
//! assert_eq!(report.contour.projected as usize, lines.len());
//! # Ok::<(), isoscatter::plane::PlaneError>(())
//! ```
//!
//! ## Guarantees
//! - Every emitted point `x` satisfies `|F(x) − iso| <= newton_tol · |∇F(x)|` (unit-square
//!   units) for the interpolant `F`; samples that cannot be projected are dropped and counted.
//! - Every point lies in exactly one polyline; polylines run with higher values on their
//!   left; the output does not depend on the number of threads.
//! - An isovalue outside the data's range is not an error: its isoline is empty and
//!   [`Report2::messages`] says why.

use isoscatter_core::ScalarField;
use std::time::Instant;

use isoscatter_contour::plane::{run, IsolineError};
use isoscatter_contour::ProgressFn;
use isoscatter_core::plane::{InUnitSquare, Quadtree};
use isoscatter_interp::MpuOptions;
use isoscatter_mesh::plane::MeshError2;

pub use isoscatter_contour::plane::{IsoPoint, IsolineParams, IsolineReport, Isolines, Polyline};
pub use isoscatter_core::plane::{
    Aabb2, BinningGrid2, Normalization2, Point2, ScatteredData2, Vector2,
};
pub use isoscatter_core::{DataError, Params};
pub use isoscatter_interp::plane::MpuField2;
pub use isoscatter_interp::InterpError;
pub use isoscatter_mesh::plane::Stencils2;

/// An error of the 2D pipeline, from any stage; [`std::error::Error::source`] gives the
/// stage's own error.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PlaneError {
    /// The data or the parameters (validation, quadtree, binning grid).
    #[error("data: {0}")]
    Data(#[from] DataError),
    /// Building the interpolant.
    #[error("interpolant: {0}")]
    Interp(#[from] InterpError),
    /// Building the stencils (regularization, triangulation).
    #[error("domain cover: {0}")]
    Mesh(#[from] MeshError2),
    /// Contouring (parameters, cancellation, a stencil that failed).
    #[error("contouring: {0}")]
    Contour(#[from] IsolineError),
}

/// Options of a 2D run beyond the method's [`Params`].
#[derive(Default)]
#[non_exhaustive]
pub struct Options2<'a> {
    /// Contour parameters replacing those derived from [`Params`] and the binning cell
    /// (spacing, tolerance, limits, join distance); lengths in unit-square units.
    pub contour: Option<IsolineParams>,
    /// Called after each batch of stencils; return `ControlFlow::Break(())` to cancel.
    pub progress: Option<&'a mut ProgressFn<'a>>,
}

impl std::fmt::Debug for Options2<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options2")
            .field("contour", &self.contour)
            .field("progress", &self.progress.is_some())
            .finish()
    }
}

/// The timings of a 2D run, wall-clock seconds (the paper's Table 1 columns).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timings2 {
    /// Normalization, quadtree and binning grid.
    pub quadtree: f64,
    /// The interpolant (0 for a field given by the caller).
    pub local_rbf: f64,
    /// Stencil plan and the values of the filler and corner points.
    pub regularization: f64,
    /// Building, triangulating, contouring and projecting every stencil, and the join.
    pub isolines: f64,
    /// Everything.
    pub total: f64,
}

/// What a 2D run did: timings, the binning grid, every count of the contouring.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Report2 {
    /// The timings.
    pub timings: Timings2,
    /// Data points after merging duplicates.
    pub data_points: usize,
    /// Points removed by merging duplicate coordinates.
    pub duplicates_merged: usize,
    /// Local interpolants (0 for a field given by the caller).
    pub local_rbfs: usize,
    /// Empty cells inside the layer, each filled with an interpolated point.
    pub empty_cells: usize,
    /// The binning level `l_b` in use.
    pub binning_level: u8,
    /// The level the median rule gave (before the guards).
    pub median_level: u8,
    /// Binning cells per axis, the layer included.
    pub grid_dims: [usize; 2],
    /// The binning cell side, unit-square units.
    pub cell_size: f64,
    /// The sample spacing `h` used, unit-square units.
    pub spacing: f64,
    /// The projection tolerance used, unit-square units.
    pub tolerance: f64,
    /// The normalization of the data into the unit square.
    #[serde(skip)]
    pub normalization: Option<Normalization2>,
    /// The isovalues.
    pub isovalues: Vec<f64>,
    /// The contouring's counts.
    pub contour: IsolineReport,
    /// Notes for the user (an isovalue outside the data's range, for instance).
    pub messages: Vec<String>,
}

/// Extracts the isolines `F = iso` for every `iso` of `isovalues` from `data` by the
/// paper's method in the plane.
///
/// # Runtime
/// `O(N log N)` for `N` data points (quadtree, binning grid, interpolant), then one
/// triangulation per stencil and a Newton projection per sample along the isolines.
///
/// # Errors
/// [`PlaneError`] from the stage that failed.
pub fn extract_isolines(
    data: &ScatteredData2,
    isovalues: &[f64],
    params: &Params,
) -> Result<(Isolines, Report2), PlaneError> {
    extract_isolines_with(data, isovalues, params, Options2::default())
}

/// As [`extract_isolines`], with [`Options2`].
///
/// # Errors
/// As [`extract_isolines`]; cancellation comes as [`PlaneError::Contour`].
pub fn extract_isolines_with(
    data: &ScatteredData2,
    isovalues: &[f64],
    params: &Params,
    options: Options2<'_>,
) -> Result<(Isolines, Report2), PlaneError> {
    params.validate()?;
    let t0 = Instant::now();
    let pre = Prepared::new(data, params)?;
    let t1 = Instant::now();
    let field = MpuField2::from_quadtree(&pre.tree, data.values(), params, &MpuOptions::default())?;
    let rbf = t1.elapsed().as_secs_f64();
    let (lines, mut report) = pre.contour(data, &field, isovalues, params, options)?;
    report.local_rbfs = field.stats().local_count;
    report.timings.local_rbf = rbf;
    report.timings.total = t0.elapsed().as_secs_f64();
    Ok((lines, report))
}

/// As [`extract_isolines_with`] with the caller's own `field` (in the caller's coordinates)
/// instead of the interpolant: the data still give the binning grid, the stencils' points and
/// their vertex values; `field` values the synthetic points and carries the projection.
///
/// # Errors
/// As [`extract_isolines`].
///
/// # Examples
/// ```
/// use isoscatter::plane::{extract_isolines_with_field, ScatteredData2};
/// use isoscatter::core::plane::{analytic::CircleDistance, datasets, Point2};
/// use isoscatter::core::ScalarField;
/// let c = CircleDistance { center: Point2::new(5.0, 5.0), radius: 3.0 };
/// let pts: Vec<Point2> = datasets::uniform_square(3000, 2).iter().map(|p| p * 10.0).collect();
/// let vals = pts.iter().map(|p| c.value(p)).collect();
/// let data = ScatteredData2::new(pts, vals)?;
/// let (lines, _) = extract_isolines_with_field(&data, &c, &[0.0], &Default::default(),
///                                              Default::default())?;
/// for p in &lines.points {
///     assert!(((p.position - c.center).norm() - 3.0).abs() < 1e-3); // world units
/// }
/// assert_eq!(lines.polylines.len(), 1);
/// assert!(lines.polylines[0].closed);
/// # Ok::<(), isoscatter::plane::PlaneError>(())
/// ```
pub fn extract_isolines_with_field<F: ScalarField<2>>(
    data: &ScatteredData2,
    field: &F,
    isovalues: &[f64],
    params: &Params,
    options: Options2<'_>,
) -> Result<(Isolines, Report2), PlaneError> {
    params.validate()?;
    let t0 = Instant::now();
    let pre = Prepared::new(data, params)?;
    let unit = InUnitSquare {
        field,
        map: pre.norm,
    };
    let (lines, mut report) = pre.contour(data, &unit, isovalues, params, options)?;
    report.timings.total = t0.elapsed().as_secs_f64();
    Ok((lines, report))
}

/// The data normalized, its quadtree and binning grid.
struct Prepared {
    norm: Normalization2,
    unit: Vec<Point2>,
    tree: Quadtree,
    grid: BinningGrid2,
    seconds: f64,
}

impl Prepared {
    fn new(data: &ScatteredData2, params: &Params) -> Result<Self, PlaneError> {
        let t = Instant::now();
        let norm = Normalization2::fit(&data.bounds());
        let unit: Vec<Point2> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
        let tree = Quadtree::new(&unit);
        let grid = BinningGrid2::new(&tree, &params.binning)?;
        Ok(Self {
            norm,
            unit,
            tree,
            grid,
            seconds: t.elapsed().as_secs_f64(),
        })
    }

    /// The contour parameters derived from `params` and the cell size.
    fn contour_params(&self, params: &Params, range: (f64, f64)) -> IsolineParams {
        let mut ip = IsolineParams::for_cell_size(self.grid.cell_size());
        let cp = &mut ip.contour;
        if let Some(h) = params.spacing {
            cp.spacing = h;
        }
        cp.tolerance = params.newton_tol;
        cp.max_iterations = params.newton_max_iterations;
        // A gradient a trillionth of the data's range per unit length is no gradient.
        cp.min_gradient = 1e-12 * (range.1 - range.0);
        ip
    }

    fn contour<F: ScalarField<2>>(
        &self,
        data: &ScatteredData2,
        field: &F,
        isovalues: &[f64],
        params: &Params,
        options: Options2<'_>,
    ) -> Result<(Isolines, Report2), PlaneError> {
        let t = Instant::now();
        let stencils = Stencils2::new(
            &self.grid,
            &self.unit,
            data.values(),
            field,
            params.stencil_width,
        )?;
        let regularization = t.elapsed().as_secs_f64();
        let (lo, hi) = data.value_range();
        let ip = options
            .contour
            .unwrap_or_else(|| self.contour_params(params, (lo, hi)));
        let messages = isovalues
            .iter()
            .filter(|iso| iso.is_finite() && !(lo..=hi).contains(*iso))
            .map(|iso| {
                format!(
                    "isovalue {iso} lies outside the data's range [{lo}, {hi}]: its isoline is empty"
                )
            })
            .collect();
        let t = Instant::now();
        let (lines, contour) = run(
            &stencils,
            field,
            isovalues,
            &ip,
            &self.norm,
            options.progress,
        )?;
        let grid = &self.grid;
        Ok((
            lines,
            Report2 {
                timings: Timings2 {
                    quadtree: self.seconds,
                    local_rbf: 0.0,
                    regularization,
                    isolines: t.elapsed().as_secs_f64(),
                    total: 0.0,
                },
                data_points: data.len(),
                duplicates_merged: data.duplicates().merged,
                local_rbfs: 0,
                empty_cells: grid.interior_empty_count(),
                binning_level: grid.level(),
                median_level: grid.median_level(),
                grid_dims: grid.dims(),
                cell_size: grid.cell_size(),
                spacing: ip.contour.spacing,
                tolerance: ip.contour.tolerance,
                normalization: Some(self.norm),
                isovalues: isovalues.to_vec(),
                contour,
                messages,
            },
        ))
    }
}
