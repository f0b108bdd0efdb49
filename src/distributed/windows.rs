//! [`window_points`]: the points of the cells of a rank's stencil windows, gathered from the
//! ranks that hold them and listed in a binning grid of the plan's geometry: the input of a
//! rank's stencils (their tetrahedrizations read the points of their windows' cells, and
//! nothing else), **without any rank holding more than its windows' points** (with its
//! Morton cells' during the exchange).
//!
//! After the plan's redistribution each rank holds the distinct points of a range of Morton
//! cells. A grid of the plan's geometry without points ([`BinningGrid::geometry`]) gives
//! each point its cell and the stencil plan each rank's windows (at most five boxes of
//! windows a range, [`index_boxes`]); every rank sends each other the points of its own
//! that lie in that rank's windows' cells (four words a point: the coordinates and the
//! value), keeps its own, and lists what it then holds in a grid of the same geometry
//! ([`BinningGrid::listing`]). A cell's list there is the whole grid's list, in its order:
//! both list a cell's points in Morton order, and points of one Morton code lie in one
//! split cell, on one holder, which sends them in its order (the global order). Tested at
//! 1, 2 and 3 ranks (`tests/mpi.rs`, shares): every cell of a rank's windows lists the
//! one-process grid's points and values, in order. The stencils of
//! [`extract_share_into`](super::extract_share_into) are built over this grid.

use super::comm;
use super::plan::plan_inner;
use super::region::index_boxes;
use super::share::Share;
use super::{DistributedError, SharePlan};
use isoscatter_core::{BinningGrid, Octree, Params, Point3, QUERY_LEAF_SIZE};
use isoscatter_mesh::StencilPlan;
use mpi::topology::{Communicator, SimpleCommunicator};
use rayon::prelude::*;
use std::ops::Range;

/// The points of this rank's stencil windows ([`window_points`]).
#[derive(Clone, Debug)]
#[non_exhaustive]
pub struct WindowPoints {
    /// The plan of the same shares.
    pub plan: SharePlan,
    /// The points of this rank's windows' cells, unit-cube coordinates: its own, then the
    /// received in rank order of their senders.
    pub unit: Vec<Point3>,
    /// The value of each point.
    pub values: Vec<f64>,
    /// A grid of the plan's geometry listing [`unit`](Self::unit) (by index) in its cells:
    /// the whole grid's lists in this rank's windows; every other cell empty.
    pub grid: BinningGrid,
    /// How many of the points came from other ranks.
    pub received: usize,
    /// The bytes of points this rank sent (32 a point).
    pub bytes_sent: u64,
}

/// The points of the cells of this rank's stencil windows in a run of `share` (one per rank
/// of `comm`) with `isovalues` and `params`, each from the rank that holds it after the
/// plan's redistribution, listed in a grid of the plan's geometry: see the module.
///
/// # Errors
/// As [`plan_shares`](super::plan_shares).
pub fn window_points<C: Communicator>(
    comm: &C,
    share: Share<'_>,
    isovalues: &[f64],
    params: &Params,
) -> Result<WindowPoints, DistributedError> {
    let _abort = super::launcher::AbortOnPanic::install();
    super::launcher::check_launcher_size()?;
    let own = comm.duplicate();
    let rank = own.rank() as usize;
    let (plan, held) = plan_inner(&own, share, isovalues, params)?;
    // the same plan on every rank: the same geometry, or the same error
    let geometry =
        BinningGrid::geometry(plan.binning_level, plan.origin, plan.dims).map_err(|e| {
            DistributedError::Pipeline {
                rank,
                source: crate::Error::Data(e),
            }
        })?;
    let stencils = StencilPlan::new(&geometry, params.stencil_width);
    let held_points = (&held.unit[..], &held.values[..]);
    windows_of(&own, plan, &geometry, &stencils, held_points, 0)
}

