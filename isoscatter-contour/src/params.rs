//! [`ContourParams`]: the sampling spacing, the Newton projection's stop rule and limits.

use crate::error::ContourError;

/// The default lattice step as a fraction of the binning cell side: `h = 2 cell / 3`.
///
/// The mesh's vertices lie on the lattice's edges: about 4.5 per `h²` of surface (the 7 Kuhn
/// edge directions), one every `0.47 h` on average, so that at `2 cell / 3` the surface gets
/// about as many points as the paper's sampling of each triangle at `cell / 3`. Halving `h`
/// quadruples the points (and the field evaluations).
pub const DEFAULT_SPACING_PER_CELL: f64 = 2.0 / 3.0;

/// The default of [`ContourParams::max_refinement`]: the lattice step may be halved twice.
pub const DEFAULT_MAX_REFINEMENT: u32 = 2;

/// The largest [`ContourParams::max_refinement`] accepted (each level quadruples the mesh).
pub const MAX_REFINEMENT: u32 = 4;

/// The share of the projected seed samples that may be thin at the lattice step before the
/// step is refined ([`ContourParams::max_refinement`]).
pub const THIN_SHARE: f64 = 0.01;

/// The default reach of a block's tracking beyond its owned box, as a fraction of the box's
/// side (about half a binning cell at the paper's stride).
pub const DEFAULT_REACH: f64 = 0.25;

/// The default projection tolerance, unit-cube units: every emitted point satisfies
/// `|F(x) - iso| <= 1e-5 * |∇F(x)|`, a first-order distance of 1e-5 of the data's longest
/// side to the interpolant's surface.
///
/// The paper's threshold (0.01, 1 % of the domain, a sixth of a binning cell of its
/// buckyball) is coarse as a guarantee. Newton converges quadratically from the triangles, so
/// the tight default is cheap. Measured on the buckyball analog (20,000 points, MpuField,
/// 6,244 samples): Newton steps per emitted point 1.00 at 1e-2 and 1e-3, 1.08 at 1e-4, 1.45 at
/// 1e-5, 1.79 at 1e-6, 1.97 at 1e-7 (one more field evaluation each for the normal); the
/// distance to the generator's true surface is then the interpolant's own error (rms 1.14e-3,
/// unchanged below 1e-4; 1.16e-3 at 1e-2).
pub const DEFAULT_TOLERANCE: f64 = 1e-5;

/// The default iteration limit of the Newton projection.
pub const DEFAULT_MAX_ITERATIONS: u32 = 20;

/// The parameters of the contouring stage. Lengths are unit-cube units.
///
/// # Examples
/// ```
/// use isoscatter_contour::ContourParams;
/// let p = ContourParams::for_cell_size(1.0 / 16.0);
/// assert!((p.spacing - 2.0 / 48.0).abs() < 1e-15);
/// p.validate()?;
/// # Ok::<(), isoscatter_contour::ContourError>(())
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[non_exhaustive]
pub struct ContourParams {
    /// The lattice step `h` the surface is meshed on (at most).
    pub spacing: f64,
    /// The projection's guarantee: an emitted point `x` satisfies
    /// `|F(x) - iso| <= tolerance * |∇F(x)|`; Newton stops at the first iterate that does
    /// (after at least one step), that is when the next step would be shorter than this.
    pub tolerance: f64,
    /// Newton steps before a sample is dropped as not converged.
    pub max_iterations: u32,
    /// A sample whose iterate moves farther than this from its start is dropped as diverged
    /// (default: two binning cells; the triangles approximate the surface within about one).
    pub max_travel: f64,
    /// A sample meeting `|∇F| <= min_gradient` (or a non-finite value or gradient) is dropped
    /// as a vanishing gradient. Units: value per unit-cube length; default 0.
    pub min_gradient: f64,
    /// Whether to send the mesh's faces to the sink (the points, its vertices, always go).
    pub mesh: bool,
    /// The box the surface is meshed in, unit-cube units: `None` for the covered box `T`;
    /// the facade sets the data's bounding box (no surface is extrapolated beyond the data).
    #[serde(skip)]
    pub domain: Option<isoscatter_core::Aabb>,
    /// The trust region: with `Some(k)`, a lattice cell is meshed only when its centre lies
    /// within `k` local data spacings of a data point ([`StencilSource::trusted`],
    /// [`isoscatter_core::TrustRegion`]); the surface gets a boundary where the region cuts it
    /// (counted in [`ContourReport::boundary_edges`](crate::ContourReport), the cells cut in
    /// `cells_cut`). `None` (the default): the whole domain.
    ///
    /// [`StencilSource::trusted`]: crate::StencilSource::trusted
    pub trust: Option<f64>,
    /// How many times the lattice step may be halved where the surface is thinner than it.
    /// Every projected seed sample checks, for each step `h / 2^r` (`r` up to this), whether
    /// `F` one step along the normal on both sides lies on the same side of the isovalue (a
    /// shell, a gap or a fold thinner than the step, which the lattice's sign changes miss
    /// in part). The run meshes at the coarsest step where at most [`THIN_SHARE`] of the
    /// samples are thin, or at the finest allowed (and the report counts, and the facade
    /// warns). Each level quadruples the mesh; 0 keeps `spacing`. Default 2.
    pub max_refinement: u32,
    /// How far beyond its owned box a block's surface tracking may go, as a fraction of the
    /// box's side (at least one lattice cell): a piece of surface that enters the box from a
    /// neighbour's side is found from the seeds on that side.
    pub reach: f64,
    /// Whether to seed also where `F` disagrees with linear interpolation near a
    /// tetrahedron (7 field values per tetrahedron near the isovalue).
    /// Off by default: the tracking already follows `F`'s surface away from the linear
    /// sheets, and the checks cost more than the rest of the contouring (measured on the
    /// head analog: 2.38 M field values, 12 CPU-s, against 2 CPU-s for the seeds' sampling
    /// and projection); on a surface the tracking finds whole they change nothing (tested).
    pub nonlinear_seeds: bool,
    /// Stencils processed per batch (the order of output never depends on it; it bounds the
    /// memory held between the workers and the sink: the batch's output and the node values
    /// and vertices the blocks share). Default [`default_batch_size`].
    pub batch_size: usize,
}

