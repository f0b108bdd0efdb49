//! The region of the domain each rank builds its part of the interpolant for, decided before
//! the interpolant from the binning grid alone.
//!
//! Rank `r` seeds and contours the stencils of its range only (the other ranks' seeds come
//! by exchange: [`isoscatter_contour::mesh_range`]'s `exchange`); the field values it needs lie
//! in the windows of those stencils (the regularization's fillers and corners are cell
//! centres of the windows) and near its blocks (the lattice nodes its tracking reaches and
//! the Newton projection: [`contour_reach`]), so its region is the union of those windows,
//! grown by [`margin`] on each side; a side on the grid's boundary reaches to infinity. A
//! contiguous range of stencil ids (x fastest, then y, then z) is a staircase: at most five
//! boxes of windows ([`index_boxes`]: a partial row, the rest of its layer, whole
//! layers, the start of the last layer, a partial row), so where a range ends inside a layer
//! of windows the two ranks meet along `y` (or `x`) there, not over the whole layer. A field
//! value asked for outside the region is not computed but counted
//! ([`super::guard::Guarded`]), and a contouring that asked for one is an error: the output
//! is the one-process output or an error, never another surface.
//!
//! Each rank counts as its own the nodes centred in the stencils' owned boxes of its range
//! ([`StencilPlan::owned_box`]), with the sides on the boundary of the covered box extended
//! to infinity: these tile space, and each lies in its rank's region, so the ranks' counts sum
//! to the whole field's.

use super::{FirstMargin, SharePlan};
use isoscatter_contour::ContourParams;
use isoscatter_core::{Aabb, BinningGrid, Point3};
use isoscatter_interp::Region;
use isoscatter_mesh::StencilPlan;
use std::ops::{Range, RangeInclusive};

/// The least margin, in binning cells, added to each side of a rank's region beyond the
/// windows of its own stencils.
pub const MARGIN_CELLS: f64 = 1.0;

/// How far beyond its stencils' owned boxes (of side at most `side`) a rank's contouring may
/// ask for field values, unit-cube units: the larger of the seeds' reach, `max_travel +
/// spacing` (a seed sample lies in its stencil's owned box; its Newton iterates travel at most
/// `max_travel` from it, farther the sample is dropped before the field is evaluated there,
/// and the thin-surface test of a projected seed looks one lattice step `h ≤ spacing` beyond
/// that, along the normal), and the blocks' [`tracking_reach`].
///
/// The regularization reads cell centres of the windows.
pub fn contour_reach(cp: &ContourParams, side: f64) -> f64 {
    (cp.max_travel + cp.spacing).max(tracking_reach(cp, side))
}

/// How far beyond its owned box (of side at most `side`) a block's tracking and meshing, the
/// contouring's second pass, may ask for field values, unit-cube units: the tracking reads
/// the lattice nodes of its reach, its owned cells (whose lower corners lie in the owned box:
/// they end within one step beyond it) grown by `⌈reach · side / h⌉ ≥ 1` cells
/// ([`ContourParams::reach`]), and its vertices stay on the edges of its owned cells:
/// `reach · side + 2 spacing`. Only the seeds, all computed in the first pass, go farther.
pub fn tracking_reach(cp: &ContourParams, side: f64) -> f64 {
    cp.reach * side + 2.0 * cp.spacing
}

/// The side of a stencil's owned box for `stencil_width` cells of side `cell` (a window
/// spans `stencil_width` cells, centre to centre one fewer): the `side` of [`margin`].
pub fn window_side(stencil_width: usize, cell: f64) -> f64 {
    (stencil_width.max(2) - 1) as f64 * cell
}

/// The margin of a rank's region beyond its stencils' windows (unit-cube units) in which
/// every value the contouring may ask for lies: [`contour_reach`] less the half cell by which
/// a window exceeds its owned box (from the centre of its first cell to the centre of its
/// last), and at least [`MARGIN_CELLS`] cells. With the default parameters (`max_travel` two
/// cells, spacing two thirds of a cell): 2.17 cells.
pub fn margin(cp: &ContourParams, cell: f64, side: f64) -> f64 {
    beyond_windows(contour_reach(cp, side), cell)
}

