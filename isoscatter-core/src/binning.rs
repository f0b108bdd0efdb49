//! [`BinningGrid`]: one full level of octree (in the plane quadtree) subdivision, chosen by
//! the paper's median rule, with one layer of cells around the data's bounding box (paper §3).

use crate::error::DataError;
use crate::geometry::{Aabb, Point, Vector};
use crate::morton;
use crate::tree::{cell_side, Tree};
use rayon::prelude::*;

/// How the binning grid level `l_b` is chosen.
///
/// The paper's median rule balances interpolant evaluations (one per empty cell) against
/// tetrahedrization cost (points per stencil), but it fails in two directions, so by default
/// two documented guards adjust it:
/// - **collapse** (hollow or flat data: a spherical shell, a slab): the median level is 0 to 2
///   and a handful of stencils hold tens of thousands of points. While more than half of the
///   points lie in cells holding more than [`max_points_per_cell`](Self::max_points_per_cell)
///   points, the level is raised by one.
/// - **explosion** (strongly clustered data): tight clusters pull the median deep, and the
///   grid gets tens of millions of empty cells. While the grid would have more than
///   [`max_cells`](Self::max_cells) cells, the level is lowered by one (never below
///   [`min_level`](Self::min_level)); the collapse guard never raises past that bound either,
///   nor past a grid of more than [`max_cells_per_point`](Self::max_cells_per_point) cells
///   per data point (tight clusters look crowded at every level: splitting them only
///   multiplies empty cells).
///
/// [`BinningRule::paper`] turns both guards off.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub struct BinningRule {
    /// `None`: the median rule with the guards; `Some(l)`: the level `l` exactly.
    pub level: Option<u8>,
    /// The lowest level the median rule may give (default 2: a 4³ lattice).
    pub min_level: u8,
    /// The collapse guard's bound on a typical cell (default 64 points, so that a typical
    /// 3×3×3 stencil holds at most about 27 × 64 points).
    pub max_points_per_cell: usize,
    /// The explosion guard's bound on the number of cells, the layer included (default
    /// 2^22 ≈ 4.2 M: each empty cell costs one interpolant evaluation and one filler point).
    pub max_cells: usize,
    /// The collapse guard never raises the level to a grid of more than this many cells per
    /// data point (default 8; the paper's HighResHead had about 5 filler points per data point).
    pub max_cells_per_point: f64,
}

impl Default for BinningRule {
    fn default() -> Self {
        Self {
            level: None,
            min_level: 2,
            max_points_per_cell: 64,
            max_cells: 1 << 22,
            max_cells_per_point: 8.0,
        }
    }
}

impl BinningRule {
    /// The paper's rule exactly: the median level, no floor and no guard.
    pub fn paper() -> Self {
        Self {
            level: None,
            min_level: 0,
            max_points_per_cell: usize::MAX,
            max_cells: usize::MAX,
            max_cells_per_point: f64::INFINITY,
        }
    }

    /// A fixed level, chosen by the user.
    pub fn fixed(level: u8) -> Self {
        Self {
            level: Some(level),
            ..Self::default()
        }
    }
}

/// The paper's median rule over an octree: traverse depth first; at a node with at least one
/// empty child (a leaf counts: all its children are empty) list its level and go no deeper;
/// `l_b` is the median of the list (the lower median for an even count, the coarser choice,
/// since the paper found finer grids too fine). Returns `(l_b, the listed levels sorted)`.
pub fn median_level<const D: usize>(tree: &Tree<D>) -> (u8, Vec<u8>) {
    // Over the paper's octree (at most one point per leaf), from the sorted Morton codes, so
    // that an octree with larger leaves ([`Octree::with_leaf_size`]) gives the same rule: a
    // node holds the codes of one prefix; it has children when it holds more than one point
    // below the depth cap, and a child is empty when no code has its digit.
    let codes = tree.codes();
    let max_depth = tree.max_depth();
    // The listed levels are counted (the list is their sorted expansion), subtrees in
    // parallel: the counts do not depend on the order of the walk.
    let counts = listed_counts::<D>(codes, max_depth, 0, 0, codes.len());
    let levels = listed_levels(&counts);
    let lb = levels[(levels.len() - 1) / 2];
    (lb, levels)
}

/// Levels of any tree (the quadtree's 31 and the root).
pub const MAX_LEVELS: usize = morton::MORTON_BITS_2D as usize + 1;

/// The sorted list of levels whose counts are `counts` (`counts[l]` nodes listed at level
/// `l`): [`median_level`]'s list, whose lower median is `l_b`.
pub fn listed_levels(counts: &[usize; MAX_LEVELS]) -> Vec<u8> {
    let mut levels = Vec::with_capacity(counts.iter().sum());
    for (l, &c) in counts.iter().enumerate() {
        levels.extend(std::iter::repeat_n(l as u8, c));
    }
    levels
}

/// How many nodes of each level the median rule lists in the subtree of one cell at `level`
/// whose points' sorted Morton codes are `codes` (depth cap [`Tree::MAX_DEPTH`]): a piece of
/// [`median_level`] for a run that holds the codes of some cells only (each cell's codes on
/// one process, the levels above from the cells' counts).
pub fn listed_counts_in_cell<const D: usize>(codes: &[u64], level: u8) -> [usize; MAX_LEVELS] {
    listed_counts::<D>(codes, Tree::<D>::MAX_DEPTH, level, 0, codes.len())
}

