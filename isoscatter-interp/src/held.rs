//! [`HeldPoints`]: the points a process holds of a partitioned data set (its own and a halo),
//! in an octree, with their values: where it finds the points of a node's ball, in the
//! placement's order, and fits the node from them.

use crate::steps::{NodeSummary, PlacementSteps};
use isoscatter_core::{Octree, Point3, QUERY_LEAF_SIZE};

/// Points (unit-cube coordinates) and their values, in an octree
/// ([`PlacementSteps::ball_points`] lists a ball's points in the placement's order when the
/// points hold the whole ball: the octree orders them by Morton code, and ties keep their
/// order).
#[derive(Clone, Debug)]
pub struct HeldPoints {
    tree: Octree,
    /// The value of each point, in the octree's order.
    values: Vec<f64>,
}

impl HeldPoints {
    /// An octree of `points`; `values[k]` is the value of `points[k]`.
    ///
    /// # Panics
    /// When the lengths differ (a caller's bug: the distributed driver makes both).
    pub fn new(points: &[Point3], values: &[f64]) -> Self {
        assert_eq!(points.len(), values.len(), "a value per point");
        let tree = Octree::with_leaf_size(points, QUERY_LEAF_SIZE);
        let values = tree.order().iter().map(|&i| values[i as usize]).collect();
        HeldPoints { tree, values }
    }

    /// How many points.
    pub fn len(&self) -> usize {
        self.values.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.values.is_empty()
    }

    /// The octree.
    pub fn tree(&self) -> &Octree {
        &self.tree
    }

    /// The rows (octree positions) of the points of `node`'s closed ball, in the
    /// placement's order, appended to `out`.
    pub fn rows(&self, steps: &PlacementSteps, node: &NodeSummary, out: &mut Vec<u32>) {
        steps.ball_points(&self.tree, &node.center, node.radius, out);
    }

    /// The point of a row.
    pub fn point(&self, row: u32) -> [f64; 3] {
        let p = &self.tree.points()[row as usize];
        [p.x, p.y, p.z]
    }

    /// The value of a row.
    pub fn value(&self, row: u32) -> f64 {
        self.values[row as usize]
    }

    /// The fit of `node` from the points of its ball, appended to `out` in
    /// [`MpuField::export_fits`](crate::MpuField::export_fits)' words
    /// ([`PlacementSteps::fit_words`]); `scratch` is reused between calls.
    pub fn fit_words(
        &self,
        steps: &PlacementSteps,
        node: &NodeSummary,
        scratch: &mut FitScratch,
        out: &mut Vec<u64>,
    ) {
        scratch.rows.clear();
        self.rows(steps, node, &mut scratch.rows);
        self.gather(scratch);
        steps.fit_words(&node.center, &scratch.pts, &scratch.vals, out);
    }

    /// The points and values of `scratch.rows` into `scratch`.
    pub(crate) fn gather(&self, scratch: &mut FitScratch) {
        scratch.pts.clear();
        scratch
            .pts
            .extend(scratch.rows.iter().map(|&r| self.point(r)));
        scratch.vals.clear();
        scratch
            .vals
            .extend(scratch.rows.iter().map(|&r| self.value(r)));
    }

    /// The points, in the octree's order (the rows' table), the octree's other arrays freed.
    pub fn into_table(self) -> Vec<[f64; 3]> {
        let (pts, _) = self.tree.into_points_and_order();
        pts.into_iter().map(|p| [p.x, p.y, p.z]).collect()
    }
}

/// The buffers of [`HeldPoints::fit_words`] (no allocation per node once grown).
#[derive(Clone, Debug, Default)]
pub struct FitScratch {
    pub(crate) rows: Vec<u32>,
    pub(crate) pts: Vec<[f64; 3]>,
    pub(crate) vals: Vec<f64>,
}