/// The margin beyond the windows that holds the second pass's values ([`tracking_reach`]),
/// at least [`MARGIN_CELLS`] cells: with the default parameters 1.08 cells. A seed of the first
/// pass may ask beyond it (on the head set 7 of 8,828 seed evaluations lie farther than 1.5
/// cells from their sample), which the ranks see before any block is emitted.
pub fn tracking_margin(cp: &ContourParams, cell: f64, side: f64) -> f64 {
    beyond_windows(tracking_reach(cp, side), cell)
}

/// The margin of the run's regions by `first` ([`FirstMargin`]): [`margin`],
/// [`tracking_margin`] or the given cells.
pub fn first_margin(first: FirstMargin, cp: &ContourParams, cell: f64, side: f64) -> f64 {
    match first {
        FirstMargin::Safe => margin(cp, cell, side),
        FirstMargin::Tracking => tracking_margin(cp, cell, side),
        FirstMargin::Cells(k) => k.max(0.0) * cell,
    }
}

/// The regions a run of the shares of `plan` gives its ranks (with `params`, the
/// contouring's parameters `contour` if given, and the first margin `first`), from the
/// plan's grid geometry alone: the regions [`regions`] draws from the run's own grid, bit for
/// bit (tested at 1, 2 and 3 ranks, `tests/mpi.rs`).
///
/// # Errors
/// [`DataError`](isoscatter_core::DataError) for a plan whose grid geometry is impossible
/// (not one [`plan_shares`](super::plan_shares) makes).
pub fn share_regions(
    plan: &SharePlan,
    params: &isoscatter_core::Params,
    contour: Option<ContourParams>,
    first: FirstMargin,
) -> Result<Vec<Region>, isoscatter_core::DataError> {
    let grid = BinningGrid::geometry(plan.binning_level, plan.origin, plan.dims)?;
    let stencils = StencilPlan::new(&grid, params.stencil_width);
    let cell = grid.cell_size();
    let cp = crate::pipeline::base_contour_params(cell, params, contour);
    let side = window_side(params.stencil_width, cell);
    let m = first_margin(first, &cp, cell, side);
    Ok(regions(&grid, &stencils, &plan.ranges, m))
}

/// A reach beyond the owned boxes as a margin beyond the windows, at least [`MARGIN_CELLS`].
fn beyond_windows(reach: f64, cell: f64) -> f64 {
    (reach - 0.5 * cell).max(MARGIN_CELLS * cell) * (1.0 + 1e-9)
}

/// The window indices of a contiguous range of stencil ids, as at most five boxes of window
/// indices (per axis an inclusive range), for `counts` windows per axis numbered x fastest.
/// Their union is exactly the range's windows, and they do not overlap.
pub fn index_boxes(counts: [usize; 3], ids: Range<usize>) -> Vec<[RangeInclusive<usize>; 3]> {
    let [nx, ny, _] = counts;
    if ids.is_empty() {
        return Vec::new();
    }
    // rows (y, z) numbered y fastest: a partial first row, whole rows, a partial last row;
    // the same split of the rows into layers
    let mut out = Vec::new();
    for (rows, xs) in split_rows(ids.start, ids.end - 1, nx) {
        for (zs, ys) in split_rows(*rows.start(), *rows.end(), ny) {
            out.push([xs.clone(), ys, zs]);
        }
    }
    out
}

/// The ids `a..=b` (id = column + `n` × row, `a ≤ b`) as at most three pieces of (rows,
/// columns): the partial first row, the whole rows, the partial last row. Only the piece of
/// whole rows spans more than one row.
fn split_rows(a: usize, b: usize, n: usize) -> Vec<(RangeInclusive<usize>, RangeInclusive<usize>)> {
    let (mut r0, c0, mut r1, c1) = (a / n, a % n, b / n, b % n);
    if r0 == r1 {
        return vec![(r0..=r0, c0..=c1)];
    }
    let mut out = Vec::new();
    if c0 > 0 {
        out.push((r0..=r0, c0..=n - 1));
        r0 += 1;
    }
    if c1 < n - 1 {
        out.push((r1..=r1, 0..=c1));
        r1 -= 1;
    }
    if r0 <= r1 {
        out.push((r0..=r1, 0..=n - 1));
    }
    out
}