/// Ranges of sorted codes above this many points are walked by parallel subtrees.
const PARALLEL_RANGE: usize = 1 << 16;

/// How many nodes of each level the median rule lists in the subtree of the codes
/// `start..end` (one prefix, at `level`).
fn listed_counts<const D: usize>(
    codes: &[u64],
    max_depth: u8,
    level: u8,
    start: usize,
    end: usize,
) -> [usize; MAX_LEVELS] {
    let mut counts = [0usize; MAX_LEVELS];
    let children = 1usize << D;
    let mut stack = vec![(level, start, end)];
    while let Some((level, start, end)) = stack.pop() {
        if end - start <= 1 || level >= max_depth {
            counts[level as usize] += 1;
            continue;
        }
        let range = &codes[start..end];
        let mut bounds = [0usize; 9];
        for slot in 0..children {
            let lo = bounds[slot];
            bounds[slot + 1] = if slot == children - 1 {
                range.len()
            } else {
                lo + range[lo..]
                    .partition_point(|&c| morton::child_slot_of::<D>(c, level as u32) <= slot)
            };
        }
        if !(0..children).all(|s| bounds[s + 1] > bounds[s]) {
            counts[level as usize] += 1;
        } else if end - start > PARALLEL_RANGE {
            let parts: Vec<_> = (0..children)
                .into_par_iter()
                .map(|s| {
                    listed_counts::<D>(
                        codes,
                        max_depth,
                        level + 1,
                        start + bounds[s],
                        start + bounds[s + 1],
                    )
                })
                .collect();
            for part in parts {
                for (c, p) in counts.iter_mut().zip(part) {
                    *c += p;
                }
            }
        } else {
            for s in 0..children {
                stack.push((level + 1, start + bounds[s], start + bounds[s + 1]));
            }
        }
    }
    counts
}

/// The median rule over the nodes of a tree of one point per leaf: the reference the rule from
/// the codes is tested against. `level`, `children` and `count` describe node `id`.
#[cfg(test)]
pub(crate) fn median_rule(
    root: u32,
    level: impl Fn(u32) -> u8,
    children: impl Fn(u32) -> Option<std::ops::Range<u32>>,
    count: impl Fn(u32) -> usize,
) -> (u8, Vec<u8>) {
    let mut levels = Vec::new();
    let mut stack = vec![root];
    while let Some(id) = stack.pop() {
        match children(id) {
            Some(ch) if ch.clone().all(|c| count(c) > 0) => stack.extend(ch),
            _ => levels.push(level(id)),
        }
    }
    levels.sort_unstable();
    let lb = levels[(levels.len() - 1) / 2];
    (lb, levels)
}

/// The number of cells (layer included) of the grid at `level` over the box `lo..hi` of the
/// points (unit-cube coordinates).
pub fn cells_at<const D: usize>(lo: &Point<D>, hi: &Point<D>, level: u8) -> u128 {
    (0..D)
        .map(|a| {
            let l = morton::lattice(lo[a], level as u32) as u128;
            let h = morton::lattice(hi[a], level as u32) as u128;
            h - l + 3
        })
        .product()
}

/// The number of points lying in cells of `level` that hold more than `k` points: cells are
/// runs of equal prefixes in the sorted Morton codes (`bits` bits per level: 3 in space, 2 in
/// the plane; `depth` levels in a code), so no grid is allocated.
pub fn crowded_points(codes: &[u64], bits: u32, depth: u8, level: u8, k: usize) -> usize {
    let shift = bits * (depth as u32 - level as u32);
    let mut crowded = 0;
    let mut start = 0;
    for i in 1..=codes.len() {
        if i == codes.len() || codes[i] >> shift != codes[start] >> shift {
            if i - start > k {
                crowded += i - start;
            }
            start = i;
        }
    }
    crowded
}

/// The bounding box of the (non-empty) points, in parallel (exact: min and max).
fn bounding_box<const D: usize>(pts: &[Point<D>]) -> Aabb<D> {
    pts.par_chunks(1 << 16)
        .map(|c| Aabb::from_points(c).expect("non-empty chunk"))
        .reduce_with(|mut a, b| {
            a.grow(&b.min);
            a.grow(&b.max);
            a
        })
        .expect("non-empty octree")
}

/// The median level adjusted by the floor and the two guards of [`BinningRule`].
fn guarded_level<const D: usize>(tree: &Tree<D>, median: u8, rule: &BinningRule) -> u8 {
    let b = bounding_box(tree.points());
    let depth = Tree::<D>::MAX_DEPTH;
    guard_level(
        median,
        rule,
        tree.len(),
        depth,
        |l| cells_at(&b.min, &b.max, l),
        |l| crowded_points(tree.codes(), D as u32, depth, l, rule.max_points_per_cell),
    )
}

/// The floor and the two guards of [`BinningRule`] in any dimension (shared with the plane's
/// binning grid): `cells(l)` is the number of cells of the grid at level `l`, the layer
/// included; `crowded(l)` the number of points in cells of more than `max_points_per_cell`.
pub fn guard_level(
    median: u8,
    rule: &BinningRule,
    points: usize,
    max_depth: u8,
    cells: impl Fn(u8) -> u128,
    crowded: impl Fn(u8) -> usize,
) -> u8 {
    let max_cells = rule.max_cells as u128;
    let mut l = median.max(rule.min_level).min(max_depth);
    while l > rule.min_level && cells(l) > max_cells {
        l -= 1;
    }
    let per_point = (rule.max_cells_per_point * points as f64).max(4096.0);
    let raise_bound = max_cells.min(per_point.min(u128::MAX as f64) as u128);
    while l < max_depth && 2 * crowded(l) > points && cells(l + 1) <= raise_bound {
        l += 1;
    }
    l
}

