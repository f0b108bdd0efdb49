//! [`Report`]: the paper's Table 1 for one run, and every count of the pipeline.

use isoscatter_contour::ContourReport;

/// The timings of the paper's Table 1, wall-clock seconds.
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
pub struct Timings {
    /// Normalization, octree and binning grid ("octree construction").
    pub octree: f64,
    /// The interpolant: node placement, local RBF fits, evaluation layout ("local RBF
    /// construction"); 0 for a field given by the caller.
    pub local_rbf: f64,
    /// Stencil plan and the interpolated values of the filler and corner points
    /// ("regularization").
    pub regularization: f64,
    /// The sum of the three ("preprocess total").
    pub preprocess: f64,
    /// Building, tetrahedrizing, contouring and projecting every stencil, and the sink
    /// ("isosurface generation").
    pub isosurface: f64,
    /// Everything.
    pub total: f64,
}

/// What the preprocessing built: the heap bytes of each structure (by capacity, when built;
/// the whole process holds more: allocator slack, the contouring's window, the sink) and the
/// interpolant's build split. Zero for a field given by the caller (its parts).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct BuildReport {
    /// The caller's data (positions and values).
    pub data_bytes: usize,
    /// The data's unit-cube positions (the stencils' points).
    pub unit_bytes: usize,
    /// The octree (nodes, order, points, Morton codes).
    pub octree_bytes: usize,
    /// The binning grid (cell starts, cell points, empty cells).
    pub binning_bytes: usize,
    /// The interpolant's point table (each data point once).
    pub interpolant_point_bytes: usize,
    /// The interpolant's terms (a point index and a coefficient each).
    pub interpolant_term_bytes: usize,
    /// The interpolant's nodes (local interpolants).
    pub interpolant_node_bytes: usize,
    /// The interpolant's evaluation hierarchy.
    pub interpolant_hierarchy_bytes: usize,
    /// The interpolant's locator (cells and their node lists).
    pub interpolant_locator_bytes: usize,
    /// The terms stored over all local interpolants (a data point counts once per sphere
    /// that holds it).
    pub stored_terms: usize,
    /// Placement of the interpolation nodes, seconds.
    pub placement_seconds: f64,
    /// The local fits, seconds.
    pub fit_seconds: f64,
    /// The evaluation layout (hierarchy, term ranges, locator), seconds.
    pub layout_seconds: f64,
}

impl BuildReport {
    /// The sum of the structures' bytes.
    pub fn total_bytes(&self) -> usize {
        self.data_bytes
            + self.unit_bytes
            + self.octree_bytes
            + self.binning_bytes
            + self.interpolant_point_bytes
            + self.interpolant_term_bytes
            + self.interpolant_node_bytes
            + self.interpolant_hierarchy_bytes
            + self.interpolant_locator_bytes
    }
}

/// What a run did: the paper's Table 1 (timings and counts), the binning grid and stencil
/// sizes, and every count of the contouring (samples, projected points, drops by reason).
/// Plain public fields, serializable (serde) so that a tool can write it as JSON.
///
/// # Examples
/// ```
/// use isoscatter::{core::datasets, Params, Point3, ScatteredData};
/// let pts = datasets::uniform_cube(3000, 3);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let (surface, report) = isoscatter::extract(&data, &[0.3, 5.0], &Params::default())?;
/// let t = &report.timings;
/// assert!(t.preprocess <= t.total && t.isosurface <= t.total);
/// assert_eq!(report.data_points, 3000);
/// assert_eq!(report.contour.projected as usize, surface.len());
/// // 5.0 lies outside the values' range: an empty surface, and a message saying why
/// assert!(report.messages.iter().any(|m| m.contains("outside the data's range")));
/// # Ok::<(), isoscatter::Error>(())
/// ```
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct Report {
    /// The timings.
    pub timings: Timings,
    /// Data points after merging duplicates ("number of data points").
    pub data_points: usize,
    /// Points removed by merging duplicate coordinates.
    pub duplicates_merged: usize,
    /// Local interpolants ("number of local RBFs"); 0 for a field given by the caller.
    pub local_rbfs: usize,
    /// Local fits that failed every solve, including the retry with Hardy's rule, and fell
    /// back to a local modified Shepard interpolant (still interpolating, less accurate
    /// between the data points); 0 for a field given by the caller.
    pub local_fallbacks: usize,
    /// Local fits rescued after the chosen factorization failed its residual check: by
    /// full-pivoting LU or by the retry with Hardy's rule (`local_retried`).
    pub local_rescued: usize,
    /// Local fits that failed with the chosen Hardy constant and were retried with Hardy's
    /// rule (those that passed are also in `local_rescued`, the others in `local_fallbacks`).
    pub local_retried: usize,
    /// The kernel that evaluated the interpolant (`Portable`, `Avx2`, `Avx512`:
    /// [`Kernel`](isoscatter_interp::Kernel), resolved for this CPU); empty for a field given
    /// by the caller.
    pub kernel: String,
    /// Empty cells inside the layer, each filled with an interpolated point ("number of
    /// empty cells").
    pub empty_cells: usize,
    /// Interpolant evaluations made by the regularization (fillers and corner points).
    pub regularization_evaluations: usize,
    /// The binning level `l_b` in use.
    pub binning_level: u8,
    /// The level the median rule gave (before the guards).
    pub median_level: u8,
    /// Binning cells per axis, the layer included.
    pub grid_dims: [usize; 3],
    /// The binning cell side, unit-cube units.
    pub cell_size: f64,
    /// The sample spacing `h` used, unit-cube units.
    pub spacing: f64,
    /// The projection tolerance used, unit-cube units.
    pub tolerance: f64,
    /// The isovalues.
    pub isovalues: Vec<f64>,
    /// The contouring's counts (stencils, stencil sizes, tetrahedra, triangles, samples,
    /// projected points, drops by reason) and its worker-time split.
    pub contour: ContourReport,
    /// Notes for the user (an isovalue outside the data's range, for instance).
    pub messages: Vec<String>,
    /// The structures' bytes and the interpolant's build split.
    pub build: BuildReport,
}