/// The regions of the ranks of `ranges` (contiguous, tiling `0..plan.len()` in order), each
/// window grown by `margin` (unit-cube units: [`margin`]).
pub fn regions(
    grid: &BinningGrid,
    plan: &StencilPlan,
    ranges: &[Range<usize>],
    margin: f64,
) -> Vec<Region> {
    let counts = plan.counts();
    let s = grid.cell_size();
    let g0 = grid.bounds().min;
    let inf = f64::INFINITY;
    ranges
        .iter()
        .map(|range| {
            let range = range.start.min(plan.len())..range.end.min(plan.len());
            let mut region = Region {
                reach: Vec::new(),
                own: Vec::new(),
            };
            for b in index_boxes(counts, range) {
                let (lo, hi) = (b.clone().map(|r| *r.start()), b.map(|r| *r.end()));
                let (own_lo, own_hi) = (
                    plan.owned_box(plan.id_of(lo)).min,
                    plan.owned_box(plan.id_of(hi)).max,
                );
                let (mut reach, mut own) = ([[0.0; 3]; 2], [[0.0; 3]; 2]);
                for a in 0..3 {
                    let first = lo[a] == 0;
                    let last = hi[a] + 1 == counts[a];
                    let cells = (plan.axis(a)[lo[a]].start, plan.axis(a)[hi[a]].end);
                    reach[0][a] = if first {
                        -inf
                    } else {
                        g0[a] + cells.0 as f64 * s - margin
                    };
                    reach[1][a] = if last {
                        inf
                    } else {
                        g0[a] + cells.1 as f64 * s + margin
                    };
                    own[0][a] = if first { -inf } else { own_lo[a] };
                    own[1][a] = if last { inf } else { own_hi[a] };
                }
                let aabb = |c: [[f64; 3]; 2]| Aabb::new(Point3::from(c[0]), Point3::from(c[1]));
                region.reach.push(aabb(reach));
                region.own.push(aabb(own));
            }
            region
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::partition::even_ranges;
    use isoscatter_core::datasets::{clustered_cube, Rng};
    use isoscatter_core::{Octree, Params};
    use proptest::prelude::*;

    proptest! {
        /// The boxes of a range hold its windows exactly once each, and no other.
        #[test]
        fn index_boxes_hold_the_range_exactly(
            nx in 1usize..6, ny in 1usize..6, nz in 1usize..6, a in 0usize..216, b in 0usize..216,
        ) {
            let n = nx * ny * nz;
            let (a, b) = (a % (n + 1), b % (n + 1));
            let ids = a.min(b)..a.max(b);
            let boxes = index_boxes([nx, ny, nz], ids.clone());
            prop_assert!(boxes.len() <= 5);
            let mut seen = vec![0u32; n];
            for bx in &boxes {
                for z in bx[2].clone() {
                    for y in bx[1].clone() {
                        for x in bx[0].clone() {
                            seen[x + nx * (y + ny * z)] += 1;
                        }
                    }
                }
            }
            for (id, &k) in seen.iter().enumerate() {
                prop_assert_eq!(k, u32::from(ids.contains(&id)), "stencil {}", id);
            }
        }
    }

    fn grid() -> BinningGrid {
        let pts = clustered_cube(4_000, 7);
        BinningGrid::new(&Octree::new(&pts), &Params::default().binning).unwrap()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// Every point of space is owned by exactly one rank; a rank owns only points of its
        /// reach; every window of a rank's stencils lies in its reach, grown by the margin,
        /// and so does every owned box grown by the contouring's reach; and the reach holds
        /// no window three windows away from its range.
        #[test]
        fn regions_own_space_once_and_reach_their_windows(
            p in 1usize..6, cut in 0usize..1000, seed in 0u64..1000,
        ) {
            let g = grid();
            let plan = StencilPlan::new(&g, 3);
            let mut ranges = even_ranges(plan.len(), p);
            if p > 1 {
                // move one cut anywhere (ranks may be empty)
                let at = cut % (plan.len() + 1);
                let lo = ranges[0].start;
                ranges[0] = lo..at.max(lo);
                ranges[1] = at.max(lo)..ranges[1].end.max(at);
                for r in 2..p {
                    let s = ranges[r].start.max(ranges[r - 1].end);
                    ranges[r] = s..ranges[r].end.max(s);
                }
                ranges[p - 1].end = plan.len();
            }
            let s = g.cell_size();
            let cp = ContourParams::for_cell_size(s);
            let reach = contour_reach(&cp, 2.0 * s);
            let regs = regions(&g, &plan, &ranges, margin(&cp, s, 2.0 * s));
            let tracking = tracking_reach(&cp, 2.0 * s);
            let thin = regions(&g, &plan, &ranges, tracking_margin(&cp, s, 2.0 * s));
            let mut rng = Rng::new(seed);
            for _ in 0..300 {
                let q = Point3::new(rng.range(-0.2, 1.2), rng.range(-0.2, 1.2), rng.range(-0.2, 1.2));
                let owners: Vec<usize> = (0..p).filter(|&r| regs[r].owns(&[q.x, q.y, q.z])).collect();
                prop_assert_eq!(owners.len(), 1, "{:?} owned by {:?}", q, owners);
                prop_assert!(regs[owners[0]].contains(&q));
            }
            let m = MARGIN_CELLS * s * (1.0 - 1e-9);
            for (r, range) in ranges.iter().enumerate() {
                for id in range.clone() {
                    let w = plan.window(id);
                    let c = |a: usize, k: usize| g.bounds().min[a] + k as f64 * s;
                    for corner in 0..8 {
                        let q: [f64; 3] = std::array::from_fn(|a| {
                            if corner >> a & 1 == 0 { c(a, w[a].start) - m } else { c(a, w[a].end) + m }
                        });
                        prop_assert!(regs[r].contains(&Point3::from(q)), "rank {} window {}", r, id);
                        // and as far beyond the owned box as the contouring may ask
                        let ob = plan.owned_box(id);
                        let q: [f64; 3] = std::array::from_fn(|a| {
                            if corner >> a & 1 == 0 { ob.min[a] - reach } else { ob.max[a] + reach }
                        });
                        prop_assert!(regs[r].contains(&Point3::from(q)), "rank {} owned box {}", r, id);
                        // the second pass's reach, in the regions of the tracking margin
                        let q: [f64; 3] = std::array::from_fn(|a| {
                            if corner >> a & 1 == 0 { ob.min[a] - tracking } else { ob.max[a] + tracking }
                        });
                        prop_assert!(thin[r].contains(&Point3::from(q)), "rank {} tracking {}", r, id);
                    }
                }
                // a window far from the range (three layers of windows beyond it) is not reached
                if let (Some(&first), Some(_)) = (range.clone().collect::<Vec<_>>().first(), range.clone().last()) {
                    let [x, y, z] = plan.coords(first);
                    if z >= 3 {
                        let w = plan.window(plan.id_of([x, y, z - 3]));
                        let q = Point3::new(
                            c_mid(&g, 0, &w[0]), c_mid(&g, 1, &w[1]), c_mid(&g, 2, &w[2]),
                        );
                        prop_assert!(!regs[r].contains(&q), "rank {} reaches {:?}", r, q);
                    }
                }
            }
        }
    }

    fn c_mid(g: &BinningGrid, a: usize, w: &Range<usize>) -> f64 {
        g.bounds().min[a] + 0.5 * (w.start + w.end) as f64 * g.cell_size()
    }
}
