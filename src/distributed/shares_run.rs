//! [`attempt_shares`]: how each rank of [`extract_share_into`](super::extract_share_into)
//! runs on its share, without any rank holding the whole data.
//!
//! Each rank takes the pieces of per-rank input in turn:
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
use super::region;
use super::share::Share;
use super::windows::windows_of;
use super::{agree, build_stencils, contour_and_gather, Built};
use super::{DistributedError, DistributedReport, FirstMargin, RankStats, SharePart};
use crate::pipeline::{contour_params, range_messages, Options};
use crate::{Error, Report};
use isoscatter_contour::Sink;
use isoscatter_core::internals::MAX_TRUST_FACTOR;
use isoscatter_core::{BinningGrid, Params};
use isoscatter_mesh::StencilPlan;
use mpi::collective::SystemOperation;
use mpi::topology::{Communicator, SimpleCommunicator};
use std::time::Instant;

/// Steps 2-7 of [`extract_share_into`](super::extract_share_into) with the regions grown by `first`, as
/// [`attempt`](super::attempt) for the whole data: the plan, the windows' points, the part
/// of the interpolant and the stencils over the windows' grid (see the module), then
/// [`contour_and_gather`].
#[allow(clippy::too_many_arguments)]
pub(super) fn attempt_shares<S: Sink + ?Sized>(
    comm: &SimpleCommunicator,
    share: Share<'_>,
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
    // with a trust region, the cells its test reads around the rank's surface points too:
    // up to 3k + 1 rings of cells and the spacing's one more, around a point as far from
    // the owned boxes as the contouring's values reach
    let grow = cp.trust.map_or(0, |k| {
        let k = k.clamp(0.0, MAX_TRUST_FACTOR);
        let side = region::window_side(params.stencil_width, cell);
        let reach = (region::margin(&cp, cell, side) / cell).ceil();
        (reach + (3.0 * k).ceil() + 3.0) as usize
    });
    let held_points = (&held.unit[..], &held.values[..]);
    let windows = windows_of(
        comm,
        plan.clone(),
        &geometry,
        &stencil_plan,
        held_points,
        grow,
    )?;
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
    let (data_points, duplicates_merged) =
        (placement.plan.points(), placement.plan.duplicates_merged);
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
