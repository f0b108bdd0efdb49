//! [`BinningGrid2`]: one full level of quadtree subdivision chosen by the paper's median rule,
//! with one layer of empty cells around the data's bounding rectangle: the 2D twin of
//! [`BinningGrid`](crate::BinningGrid).

use super::{Quadtree, QUADTREE_MAX_DEPTH};
use crate::binning::{crowded_points, guard_level, median_rule, BinningRule, Bins};
use crate::error::DataError;
use crate::geometry::{Aabb2, Point2, Vector2};
use crate::morton::{lattice, MORTON_BITS_2D};
use crate::tree::cell_side;

/// The paper's median rule over a quadtree, exactly as [`median_level`](crate::binning::median_level)
/// over an octree (the same code): depth first, at a node with an empty child (a leaf counts)
/// list its level and go no deeper; `l_b` is the lower median of the list. Returns
/// `(l_b, the listed levels sorted)`.
pub fn median_level2(tree: &Quadtree) -> (u8, Vec<u8>) {
    median_rule(
        tree.root(),
        |id| tree.node(id).level(),
        |id| tree.node(id).children(),
        |id| tree.node(id).count(),
    )
}

/// The number of cells (layer included) of the grid at `level` over the box `[lo, hi]`.
fn cells_at(lo: &Point2, hi: &Point2, level: u8) -> u128 {
    (0..2)
        .map(|a| {
            let l = lattice(lo[a], level as u32) as u128;
            let h = lattice(hi[a], level as u32) as u128;
            h - l + 3
        })
        .product()
}

/// The binning grid of the plane: cells of side `2^-l_b` (unit-square units), exactly one
/// layer of cells around the data's bounding rectangle, and for every cell the points inside
/// it (compressed rows).
///
/// # The level
/// [`BinningRule`] is the 3D type, reused: the median rule (same code as in 3D) and the same
/// guards, applied to the quadtree. Its default thresholds read in 2D as follows:
/// `min_level` 2 is a 4×4 lattice; the collapse guard's `max_points_per_cell` = 64 bounds a
/// typical 3×3 stencil at 9 × 64 = 576 points (in 3D 27 × 64); `max_cells` = 2^22 is a
/// 2048 × 2048 grid (each empty cell costs one interpolant evaluation and one filler point, as
/// in 3D); `max_cells_per_point` = 8 bounds the cells the collapse guard may create per data
/// point. A thin ring (see [`datasets::ring`](super::datasets::ring)) collapses the plain
/// median rule as a spherical shell does in 3D.
///
/// # Cells
/// Cells are indexed `[i, j]` with `0 <= i < dims[0]`, `0 <= j < dims[1]`, linear index
/// `i + dims[0] j`; cell `[i, j]` is the half-open square `[(o_x + i) s, (o_x + i + 1) s) × …`
/// where `o` is [`origin`](Self::origin) and `s` the cell side; points on the root square's far
/// sides belong to the last cell (the quadtree's root is closed). Cells of index 0 and
/// `dims[a] - 1` form the surrounding layer; they hold no data points.
///
/// # Examples
/// ```
/// use isoscatter_core::plane::{BinningGrid2, Point2, Quadtree};
/// use isoscatter_core::BinningRule;
/// let pts: Vec<Point2> = (0..64)
///     .map(|i| Point2::new((i % 8) as f64 / 8.0 + 0.06, (i / 8) as f64 / 8.0 + 0.06))
///     .collect();
/// let tree = Quadtree::new(&pts);
/// let grid = BinningGrid2::new(&tree, &BinningRule::paper())?;
/// assert_eq!(grid.level(), 3);          // one point per level-3 cell
/// assert_eq!(grid.dims(), [10, 10]);    // 8 cells and a layer on each side
/// assert_eq!(grid.interior_empty_count(), 0);
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
#[derive(Clone, Debug)]
pub struct BinningGrid2 {
    level: u8,
    median_level: u8,
    listed_levels: Vec<u8>,
    origin: [i64; 2],
    dims: [usize; 2],
    cell_start: Vec<u32>,
    cell_points: Vec<u32>,
    empty: Vec<u32>,
    max_cell_count: usize,
}

