//! [`extract_share_into`]: each rank passes only its own share of the points (in situ: the
//! points a simulation's rank holds), and the run is the one-process run of the shares
//! concatenated in rank order, **without any rank holding the whole data**.
//!
//! Each rank's attempt ([`attempt_shares`]) takes the pieces of per-rank input in turn:
//! 1. the plan ([`plan_shares`](super::plan_shares)): the points redistributed by Morton
//!    cells, merged and checked there, and the binning grid's level, cells and stencil
//!    ranges from reduced per-cell counts;
//! 2. the points of its stencil windows ([`window_points`](super::window_points)), listed in
//!    a grid of the plan's geometry: all that its tetrahedrizations read;
//! 3. its part of the interpolant for its region, from the placement walked together and
//!    the fits of the nodes' owners ([`build_run_part`](super::build_run_part));
//! 4. the stencils over its windows' grid with that part, and the contouring, the gather and
//!    the report of [`extract_into_with`](super::extract_into_with)'s own driver.
//!
//! The run's global numbers (the data's box and value range, the grid's empty cells and
//! the regularization's evaluations, the interpolant's counts) come from reductions, so the
//! report is the one-process report's, as the surface is.

use super::comm;
use super::guard::Guarded;
use super::part::assemble;
use super::placement::{place_held, Regions};
use super::plan::plan_inner;
use super::windows::windows_of;
use super::SharePart;
use super::{agree, build_stencils, contour_and_gather, extract_into_inner, Built, Input};
use super::{DistributedError, DistributedOptions, DistributedReport, FirstMargin, RankStats};
use crate::pipeline::{contour_params, range_messages, Options};
use crate::Error;
use crate::Report;
use isoscatter_contour::Sink;
use isoscatter_core::{BinningGrid, DataError, DuplicatePolicy, Params, Point3};
use isoscatter_mesh::StencilPlan;
use mpi::collective::SystemOperation;
use mpi::topology::{Communicator, SimpleCommunicator};
use std::time::Instant;

/// One rank's share of the data: its points' positions and values (index `i` of one is
/// index `i` of the other), and how duplicate positions are merged (the same on every rank).
#[derive(Clone, Copy, Debug)]
#[non_exhaustive]
pub struct Share<'a> {
    /// The positions of this rank's points.
    pub positions: &'a [Point3],
    /// Their values.
    pub values: &'a [f64],
    /// How points of equal positions (on one rank or on several) are merged.
    pub duplicates: DuplicatePolicy,
}

impl<'a> Share<'a> {
    /// A share merging duplicates by the default [`DuplicatePolicy::Average`].
    pub fn new(positions: &'a [Point3], values: &'a [f64]) -> Self {
        Self {
            positions,
            values,
            duplicates: DuplicatePolicy::default(),
        }
    }
}