/// Points binned into cells as compressed rows (shared by the 3D and the 2D binning grids).
pub(crate) struct Bins {
    /// `cell_start[c]..cell_start[c + 1]` is cell `c`'s range in `cell_points`.
    pub(crate) cell_start: Vec<u32>,
    /// The caller's point indices, cell by cell, each cell's in tree order.
    pub(crate) cell_points: Vec<u32>,
    /// The empty cells, ascending.
    pub(crate) empty: Vec<u32>,
    /// The most points in one cell.
    pub(crate) max_cell_count: usize,
}

impl Bins {
    /// Bins the tree-ordered points (`order[i]` the caller's index of point `i`) into `ncells`
    /// cells, point `i` into cell `cell(i)`.
    pub(crate) fn new(ncells: usize, order: &[u32], cell: impl Fn(usize) -> usize) -> Self {
        let mut cell_start = vec![0u32; ncells + 1];
        for i in 0..order.len() {
            cell_start[cell(i) + 1] += 1;
        }
        let max_cell_count = cell_start.iter().copied().max().unwrap_or(0) as usize;
        let mut empty = Vec::new();
        for c in 0..ncells {
            if cell_start[c + 1] == 0 {
                empty.push(c as u32);
            }
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut cell_points = vec![0u32; order.len()];
        for (i, &o) in order.iter().enumerate() {
            let c = cell(i);
            cell_points[fill[c] as usize] = o;
            fill[c] += 1;
        }
        Self {
            cell_start,
            cell_points,
            empty,
            max_cell_count,
        }
    }
}

/// The binning grid in `D` dimensions (3 by default; the plane's
/// [`BinningGrid2`](crate::plane::BinningGrid2) is `D = 2`): cells of side `2^-l_b`
/// (unit-cube units), exactly one layer of cells around the data's bounding box, and for every
/// cell the points inside it (compressed rows).
///
/// Cells are indexed `[i, j, k]` with `0 <= i < dims[0]` etc.; cell `[i, j, k]` is the
/// half-open cube `[(o_x + i) s, (o_x + i + 1) s) × …` where `o` is [`origin`](Self::origin) and
/// `s` the cell side; points on the root cube's far faces belong to the last cell (the octree's
/// root is closed). Cells of index 0 and `dims[a] - 1` form the surrounding layer; they hold no
/// data points.
///
/// # In the plane
/// In the plane ([`BinningGrid2`](crate::plane::BinningGrid2)) the same rule and guards apply to
/// the quadtree; the default thresholds read in 2D as follows:
/// `min_level` 2 is a 4×4 lattice; the collapse guard's `max_points_per_cell` = 64 bounds a
/// typical 3×3 stencil at 9 × 64 = 576 points (in 3D 27 × 64); `max_cells` = 2^22 is a
/// 2048 × 2048 grid (each empty cell costs one interpolant evaluation and one filler point, as
/// in 3D); `max_cells_per_point` = 8 bounds the cells the collapse guard may create per data
/// point. A thin ring (see [`datasets::ring`](crate::plane::datasets::ring)) collapses the plain
/// median rule as a spherical shell does in 3D.
///
/// # Examples
/// ```
/// use isoscatter_core::{BinningGrid, BinningRule, Octree, Point3};
/// let pts: Vec<Point3> = (0..512)
///     .map(|i| Point3::new((i % 8) as f64 / 8.0 + 0.06, ((i / 8) % 8) as f64 / 8.0 + 0.06,
///                          (i / 64) as f64 / 8.0 + 0.06))
///     .collect();
/// let tree = Octree::new(&pts);
/// let grid = BinningGrid::new(&tree, &BinningRule::paper())?;
/// assert_eq!(grid.level(), 3);             // one point per level-3 cell
/// assert_eq!(grid.dims(), [10, 10, 10]);   // 8 cells and a layer on each side
/// assert_eq!(grid.interior_empty_count(), 0);
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
///
/// In the plane:
/// ```
/// use isoscatter_core::plane::{BinningGrid2, Point2, Quadtree};
/// use isoscatter_core::BinningRule;
/// let pts: Vec<Point2> = (0..64)
///     .map(|i| Point2::new((i % 8) as f64 / 8.0 + 0.06, (i / 8) as f64 / 8.0 + 0.06))
///     .collect();
/// let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::paper())?;
/// assert_eq!((grid.level(), grid.dims()), (3, [10, 10]));
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
#[derive(Clone, Debug)]
pub struct BinningGrid<const D: usize = 3> {
    level: u8,
    median_level: u8,
    listed_levels: Vec<u8>,
    origin: [i64; D],
    dims: [usize; D],
    cell_start: Vec<u32>,
    cell_points: Vec<u32>,
    empty: Vec<u32>,
    max_cell_count: usize,
}

impl<const D: usize> BinningGrid<D> {
    /// Builds the grid over the points of `tree` by `rule`.
    ///
    /// # Errors
    /// [`DataError::InvalidParameter`] for an empty tree, a fixed level above
    /// [`Tree::MAX_DEPTH`], or one whose grid would not fit in memory (more than 2^31 cells).
    ///
    /// # Runtime
    /// O(n + cells), the median rule's walk in parallel subtrees.
    pub fn new(tree: &Tree<D>, rule: &BinningRule) -> Result<Self, DataError> {
        if tree.is_empty() {
            return Err(DataError::InvalidParameter {
                name: "points",
                value: 0.0,
                reason: "a binning grid needs at least one point",
            });
        }
        let (median, listed) = median_level(tree);
        let level = match rule.level {
            Some(l) if l > Tree::<D>::MAX_DEPTH => {
                return Err(DataError::InvalidParameter {
                    name: "binning level",
                    value: l as f64,
                    reason: if D == 2 {
                        "at most 31 in the plane"
                    } else {
                        "at most 21"
                    },
                })
            }
            Some(l) => l,
            None => guarded_level(tree, median, rule),
        };
        Self::at_level(tree, level, median, &listed)
    }

