//! [`Quadtree`]: the adaptive quadtree of the plane (the paper's octree, §3, with squares),
//! refined until each leaf holds at most one data point.

use super::morton::{child_slot2, code_of, MORTON_BITS_2D};
use crate::geometry::{Aabb2, Point2, Vector2};
use crate::octree::cell_side;
use rayon::prelude::*;

/// Index of a node in [`Quadtree::nodes`].
pub type QuadId = u32;

/// The deepest level a quadtree may reach: cells of `2^-31` ≈ 4.7e-10 unit-square units.
/// Points closer than that (after duplicates are merged) may share a leaf at this level.
pub const QUADTREE_MAX_DEPTH: u8 = MORTON_BITS_2D as u8;

const NO_CHILD: u32 = u32::MAX;

/// One quadtree node: a square of its level's lattice and the contiguous range of points it
/// owns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct QuadNode {
    level: u8,
    cell: [u32; 2],
    start: u32,
    end: u32,
    first_child: u32,
}

impl QuadNode {
    /// The node's level (the root is 0; a level-l cell has side `2^-l`).
    pub fn level(&self) -> u8 {
        self.level
    }
    /// The node's cell: integer coordinates in the `2^l × 2^l` lattice of its level.
    pub fn cell(&self) -> [u32; 2] {
        self.cell
    }
    /// The node's points, as positions in quadtree order (see [`Quadtree::order`]).
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
    /// How many points the node holds.
    pub fn count(&self) -> usize {
        (self.end - self.start) as usize
    }
    /// Whether the node has no children (it holds at most one point, or sits at the depth cap).
    pub fn is_leaf(&self) -> bool {
        self.first_child == NO_CHILD
    }
    /// The ids of the 4 children (slot `x | y << 1`), or `None` for a leaf. Empty children are
    /// stored too.
    pub fn children(&self) -> Option<std::ops::Range<QuadId>> {
        (!self.is_leaf()).then(|| self.first_child..self.first_child + 4)
    }
    /// The node's square in unit-square coordinates.
    pub fn square(&self) -> Aabb2 {
        let s = cell_side(self.level);
        let min = Point2::new(self.cell[0] as f64 * s, self.cell[1] as f64 * s);
        Aabb2::new(min, min + Vector2::repeat(s))
    }
}

/// The quadtree over a point set in unit-square coordinates: the 2D twin of
/// [`Octree`](crate::Octree).
///
/// Built by sorting the points by 2D Morton code and splitting ranges, so every node owns a
/// contiguous range of the reordered points ([`order`](Self::order) maps back to the caller's
/// indices). A node with more than one point is split into 4 children (all stored, empty ones
/// too, so the 4 children of a node are consecutive ids) until [`QUADTREE_MAX_DEPTH`] or the
/// cap given to [`with_max_depth`](Self::with_max_depth). Points outside `[0, 1]²` are clamped
/// into the border cells.
///
/// # Examples
/// ```
/// use isoscatter_core::plane::{Point2, Quadtree};
/// let pts: Vec<Point2> = (0..100)
///     .map(|i| Point2::new((i % 10) as f64 / 10.0, (i / 10) as f64 / 10.0))
///     .collect();
/// let tree = Quadtree::new(&pts);
/// assert!(tree.nodes().iter().filter(|n| n.is_leaf()).all(|n| n.count() <= 1));
/// let mut found = Vec::new();
/// tree.points_in_disc(&Point2::new(0.0, 0.0), 0.15, &mut found);
/// assert_eq!(found.len(), 4); // (0,0), (0.1,0), (0,0.1), (0.1,0.1)
/// ```
///
/// # Performance
/// Construction is O(n log n) (a parallel sort); disc queries visit only the nodes whose
/// square meets the disc and allocate nothing beyond the output.
#[derive(Clone, Debug)]
pub struct Quadtree {
    nodes: Vec<QuadNode>,
    order: Vec<u32>,
    points: Vec<Point2>,
    codes: Vec<u64>,
    max_depth: u8,
    /// Whether some point lies outside the unit square (clamped into a border cell).
    clamped: bool,
}

