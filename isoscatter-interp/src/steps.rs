//! The placement's steps, for a caller that holds only some of the points
//! ([`PlacementSteps`]): the same cells, balls, decisions and radii as the placement of
//! [`MpuField`](crate::MpuField), each decision taken from counts and distances that the
//! caller may have summed or merged over several holders of the points.
//!
//! Why the pieces compose: a cell is split when its ball holds more than `max_points`
//! points, and the count of a union of disjoint point sets is the sum of their counts (a
//! holder may stop counting above `max_points`: a sum above it is then still above it, and
//! a sum at most `max_points` has no stopped term). A node whose ball holds fewer than
//! `min_points` grows to the distance of its `min_points`-th nearest point, which is the
//! `min_points`-th smallest of the union of every holder's `min_points` nearest squared
//! distances. Membership is the one formula of the placement and the evaluation
//! (`dist2 <= r²`), tested point by point, so the holders' balls partition the whole ball.

use isoscatter_core::{Aabb, Octree};

use crate::placement::{self, Cell, PlaceParams};
use crate::MpuOptions;
use isoscatter_core::Params;

/// A cell of the placement: level and integer coordinates (which may lie outside the unit
/// cube, over the binning grid's layer).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct StepCell {
    /// The level (side `2^-level`).
    pub level: u8,
    /// The integer coordinates.
    pub ijk: [i64; 3],
}

impl From<StepCell> for Cell {
    fn from(c: StepCell) -> Cell {
        Cell {
            level: c.level,
            ijk: c.ijk,
        }
    }
}

impl From<Cell> for StepCell {
    fn from(c: Cell) -> StepCell {
        StepCell {
            level: c.level,
            ijk: c.ijk,
        }
    }
}

/// A node of the placement, without its points: what a test compares between placements.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NodeSummary {
    /// The sphere's centre (the cell's), unit-cube coordinates.
    pub center: [f64; 3],
    /// The sphere's radius (grown or not).
    pub radius: f64,
    /// The cell's level.
    pub level: u8,
    /// Whether the sphere grew to hold `min_points` points.
    pub grown: bool,
    /// The data points in the closed ball.
    pub points: usize,
}

/// The placement's rules for `points` points in all over `domain` (unit-cube coordinates),
/// by `params` and `options` (alpha, the node sizes, the deepest level).
#[derive(Clone, Debug)]
pub struct PlacementSteps {
    p: PlaceParams,
    domain: Aabb,
    points: usize,
}

impl PlacementSteps {
    /// The rules of the placement of `points` points over `domain`.
    pub fn new(params: &Params, options: &MpuOptions, domain: Aabb, points: usize) -> Self {
        PlacementSteps {
            p: PlaceParams {
                alpha: params.alpha,
                max_points: params.max_rbf_points,
                min_points: params.min_rbf_points,
                max_level: options.max_level,
            },
            domain,
            points,
        }
    }

    /// The level-0 cells that meet the domain, in the placement's order.
    pub fn roots(&self) -> Vec<StepCell> {
        placement::roots(&self.domain)
            .into_iter()
            .map(StepCell::from)
            .collect()
    }

    /// A cell's children that meet the domain, in the placement's order.
    pub fn children(&self, cell: StepCell) -> Vec<StepCell> {
        let c = Cell::from(cell);
        (0..8i64)
            .map(|slot| c.child(slot))
            .filter(|ch| placement::overlaps(&ch.aabb(), &self.domain))
            .map(StepCell::from)
            .collect()
    }

    /// A cell's centre and the radius of its ball before any growth.
    pub fn ball(&self, cell: StepCell) -> ([f64; 3], f64) {
        let c = Cell::from(cell);
        (c.center(), placement::ball_radius(&c, &self.p))
    }

    /// The cap of a split count: a holder may stop counting above it.
    pub fn cap(&self) -> usize {
        self.p.max_points
    }

    /// The points a node's sphere must hold (`min_points`, at most all the points).
    pub fn wanted(&self) -> usize {
        placement::wanted(&self.p, self.points)
    }

    /// Whether `cell`, whose ball holds `count` points in all (a sum of capped counts), is
    /// split.
    pub fn splits(&self, cell: StepCell, count: usize) -> bool {
        placement::splits(count, cell.level, &self.p)
    }

    /// The radius of a node whose ball of radius `r0` holds fewer than
    /// [`wanted`](Self::wanted) points and whose `wanted`-th nearest point lies at squared
    /// distance `kth`.
    pub fn grown_radius(&self, kth: f64, r0: f64) -> f64 {
        placement::grown_radius(kth, r0)
    }

    /// The points of `tree` in the closed ball, counting stopped above [`cap`](Self::cap).
    pub fn count_capped(&self, tree: &Octree, c: &[f64; 3], r: f64) -> usize {
        if tree.is_empty() {
            return 0;
        }
        placement::count_capped(tree, c, r, self.p.max_points)
    }

    /// The points of `tree` in the closed ball, all counted.
    pub fn count(&self, tree: &Octree, c: &[f64; 3], r: f64) -> usize {
        if tree.is_empty() {
            return 0;
        }
        placement::count_capped(tree, c, r, usize::MAX)
    }

    /// The [`wanted`](Self::wanted) smallest squared distances from `c` to the points of
    /// `tree`, ascending (all of them when it holds fewer), into `best`.
    pub fn nearest_d2(&self, tree: &Octree, c: &[f64; 3], best: &mut Vec<f64>) {
        placement::nearest_d2(tree, c, self.wanted(), best);
    }
}

/// The nodes of the placement of all the points of `tree` (one process), in the
/// placement's order: what [`MpuField`](crate::MpuField) places with the same parameters
/// and domain.
pub fn whole_placement(tree: &Octree, steps: &PlacementSteps) -> Vec<NodeSummary> {
    placement::place(tree, &steps.domain, &steps.p, None)
        .leaves
        .iter()
        .map(|l| NodeSummary {
            center: l.center,
            radius: l.radius,
            level: l.level,
            grown: l.grown,
            points: l.positions.len(),
        })
        .collect()
}