/// As [`extract_into_with`](super::extract_into_with), where each rank of `comm` passes only
/// its own `share` of the points: the data are the shares concatenated in rank order (a
/// rank's share may be empty), validated and merged as [`ScatteredData::with_policy`] does
/// on one machine, so that rank 0's sink receives what [`crate::extract_into`] would send it
/// for that data. The isovalues, parameters and options are the same on every rank.
///
/// No rank holds the whole data: a rank holds its share, the points of its Morton cells
/// (about `1/P` of the data), those of its stencil windows and of the balls of its region's
/// interpolation nodes, and its part of the interpolant (see the module; measured in
/// docs/DISTRIBUTED.md).
///
/// # Errors
/// As [`extract_into`](super::extract_into); besides:
/// - a share whose positions and values differ in length is
///   [`DataError::LengthMismatch`] on its rank ([`DistributedError::Pipeline`]) and
///   [`DistributedError::OtherRank`] on the others, before anything is exchanged;
/// - invalid data (a non-finite coordinate or value, too few or degenerate points, duplicates
///   that conflict under [`DuplicatePolicy::Error`]) is the same [`DataError`] on every rank,
///   its index counted in the shares concatenated in rank order; shares of different
///   policies are [`DistributedError::InputMismatch`].
///
/// # Examples
/// ```no_run
/// use isoscatter::distributed::{self, Share};
/// use isoscatter::{Params, Point3, Surface};
/// # fn my_points() -> (Vec<Point3>, Vec<f64>) { (Vec::new(), Vec::new()) }
/// let universe = mpi::initialize().unwrap();
/// let world = universe.world();
/// let (positions, values) = my_points(); // this rank's part of the simulation
/// let mut surface = Surface::new();
/// let out = distributed::extract_share_into(&world, Share::new(&positions, &values), &[0.5],
///                                           &Params::default(), &mut surface,
///                                           Default::default(), Default::default())?;
/// // rank 0's `surface` holds the whole run's surface; every rank has `out.report`
/// # Ok::<(), isoscatter::distributed::DistributedError>(())
/// ```
#[allow(clippy::too_many_arguments)]
pub fn extract_share_into<C: Communicator, S: Sink + ?Sized>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    options: Options<'_>,
    distributed: DistributedOptions,
) -> Result<DistributedReport, DistributedError> {
    let _abort = super::launcher::AbortOnPanic::install();
    super::launcher::check_launcher_size()?;
    extract_into_inner(
        &comm.duplicate(),
        Input::Shares(share),
        isovalues,
        params,
        sink,
        options,
        distributed,
        (0, 0),
    )
}

/// Steps 2-7 of [`extract_share_into`] with the regions grown by `first`, as
/// [`attempt`](super::attempt) for the whole data: the plan, the windows' points, the part
/// of the interpolant and the stencils over the windows' grid (see the module), then
/// [`contour_and_gather`].
#[allow(clippy::too_many_arguments)]
pub(super) fn attempt_shares<S: Sink + ?Sized>(
    comm: &SimpleCommunicator,
    share: Share<'_>,
    merged: Option<usize>,
    isovalues: &[f64],
    params: &Params,
    sink: &mut S,
    options: &mut Options<'_>,
    stats: &mut RankStats,
    times: (Instant, f64),
    first: FirstMargin,
    began: &mut bool,
) -> Result<Option<DistributedReport>, DistributedError> {
    let rank = comm.rank() as usize;
    let pipeline = |e: Error| DistributedError::Pipeline { rank, source: e };
    // 2. the plan: the points redistributed and merged, the grid's level and cells, the
    //    stencil ranges (the run's partition)
    let t = Instant::now();
    let (plan, held) = plan_inner(comm, share, isovalues, params)?;
    let geometry = BinningGrid::geometry(plan.binning_level, plan.origin, plan.dims)
        .map_err(|e| pipeline(e.into()));
    let geometry = agree(comm, "preprocessing", geometry)?;
    let cell = geometry.cell_size();
    let cp = contour_params(
        cell,
        held.value_range,
        params,
        options.contour.clone(),
        options.mesh,
        Some(held.data_box),
    );
    stats.stencils = plan.ranges[rank].clone();
    stats.estimated_cost = plan.costs[rank];
    stats.timings.octree = t.elapsed().as_secs_f64();
    stats.estimate_seconds = stats.timings.octree;
    let stencil_plan = StencilPlan::new(&geometry, params.stencil_width);
    let (empty_cells, regularization_evaluations) =
        regularization_counts(&geometry, &stencil_plan, &held.cell_counts);
    let norm = held.norm;
    let messages = range_messages(held.value_range, isovalues);

    // 3. the points of this rank's windows, and its part of the interpolant
    let t = Instant::now();
    let windows = windows_of(comm, plan.clone(), &held.unit, &held.values, params)?;
    stats.bytes_sent += windows.bytes_sent;
    stats.bytes_received += 32 * windows.received as u64;
    let contour = Some(cp.clone());
    let regions = Regions::Run { contour, first };
    let placed = place_held(comm, plan, held, params, &options.interpolant, regions)?;
    stats.bytes_sent += placed.placement.bytes_sent + placed.placement.point_bytes_sent;
    stats.bytes_received += 32 * placed.placement.received as u64;
    let part = assemble(comm, placed, &options.interpolant)?;
    stats.bytes_sent += part.fit_bytes_sent;
    stats.bytes_received += part.fit_bytes_received;
    let SharePart {
        placement,
        region,
        field,
        ..
    } = part;
    let (data_points, duplicates_merged) = (
        placement.plan.points(),
        merged.unwrap_or(placement.plan.duplicates_merged),
    );
    drop(placement);
    let owned = field.owned();
    let counts = comm::all_reduce(
        comm,
        &[owned.local, owned.fallbacks, owned.rescued, owned.retried].map(|c| c as u64),
        SystemOperation::sum(),
    );
    let size = comm.size() as u64;
    stats.bytes_sent += 32 * (size - 1);
    stats.bytes_received += 32 * (size - 1);
    stats.timings.local_rbf = t.elapsed().as_secs_f64();
    stats.local_rbfs = field.stats().local_count as u64;

    // 4. the stencils over the windows' grid, with the part guarded by the region (the
    //    grid lists only this rank's windows)
    let guarded = Guarded::new(&field, &region);
    let grid = &windows.grid;
    let (unit, values) = (&windows.unit, &windows.values);
    let stencils = build_stencils(comm, grid, unit, values, &guarded, stencil_plan, stats)?;
    let facts = Report {
        data_points,
        duplicates_merged,
        local_rbfs: counts[0] as usize,
        local_fallbacks: counts[1] as usize,
        local_rescued: counts[2] as usize,
        local_retried: counts[3] as usize,
        kernel: format!("{:?}", field.stats().kernel),
        empty_cells,
        regularization_evaluations,
        binning_level: geometry.level(),
        median_level: windows.plan.median_level,
        grid_dims: geometry.dims(),
        cell_size: cell,
        messages,
        ..Report::default()
    };
    let ranges = windows.plan.ranges.clone();
    let built = Built {
        stencils: &stencils,
        guarded: &guarded,
        ranges: &ranges,
        cp,
        norm,
        facts,
    };
    contour_and_gather(
        comm, built, isovalues, sink, options, stats, times, first, began,
    )
}