impl BinningGrid2 {
    /// Builds the grid over the points of `tree` by `rule`.
    ///
    /// # Errors
    /// [`DataError::InvalidParameter`] for an empty tree, a fixed level above
    /// [`QUADTREE_MAX_DEPTH`], or one whose grid would not fit in memory (more than 2^31
    /// cells).
    pub fn new(tree: &Quadtree, rule: &BinningRule) -> Result<Self, DataError> {
        if tree.is_empty() {
            return Err(DataError::InvalidParameter {
                name: "points",
                value: 0.0,
                reason: "a binning grid needs at least one point",
            });
        }
        let (median, listed) = median_level2(tree);
        let level = match rule.level {
            Some(l) if l > QUADTREE_MAX_DEPTH => {
                return Err(DataError::InvalidParameter {
                    name: "binning level",
                    value: l as f64,
                    reason: "at most 31 in the plane",
                })
            }
            Some(l) => l,
            None => {
                let b = Aabb2::from_points(tree.points()).expect("non-empty quadtree");
                guard_level(
                    median,
                    rule,
                    tree.len(),
                    QUADTREE_MAX_DEPTH,
                    |l| cells_at(&b.min, &b.max, l),
                    |l| {
                        crowded_points(
                            tree.codes(),
                            2,
                            MORTON_BITS_2D as u8,
                            l,
                            rule.max_points_per_cell,
                        )
                    },
                )
            }
        };
        Self::at_level(tree, level, median, listed)
    }

    fn at_level(
        tree: &Quadtree,
        level: u8,
        median: u8,
        listed: Vec<u8>,
    ) -> Result<Self, DataError> {
        let pts = tree.points();
        let lat = |p: &Point2| [0, 1].map(|a| lattice(p[a], level as u32) as i64);
        let mut lo = [i64::MAX; 2];
        let mut hi = [i64::MIN; 2];
        for p in pts {
            let c = lat(p);
            for a in 0..2 {
                lo[a] = lo[a].min(c[a]);
                hi[a] = hi[a].max(c[a]);
            }
        }
        let origin = lo.map(|l| l - 1);
        let dims = [0, 1].map(|a| (hi[a] - lo[a] + 3) as usize);
        let ncells = match dims[0].checked_mul(dims[1]) {
            Some(n) if n < (1 << 31) => n,
            _ => {
                return Err(DataError::InvalidParameter {
                    name: "binning level",
                    value: level as f64,
                    reason: "the grid would have more than 2^31 cells",
                })
            }
        };
        let index_of = |p: &Point2| {
            let c = lat(p);
            (c[0] - origin[0]) as usize + dims[0] * (c[1] - origin[1]) as usize
        };
        let Bins {
            cell_start,
            cell_points,
            empty,
            max_cell_count,
        } = Bins::new(ncells, tree.order(), |i| index_of(&pts[i]));
        Ok(Self {
            level,
            median_level: median,
            listed_levels: listed,
            origin,
            dims,
            cell_start,
            cell_points,
            empty,
            max_cell_count,
        })
    }

