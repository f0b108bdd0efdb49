//! The static partition of the stencils: contiguous ranges of ids (slabs of the binning grid,
//! the plan numbering windows x fastest), balanced by each stencil's estimated cost.
//!
//! A distributed run partitions before the interpolant exists (each rank builds only its
//! slab's part of it), so it estimates from the data alone ([`costs`]): the points of each
//! window, which the interpolant's build follows, and the cells of the window the
//! isosurface may cross ([`surface_cells`]: an isovalue between the data values around
//! them), which the contouring follows. On 1 M uniform points of Marschner–Lobb, whose
//! isosurface lies in the middle slabs, equal point counts left two of 4 ranks with 0.4 and
//! 1.0 contouring CPU-s against 12.5 and 13.2; with the surface cells, 9.3 to 12.8
//! (docs/DISTRIBUTED.md). The costs are integers, so every rank, summing the same costs in
//! the same order, draws the same boundaries.

use isoscatter_core::internals::grid_coords;
use isoscatter_core::BinningGrid;
use isoscatter_mesh::StencilPlan;
use std::ops::Range;

/// What the partition knows of each binning cell before the interpolant (linear order, x
/// fastest): its data points and the smallest and largest of their values (`+∞` and `−∞` in
/// an empty cell). One process takes it from the grid ([`CellSummary::of_grid`]); a plan of
/// the ranks' shares ([`super::plan_shares`]) sums and reduces it over the ranks, without
/// gathering the points. Either way the costs below are the same integers.
#[derive(Clone, Debug, PartialEq)]
pub struct CellSummary {
    /// The grid's cells per axis.
    pub dims: [usize; 3],
    /// The data points in each cell.
    pub counts: Vec<u32>,
    /// The smallest data value in each cell.
    pub lo: Vec<f64>,
    /// The largest data value in each cell.
    pub hi: Vec<f64>,
}

impl CellSummary {
    /// The summary of `grid`'s cells, `values` the data's (indexed as the grid's points).
    pub fn of_grid(grid: &BinningGrid, values: &[f64]) -> Self {
        let dims = grid.dims();
        let n = grid.cell_count();
        let mut lo = vec![f64::INFINITY; n];
        let mut hi = vec![f64::NEG_INFINITY; n];
        for (c, (l, h)) in lo.iter_mut().zip(hi.iter_mut()).enumerate() {
            for &q in grid.cell_points(grid_coords(&dims, c)) {
                let v = values[q as usize];
                *l = l.min(v);
                *h = h.max(v);
            }
        }
        Self {
            dims,
            counts: (0..n).map(|c| grid.count(c) as u32).collect(),
            lo,
            hi,
        }
    }
}

/// The windows of `plan` per axis, as [`window_costs`] takes them.
pub fn plan_windows(plan: &StencilPlan) -> [&[Range<usize>]; 3] {
    [plan.axis(0), plan.axis(1), plan.axis(2)]
}

/// The cost of each stencil of `plan` over `grid` known before the interpolant: the data
/// points in its window's cells, plus one (a window without data still costs its fillers).
/// The partition of a distributed run ([`super::extract_into`]) balances these, which
/// balances the interpolant's build (its nodes and fits follow the points) and the stencils'
/// gathering, not the contouring (it follows the surface, unknown before the interpolant).
pub fn point_costs(grid: &BinningGrid, plan: &StencilPlan) -> Vec<u64> {
    let mut costs = window_sums(grid.dims(), plan_windows(plan), |c| grid.count(c) as u64);
    costs.iter_mut().for_each(|c| *c += 1);
    costs
}

/// Per stencil of the windows `windows` (per axis; stencils numbered x fastest, as
/// [`StencilPlan`] numbers them), the sum of `weight` over its window's cells (linear
/// indices in a grid of `dims` cells).
fn window_sums(
    dims: [usize; 3],
    windows: [&[Range<usize>]; 3],
    weight: impl Fn(usize) -> u64,
) -> Vec<u64> {
    let mut sums = Vec::with_capacity(windows.iter().map(|w| w.len()).product());
    for z in windows[2] {
        for y in windows[1] {
            for x in windows[0] {
                let mut n = 0u64;
                for k in z.clone() {
                    for j in y.clone() {
                        for i in x.clone() {
                            n += weight(i + dims[0] * (j + dims[1] * k));
                        }
                    }
                }
                sums.push(n);
            }
        }
    }
    sums
}

