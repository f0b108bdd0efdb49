//! The slab of the domain each rank builds its part of the interpolant for, decided before
//! the interpolant from the binning grid alone.
//!
//! Rank `r` seeds and contours the stencils of its range only (the other ranks' seeds come
//! by exchange: [`isoscatter_contour::mesh_range`]'s `exchange`); the field values it needs lie
//! in the windows of those stencils (the regularization's fillers and corners are cell
//! centres of the windows) and near its blocks (the lattice nodes its tracking reaches and
//! the Newton projection), so its region is the `z` extent of those windows, grown by
//! [`MARGIN_CELLS`] binning cells on each side, over all `x` and `y`; the first rank's
//! reaches down to `-∞`, the last rank's up to `+∞`. A field value asked for outside the region is
//! not computed but counted ([`super::guard::Guarded`]), and a contouring that asked for one
//! is an error: the output is the one-process output or an error, never another surface.
//!
//! Each rank counts as its own the nodes centred in `[b_r, b_{r+1})` in `z`, `b_r` the lowest
//! `z` of the first window of range `r` (`b_0 = -∞`, `b_P = +∞`): these intervals partition
//! the line and each lies in its rank's region, so the ranks' counts sum to the whole
//! field's.

use isoscatter_core::{Aabb, BinningGrid, Point3};
use isoscatter_interp::Region;
use isoscatter_mesh::StencilPlan;
use std::ops::Range;

/// Binning cells added to each side of a rank's slab, beyond the windows of its own stencils
/// (the lattice nodes and Newton steps next to its blocks).
pub const MARGIN_CELLS: f64 = 1.0;

/// The lowest `z` (unit-cube coordinates) of stencil `id`'s window.
fn window_z0(grid: &BinningGrid, plan: &StencilPlan, id: usize) -> f64 {
    grid.bounds().min.z + plan.window(id)[2].start as f64 * grid.cell_size()
}

/// The regions of the ranks of `ranges` (contiguous, tiling `0..plan.len()` in order).
pub fn regions(grid: &BinningGrid, plan: &StencilPlan, ranges: &[Range<usize>]) -> Vec<Region> {
    let n = plan.len();
    let s = grid.cell_size();
    let z_min = grid.bounds().min.z;
    let inf = f64::INFINITY;
    // b_r: the lowest z of range r's first window (+∞ for an empty range at the end)
    let bound = |r: usize| -> f64 {
        if r == 0 {
            -inf
        } else if r >= ranges.len() || ranges[r].start >= n {
            inf
        } else {
            window_z0(grid, plan, ranges[r].start)
        }
    };
    ranges
        .iter()
        .enumerate()
        .map(|(r, range)| {
            let (lo, hi) = if range.is_empty() {
                let b = bound(r).clamp(z_min, grid.bounds().max.z);
                (b, b)
            } else {
                let (first, last) = (range.start, range.end.min(n));
                let (mut lo, mut hi) = (inf, -inf);
                for id in [first, last - 1] {
                    let w = &plan.window(id)[2];
                    lo = f64::min(lo, z_min + w.start as f64 * s);
                    hi = f64::max(hi, z_min + w.end as f64 * s);
                }
                (lo - MARGIN_CELLS * s, hi + MARGIN_CELLS * s)
            };
            let lo = if r == 0 { -inf } else { lo };
            let hi = if r + 1 == ranges.len() { inf } else { hi };
            Region {
                reach: Aabb::new(Point3::new(-inf, -inf, lo), Point3::new(inf, inf, hi)),
                own: Aabb::new(
                    Point3::new(-inf, -inf, bound(r)),
                    Point3::new(inf, inf, bound(r + 1)),
                ),
            }
        })
        .collect()
}
