//! The one-call pipeline: `ScatteredData` → `Normalization::fit` → unit positions → `Octree`
//! → `BinningGrid` → `MpuField` → `Stencils` → contour → the caller's coordinates.

use crate::error::Error;
use crate::report::{BuildReport, Report, Timings};
use crate::stage::Stage;
use isoscatter_contour::internals::THIN_SHARE;
use isoscatter_contour::{run, ContourParams, ContourReport, ProgressFn, Sink, Surface};
use isoscatter_core::{
    Aabb, BinningGrid, Domain, InUnitCube, Normalization, Octree, Params, Point3, ScalarField,
    ScatteredData, QUERY_LEAF_SIZE,
};
use isoscatter_interp::{FitProgressFn, MpuField, MpuOptions};
use isoscatter_mesh::Stencils;
use rayon::prelude::*;
use std::time::Instant;

/// Options of a run beyond the method's [`Params`].
///
/// # Examples
/// Progress with cancellation, the stage in progress, the mesh, and the portable kernel.
/// ```
/// use std::ops::ControlFlow;
/// use isoscatter::{core::datasets, interp::Kernel, Error, FitProgress, Options, Params, Point3,
///                  Progress, ScatteredData, Stage, Surface};
/// let pts = datasets::uniform_cube(3000, 8);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
///
/// let mut stages = Vec::new();
/// let mut on_stage = |s: Stage| stages.push(s);
/// // give up once half of the stencils are done
/// let mut on_progress = |p: &Progress| {
///     if 2 * p.stencils_done >= p.stencils_total { ControlFlow::Break(()) } else { ControlFlow::Continue(()) }
/// };
/// let mut fits = (0, 0);
/// let mut on_fits = |p: &FitProgress| { fits = (p.done, p.total); ControlFlow::Continue(()) };
/// let mut opts = Options::default();
/// opts.mesh = true;
/// opts.stage = Some(&mut on_stage);
/// opts.fit_progress = Some(&mut on_fits);
/// opts.progress = Some(&mut on_progress);
/// opts.interpolant.kernel = Kernel::Portable;
/// let r = isoscatter::extract_into(&data, &[0.3], &Params::default(), &mut Surface::new(), opts);
/// assert!(matches!(r, Err(Error::Contour(_))), "cancelled");
/// assert_eq!(stages.last(), Some(&Stage::Contouring));
/// assert!(fits.0 == fits.1 && fits.1 > 0, "every local fit reported");
/// # Ok::<(), isoscatter::Error>(())
/// ```
#[derive(Default)]
#[non_exhaustive]
pub struct Options<'a> {
    /// Also send the mesh's faces (an indexed, welded triangle mesh whose vertices are the
    /// points) to the sink.
    pub mesh: bool,
    /// Called after each batch of stencils; return `ControlFlow::Break(())` to cancel.
    pub progress: Option<&'a mut ProgressFn<'a>>,
    /// Called when the local fits start (after the node placement, with `done == 0`) and
    /// after each batch of about a hundredth of them; return `ControlFlow::Break(())` to
    /// cancel ([`InterpError::Cancelled`](isoscatter_interp::InterpError::Cancelled)).
    /// With [`progress`](Self::progress) it covers most of a run's time: the octree, the
    /// placement and the regularization are reported only by [`stage`](Self::stage).
    pub fit_progress: Option<&'a mut FitProgressFn<'a>>,
    /// Called when each [`Stage`] starts: a caller shows the stage and its elapsed time, then
    /// the fits' bar from `fit_progress` and the stencils' bar from `progress`.
    pub stage: Option<&'a mut dyn FnMut(Stage)>,
    /// Contour parameters replacing the ones derived from [`Params`] (spacing, tolerance,
    /// limits); lengths in unit-cube units.
    pub contour: Option<ContourParams>,
    /// Options of the interpolant beyond [`Params`]: the local method, the factorization,
    /// and the evaluation [`Kernel`](isoscatter_interp::Kernel) (by default the fastest this
    /// CPU runs; `Kernel::Portable` for the same bits on every machine).
    pub interpolant: MpuOptions,
}

impl Options<'_> {
    /// Tells the stage callback, if any, that `s` starts.
    fn announce(&mut self, s: Stage) {
        if let Some(f) = self.stage.as_deref_mut() {
            f(s);
        }
    }
}

impl std::fmt::Debug for Options<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Options")
            .field("mesh", &self.mesh)
            .field("progress", &self.progress.is_some())
            .field("fit_progress", &self.fit_progress.is_some())
            .field("stage", &self.stage.is_some())
            .field("contour", &self.contour)
            .field("interpolant", &self.interpolant)
            .finish()
    }
}