/// Whether the isosurface may cross each binning cell (in the grid's linear order), from the
/// data alone: some isovalue lies between the smallest and the largest data value of the
/// cell's 3 × 3 × 3 block (a surface crossing a cell lies between data values on its two
/// sides, which lie in the cell or next to it where the data are as dense as the cells).
pub fn surface_cells(grid: &BinningGrid, values: &[f64], isovalues: &[f64]) -> Vec<bool> {
    summary_surface_cells(&CellSummary::of_grid(grid, values), isovalues)
}

/// [`surface_cells`] from the cells' summary.
fn summary_surface_cells(summary: &CellSummary, isovalues: &[f64]) -> Vec<bool> {
    let dims = summary.dims;
    let n = summary.counts.len();
    let (mut lo, mut hi) = (summary.lo.clone(), summary.hi.clone());
    // the block's extremes, one axis at a time
    let stride = [1, dims[0], dims[0] * dims[1]];
    for a in 0..3 {
        let (l0, h0) = (lo.clone(), hi.clone());
        for c in 0..n {
            let at = c / stride[a] % dims[a];
            let mut take = |o: usize| {
                lo[c] = lo[c].min(l0[o]);
                hi[c] = hi[c].max(h0[o]);
            };
            if at > 0 {
                take(c - stride[a]);
            }
            if at + 1 < dims[a] {
                take(c + stride[a]);
            }
        }
    }
    (0..n)
        .map(|c| isovalues.iter().any(|&v| lo[c] <= v && v <= hi[c]))
        .collect()
}

/// Data points a binning cell the isosurface may cross weighs in [`costs`]: the contouring
/// of such a cell (seeding, tracking, meshing, Newton steps) against the build and
/// contouring of one point. A fit of the CPU of 1 M uniform points of Marschner–Lobb at 4
/// ranks (waits that sleep) to the ranges' two terms gives 2.9 CPU-µs a point and 235 a
/// surface cell: 81 (docs/DISTRIBUTED.md, 2026-12-22, third session; 40 until then, whose
/// runs took 18–39 % longer on that set; the head set's ranges hardly move).
pub const SURFACE_CELL_POINTS: u64 = 80;

/// The cost of each stencil of `plan` known before the interpolant: [`point_costs`], plus
/// [`SURFACE_CELL_POINTS`] for each cell of its window the isosurface of `isovalues` may
/// cross ([`surface_cells`], from `values`, the data's). The interpolant's build follows the
/// points, the contouring the surface; a distributed run balances the sum.
pub fn costs(
    grid: &BinningGrid,
    plan: &StencilPlan,
    values: &[f64],
    isovalues: &[f64],
) -> Vec<u64> {
    window_costs(
        &CellSummary::of_grid(grid, values),
        plan_windows(plan),
        isovalues,
    )
}

/// [`costs`] from the cells' summary and the plan's windows per axis.
pub fn window_costs(
    summary: &CellSummary,
    windows: [&[Range<usize>]; 3],
    isovalues: &[f64],
) -> Vec<u64> {
    let surface = summary_surface_cells(summary, isovalues);
    let counts = &summary.counts;
    window_sums(summary.dims, windows, |c| {
        u64::from(counts[c]) + u64::from(surface[c]) * SURFACE_CELL_POINTS
    })
    .into_iter()
    .map(|c| c + 1)
    .collect()
}

/// `parts` contiguous ranges tiling `0..costs.len()` in order, each of cost at most
/// `total / parts + max(costs)`: range `r` starts where the prefix sum of costs is nearest
/// to `r / parts` of the total. When every cost is 0 the ids are split evenly.
///
/// # Panics
/// If `parts == 0`.
pub fn balanced_ranges(costs: &[u64], parts: usize) -> Vec<Range<usize>> {
    assert!(parts > 0, "at least one part");
    let n = costs.len();
    let total: u128 = costs.iter().map(|&c| c as u128).sum();
    if total == 0 {
        return even_ranges(n, parts);
    }
    let mut prefix: Vec<u128> = Vec::with_capacity(n + 1);
    prefix.push(0);
    for &c in costs {
        prefix.push(prefix[prefix.len() - 1] + c as u128);
    }
    let p = parts as u128;
    let mut bounds = Vec::with_capacity(parts + 1);
    bounds.push(0);
    for r in 1..parts {
        let target = r as u128 * total;
        // the first prefix at or past the target, or the one before it if that is nearer
        let j = prefix.partition_point(|&s| s * p < target).min(n);
        let prev = bounds[r - 1];
        let b = if j > prev && target - prefix[j - 1] * p < prefix[j] * p - target {
            j - 1
        } else {
            j
        };
        bounds.push(b.max(prev));
    }
    bounds.push(n);
    bounds.windows(2).map(|w| w[0]..w[1]).collect()
}

