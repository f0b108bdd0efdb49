//! [`MpuStats`]: what building an [`MpuField`](crate::MpuField) did, for reports and tuning.

use rayon::prelude::*;
use std::time::Duration;

/// A summary of a distribution of non-negative numbers.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Summary {
    /// The smallest value.
    pub min: f64,
    /// The 10th percentile.
    pub p10: f64,
    /// The median.
    pub median: f64,
    /// The mean.
    pub mean: f64,
    /// The 90th percentile.
    pub p90: f64,
    /// The largest value.
    pub max: f64,
}

impl Summary {
    /// The summary of `values` (all zero when empty).
    pub fn of(values: &[f64]) -> Self {
        if values.is_empty() {
            return Self::default();
        }
        let mut v = values.to_vec();
        // In parallel: elements that compare equal have the same bits, so the sorted
        // vector (and the mean summed over it) is the same as a serial sort's.
        v.par_sort_unstable_by(|a, b| a.total_cmp(b));
        let q = |f: f64| v[((v.len() - 1) as f64 * f).round() as usize];
        Self {
            min: v[0],
            p10: q(0.1),
            median: q(0.5),
            mean: v.iter().sum::<f64>() / v.len() as f64,
            p90: q(0.9),
            max: v[v.len() - 1],
        }
    }
}

/// Statistics of a built [`MpuField`](crate::MpuField).
#[derive(Clone, Debug, Default, PartialEq)]
#[non_exhaustive]
pub struct MpuStats {
    /// Number of data points.
    pub points: usize,
    /// Number of local interpolants (interpolation nodes).
    pub local_count: usize,
    /// Of those, the nodes whose cell lies inside the unit cube (the paper's octree); the
    /// others cover the binning grid's layer outside it.
    pub interior_local_count: usize,
    /// Number of internal (subdivided) cells.
    pub internal_count: usize,
    /// The deepest node level.
    pub max_level: u8,
    /// Points per local interpolant.
    pub sizes: Summary,
    /// Histogram of points per local interpolant: `size_histogram[k]` counts the nodes with
    /// `10k ..= 10k + 9` points (the last bin holds everything larger).
    pub size_histogram: Vec<usize>,
    /// Nodes whose radius grew to reach `min_rbf_points`.
    pub grown: usize,
    /// Nodes with more than `max_rbf_points` points (at the level cap).
    pub oversized: usize,
    /// Local systems solved directly.
    pub solved_direct: usize,
    /// Local systems that needed one step of iterative refinement.
    pub solved_refined: usize,
    /// Local systems rescued by full-pivoting LU.
    pub solved_rescued: usize,
    /// Local systems that failed every solve: modified-Shepard fallback nodes.
    pub fallbacks: usize,
    /// Local systems that failed with the chosen Hardy constant and were retried with
    /// Hardy's rule (0.815 × the mean nearest-neighbour distance, at most a constant term):
    /// those that passed are counted in `solved_rescued` too, those that failed in
    /// `fallbacks`.
    pub retried: usize,
    /// Hardy's constant over the nodes.
    pub hardy_c: Summary,
    /// The relative residual of the accepted solves.
    pub residual: Summary,
    /// Stored (point, coefficient) pairs over all nodes.
    pub stored_terms: usize,
    /// Time to normalize the data and build the octree ([`MpuField::build`](crate::MpuField::build)
    /// only).
    pub octree_time: Duration,
    /// Time to place the nodes (sphere queries).
    pub placement_time: Duration,
    /// Time to fit the local interpolants (the dense solves).
    pub fit_time: Duration,
    /// Time to lay out the evaluation hierarchy.
    pub layout_time: Duration,
    /// The kernel that evaluates the local multiquadrics ([`MpuOptions::kernel`](crate::MpuOptions::kernel), resolved
    /// for this CPU).
    pub kernel: crate::Kernel,
}

impl MpuStats {
    /// Placement, fit and layout time (what the paper's Table 1 calls local RBF construction).
    pub fn construction_time(&self) -> Duration {
        self.placement_time + self.fit_time + self.layout_time
    }
}

/// The heap bytes of a built [`MpuField`](crate::MpuField), by structure (capacities), from
/// [`MpuField::memory`](crate::MpuField::memory).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub struct MpuMemory {
    /// The point table: every data point once, `[x, y, z]` (24 bytes a point).
    pub points: usize,
    /// The terms: a point index and a coefficient each (12 bytes a term).
    pub terms: usize,
    /// The local interpolants (centre, radius, Hardy constant, polynomial, range of terms).
    pub nodes: usize,
    /// The flat evaluation hierarchy (one entry per placement cell).
    pub hierarchy: usize,
    /// The locator: the placement cells and, per leaf cell, the nodes whose sphere meets it.
    pub locator: usize,
}

impl MpuMemory {
    /// The sum of the parts.
    pub fn total(&self) -> usize {
        self.points + self.terms + self.nodes + self.hierarchy + self.locator
    }
}