/// Extracts the isosurfaces `F = iso` for every `iso` of `isovalues` from `data` by the
/// paper's method, into memory.
///
/// # Runtime
/// `O(N log N)` for `N` data points to build the octree, the binning grid and the
/// interpolant; then the contouring's `O(S + C · E)` ([`isoscatter_contour::run`]): about
/// linear in the data and in the surface's area over the spacing squared.
///
/// # Errors
/// [`Error`] from the stage that failed: parameters out of range, the interpolant, the domain
/// cover, or the contouring. An isovalue outside the data's range is not an error: its
/// surface is empty and [`Report::messages`] says why.
///
/// # Examples
/// ```
/// use isoscatter::{core::datasets, Params, Point3, ScatteredData};
/// let pts = datasets::uniform_cube(3000, 1);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let (surface, report) = isoscatter::extract(&data, &[0.3], &Params::default())?;
/// assert!(surface.len() > 100);
/// assert_eq!(report.data_points, 3000);
/// # Ok::<(), isoscatter::Error>(())
/// ```
pub fn extract(
    data: &ScatteredData,
    isovalues: &[f64],
    params: &Params,
) -> Result<(Surface, Report), Error> {
    let mut surface = Surface::new();
    let report = extract_into(data, isovalues, params, &mut surface, Options::default())?;
    Ok((surface, report))
}

/// As [`extract`], streaming the surface into `sink` in a fixed order (independent of the
/// number of threads), with [`Options`].
///
/// # Errors
/// As [`extract`]; the sink's own errors and cancellation come as [`Error::Contour`].
///
/// # Examples
/// The welded mesh of two isovalues into memory ([`Surface`]); a file sink (feature `io`:
/// `isoscatter::io::FileSink`) streams the same into `.ply` or `.vtp` files.
/// ```
/// use isoscatter::{core::datasets, Options, Params, Point3, ScatteredData, Surface};
/// let pts = datasets::uniform_cube(3000, 2);
/// let vals = pts.iter().map(|p| (p - Point3::new(0.5, 0.5, 0.5)).norm()).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let mut surface = Surface::new();
/// let mut opts = Options::default();
/// opts.mesh = true;
/// let report = isoscatter::extract_into(&data, &[0.2, 0.3], &Params::default(), &mut surface, opts)?;
/// assert_eq!(surface.isovalues, [0.2, 0.3]);
/// assert_eq!(report.contour.projected as usize, surface.len());
/// let (small, large) = (surface.mesh(0), surface.mesh(1));
/// assert!(large.vertices.len() > small.vertices.len(), "area grows with the radius");
/// # Ok::<(), isoscatter::Error>(())
/// ```
pub fn extract_into<S: Sink + ?Sized>(
    data: &ScatteredData,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    mut options: Options<'_>,
) -> Result<Report, Error> {
    params.validate()?;
    let t0 = Instant::now();
    options.announce(Stage::Octree);
    let mut pre = Prepared::new(data, params)?;
    options.announce(Stage::LocalFits);
    let t1 = Instant::now();
    // The octree has served the binning grid: the interpolant takes it, and frees it as soon
    // as its fits need it no more.
    let field = MpuField::from_octree_with_progress(
        pre.take_tree(),
        data.values(),
        params,
        &options.interpolant,
        options.fit_progress.take(),
    )?;
    let rbf = t1.elapsed().as_secs_f64();
    let stats = field.stats().clone();
    let kernel = format!("{:?}", stats.kernel);
    let mut report = pre.contour(data, &field, isovalues, params, sink, options)?;
    report.local_rbfs = stats.local_count;
    report.local_fallbacks = stats.fallbacks;
    report.local_rescued = stats.solved_rescued;
    report.local_retried = stats.retried;
    report.kernel = kernel;
    report.timings.local_rbf = rbf;
    let mem = field.memory();
    report.build.interpolant_point_bytes = mem.points;
    report.build.interpolant_term_bytes = mem.terms;
    report.build.interpolant_node_bytes = mem.nodes;
    report.build.interpolant_hierarchy_bytes = mem.hierarchy;
    report.build.interpolant_locator_bytes = mem.locator;
    report.build.stored_terms = stats.stored_terms;
    report.build.placement_seconds = stats.placement_time.as_secs_f64();
    report.build.fit_seconds = stats.fit_time.as_secs_f64();
    report.build.layout_seconds = stats.layout_time.as_secs_f64();
    report.timings.preprocess += rbf;
    report.timings.total = t0.elapsed().as_secs_f64();
    Ok(report)
}