    /// A grid of the geometry of a grid of level `level`, cell `[0; D]` at lattice
    /// coordinates `origin` and `dims` cells per axis, with no points: every cell is empty
    /// (and [`empty_cells`](Self::empty_cells) lists none). For a process that knows a grid's
    /// geometry but holds only some of its points (a rank of a partitioned run): its
    /// boxes, cell centres and stencils are the grid's, bit for bit.
    ///
    /// # Errors
    /// [`DataError::InvalidParameter`] for a level above [`Tree::MAX_DEPTH`], a side of fewer
    /// than three cells (a grid's layer and one cell), or more than 2^31 cells.
    pub fn geometry(level: u8, origin: [i64; D], dims: [usize; D]) -> Result<Self, DataError> {
        let bad = |name, value: f64, reason| {
            Err(DataError::InvalidParameter {
                name,
                value,
                reason,
            })
        };
        if level > Tree::<D>::MAX_DEPTH {
            return bad(
                "binning level",
                f64::from(level),
                "at most the octree's depth",
            );
        }
        let ncells = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
        if dims.iter().any(|&d| d < 3) {
            return bad(
                "grid cells",
                0.0,
                "at least three a side (two of them the layer)",
            );
        }
        let ncells = match ncells {
            Some(n) if n < (1 << 31) => n,
            _ => return bad("grid cells", f64::INFINITY, "at most 2^31"),
        };
        Ok(Self {
            level,
            median_level: level,
            listed_levels: Vec::new(),
            origin,
            dims,
            cell_start: vec![0; ncells + 1],
            cell_points: Vec::new(),
            empty: Vec::new(),
            max_cell_count: 0,
        })
    }

    /// A grid of the geometry of [`geometry`](Self::geometry) listing the points of `tree`
    /// (unit-cube coordinates) in their cells, each cell's in the tree's order, as
    /// [`new`](Self::new) lists them: for a process that holds the points of some cells (a
    /// rank's stencil windows), whose lists are then the whole grid's lists there, the points
    /// named by the tree's input indices. Every other cell is empty (and listed so).
    ///
    /// # Errors
    /// As [`geometry`](Self::geometry), and [`DataError::InvalidParameter`] for a point
    /// outside the grid.
    pub fn listing(
        level: u8,
        origin: [i64; D],
        dims: [usize; D],
        tree: &Tree<D>,
    ) -> Result<Self, DataError> {
        let mut grid = Self::geometry(level, origin, dims)?;
        let cells: Vec<Option<usize>> = tree
            .points()
            .par_iter()
            .map(|p| grid.cell_of(p).map(|c| grid.index(c)))
            .collect();
        if let Some(k) = cells.iter().position(Option::is_none) {
            return Err(DataError::InvalidParameter {
                name: "point coordinate",
                value: tree.points()[k][0],
                reason: "inside the grid",
            });
        }
        let bins = Bins::new(grid.cell_count(), tree.order(), |i| {
            cells[i].expect("checked above")
        });
        grid.cell_start = bins.cell_start;
        grid.cell_points = bins.cell_points;
        grid.empty = bins.empty;
        grid.max_cell_count = bins.max_cell_count;
        Ok(grid)
    }

    fn at_level(tree: &Tree<D>, level: u8, median: u8, listed: &[u8]) -> Result<Self, DataError> {
        let pts = tree.points();
        let lat = |p: &Point<D>| -> [i64; D] {
            std::array::from_fn(|a| morton::lattice(p[a], level as u32) as i64)
        };
        // The lattice is monotone: the bounding box's corners give the extreme cells.
        let b = bounding_box(pts);
        let (lo, hi) = (lat(&b.min), lat(&b.max));
        let origin = lo.map(|l| l - 1);
        let dims: [usize; D] = std::array::from_fn(|a| (hi[a] - lo[a] + 3) as usize);
        let ncells = dims.iter().try_fold(1usize, |acc, &d| acc.checked_mul(d));
        let ncells = match ncells {
            Some(n) if n < (1 << 31) => n,
            _ => {
                return Err(DataError::InvalidParameter {
                    name: "binning level",
                    value: level as f64,
                    reason: "the grid would have more than 2^31 cells",
                })
            }
        };
        let index_of = |p: &Point<D>| {
            let c = lat(p);
            linear_index(&dims, std::array::from_fn(|a| (c[a] - origin[a]) as usize))
        };
        let Bins {
            cell_start,
            cell_points,
            empty,
            max_cell_count,
        } = {
            let cells: Vec<u32> = pts.par_iter().map(|p| index_of(p) as u32).collect();
            Bins::new(ncells, tree.order(), |i| cells[i] as usize)
        };
        Ok(Self {
            level,
            median_level: median,
            listed_levels: listed.to_vec(),
            origin,
            dims,
            cell_start,
            cell_points,
            empty,
            max_cell_count,
        })
    }