/// The default [`ContourParams::batch_size`]: 16 stencils a worker thread of the current
/// rayon pool, at least 64 and at most 1,024. A batch holds its blocks' output until the sink
/// takes it: on 1 M uniform points on 2 threads, 256 stencils a batch peaked at
/// 594,436–601,008 kB and 64 at 468,508–492,004 kB, with the same output and the same field
/// evaluations (docs/PERFORMANCE.md); fewer stencils than about 16 a thread leave threads idle at the
/// batches' ends.
pub fn default_batch_size() -> usize {
    (16 * rayon::current_num_threads()).clamp(64, 1024)
}

impl ContourParams {
    /// The defaults for a binning grid of cell side `cell` (unit-cube units):
    /// `spacing = 2 cell / 3`, `tolerance = 1e-5`, 20 iterations, `max_travel = 2 cell`.
    pub fn for_cell_size(cell: f64) -> Self {
        Self {
            spacing: cell * DEFAULT_SPACING_PER_CELL,
            tolerance: DEFAULT_TOLERANCE,
            max_iterations: DEFAULT_MAX_ITERATIONS,
            max_travel: 2.0 * cell,
            min_gradient: 0.0,
            mesh: false,
            domain: None,
            trust: None,
            max_refinement: DEFAULT_MAX_REFINEMENT,
            reach: DEFAULT_REACH,
            nonlinear_seeds: false,
            batch_size: default_batch_size(),
        }
    }

    /// Checks every parameter's range.
    ///
    /// # Errors
    /// [`ContourError::InvalidParameter`] naming the first parameter out of range.
    pub fn validate(&self) -> Result<(), ContourError> {
        let bad = |name, value: f64, reason| {
            Err(ContourError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.spacing) {
            return bad("spacing", self.spacing, "a positive number");
        }
        if !positive(self.tolerance) {
            return bad("tolerance", self.tolerance, "a positive number");
        }
        if self.max_iterations == 0 {
            return bad("max_iterations", 0.0, "at least 1");
        }
        if !positive(self.max_travel) {
            return bad("max_travel", self.max_travel, "a positive number");
        }
        if !(self.min_gradient.is_finite() && self.min_gradient >= 0.0) {
            return bad("min_gradient", self.min_gradient, "a number >= 0");
        }
        if !(self.reach.is_finite() && (0.0..=1.0).contains(&self.reach)) {
            return bad("reach", self.reach, "a number in [0, 1]");
        }
        if let Some(d) = &self.domain {
            if !(0..3).all(|a| d.min[a].is_finite() && d.max[a].is_finite() && d.min[a] <= d.max[a])
            {
                return bad("domain", f64::NAN, "a finite, non-empty box");
            }
        }
        if let Some(k) = self.trust {
            if !(k.is_finite() && k > 0.0 && k <= isoscatter_core::internals::MAX_TRUST_FACTOR) {
                return bad("trust", k, "a factor in (0, 4] (local data spacings)");
            }
        }
        if self.max_refinement > MAX_REFINEMENT {
            return bad("max_refinement", self.max_refinement as f64, "at most 4");
        }
        if self.batch_size == 0 {
            return bad("batch_size", 0.0, "at least 1");
        }
        Ok(())
    }
}