/// As [`extract_into`] with the caller's own field instead of the paper's interpolant:
/// `field` is in the caller's coordinates (it is seen from the unit cube through
/// [`InUnitCube`]). The data still give the binning grid, the stencils' points and their
/// values (the tetrahedra's vertex values); `field` values the filler points and carries the
/// projection.
///
/// # Errors
/// As [`extract_into`].
///
/// # Examples
/// ```
/// use isoscatter::{core::analytic::SphereDistance, core::datasets, Params, Point3, ScatteredData, Surface};
/// let sphere = SphereDistance { center: Point3::new(0.5, 0.5, 0.5), radius: 0.3 };
/// let pts = datasets::uniform_cube(2000, 3);
/// let vals = pts.iter().map(|p| isoscatter::ScalarField::value(&sphere, p)).collect();
/// let data = ScatteredData::new(pts, vals)?;
/// let mut surface = Surface::new();
/// isoscatter::extract_with_field(&data, &sphere, &[0.0], &Params::default(), &mut surface,
///                                Default::default())?;
/// for p in &surface.points {
///     assert!(((p.position - sphere.center).norm() - 0.3).abs() < 1e-5);
/// }
/// # Ok::<(), isoscatter::Error>(())
/// ```
pub fn extract_with_field<F: ScalarField, S: Sink + ?Sized>(
    data: &ScatteredData,
    field: &F,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    mut options: Options<'_>,
) -> Result<Report, Error> {
    params.validate()?;
    let t0 = Instant::now();
    options.announce(Stage::Octree);
    let pre = Prepared::new(data, params)?;
    let unit_field = InUnitCube {
        field,
        map: pre.norm,
    };
    let mut report = pre.contour(data, &unit_field, isovalues, params, sink, options)?;
    report.timings.total = t0.elapsed().as_secs_f64();
    Ok(report)
}

/// The data normalized, its octree and binning grid (shared with the distributed driver).
/// The unit-cube positions in the caller's order are not kept while the interpolant is
/// built (the octree holds them in its order): [`Prepared::unit`] makes them again, the same
/// bits, for the stencils.
pub(crate) struct Prepared {
    pub(crate) norm: Normalization,
    /// The bounding box of the unit-cube positions.
    pub(crate) data_box: Option<Aabb>,
    pub(crate) tree: Octree,
    pub(crate) grid: BinningGrid,
    pub(crate) octree_seconds: f64,
    /// The octree's heap bytes when built (for the report, after [`Prepared::take_tree`]).
    pub(crate) octree_bytes: usize,
}

/// The contour parameters of a run: `options` if given, else derived from the binning cell and
/// `params` (spacing, Newton tolerance and iterations, a gradient floor a trillionth of the
/// data's range per unit length), the domain from `params.domain` (`data_box`: the box of
/// the data's unit-cube positions); `mesh` added.
pub(crate) fn contour_params(
    cell: f64,
    (lo, hi): (f64, f64),
    params: &Params,
    contour: Option<ContourParams>,
    mesh: bool,
    data_box: Option<Aabb>,
) -> ContourParams {
    let contour_given = contour.as_ref().map(|_| ());
    let mut cp = base_contour_params(cell, params, contour);
    if contour_given.is_none() {
        // A gradient a trillionth of the data's range per unit length is no gradient.
        cp.min_gradient = 1e-12 * (hi - lo);
    }
    cp.mesh |= mesh;
    if cp.domain.is_none() && params.domain == Domain::DataBox {
        cp.domain = data_box;
    }
    if cp.trust.is_none() {
        cp.trust = params.trust;
    }
    if contour_given.is_none() {
        cp.max_refinement = params.max_refinement;
    }
    cp
}

/// The contouring's parameters that do not depend on the data's values or box: `contour`
/// when given, else those of a grid of cells of side `cell` with the parameters' spacing and
/// Newton settings. What the reach of a rank's contouring, hence its region, depends on.
pub(crate) fn base_contour_params(
    cell: f64,
    params: &Params,
    contour: Option<ContourParams>,
) -> ContourParams {
    contour.unwrap_or_else(|| {
        let mut cp = ContourParams::for_cell_size(cell);
        if let Some(h) = params.spacing {
            cp.spacing = h;
        }
        cp.tolerance = params.newton_tol;
        cp.max_iterations = params.newton_max_iterations;
        cp
    })
}

/// The data's positions mapped into the unit cube by `norm`, in the caller's order.
fn unit_positions(data: &ScatteredData, norm: &Normalization) -> Vec<Point3> {
    data.positions()
        .par_iter()
        .map(|p| norm.to_unit(p))
        .collect()
}

/// The bounding box of `unit` (exact: the same coordinates as the points).
fn data_box(unit: &[Point3]) -> Option<Aabb> {
    let first = unit.first()?;
    let mut b = Aabb::new(*first, *first);
    for p in unit {
        b.grow(p);
    }
    Some(b)
}