    /// Checks the grid's invariants against the unit-cube points it was built from (the
    /// octree's input order), for tests and fuzzing: at least 3 cells per axis; the cells'
    /// lists partition the points, each point in the cell [`cell_of`](Self::cell_of) gives
    /// it; the layer holds no point; the empty cells are exactly the cells without points,
    /// ascending; [`max_cell_count`](Self::max_cell_count) is the largest count.
    ///
    /// # Errors
    /// The first broken invariant, in words.
    ///
    /// # Runtime
    /// O(n + cells).
    pub fn sanity_check(&self, unit_points: &[Point<D>]) -> Result<(), String> {
        let cells = self.cell_count();
        if self.dims.iter().any(|&d| d < 3) {
            return Err(format!(
                "dims {:?}: fewer than 3 cells on an axis",
                self.dims
            ));
        }
        if self.cell_start.len() != cells + 1
            || self.cell_start.first() != Some(&0)
            || self.cell_start.last().map(|&e| e as usize) != Some(self.cell_points.len())
            || self.cell_start.windows(2).any(|w| w[0] > w[1])
        {
            return Err("cell starts are not a partition of the cell points".into());
        }
        if self.cell_points.len() != unit_points.len() {
            return Err(format!(
                "{} points listed, {} given",
                self.cell_points.len(),
                unit_points.len()
            ));
        }
        let mut seen = vec![false; unit_points.len()];
        let (mut empty, mut max) = (Vec::new(), 0usize);
        for i in 0..cells {
            let c = self.coords(i);
            let pts = self.cell_points(c);
            if pts.is_empty() {
                empty.push(i as u32);
            } else if self.is_layer(c) {
                return Err(format!("layer cell {c:?} holds points"));
            }
            max = max.max(pts.len());
            for &p in pts {
                match seen.get_mut(p as usize) {
                    Some(s) if !*s => *s = true,
                    _ => return Err(format!("point {p} is listed twice or does not exist")),
                }
                if self.cell_of(&unit_points[p as usize]) != Some(c) {
                    return Err(format!("point {p} is listed in cell {c:?}, not its own"));
                }
            }
        }
        if empty != self.empty {
            return Err("the empty cells are not the cells without points".into());
        }
        if max != self.max_cell_count {
            return Err(format!(
                "max cell count {} but {max} found",
                self.max_cell_count
            ));
        }
        Ok(())
    }

