//! The static partition of the stencils: contiguous ranges of ids (slabs of the binning grid,
//! the plan numbering windows x fastest), balanced by each stencil's data points.
//!
//! A distributed run partitions before the interpolant exists (each rank builds only its
//! slab's part of it), so it cannot tell the stencils an isovalue crosses (tetrahedrized,
//! seeded and meshed) from those it skips: it balances [`point_costs`], the points of each
//! window, which the interpolant's build follows. The costs are integers, so every rank,
//! summing the same costs in the same order, draws the same boundaries.

use isoscatter_core::BinningGrid;
use isoscatter_mesh::StencilPlan;
use std::ops::Range;

/// The cost of each stencil of `plan` over `grid` known before the interpolant: the data
/// points in its window's cells, plus one (a window without data still costs its fillers).
/// The partition of a distributed run ([`super::extract_into`]) balances these, which
/// balances the interpolant's build (its nodes and fits follow the points) and the stencils'
/// gathering, not the contouring (it follows the surface, unknown before the interpolant).
pub fn point_costs(grid: &BinningGrid, plan: &StencilPlan) -> Vec<u64> {
    (0..plan.len())
        .map(|id| {
            let [x, y, z] = plan.window(id);
            let mut n = 1u64;
            for k in z.clone() {
                for j in y.clone() {
                    for i in x.clone() {
                        n += grid.count(grid.index([i, j, k])) as u64;
                    }
                }
            }
            n
        })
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