/// `parts` contiguous ranges tiling `0..n`, their lengths differing by at most one.
///
/// # Panics
/// If `parts == 0`.
pub fn even_ranges(n: usize, parts: usize) -> Vec<Range<usize>> {
    assert!(parts > 0, "at least one part");
    (0..parts)
        .map(|r| (r * n / parts)..((r + 1) * n / parts))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn check_tiling(ranges: &[Range<usize>], n: usize, parts: usize) {
        assert_eq!(ranges.len(), parts);
        assert_eq!(ranges[0].start, 0);
        assert_eq!(ranges[parts - 1].end, n);
        for w in ranges.windows(2) {
            assert_eq!(w[0].end, w[1].start);
        }
        for r in ranges {
            assert!(r.start <= r.end);
        }
    }

    proptest! {
        #[test]
        fn balanced_ranges_tile_and_balance(
            costs in prop::collection::vec(0u64..1000, 0..300),
            parts in 1usize..9,
        ) {
            let ranges = balanced_ranges(&costs, parts);
            check_tiling(&ranges, costs.len(), parts);
            let total: u64 = costs.iter().sum();
            let max = costs.iter().copied().max().unwrap_or(0);
            for r in &ranges {
                let c: u64 = costs[r.clone()].iter().sum();
                prop_assert!(c * parts as u64 <= total + max * parts as u64,
                    "part {r:?} costs {c} of {total} over {parts} parts (max {max})");
            }
        }

        #[test]
        fn even_ranges_differ_by_at_most_one(n in 0usize..1000, parts in 1usize..9) {
            let ranges = even_ranges(n, parts);
            check_tiling(&ranges, n, parts);
            let lens: Vec<usize> = ranges.iter().map(|r| r.len()).collect();
            prop_assert!(lens.iter().max().unwrap() - lens.iter().min().unwrap() <= 1);
        }
    }

    /// The cells marked are those near the isosurface of the data's values: around a
    /// sphere of a distance field, every cell the sphere crosses and none two cells away.
    #[test]
    fn surface_cells_follow_the_isosurface() {
        use isoscatter_core::{datasets, Octree, Params};
        let pts = datasets::uniform_cube(40_000, 7);
        let d =
            |p: &isoscatter_core::Point3| (p - isoscatter_core::Point3::new(0.5, 0.5, 0.5)).norm();
        let values: Vec<f64> = pts.iter().map(d).collect();
        let grid = BinningGrid::new(&Octree::new(&pts), &Params::default().binning).unwrap();
        let marked = surface_cells(&grid, &values, &[0.3]);
        let s = grid.cell_size();
        let dims = grid.dims();
        let (mut crossed, mut far) = (0, 0);
        for c in 0..grid.cell_count() {
            let centre = grid.cell_center(grid_coords(&dims, c));
            let r = d(&centre);
            if (r - 0.3).abs() < 0.25 * s {
                crossed += 1;
                assert!(marked[c], "cell {c} at {r} not marked");
            }
            if (r - 0.3).abs() > 3.0 * s {
                far += 1;
                assert!(!marked[c], "cell {c} at {r} marked");
            }
        }
        assert!(crossed > 50 && far > 1000, "{crossed} {far}");
        // no isovalue in the range: nothing
        assert!(!surface_cells(&grid, &values, &[5.0]).contains(&true));
        // the costs add the marked cells of each window
        let plan = StencilPlan::new(&grid, 3);
        let (p, c) = (
            point_costs(&grid, &plan),
            costs(&grid, &plan, &values, &[0.3]),
        );
        assert!(p
            .iter()
            .zip(&c)
            .all(|(p, c)| c >= p && (c - p) % SURFACE_CELL_POINTS == 0));
        assert!(c.iter().sum::<u64>() > p.iter().sum::<u64>());
    }

    #[test]
    fn one_expensive_stencil_gets_a_part_to_itself() {
        let mut costs = vec![1u64; 10];
        costs[5] = 1000;
        let ranges = balanced_ranges(&costs, 3);
        check_tiling(&ranges, 10, 3);
        let heavy = ranges.iter().find(|r| r.contains(&5)).unwrap();
        assert!(heavy.len() <= 5, "{ranges:?}");
    }
}