/// [`window_points`] after the plan: from the plan, a grid of its geometry and that grid's
/// stencil plan, and this rank's held points (`unit`, `values`: its Morton cells', after
/// the redistribution), each range's windows grown by `grow` cells on every side (within
/// the grid: the cells the trust region reads beyond them).
pub(super) fn windows_of(
    own: &SimpleCommunicator,
    plan: SharePlan,
    geometry: &BinningGrid,
    stencils: &StencilPlan,
    (unit, values): (&[Point3], &[f64]),
    grow: usize,
) -> Result<WindowPoints, DistributedError> {
    let (rank, size) = (own.rank() as usize, own.size() as usize);
    // the same plan on every rank: the same geometry, or the same error
    let pipeline = |e: isoscatter_core::DataError| DistributedError::Pipeline {
        rank,
        source: crate::Error::Data(e),
    };
    let dims = plan.dims;
    let windows: Vec<Vec<[Range<usize>; 3]>> = plan
        .ranges
        .iter()
        .map(|r| {
            window_cells(stencils, r.clone())
                .into_iter()
                .map(|b| {
                    std::array::from_fn(|a| {
                        b[a].start.saturating_sub(grow)..(b[a].end + grow).min(dims[a])
                    })
                })
                .collect()
        })
        .collect();
    // each held point's cell (every point lies in the grid: its box holds the data's)
    let cells: Vec<[usize; 3]> = unit
        .par_iter()
        .map(|p| geometry.cell_of(p).unwrap_or([usize::MAX; 3]))
        .collect();
    let inside = |q: usize, c: &[usize; 3]| {
        windows[q]
            .iter()
            .any(|b| (0..3).all(|a| b[a].contains(&c[a])))
    };
    let outgoing: Vec<Vec<u64>> = (0..size)
        .map(|q| {
            if q == rank {
                return Vec::new();
            }
            let mut out = Vec::new();
            for (k, c) in cells.iter().enumerate() {
                if inside(q, c) {
                    let p = &unit[k];
                    out.extend([p.x, p.y, p.z, values[k]].map(f64::to_bits));
                }
            }
            out
        })
        .collect();
    let bytes_sent = 8 * outgoing.iter().map(|w| w.len() as u64).sum::<u64>();
    let incoming = comm::exchange_u64s(own, &outgoing);
    drop(outgoing);
    // this rank's points in its windows, then the received in rank order of their senders
    // (no slack: the stencils hold these through the contouring)
    let n_mine = cells.iter().filter(|c| inside(rank, c)).count();
    let n_in: usize = incoming.iter().map(|w| w.len() / 4).sum();
    let mut mine_unit = Vec::with_capacity(n_mine + n_in);
    let mut mine_values = Vec::with_capacity(n_mine + n_in);
    for (k, c) in cells.iter().enumerate() {
        if inside(rank, c) {
            mine_unit.push(unit[k]);
            mine_values.push(values[k]);
        }
    }
    drop(cells);
    let mut received = 0usize;
    for (q, words) in incoming.iter().enumerate() {
        if q == rank {
            continue;
        }
        for w in words.chunks_exact(4) {
            let [x, y, z, v] = [w[0], w[1], w[2], w[3]].map(f64::from_bits);
            mine_unit.push(Point3::new(x, y, z));
            mine_values.push(v);
            received += 1;
        }
    }
    drop(incoming);
    let tree = Octree::with_leaf_size(&mine_unit, QUERY_LEAF_SIZE);
    let grid =
        BinningGrid::listing(plan.binning_level, plan.origin, plan.dims, &tree).map_err(pipeline);
    // a point outside the grid would be every rank's error only by chance: agree
    let grid = super::agree(own, "preprocessing", grid)?;
    Ok(WindowPoints {
        plan,
        unit: mine_unit,
        values: mine_values,
        grid,
        received,
        bytes_sent,
    })
}

/// The cells of the windows of the stencils `ids` of `plan`, as at most five boxes of cells
/// (per axis a half-open range).
pub fn window_cells(plan: &StencilPlan, ids: Range<usize>) -> Vec<[Range<usize>; 3]> {
    index_boxes(plan.counts(), ids)
        .into_iter()
        .map(|b| {
            std::array::from_fn(|a| {
                plan.axis(a)[*b[a].start()].start..plan.axis(a)[*b[a].end()].end
            })
        })
        .collect()
}