impl Quadtree {
    /// Builds the quadtree with the depth cap [`QUADTREE_MAX_DEPTH`].
    pub fn new(points: &[Point2]) -> Self {
        Self::with_max_depth(points, QUADTREE_MAX_DEPTH)
    }

    /// Builds the quadtree, refining no deeper than `max_depth` (clamped to
    /// 1..=[`QUADTREE_MAX_DEPTH`]).
    pub fn with_max_depth(points: &[Point2], max_depth: u8) -> Self {
        let max_depth = max_depth.clamp(1, QUADTREE_MAX_DEPTH);
        let mut keyed: Vec<(u64, u32)> = points
            .par_iter()
            .enumerate()
            .map(|(i, p)| (code_of(p.x, p.y), i as u32))
            .collect();
        keyed.par_sort_unstable();
        let codes: Vec<u64> = keyed.iter().map(|k| k.0).collect();
        let order: Vec<u32> = keyed.iter().map(|k| k.1).collect();
        let sorted: Vec<Point2> = order.iter().map(|&i| points[i as usize]).collect();
        let mut nodes = Vec::with_capacity(points.len() * 4 / 3 + 1);
        nodes.push(QuadNode {
            level: 0,
            cell: [0; 2],
            start: 0,
            end: points.len() as u32,
            first_child: NO_CHILD,
        });
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let node = nodes[id as usize];
            if node.count() <= 1 || node.level >= max_depth {
                continue;
            }
            let first = nodes.len() as u32;
            nodes[id as usize].first_child = first;
            let range = &codes[node.range()];
            let mut lo = 0usize;
            for slot in 0..4 {
                let hi = if slot == 3 {
                    range.len()
                } else {
                    lo + range[lo..].partition_point(|&c| child_slot2(c, node.level as u32) <= slot)
                };
                let cell = [0, 1].map(|a| node.cell[a] * 2 + ((slot >> a) & 1) as u32);
                nodes.push(QuadNode {
                    level: node.level + 1,
                    cell,
                    start: node.start + lo as u32,
                    end: node.start + hi as u32,
                    first_child: NO_CHILD,
                });
                lo = hi;
            }
            // Reverse push: slot 0 is refined first, so ids follow a depth-first order.
            for c in (first..first + 4).rev() {
                if nodes[c as usize].count() > 1 {
                    stack.push(c);
                }
            }
        }
        let clamped = points
            .iter()
            .any(|p| !(0.0..=1.0).contains(&p.x) || !(0.0..=1.0).contains(&p.y));
        Self {
            nodes,
            order,
            points: sorted,
            codes,
            max_depth,
            clamped,
        }
    }

    /// All nodes; the root is node 0.
    pub fn nodes(&self) -> &[QuadNode] {
        &self.nodes
    }
    /// The node `id`.
    pub fn node(&self, id: QuadId) -> &QuadNode {
        &self.nodes[id as usize]
    }
    /// The root node's id (0).
    pub fn root(&self) -> QuadId {
        0
    }
    /// The depth cap this tree was built with.
    pub fn max_depth(&self) -> u8 {
        self.max_depth
    }
    /// The deepest level any node reaches.
    pub fn depth(&self) -> u8 {
        self.nodes.iter().map(|n| n.level).max().unwrap_or(0)
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// Whether the tree holds no points.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    /// `order()[i]` is the caller's index of the point at quadtree position `i`.
    pub fn order(&self) -> &[u32] {
        &self.order
    }
    /// The points in quadtree order (unit-square coordinates).
    pub fn points(&self) -> &[Point2] {
        &self.points
    }
    /// The 2D Morton codes of the points, in quadtree order (sorted).
    pub fn codes(&self) -> &[u64] {
        &self.codes
    }
    /// The caller's indices of the points in node `id`.
    pub fn node_indices(&self, id: QuadId) -> &[u32] {
        &self.order[self.node(id).range()]
    }
    /// The positions of the points in node `id`.
    pub fn node_points(&self, id: QuadId) -> &[Point2] {
        &self.points[self.node(id).range()]
    }

    /// The leaf whose square contains `p` (clamped into the root square).
    pub fn leaf_containing(&self, p: &Point2) -> QuadId {
        let code = code_of(p.x, p.y);
        let mut id = 0u32;
        loop {
            let n = &self.nodes[id as usize];
            if n.is_leaf() {
                return id;
            }
            id = n.first_child + child_slot2(code, n.level as u32) as u32;
        }
    }

    /// Calls `f(i)` for the quadtree position `i` of every point within distance `radius` of
    /// `center` (closed disc), in quadtree order. Exact also for points outside the unit
    /// square (the border cells then reach to infinity for the query).
    pub fn for_each_in_disc(&self, center: &Point2, radius: f64, mut f: impl FnMut(usize)) {
        if self.points.is_empty() {
            return;
        }
        let r2 = radius * radius;
        // Depth-first with a fixed stack: at most 3 pending siblings per level.
        let mut stack = [0u32; 4 * (QUADTREE_MAX_DEPTH as usize + 1)];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if node.count() == 0 {
                continue;
            }
            let mut sq = node.square();
            if self.clamped {
                // Clamped points lie beyond the border cells' squares: extend those to infinity.
                let last = (1u64 << node.level) as u32 - 1;
                for a in 0..2 {
                    if node.cell[a] == 0 {
                        sq.min[a] = f64::NEG_INFINITY;
                    }
                    if node.cell[a] == last {
                        sq.max[a] = f64::INFINITY;
                    }
                }
            }
            if sq.distance_squared(center) > r2 {
                continue;
            }
            let far = farthest_corner_distance_squared(&sq, center);
            if far <= r2 || node.is_leaf() {
                let inside_all = far <= r2;
                for i in node.range() {
                    if inside_all || (self.points[i] - center).norm_squared() <= r2 {
                        f(i);
                    }
                }
                continue;
            }
            for c in (node.first_child..node.first_child + 4).rev() {
                stack[top] = c;
                top += 1;
            }
        }
    }

    /// Appends to `out` the caller's indices of the points within `radius` of `center`.
    pub fn points_in_disc(&self, center: &Point2, radius: f64, out: &mut Vec<u32>) {
        self.for_each_in_disc(center, radius, |i| out.push(self.order[i]));
    }

    /// The number of points within `radius` of `center`.
    pub fn count_in_disc(&self, center: &Point2, radius: f64) -> usize {
        let mut n = 0;
        self.for_each_in_disc(center, radius, |_| n += 1);
        n
    }

    /// The node ids in depth-first pre-order (children by slot).
    pub fn depth_first(&self) -> impl Iterator<Item = QuadId> + '_ {
        let mut stack = vec![self.root()];
        std::iter::from_fn(move || {
            let id = stack.pop()?;
            if let Some(ch) = self.node(id).children() {
                stack.extend(ch.rev());
            }
            Some(id)
        })
    }

    /// Checks the tree's invariants: children partition their parent's range and square,
    /// points lie in their leaf's square (the root clamps), leaves hold at most one point
    /// below the depth cap, codes are sorted. Returns the first violation found.
    pub fn sanity_check(&self) -> Result<(), String> {
        if self.codes.windows(2).any(|w| w[0] > w[1]) {
            return Err("codes not sorted".into());
        }
        for (id, n) in self.nodes.iter().enumerate() {
            if let Some(ch) = n.children() {
                let mut start = n.start;
                for (slot, c) in ch.enumerate() {
                    let c = self.node(c);
                    let want = [0, 1].map(|a| n.cell[a] * 2 + ((slot >> a) & 1) as u32);
                    if c.start != start || c.level != n.level + 1 || c.cell != want {
                        return Err(format!("node {id}: child {slot} malformed"));
                    }
                    start = c.end;
                }
                if start != n.end {
                    return Err(format!("node {id}: children do not cover its range"));
                }
            } else {
                if n.count() > 1 && n.level < self.max_depth {
                    return Err(format!("leaf {id} holds {} points", n.count()));
                }
                for i in n.range() {
                    if code_of(self.points[i].x, self.points[i].y) != self.codes[i] {
                        return Err(format!("point {i}: wrong code"));
                    }
                    let c = self.codes[i] >> (2 * (MORTON_BITS_2D - n.level as u32));
                    if c != super::morton::encode2(n.cell) {
                        return Err(format!("point {i} outside its leaf {id}"));
                    }
                }
            }
        }
        Ok(())
    }
}