    /// The binning level `l_b` in use.
    pub fn level(&self) -> u8 {
        self.level
    }
    /// The level the median rule gave (before the floor and the guard).
    pub fn median_level(&self) -> u8 {
        self.median_level
    }
    /// The levels the median rule listed, sorted.
    pub fn listed_levels(&self) -> &[u8] {
        &self.listed_levels
    }
    /// The side of a cell, unit-cube units.
    pub fn cell_size(&self) -> f64 {
        cell_side(self.level)
    }
    /// The level-`l_b` lattice coordinates of cell `[0, 0, 0]` (may be negative: the layer
    /// can lie outside the unit cube).
    pub fn origin(&self) -> [i64; D] {
        self.origin
    }
    /// Number of cells per axis, the layer included.
    pub fn dims(&self) -> [usize; D] {
        self.dims
    }
    /// Number of cells.
    pub fn cell_count(&self) -> usize {
        self.dims.iter().product()
    }
    /// The linear index of cell `c` (x fastest).
    #[inline]
    pub fn index(&self, c: [usize; D]) -> usize {
        linear_index(&self.dims, c)
    }
    /// The cell of linear index `i`.
    #[inline]
    pub fn coords(&self, i: usize) -> [usize; D] {
        grid_coords(&self.dims, i)
    }
    /// The cube of cell `c`, unit-cube coordinates.
    pub fn cell_box(&self, c: [usize; D]) -> Aabb<D> {
        let s = self.cell_size();
        let min = Point::from(std::array::from_fn(|a| {
            (self.origin[a] + c[a] as i64) as f64 * s
        }));
        Aabb::new(min, min + Vector::repeat(s))
    }
    /// The centre of cell `c`, unit-cube coordinates.
    pub fn cell_center(&self, c: [usize; D]) -> Point<D> {
        let s = self.cell_size();
        Point::from(std::array::from_fn(|a| {
            ((self.origin[a] + c[a] as i64) as f64 + 0.5) * s
        }))
    }
    /// The cell holding the point `p` (unit-cube coordinates), or `None` when it lies outside
    /// the grid. Inside the unit cube this is the octree's lattice rule (the cube is closed:
    /// a point at 1 lies in the last cell); outside it, in the layer, the cell whose box holds
    /// `p` (lower faces closed).
    pub fn cell_of(&self, p: &Point<D>) -> Option<[usize; D]> {
        let n = (1u64 << self.level) as f64;
        let mut c = [0usize; D];
        for a in 0..D {
            if !p[a].is_finite() {
                return None;
            }
            let k = if (0.0..=1.0).contains(&p[a]) {
                morton::lattice(p[a], self.level as u32) as i64
            } else {
                (p[a] * n).floor() as i64
            } - self.origin[a];
            if k < 0 || k as usize >= self.dims[a] {
                return None;
            }
            c[a] = k as usize;
        }
        Some(c)
    }
    /// The caller's indices of the data points in cell `c`.
    pub fn cell_points(&self, c: [usize; D]) -> &[u32] {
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

    /// The bytes this grid holds on the heap (cell starts, cell points, empty cells), by
    /// capacity.
    pub fn heap_bytes(&self) -> usize {
        self.listed_levels.capacity()
            + (self.cell_start.capacity() + self.cell_points.capacity() + self.empty.capacity()) * 4
    }

    /// Linear indices of every empty cell, the layer included, ascending.
    pub fn empty_cells(&self) -> &[u32] {
        &self.empty
    }
    /// Whether cell `c` belongs to the surrounding layer.
    pub fn is_layer(&self, c: [usize; D]) -> bool {
        (0..D).any(|a| c[a] == 0 || c[a] + 1 == self.dims[a])
    }
    /// Number of cells in the surrounding layer.
    pub fn layer_count(&self) -> usize {
        self.cell_count() - self.dims.iter().map(|d| d - 2).product::<usize>()
    }
    /// Empty cells inside the layer: the cells regularization fills with an interpolated point
    /// (the paper's Table 1 column "number of empty cells").
    pub fn interior_empty_count(&self) -> usize {
        self.empty.len() - self.layer_count()
    }
    /// The whole grid's box, unit-cube coordinates.
    pub fn bounds(&self) -> Aabb<D> {
        let s = self.cell_size();
        let min = Point::from(self.origin.map(|o| o as f64 * s));
        let max = Point::from(std::array::from_fn(|a| {
            (self.origin[a] + self.dims[a] as i64) as f64 * s
        }));
        Aabb::new(min, max)
    }
    /// The box T spanned by the layer's centre points (from the centre of cell `[0, 0, 0]` to
    /// the centre of the last cell): the box that the stencils provably cover. It contains the
    /// data's bounding box.
    pub fn covered_box(&self) -> Aabb<D> {
        Aabb::new(
            self.cell_center([0; D]),
            self.cell_center(self.dims.map(|d| d - 1)),
        )
    }
}

/// The linear index of cell `c` in a grid of `dims` (x fastest); [`grid_coords`] inverts it.
/// Shared by the binning grid and the stencil plan (its windows are a grid too).
#[inline]
pub fn linear_index<const D: usize>(dims: &[usize; D], c: [usize; D]) -> usize {
    let mut i = c[D - 1];
    for a in (0..D - 1).rev() {
        i = i * dims[a] + c[a];
    }
    i
}

/// The cell of linear index `i` in a grid of `dims` (x fastest): the inverse of
/// [`linear_index`].
#[inline]
pub fn grid_coords<const D: usize>(dims: &[usize; D], i: usize) -> [usize; D] {
    let mut rest = i;
    std::array::from_fn(|a| {
        if a + 1 == D {
            rest
        } else {
            let c = rest % dims[a];
            rest /= dims[a];
            c
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A grid of a real grid's geometry has its boxes, size and cell centres, bit for bit,
    /// and no points; impossible geometries are errors.
    #[test]
    fn a_geometry_grid_has_the_grids_geometry() {
        let pts = crate::datasets::clustered_cube(3000, 2);
        let tree = Tree::<3>::new(&pts);
        let grid = BinningGrid::new(&tree, &BinningRule::default()).expect("a grid");
        let g = BinningGrid::geometry(grid.level(), grid.origin(), grid.dims()).expect("valid");
        assert_eq!(
            (g.level(), g.origin(), g.dims()),
            (grid.level(), grid.origin(), grid.dims())
        );
        assert_eq!(g.bounds(), grid.bounds());
        assert_eq!(g.covered_box(), grid.covered_box());
        assert_eq!(g.cell_size().to_bits(), grid.cell_size().to_bits());
        let d = grid.dims();
        for c in [[0, 0, 0], [d[0] - 1, 1, 2], d.map(|x| x - 1)] {
            assert_eq!(g.cell_center(c), grid.cell_center(c));
            assert_eq!(g.cell_points(c).len(), 0);
        }
        assert!(BinningGrid::<3>::geometry(22, [0; 3], [3; 3]).is_err());
        assert!(BinningGrid::<3>::geometry(4, [0; 3], [3, 0, 3]).is_err());
        assert!(BinningGrid::<3>::geometry(4, [0; 3], [3, 2, 3]).is_err());
        // the points of some cells, listed: those cells' lists are the grid's (as points)
        let some: Vec<_> = pts.iter().copied().filter(|p| p.z < 0.4).collect();
        let part_tree = Tree::<3>::new(&some);
        let part = BinningGrid::listing(grid.level(), grid.origin(), grid.dims(), &part_tree)
            .expect("inside");
        let mut compared = 0;
        for i in 0..grid.cell_count() {
            let c = grid.coords(i);
            let whole: Vec<_> = grid
                .cell_points(c)
                .iter()
                .map(|&k| pts[k as usize])
                .collect();
            let here: Vec<_> = part
                .cell_points(c)
                .iter()
                .map(|&k| some[k as usize])
                .collect();
            if whole.iter().all(|p| p.z < 0.4) {
                assert_eq!(here, whole, "cell {c:?}");
                compared += whole.len();
            }
        }
        assert!(compared > 500);
        let far = Tree::<3>::new(&[crate::Point3::new(0.5, 0.5, 3.0)]);
        assert!(BinningGrid::listing(grid.level(), grid.origin(), grid.dims(), &far).is_err());
        assert!(BinningGrid::<3>::geometry(4, [0; 3], [1 << 11; 3]).is_err());
    }
    use crate::geometry::Point3;
    use crate::tree::Octree;

    #[test]
    fn sanity_check_passes_and_sees_broken_grids() {
        let pts = crate::datasets::clustered_cube(500, 5);
        let tree = Octree::new(&pts);
        let grid = BinningGrid::new(&tree, &BinningRule::default()).unwrap();
        assert_eq!(grid.sanity_check(&pts), Ok(()));
        assert!(grid.sanity_check(&pts[1..]).is_err(), "other points");
        let mut g = grid.clone();
        g.cell_points.swap(0, 499);
        assert!(g.sanity_check(&pts).is_err(), "points in other cells");
        let mut g = grid.clone();
        g.empty.pop();
        assert!(g.sanity_check(&pts).is_err(), "an empty cell not listed");
        let mut g = grid;
        g.max_cell_count += 1;
        assert!(g.sanity_check(&pts).is_err());
    }

    /// The points in cells of more than `k` points.
    pub(super) fn crowded_in<const D: usize>(g: &BinningGrid<D>, k: usize) -> usize {
        (0..g.cell_count())
            .map(|c| g.count(c))
            .filter(|&c| c > k)
            .sum()
    }

    fn p(x: f64, y: f64, z: f64) -> Point3 {
        Point3::new(x, y, z)
    }

    /// The median rule from the codes is the rule over the paper's octree's nodes, and it does
    /// not change with the leaf size; nor does the grid.
    #[test]
    fn median_rule_from_codes_is_the_nodes_rule_at_every_leaf_size() {
        use crate::datasets;
        let sets = [
            datasets::uniform_cube(20_000, 1),
            datasets::clustered_cube(20_000, 2),
            // above `PARALLEL_RANGE`: subtrees counted in parallel
            datasets::uniform_cube(3 * PARALLEL_RANGE, 5),
            datasets::clustered_cube(3 * PARALLEL_RANGE, 6),
            datasets::shell(5_000, 3),
            datasets::slab(5_000, 0.01, 4),
            vec![p(0.5, 0.5, 0.5), p(0.5, 0.5, 0.5), p(0.1, 0.2, 0.3)],
        ];
        for pts in &sets {
            let paper = Octree::new(pts);
            let nodes = median_rule(
                paper.root(),
                |id| paper.node(id).level(),
                |id| paper.node(id).children(),
                |id| paper.node(id).count(),
            );
            assert_eq!(median_level(&paper), nodes);
            let g = BinningGrid::new(&paper, &BinningRule::default()).unwrap();
            g.sanity_check(pts).unwrap();
            for leaf in [2, 8, 64] {
                let t = Octree::with_leaf_size(pts, leaf);
                assert!(t.nodes().len() < paper.nodes().len() || pts.len() < 4);
                assert_eq!(median_level(&t), nodes, "leaf size {leaf}");
                let h = BinningGrid::new(&t, &BinningRule::default()).unwrap();
                assert_eq!((h.level(), h.dims()), (g.level(), g.dims()));
                assert_eq!(h.cell_points, g.cell_points);
            }
        }
    }

    #[test]
    fn collapse_guard_does_not_split_tight_clusters_forever() {
        // 20,000 clustered points look crowded at every level; without the per-point bound
        // the guard raised l_b from 3 to 7 (2.1 M empty cells for 20,000 points).
        let pts = crate::datasets::clustered_cube(20_000, 2);
        let t = Octree::new(&pts);
        let rule = BinningRule::default();
        let g = BinningGrid::new(&t, &rule).unwrap();
        assert!(
            g.cell_count() as f64 <= rule.max_cells_per_point * 20_000.0,
            "{}",
            g.cell_count()
        );
        assert!(g.level() >= g.median_level());
    }

    #[test]
    fn explosion_guard_bounds_the_cells() {
        // Dense Gaussian clusters pull the median level deep (8 here: 258³ ≈ 17 M cells);
        // the guard lowers it until the grid fits in `max_cells`.
        let pts = crate::datasets::clustered_cube(345_452, 2);
        let t = Octree::new(&pts);
        let rule = BinningRule::default();
        let g = BinningGrid::new(&t, &rule).unwrap();
        assert!(g.median_level() >= 8, "median {}", g.median_level());
        assert!(g.cell_count() <= rule.max_cells, "{}", g.cell_count());
        assert!(g.level() < g.median_level());
        let paper = BinningGrid::new(&t, &BinningRule::paper()).unwrap();
        assert_eq!(paper.level(), paper.median_level());
        assert!(paper.cell_count() > rule.max_cells);
        // No points: a typed error, not a panic (as in the plane).
        assert!(matches!(
            BinningGrid::new(&Octree::new(&[]), &rule),
            Err(DataError::InvalidParameter { name: "points", .. })
        ));
    }

    #[test]
    fn median_of_one_point_per_octant() {
        // 8 points, one per octant: the root's children are all non-empty and all leaves,
        // so the list is eight 1s: l_b = 1.
        let pts: Vec<_> = (0..8)
            .map(|s| {
                p(
                    0.25 + 0.5 * (s & 1) as f64,
                    0.25 + 0.5 * ((s >> 1) & 1) as f64,
                    0.25 + 0.5 * (s >> 2) as f64,
                )
            })
            .collect();
        let t = Octree::new(&pts);
        let (lb, list) = median_level(&t);
        assert_eq!(list, vec![1; 8]);
        assert_eq!(lb, 1);
    }

    #[test]
    fn median_stops_at_first_empty_child() {
        // 4 points in 4 octants of the root: the root has an empty child, so the list is [0].
        let t = Octree::new(&[
            p(0.1, 0.1, 0.1),
            p(0.9, 0.1, 0.1),
            p(0.1, 0.9, 0.1),
            p(0.1, 0.1, 0.9),
        ]);
        assert_eq!(median_level(&t), (0, vec![0]));
    }

    #[test]
    fn median_of_mixed_depths() {
        // Octants 1..7 hold one point each (leaves at level 1). Octant 0 holds a full level-2
        // lattice of 8 points (its children all non-empty leaves at level 2) -> listed 2 ×8.
        // List: 1 ×7, 2 ×8, 15 entries, median (index 7) = 2.
        let mut pts: Vec<_> = (1..8)
            .map(|s| {
                p(
                    0.25 + 0.5 * (s & 1) as f64,
                    0.25 + 0.5 * ((s >> 1) & 1) as f64,
                    0.25 + 0.5 * (s >> 2) as f64,
                )
            })
            .collect();
        for s in 0..8 {
            pts.push(p(
                0.125 + 0.25 * (s & 1) as f64,
                0.125 + 0.25 * ((s >> 1) & 1) as f64,
                0.125 + 0.25 * (s >> 2) as f64,
            ));
        }
        let t = Octree::new(&pts);
        let (lb, list) = median_level(&t);
        assert_eq!(list.iter().filter(|&&l| l == 1).count(), 7);
        assert_eq!(list.iter().filter(|&&l| l == 2).count(), 8);
        assert_eq!(lb, 2);
        // With one more level-1 leaf... the lower median of an even list is taken:
        // remove one level-2 point: octant 0 now has an empty child and is listed at level 1.
        pts.pop();
        let (lb, list) = median_level(&Octree::new(&pts));
        assert_eq!(list, vec![1; 8]);
        assert_eq!(lb, 1);
    }

    #[test]
    fn guard_raises_a_collapsed_level() {
        // A thin shell: the median rule collapses; the guard raises l_b.
        let mut pts = Vec::new();
        let n = 4000;
        for i in 0..n {
            let t = (i as f64 + 0.5) / n as f64;
            let z = 1.0 - 2.0 * t;
            let r = (1.0 - z * z).sqrt();
            let phi = i as f64 * 2.399963229728653;
            pts.push(p(
                0.5 + 0.5 * r * phi.cos(),
                0.5 + 0.5 * r * phi.sin(),
                0.5 + 0.5 * z,
            ));
        }
        let t = Octree::new(&pts);
        let paper = BinningGrid::new(&t, &BinningRule::paper()).unwrap();
        let guarded = BinningGrid::new(&t, &BinningRule::default()).unwrap();
        let crowded = |g: &BinningGrid| crowded_in(g, 64);
        assert!(2 * crowded(&paper) > n, "{} of {n}", crowded(&paper));
        assert!(2 * crowded(&guarded) <= n);
        assert!(guarded.level() > paper.level());
        let fixed = BinningGrid::new(&t, &BinningRule::fixed(1)).unwrap();
        assert_eq!(fixed.level(), 1);
        assert_eq!(fixed.dims(), [4, 4, 4]);
    }

    #[test]
    fn cell_of_finds_every_cell_centre_layer_included() {
        let pts = crate::datasets::uniform_cube(2_000, 4);
        let t = Octree::new(&pts);
        let g = BinningGrid::new(&t, &BinningRule::default()).unwrap();
        let d = g.dims();
        for k in 0..d[2] {
            for j in 0..d[1] {
                for i in 0..d[0] {
                    let c = g.cell_center([i, j, k]);
                    assert_eq!(g.cell_of(&c), Some([i, j, k]), "centre {c:?}");
                }
            }
        }
        for (i, q) in pts.iter().enumerate() {
            let c = g.cell_of(q).unwrap();
            assert!(g.cell_points(c).contains(&(i as u32)));
        }
        let b = g.bounds();
        assert_eq!(g.cell_of(&(b.max + nalgebra::Vector3::repeat(1e-9))), None);
        assert_eq!(g.cell_of(&Point3::new(f64::NAN, 0.5, 0.5)), None);
    }
}

#[cfg(test)]
mod plane_tests {
    use super::tests::crowded_in;
    use super::*;
    use crate::plane::{datasets, BinningGrid2, Point2, Quadtree};

    #[test]
    fn median_of_one_point_per_quadrant() {
        let pts: Vec<_> = (0..4)
            .map(|s| Point2::new(0.25 + 0.5 * (s & 1) as f64, 0.25 + 0.5 * (s >> 1) as f64))
            .collect();
        let t = Quadtree::new(&pts);
        assert_eq!(median_level(&t), (1, vec![1; 4]));
        // Three quadrants: the root has an empty child.
        let t = Quadtree::new(&pts[..3]);
        assert_eq!(median_level(&t), (0, vec![0]));
    }

    #[test]
    fn guard_raises_a_collapsed_ring() {
        let n = 4000;
        let pts = datasets::ring(n, 0.005, 4);
        let t = Quadtree::new(&pts);
        let paper = BinningGrid2::new(&t, &BinningRule::paper()).unwrap();
        let guarded = BinningGrid2::new(&t, &BinningRule::default()).unwrap();
        let crowded = |g: &BinningGrid2| crowded_in(g, 64);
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