/// The whole grid's interior empty cells and the regularization's evaluations (every empty
/// cell, and every non-empty corner cell: [`Regularization`]), from the whole grid's counts
/// (`counts`, the grid's linear order) on a grid of its geometry.
///
/// [`Regularization`]: isoscatter_mesh::Regularization
fn regularization_counts(
    geometry: &BinningGrid,
    plan: &StencilPlan,
    counts: &[u32],
) -> (usize, usize) {
    let empty = counts.iter().filter(|&&c| c == 0).count();
    let axes: [Vec<usize>; 3] = std::array::from_fn(|a| plan.corner_cells_along(a));
    let mut corners = 0usize;
    for &z in &axes[2] {
        for &y in &axes[1] {
            for &x in &axes[0] {
                corners += usize::from(counts[geometry.index([x, y, z])] > 0);
            }
        }
    }
    (empty - geometry.layer_count(), empty + corners)
}

/// Whether every rank's share has as many values as positions (agreed: a rank's
/// [`DataError::LengthMismatch`] is [`DistributedError::OtherRank`] on the others).
pub(super) fn check_lengths(
    comm: &SimpleCommunicator,
    share: Share<'_>,
) -> Result<(), DistributedError> {
    let lengths = if share.positions.len() == share.values.len() {
        Ok(())
    } else {
        Err(DistributedError::Pipeline {
            rank: comm.rank() as usize,
            source: Error::Data(DataError::LengthMismatch {
                positions: share.positions.len(),
                values: share.values.len(),
            }),
        })
    };
    agree(comm, "input", lengths)
}
