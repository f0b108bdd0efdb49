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

use crate::hardy::HardyOptions;
use crate::placement::{self, Cell, PlaceParams};
use crate::{LocalMethod, MpuOptions};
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

/// The bit of a fit's flag word ([`PlacementSteps::fit_words`]) for a Shepard node.
pub const FIT_SHEPARD: u64 = 1;
/// The bit of a fit's flag word for a solve rescued by full-pivoting LU
/// ([`MpuStats::solved_rescued`](crate::MpuStats::solved_rescued)).
pub const FIT_RESCUED: u64 = 2;
/// The bit of a fit's flag word for a fit that needed the Hardy retry
/// ([`MpuStats::retried`](crate::MpuStats::retried)).
pub const FIT_RETRIED: u64 = 4;

/// The placement's rules for `points` points in all over `domain` (unit-cube coordinates),
/// by `params` and `options` (alpha, the node sizes, the deepest level).
#[derive(Clone, Debug)]
pub struct PlacementSteps {
    p: PlaceParams,
    domain: Aabb,
    points: usize,
    hardy: HardyOptions,
    local: LocalMethod,
    kernel: crate::Kernel,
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
            hardy: HardyOptions {
                c: params.hardy_c,
                polynomial: options.polynomial,
                factorization: options.factorization,
                tolerance: options.solve_tolerance,
            },
            local: options.local,
            kernel: options.kernel,
        }
    }

    /// The placement's parameters.
    pub(crate) fn place_params(&self) -> PlaceParams {
        self.p
    }

    /// The domain box the nodes cover.
    pub(crate) fn domain(&self) -> Aabb {
        self.domain
    }

    /// The points in all.
    pub(crate) fn points(&self) -> usize {
        self.points
    }

    /// The local method of the fits.
    pub(crate) fn local(&self) -> LocalMethod {
        self.local
    }

    /// The kernel the options ask for (resolved by the field for its smallest `c²`).
    pub(crate) fn kernel(&self) -> crate::Kernel {
        self.kernel
    }

    /// The fit of the node centred at `center` over its ball's points `pts` (unit-cube
    /// coordinates, in the placement's order) and their values, appended to `out` as
    /// [`MpuField::export_fits`](crate::MpuField::export_fits) writes a node's: the bits of
    /// its `c²`, offset, slope (3), a flag word and one coefficient a point. The flag word
    /// is [`FIT_SHEPARD`] for a Shepard node (as `export_fits`' flag), or'd with
    /// [`FIT_RESCUED`] and [`FIT_RETRIED`] for how its solve went (which `export_fits` does
    /// not say). The field's own fit of the node, bit for bit: the same function on the same
    /// points.
    pub fn fit_words(&self, center: &[f64; 3], pts: &[[f64; 3]], vals: &[f64], out: &mut Vec<u64>) {
        let (fit, lambdas) = crate::mpu::fit_node(center, pts, vals, self.local, &self.hardy);
        out.push((fit.c * fit.c).to_bits());
        out.push(fit.offset.to_bits());
        out.extend(fit.slope.map(f64::to_bits));
        let shepard = fit.status.is_none_or(|s| s == crate::SolveStatus::Fallback);
        let rescued = fit.status == Some(crate::SolveStatus::Rescued);
        let flag = |on: bool, bit: u64| if on { bit } else { 0 };
        out.push(
            flag(shepard, FIT_SHEPARD)
                | flag(rescued, FIT_RESCUED)
                | flag(fit.retried, FIT_RETRIED),
        );
        out.extend(
            lambdas
                .as_deref()
                .unwrap_or(vals)
                .iter()
                .map(|x| x.to_bits()),
        );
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

    /// The points of `tree` in the closed ball, counting stopped above [`cap`](Self::cap);
    /// `buf` is scratch (no allocation once it has grown).
    pub fn count_capped(&self, tree: &Octree, c: &[f64; 3], r: f64, buf: &mut Vec<u32>) -> usize {
        if tree.is_empty() {
            return 0;
        }
        placement::count_capped(tree, c, r, self.p.max_points, buf)
    }

    /// The points of `tree` in the closed ball, all counted; `buf` as in
    /// [`count_capped`](Self::count_capped).
    pub fn count(&self, tree: &Octree, c: &[f64; 3], r: f64, buf: &mut Vec<u32>) -> usize {
        if tree.is_empty() {
            return 0;
        }
        placement::count_capped(tree, c, r, usize::MAX, buf)
    }

    /// The octree positions of the points of `tree` in the closed ball, appended to `out` in
    /// the placement's order (the order of a node's points, and of its fit's terms).
    pub fn ball_points(&self, tree: &Octree, c: &[f64; 3], r: f64, out: &mut Vec<u32>) {
        if !tree.is_empty() {
            placement::collect(tree, c, r, out);
        }
    }

    /// The [`wanted`](Self::wanted) smallest squared distances from `c` to the points of
    /// `tree`, ascending (all of them when it holds fewer), into `best`.
    pub fn nearest_d2(&self, tree: &Octree, c: &[f64; 3], best: &mut Vec<f64>) {
        placement::k_nearest_d2(tree, c, self.wanted(), best);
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

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::{datasets, Point3, QUERY_LEAF_SIZE};
    use proptest::prelude::*;

    fn steps(n: usize) -> PlacementSteps {
        let mut params = Params::default();
        params.min_rbf_points = 12;
        params.max_rbf_points = 40;
        let domain = Aabb::new(
            Point3::new(-0.25, -0.25, -0.25),
            Point3::new(1.25, 1.25, 1.25),
        );
        PlacementSteps::new(&params, &MpuOptions::default(), domain, n)
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]
        /// The nearest distances are the smallest of all the points' (brute force); a capped
        /// count is the count when at most the cap and above the cap otherwise; and the
        /// counts and nearest distances of two halves of the points compose to the whole's.
        #[test]
        fn the_queries_compose_over_parts(
            seed in 0u64..1000, n in 1usize..400, cut in 0usize..400,
            c in prop::array::uniform3(-0.3f64..1.3), r in 0.01f64..0.8,
        ) {
            let pts = datasets::uniform_cube(n, seed);
            let s = steps(n);
            let cut = cut % (n + 1);
            let whole = Octree::with_leaf_size(&pts, QUERY_LEAF_SIZE);
            let parts = [&pts[..cut], &pts[cut..]].map(|p| Octree::with_leaf_size(p, QUERY_LEAF_SIZE));
            let d2 = |p: &Point3| (0..3).map(|a| (p[a] - c[a]) * (p[a] - c[a])).sum::<f64>();
            let mut all: Vec<f64> = pts.iter().map(d2).collect();
            all.sort_unstable_by(f64::total_cmp);
            let inside = all.iter().filter(|&&d| d <= r * r).count();
            let mut buf = Vec::new();
            prop_assert_eq!(s.count(&whole, &c, r, &mut buf), inside);
            let capped = s.count_capped(&whole, &c, r, &mut buf);
            if inside <= s.cap() {
                prop_assert_eq!(capped, inside);
            } else {
                prop_assert!(capped > s.cap());
            }
            let sum: usize = parts.iter().map(|t| s.count_capped(t, &c, r, &mut buf)).sum();
            prop_assert_eq!(sum.min(s.cap() + 1), inside.min(s.cap() + 1));
            let mut best = Vec::new();
            s.nearest_d2(&whole, &c, &mut best);
            let k = s.wanted();
            prop_assert_eq!(&best[..], &all[..k.min(n)]);
            let mut union = Vec::new();
            for t in &parts {
                s.nearest_d2(t, &c, &mut best);
                union.extend_from_slice(&best);
            }
            union.sort_unstable_by(f64::total_cmp);
            union.truncate(k);
            prop_assert_eq!(&union[..], &all[..k.min(n)]);
        }
    }

    /// The placement's own nodes follow the rules the steps expose: a node holds at most
    /// `max_points` points unless at the deepest level, and a grown node holds at least
    /// `min_points` at the radius `grown_radius` gives.
    #[test]
    fn whole_placement_follows_the_steps() {
        let pts = datasets::clustered_cube(3000, 4);
        let s = steps(pts.len());
        let tree = Octree::with_leaf_size(&pts, QUERY_LEAF_SIZE);
        let nodes = whole_placement(&tree, &s);
        assert!(nodes.iter().any(|n| n.grown) && nodes.iter().any(|n| !n.grown));
        let mut buf = Vec::new();
        let mut best = Vec::new();
        for n in &nodes {
            assert_eq!(s.count(&tree, &n.center, n.radius, &mut buf), n.points);
            if n.grown {
                s.nearest_d2(&tree, &n.center, &mut best);
                let r0 = n.radius.min(s.ball(cell_of(n)).1);
                assert_eq!(n.radius, s.grown_radius(*best.last().unwrap(), r0));
                assert!(n.points >= s.wanted());
            } else {
                assert!(n.points <= s.cap() || n.level == MpuOptions::default().max_level);
            }
        }
    }

    /// The cell of a node, from its centre and level.
    fn cell_of(n: &NodeSummary) -> StepCell {
        let side = (-f64::from(n.level)).exp2();
        StepCell {
            level: n.level,
            ijk: n.center.map(|c| (c / side - 0.5).round() as i64),
        }
    }
}