    /// The binning level `l_b` in use.
    pub fn level(&self) -> u8 {
        self.level
    }
    /// The level the median rule gave (before the floor and the guards).
    pub fn median_level(&self) -> u8 {
        self.median_level
    }
    /// The levels the median rule listed, sorted.
    pub fn listed_levels(&self) -> &[u8] {
        &self.listed_levels
    }
    /// The side of a cell, unit-square units.
    pub fn cell_size(&self) -> f64 {
        cell_side(self.level)
    }
    /// The level-`l_b` lattice coordinates of cell `[0, 0]` (may be negative: the layer can
    /// lie outside the unit square).
    pub fn origin(&self) -> [i64; 2] {
        self.origin
    }
    /// Number of cells per axis, the layer included.
    pub fn dims(&self) -> [usize; 2] {
        self.dims
    }
    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.dims[0] * self.dims[1]
    }
    /// The linear index of cell `c` (x fastest).
    #[inline]
    pub fn index(&self, c: [usize; 2]) -> usize {
        c[0] + self.dims[0] * c[1]
    }
    /// The cell of linear index `i`.
    #[inline]
    pub fn coords(&self, i: usize) -> [usize; 2] {
        [i % self.dims[0], i / self.dims[0]]
    }
    /// The square of cell `c`, unit-square coordinates.
    pub fn cell_box(&self, c: [usize; 2]) -> Aabb2 {
        let s = self.cell_size();
        let min = Point2::from([0, 1].map(|a| (self.origin[a] + c[a] as i64) as f64 * s));
        Aabb2::new(min, min + Vector2::repeat(s))
    }
    /// The centre of cell `c`, unit-square coordinates.
    pub fn cell_center(&self, c: [usize; 2]) -> Point2 {
        let s = self.cell_size();
        Point2::from([0, 1].map(|a| ((self.origin[a] + c[a] as i64) as f64 + 0.5) * s))
    }
    /// The cell holding the unit-square point `p`, or `None` when it lies outside the grid (or
    /// is NaN). Inside the unit square this is the quadtree's lattice rule (its far sides
    /// belong to the last cell); outside it (the layer may reach beyond), `⌊p 2^l_b⌋`.
    pub fn cell_of(&self, p: &Point2) -> Option<[usize; 2]> {
        let mut c = [0usize; 2];
        for a in 0..2 {
            let x = p[a];
            let l = if (0.0..=1.0).contains(&x) {
                lattice(x, self.level as u32) as i64
            } else if x.is_finite() {
                (x / self.cell_size()).floor() as i64
            } else {
                return None;
            };
            let k = l - self.origin[a];
            if k < 0 || k as usize >= self.dims[a] {
                return None;
            }
            c[a] = k as usize;
        }
        Some(c)
    }
    /// The caller's indices of the data points in cell `c`.
    pub fn cell_points(&self, c: [usize; 2]) -> &[u32] {
        let i = self.index(c);
        &self.cell_points[self.cell_start[i] as usize..self.cell_start[i + 1] as usize]
    }
    /// The number of data points in the cell of linear index `i`.
    pub fn count(&self, i: usize) -> usize {
        (self.cell_start[i + 1] - self.cell_start[i]) as usize
    }
    /// The most points any cell holds.
    pub fn max_cell_count(&self) -> usize {
        self.max_cell_count
    }
    /// Linear indices of every empty cell, the layer included, ascending.
    pub fn empty_cells(&self) -> &[u32] {
        &self.empty
    }
    /// Whether cell `c` belongs to the surrounding layer.
    pub fn is_layer(&self, c: [usize; 2]) -> bool {
        (0..2).any(|a| c[a] == 0 || c[a] + 1 == self.dims[a])
    }
    /// Number of cells in the surrounding layer.
    pub fn layer_count(&self) -> usize {
        let [x, y] = self.dims;
        x * y - (x - 2) * (y - 2)
    }
    /// Empty cells inside the layer: the cells regularization fills with an interpolated point.
    pub fn interior_empty_count(&self) -> usize {
        self.empty.len() - self.layer_count()
    }
    /// The whole grid's rectangle, unit-square coordinates.
    pub fn bounds(&self) -> Aabb2 {
        let s = self.cell_size();
        let min = Point2::from(self.origin.map(|o| o as f64 * s));
        let max = Point2::from([0, 1].map(|a| (self.origin[a] + self.dims[a] as i64) as f64 * s));
        Aabb2::new(min, max)
    }
    /// The rectangle T spanned by the layer's centre points (from the centre of cell `[0, 0]`
    /// to the centre of the last cell): the rectangle that the stencils provably cover. It
    /// contains the data's bounding rectangle.
    pub fn covered_box(&self) -> Aabb2 {
        let [x, y] = self.dims;
        Aabb2::new(self.cell_center([0, 0]), self.cell_center([x - 1, y - 1]))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plane::datasets;

    #[test]
    fn median_of_one_point_per_quadrant() {
        let pts: Vec<_> = (0..4)
            .map(|s| Point2::new(0.25 + 0.5 * (s & 1) as f64, 0.25 + 0.5 * (s >> 1) as f64))
            .collect();
        let t = Quadtree::new(&pts);
        assert_eq!(median_level2(&t), (1, vec![1; 4]));
        // Three quadrants: the root has an empty child.
        let t = Quadtree::new(&pts[..3]);
        assert_eq!(median_level2(&t), (0, vec![0]));
    }

    #[test]
    fn guard_raises_a_collapsed_ring() {
        let n = 4000;
        let pts = datasets::ring(n, 0.005, 4);
        let t = Quadtree::new(&pts);
        let paper = BinningGrid2::new(&t, &BinningRule::paper()).unwrap();
        let guarded = BinningGrid2::new(&t, &BinningRule::default()).unwrap();
        let crowded = |g: &BinningGrid2| {
            (0..g.cell_count())
                .map(|c| g.count(c))
                .filter(|&c| c > 64)
                .sum::<usize>()
        };
        assert!(2 * crowded(&paper) > n, "{} of {n}", crowded(&paper));
        assert!(2 * crowded(&guarded) <= n);
        assert!(guarded.level() > paper.level());
        let fixed = BinningGrid2::new(&t, &BinningRule::fixed(1)).unwrap();
        assert_eq!(fixed.dims(), [4, 4]);
    }

    #[test]
    fn explosion_guard_bounds_the_cells() {
        let pts = datasets::clustered_square(200_000, 2);
        let t = Quadtree::new(&pts);
        let rule = BinningRule {
            max_cells: 1 << 16,
            ..BinningRule::default()
        };
        let g = BinningGrid2::new(&t, &rule).unwrap();
        assert!(g.cell_count() <= rule.max_cells, "{}", g.cell_count());
        assert!(g.level() < g.median_level());
        assert!(BinningGrid2::new(&t, &BinningRule::fixed(32)).is_err());
        assert!(BinningGrid2::new(&Quadtree::new(&[]), &rule).is_err());
    }

    #[test]
    fn cell_of_finds_layer_cells_outside_the_unit_square() {
        let pts = vec![
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.5),
            Point2::new(0.3, 1.0),
        ];
        let g = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::fixed(3)).unwrap();
        assert_eq!(g.origin(), [-1, -1]);
        for i in 0..g.cell_count() {
            let c = g.coords(i);
            assert_eq!(g.cell_of(&g.cell_center(c)), Some(c));
        }
        assert_eq!(g.cell_of(&Point2::new(1.0, 1.0)), Some([8, 8]));
        assert_eq!(g.cell_of(&Point2::new(-0.2, 0.5)), None);
        assert_eq!(g.cell_of(&Point2::new(f64::NAN, 0.5)), None);
    }

    #[test]
    fn uniform_points_give_a_few_points_per_cell() {
        let pts = datasets::uniform_square(100_000, 1);
        let g = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
        let mean = 100_000.0 / (g.cell_count() - g.layer_count()) as f64;
        assert!(
            (1.0..16.0).contains(&mean),
            "level {} mean {mean}",
            g.level()
        );
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Every data point lies in exactly one cell, the one `cell_of` names, inside its
        /// square; the layer is empty; the empty list is exactly the cells of count 0; T holds
        /// every point.
        #[test]
        fn every_point_in_its_cell_and_the_layer_empty(
            raw in proptest::collection::vec((0u32..65, 0u32..65, 0u32..3), 1..200),
            level in proptest::option::of(0u8..8),
        ) {
            let nudge = [0.0, 1e-9, -1e-15];
            let pts: Vec<Point2> = raw
                .iter()
                .map(|&(x, y, e)| {
                    let c = |k: u32| (k as f64 / 64.0 + nudge[e as usize]).clamp(0.0, 1.0);
                    Point2::new(c(x), c(y))
                })
                .collect();
            let rule = level.map_or_else(BinningRule::default, BinningRule::fixed);
            let g = BinningGrid2::new(&Quadtree::new(&pts), &rule).unwrap();
            let mut seen = vec![0usize; pts.len()];
            for i in 0..g.cell_count() {
                let c = g.coords(i);
                proptest::prop_assert_eq!(g.index(c), i);
                for &k in g.cell_points(c) {
                    seen[k as usize] += 1;
                    let p = pts[k as usize];
                    proptest::prop_assert_eq!(g.cell_of(&p), Some(c));
                    let b = g.cell_box(c);
                    proptest::prop_assert!(b.contains(&p));
                    proptest::prop_assert!(!g.is_layer(c));
                }
                proptest::prop_assert_eq!(g.count(i) == 0, g.empty_cells().binary_search(&(i as u32)).is_ok());
            }
            proptest::prop_assert!(seen.iter().all(|&k| k == 1));
            let layer = (0..g.cell_count()).filter(|&i| g.is_layer(g.coords(i))).count();
            proptest::prop_assert_eq!(layer, g.layer_count());
            let t = g.covered_box();
            proptest::prop_assert!(pts.iter().all(|p| t.contains(p)));
        }
    }
}