/// A warning when more than [`THIN_SHARE`] of the projected seed samples lie where the
/// surface is thinner than the lattice step the run meshed at, after its refinement
/// ([`ContourReport::thin_samples`]): parts of the surface are then missing.
pub(crate) fn resolution_message(c: &ContourReport, norm: &Normalization) -> Option<String> {
    let share = c.thin_share();
    (share > THIN_SHARE).then(|| {
        let h = norm.length_to_world(c.lattice_step);
        format!(
            "{:.1} % of the seed samples lie where the surface is thinner than the lattice \
             step {h:.3e} (a shell, a gap or a fold; refined {} times): the mesh misses \
             parts of it there; a smaller spacing (for example {:.3e}) or a larger \
             max_refinement resolves them",
            100.0 * share,
            c.refinement,
            h / 2.0
        )
    })
}

/// One message per finite isovalue outside the data's range (its surface is empty).
pub(crate) fn range_messages((lo, hi): (f64, f64), isovalues: &[f64]) -> Vec<String> {
    isovalues
        .iter()
        .filter(|iso| iso.is_finite() && !(lo..=hi).contains(*iso))
        .map(|iso| {
            format!(
                "isovalue {iso} lies outside the data's range [{lo}, {hi}]: its surface is empty"
            )
        })
        .collect()
}

impl Prepared {
    pub(crate) fn new(data: &ScatteredData, params: &Params) -> Result<Self, Error> {
        let t = Instant::now();
        let norm = Normalization::fit(&data.bounds());
        let unit = unit_positions(data, &norm);
        let tree = Octree::with_leaf_size(&unit, QUERY_LEAF_SIZE);
        let grid = BinningGrid::new(&tree, &params.binning)?;
        Ok(Self {
            norm,
            data_box: data_box(&unit),
            octree_bytes: tree.heap_bytes(),
            tree,
            grid,
            octree_seconds: t.elapsed().as_secs_f64(),
        })
    }

    /// The data's unit-cube positions in the caller's order (made again: the same bits as
    /// the octree's).
    pub(crate) fn unit(&self, data: &ScatteredData) -> Vec<Point3> {
        unit_positions(data, &self.norm)
    }

    /// [`contour_params`] over this run's grid and data box.
    pub(crate) fn contour_params(
        &self,
        data: &ScatteredData,
        params: &Params,
        contour: Option<ContourParams>,
        mesh: bool,
    ) -> ContourParams {
        contour_params(
            self.grid.cell_size(),
            data.value_range(),
            params,
            contour,
            mesh,
            self.data_box,
        )
    }

    /// Takes the octree, leaving an empty one: the interpolant frees it once built.
    pub(crate) fn take_tree(&mut self) -> Octree {
        std::mem::replace(&mut self.tree, Octree::new(&[]))
    }

    /// Regularization and the marching stencil with `field` (unit-cube coordinates).
    fn contour<F: ScalarField, S: Sink + ?Sized>(
        &self,
        data: &ScatteredData,
        field: &F,
        isovalues: &[f64],
        params: &Params,
        sink: &mut S,
        mut options: Options<'_>,
    ) -> Result<Report, Error> {
        let grid = &self.grid;
        options.announce(Stage::Regularization);
        let t = Instant::now();
        let unit = self.unit(data);
        let stencils = Stencils::new(grid, &unit, data.values(), field, params.stencil_width)?;
        let regularization = t.elapsed().as_secs_f64();
        options.announce(Stage::Contouring);
        let cp = self.contour_params(data, params, options.contour, options.mesh);
        let mut messages = range_messages(data.value_range(), isovalues);
        let t = Instant::now();
        let contour = run(
            &stencils,
            field,
            isovalues,
            &cp,
            &self.norm,
            sink,
            options.progress,
        )?;
        let isosurface = t.elapsed().as_secs_f64();
        messages.extend(resolution_message(&contour, &self.norm));
        let preprocess = self.octree_seconds + regularization;
        Ok(Report {
            timings: Timings {
                octree: self.octree_seconds,
                local_rbf: 0.0,
                regularization,
                preprocess,
                isosurface,
                total: 0.0,
            },
            data_points: data.len(),
            duplicates_merged: data.duplicates().merged,
            local_rbfs: 0,
            kernel: String::new(),
            empty_cells: grid.interior_empty_count(),
            regularization_evaluations: stencils.regularization().evaluations(),
            binning_level: grid.level(),
            median_level: grid.median_level(),
            grid_dims: grid.dims(),
            cell_size: grid.cell_size(),
            spacing: cp.spacing,
            tolerance: cp.tolerance,
            isovalues: isovalues.to_vec(),
            contour,
            messages,
            build: BuildReport {
                data_bytes: data.heap_bytes(),
                unit_bytes: unit.capacity() * std::mem::size_of::<Point3>(),
                octree_bytes: self.octree_bytes,
                binning_bytes: grid.heap_bytes(),
                ..BuildReport::default()
            },
            ..Report::default()
        })
    }
}