fn farthest_corner_distance_squared(b: &Aabb2, p: &Point2) -> f64 {
    let mut d2 = 0.0;
    for a in 0..2 {
        let d = (p[a] - b.min[a]).abs().max((b.max[a] - p[a]).abs());
        d2 += d * d;
    }
    d2
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::datasets::Rng;

    #[test]
    fn disc_query_matches_brute_force() {
        let mut r = Rng::new(7);
        let pts: Vec<Point2> = (0..3000)
            .map(|_| Point2::new(r.uniform(), r.uniform().powi(3)))
            .collect();
        let t = Quadtree::new(&pts);
        t.sanity_check().unwrap();
        for q in 0..50 {
            let c = Point2::new(r.uniform(), r.uniform());
            let rad = 0.02 + 0.3 * (q as f64 / 50.0);
            let mut got = Vec::new();
            t.points_in_disc(&c, rad, &mut got);
            got.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| (pts[i as usize] - c).norm() <= rad)
                .collect();
            assert_eq!(got, want);
            assert_eq!(t.count_in_disc(&c, rad), want.len());
        }
    }

    #[test]
    fn leaf_containing_holds_the_point() {
        let mut r = Rng::new(3);
        let pts: Vec<Point2> = (0..500)
            .map(|_| Point2::new(r.uniform(), r.uniform()))
            .collect();
        let t = Quadtree::new(&pts);
        for (i, p) in pts.iter().enumerate() {
            let leaf = t.leaf_containing(p);
            assert!(t.node_indices(leaf).contains(&(i as u32)));
            assert!(t.node(leaf).square().contains(p));
        }
        let df: Vec<_> = t.depth_first().collect();
        assert_eq!(df.len(), t.nodes().len());
        assert_eq!(df[0], 0);
    }

    #[test]
    fn depth_cap_keeps_near_coincident_points_together() {
        let mut pts = vec![
            Point2::new(0.5, 0.5),
            Point2::new(0.5 + 1e-11, 0.5),
            Point2::new(0.1, 0.2),
        ];
        let t = Quadtree::new(&pts);
        let leaf = t.leaf_containing(&pts[0]);
        assert_eq!(t.node(leaf).level(), QUADTREE_MAX_DEPTH);
        assert_eq!(t.node(leaf).count(), 2);
        t.sanity_check().unwrap();
        pts[1].x = 0.5 + 1e-3;
        let t = Quadtree::with_max_depth(&pts, 4);
        assert!(t.depth() <= 4);
        t.sanity_check().unwrap();
    }

    proptest::proptest! {
        #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
        /// Every point lies in exactly one leaf (its own), leaves hold at most one point below
        /// the cap, and the disc query agrees with a linear scan; on coarse-lattice
        /// coordinates with duplicates, near-ties and points outside the unit square.
        #[test]
        fn every_point_in_exactly_one_leaf(
            raw in proptest::collection::vec((0u32..65, 0u32..65, 0u32..4), 1..200),
            cap in 1u8..=QUADTREE_MAX_DEPTH,
            r in 0.0f64..0.5,
        ) {
            let nudge = [0.0, 1e-9, -1e-15, 0.3];
            let pts: Vec<Point2> = raw
                .iter()
                .map(|&(x, y, e)| Point2::new(x as f64 / 64.0 + nudge[e as usize] - 0.1, y as f64 / 64.0))
                .collect();
            let t = Quadtree::with_max_depth(&pts, cap);
            proptest::prop_assert_eq!(t.sanity_check(), Ok(()));
            let mut seen = vec![0usize; pts.len()];
            for n in t.nodes().iter().filter(|n| n.is_leaf()) {
                for &i in &t.order()[n.range()] {
                    seen[i as usize] += 1;
                }
            }
            proptest::prop_assert!(seen.iter().all(|&k| k == 1));
            for (i, p) in pts.iter().enumerate() {
                proptest::prop_assert!(t.node_indices(t.leaf_containing(p)).contains(&(i as u32)));
            }
            let c = pts[0];
            let mut got = Vec::new();
            t.points_in_disc(&c, r, &mut got);
            got.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| (pts[i as usize] - c).norm() <= r)
                .collect();
            proptest::prop_assert_eq!(got, want);
        }
    }
}
