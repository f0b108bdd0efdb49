//! [`Tree`]: the adaptive octree of the paper (§3) in any dimension `D` ([`Octree`] in
//! space, the plane's [`Quadtree`](crate::plane::Quadtree)), refined until each leaf holds at
//! most one data point (or [`Tree::leaf_size`] points).

use crate::geometry::{Aabb, Point, Vector};
use crate::morton::{self, MORTON_BITS};
use rayon::prelude::*;

/// Index of a node in [`Tree::nodes`].
pub type NodeId = u32;

/// The deepest level an octree may reach: cells of `2^-21` ≈ 4.8e-7 unit-cube units. Points
/// closer than that (after duplicates are merged) may share a leaf at this level.
pub const MAX_DEPTH: u8 = MORTON_BITS as u8;

const NO_CHILD: u32 = u32::MAX;

/// The deepest tree of any dimension (the quadtree's, 31 levels), for the queries' fixed stack.
const MAX_ANY_DEPTH: usize = morton::MORTON_BITS_2D as usize;

/// The leaf size of the octrees the pipeline and the interpolant build for their sphere
/// queries ([`Octree::with_leaf_size`]): the same answers as the paper's octree of one point
/// per leaf, with about a twelfth of its nodes on uniform data.
pub const QUERY_LEAF_SIZE: usize = 8;

/// One tree node: a cell of the level's lattice (a cube in space, a square in the plane) and
/// the contiguous range of points it owns.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Node<const D: usize = 3> {
    level: u8,
    cell: [u32; D],
    start: u32,
    end: u32,
    first_child: u32,
}

impl<const D: usize> Node<D> {
    /// The node's level (the root is 0; a level-l cell has side `2^-l`).
    pub fn level(&self) -> u8 {
        self.level
    }
    /// The node's cell: integer coordinates in the `2^l × … × 2^l` lattice of its level.
    pub fn cell(&self) -> [u32; D] {
        self.cell
    }
    /// The node's points, as positions in tree order (see [`Tree::order`]).
    pub fn range(&self) -> std::ops::Range<usize> {
        self.start as usize..self.end as usize
    }
    /// How many points the node holds.
    pub fn count(&self) -> usize {
        (self.end - self.start) as usize
    }
    /// Whether the node has no children (it holds at most [`Tree::leaf_size`] points, or
    /// sits at the depth cap).
    pub fn is_leaf(&self) -> bool {
        self.first_child == NO_CHILD
    }
    /// The ids of the `2^D` children (slot `x | y << 1 | z << 2`), or `None` for a leaf.
    /// Empty children are stored too.
    pub fn children(&self) -> Option<std::ops::Range<NodeId>> {
        (!self.is_leaf()).then(|| self.first_child..self.first_child + (1 << D))
    }
    /// The node's cell in unit-cube coordinates (a square in the plane).
    pub fn cube(&self) -> Aabb<D> {
        let s = cell_side(self.level);
        let min = Point::from(std::array::from_fn(|a| self.cell[a] as f64 * s));
        Aabb::new(min, min + Vector::repeat(s))
    }
}

/// The side of a level-`level` cell in unit-cube units.
pub fn cell_side(level: u8) -> f64 {
    1.0 / (1u64 << level) as f64
}

/// The adaptive tree over a point set in unit-cube (unit-square) coordinates: the paper's
/// octree for `D = 3`, a quadtree for `D = 2`.
///
/// Built by sorting the points by Morton code and splitting ranges, so every node owns a
/// contiguous range of the reordered points ([`order`](Self::order) maps back to the caller's
/// indices). A node with more than one point is split into `2^D` children (all stored, empty
/// ones too, so the children of a node are consecutive ids) until [`Tree::MAX_DEPTH`] or the
/// depth cap given to [`with_max_depth`](Self::with_max_depth). Points outside `[0, 1]^D` are
/// clamped into the border cells, and the sphere queries stay exact for them.
///
/// # Examples
/// ```
/// use isoscatter_core::{Octree, Point3};
/// let pts: Vec<Point3> = (0..100)
///     .map(|i| Point3::new((i % 10) as f64 / 10.0, (i / 10) as f64 / 10.0, 0.5))
///     .collect();
/// let tree = Octree::new(&pts);
/// assert!(tree.nodes().iter().filter(|n| n.is_leaf()).all(|n| n.count() <= 1));
/// let mut found = Vec::new();
/// tree.points_in_sphere(&Point3::new(0.0, 0.0, 0.5), 0.15, &mut found);
/// assert_eq!(found.len(), 4); // (0,0), (0.1,0), (0,0.1), (0.1,0.1)
/// ```
///
/// In the plane:
/// ```
/// use isoscatter_core::plane::{Point2, Quadtree};
/// let pts: Vec<Point2> = (0..100)
///     .map(|i| Point2::new((i % 10) as f64 / 10.0, (i / 10) as f64 / 10.0))
///     .collect();
/// let tree = Quadtree::new(&pts);
/// let mut found = Vec::new();
/// tree.points_in_sphere(&Point2::new(0.0, 0.0), 0.15, &mut found);
/// assert_eq!(found.len(), 4);
/// ```
///
/// # Runtime
/// Construction is O(n log n) (a parallel sort); sphere queries visit only the nodes whose
/// cell meets the sphere, and allocate nothing beyond the output.
#[derive(Clone, Debug)]
pub struct Tree<const D: usize> {
    nodes: Vec<Node<D>>,
    order: Vec<u32>,
    points: Vec<Point<D>>,
    codes: Vec<u64>,
    max_depth: u8,
    leaf_size: usize,
    /// Whether some point lies outside the unit cube (clamped into a border cell).
    clamped: bool,
}

/// The paper's octree (§3): [`Tree`] in space.
pub type Octree = Tree<3>;

impl<const D: usize> Tree<D> {
    /// The deepest level: the Morton code's bits per axis (21 in space, 31 in the plane).
    pub const MAX_DEPTH: u8 = morton::bits(D) as u8;

    /// Builds the tree with the depth cap [`Tree::MAX_DEPTH`].
    pub fn new(points: &[Point<D>]) -> Self {
        Self::with_max_depth(points, Self::MAX_DEPTH)
    }

    /// Builds the tree, refining no deeper than `max_depth` (clamped to
    /// 1..=[`Tree::MAX_DEPTH`]).
    pub fn with_max_depth(points: &[Point<D>], max_depth: u8) -> Self {
        Self::build(points, max_depth, 1)
    }

    /// Builds the tree with leaves of up to `leaf_size` points (at least 1; the paper's
    /// octree is `1`) and the depth cap [`Tree::MAX_DEPTH`]. The sphere queries, the binning
    /// grid's median rule ([`median_level`](crate::binning::median_level), computed from the
    /// Morton codes) and everything built on them answer the same as over the paper's tree;
    /// only the nodes are fewer: on uniform points, leaves of 8 points store about 0.3 nodes a
    /// point instead of 4 (28 bytes each).
    pub fn with_leaf_size(points: &[Point<D>], leaf_size: usize) -> Self {
        Self::build(points, Self::MAX_DEPTH, leaf_size.max(1))
    }

    fn build(points: &[Point<D>], max_depth: u8, leaf_size: usize) -> Self {
        let max_depth = max_depth.clamp(1, Self::MAX_DEPTH);
        let mut keyed: Vec<(u64, u32)> = points
            .par_iter()
            .enumerate()
            .map(|(i, p)| (morton::code_of(p), i as u32))
            .collect();
        keyed.par_sort_unstable();
        let codes: Vec<u64> = keyed.par_iter().map(|k| k.0).collect();
        let order: Vec<u32> = keyed.par_iter().map(|k| k.1).collect();
        drop(keyed);
        let sorted: Vec<Point<D>> = order.par_iter().map(|&i| points[i as usize]).collect();
        let n = points.len() as u32;
        let children = 1usize << D;
        let mut nodes = Vec::with_capacity(points.len() * 2 / leaf_size + 1);
        nodes.push(Node {
            level: 0,
            cell: [0; D],
            start: 0,
            end: n,
            first_child: NO_CHILD,
        });
        let mut stack = vec![0u32];
        while let Some(id) = stack.pop() {
            let node = nodes[id as usize];
            if node.count() <= leaf_size || node.level >= max_depth {
                continue;
            }
            let first = nodes.len() as u32;
            nodes[id as usize].first_child = first;
            let range = &codes[node.range()];
            let mut lo = 0usize;
            for slot in 0..children {
                let hi = if slot == children - 1 {
                    range.len()
                } else {
                    lo + range[lo..].partition_point(|&c| {
                        morton::child_slot_of::<D>(c, node.level as u32) <= slot
                    })
                };
                let cell = std::array::from_fn(|a| node.cell[a] * 2 + ((slot >> a) & 1) as u32);
                nodes.push(Node {
                    level: node.level + 1,
                    cell,
                    start: node.start + lo as u32,
                    end: node.start + hi as u32,
                    first_child: NO_CHILD,
                });
                lo = hi;
            }
            // Push in reverse so that slot 0 is refined first: ids follow a depth-first order.
            for c in (first..first + children as u32).rev() {
                if nodes[c as usize].count() > leaf_size {
                    stack.push(c);
                }
            }
        }
        let clamped = points
            .par_iter()
            .any(|p| p.iter().any(|c| !(0.0..=1.0).contains(c)));
        Self {
            nodes,
            order,
            points: sorted,
            codes,
            max_depth,
            leaf_size,
            clamped,
        }
    }

    /// Checks the tree's invariants, for tests and fuzzing: the order is a permutation;
    /// the codes are sorted and each is its point's Morton code; the root holds every point;
    /// the 8 children of a node are consecutive ids one level down, in the octants of their
    /// parent's cell, and tile its range in order; every node's points lie in its cell (by
    /// their codes); a node is a leaf exactly when it holds at most
    /// [`leaf_size`](Self::leaf_size) points or sits at the depth cap; every node but the
    /// root has one parent.
    ///
    /// # Errors
    /// The first broken invariant, in words.
    ///
    /// # Runtime
    /// O(n + nodes).
    pub fn sanity_check(&self) -> Result<(), String> {
        let n = self.points.len();
        if self.order.len() != n || self.codes.len() != n {
            return Err(format!(
                "{n} points, {} order entries, {} codes",
                self.order.len(),
                self.codes.len()
            ));
        }
        let mut seen = vec![false; n];
        for &i in &self.order {
            match seen.get_mut(i as usize) {
                Some(s) if !*s => *s = true,
                _ => return Err(format!("order is not a permutation (index {i})")),
            }
        }
        for (i, p) in self.points.iter().enumerate() {
            if morton::code_of(p) != self.codes[i] {
                return Err(format!("point {i}: its code is not its Morton code"));
            }
            if i > 0 && self.codes[i - 1] > self.codes[i] {
                return Err(format!("codes {} and {i} are out of order", i - 1));
            }
        }
        let root = self.nodes.first().ok_or("no root")?;
        if root.level != 0 || root.cell != [0; D] || root.range() != (0..n) {
            return Err(format!("bad root {root:?}"));
        }
        let mut parents = vec![0u8; self.nodes.len()];
        for (id, node) in self.nodes.iter().enumerate() {
            if node.start > node.end || node.end as usize > n {
                return Err(format!("node {id}: bad range {:?}", node.range()));
            }
            let bits = morton::bits(D);
            let shift = D as u32 * (bits - node.level as u32);
            let prefix = morton::encode_of(node.cell.map(|c| c << (bits - node.level as u32)));
            if let Some(i) = node
                .range()
                .find(|&i| self.codes[i] >> shift << shift != prefix)
            {
                return Err(format!("node {id}: point {i} lies outside its cell"));
            }
            let should_split = node.count() > self.leaf_size && node.level < self.max_depth;
            let Some(children) = node.children() else {
                if should_split {
                    return Err(format!("leaf {id} holds {} points", node.count()));
                }
                continue;
            };
            if !should_split {
                return Err(format!("node {id} of {} points is split", node.count()));
            }
            if children.end as usize > self.nodes.len() {
                return Err(format!("node {id}: children beyond the nodes"));
            }
            let mut next = node.start;
            for (slot, c) in children.enumerate() {
                let child = &self.nodes[c as usize];
                parents[c as usize] += 1;
                let cell: [u32; D] =
                    std::array::from_fn(|a| node.cell[a] * 2 + ((slot >> a) & 1) as u32);
                if child.level != node.level + 1 || child.cell != cell || child.start != next {
                    return Err(format!("node {id}: child {c} (slot {slot}) is misplaced"));
                }
                next = child.end;
            }
            if next != node.end {
                return Err(format!("node {id}: the children do not tile its range"));
            }
        }
        if let Some(id) = (1..self.nodes.len()).find(|&i| parents[i] != 1) {
            return Err(format!("node {id} has {} parents", parents[id]));
        }
        Ok(())
    }

    /// The most points a leaf holds below the depth cap (1 for the paper's tree).
    pub fn leaf_size(&self) -> usize {
        self.leaf_size
    }

    /// All nodes; the root is node 0.
    pub fn nodes(&self) -> &[Node<D>] {
        &self.nodes
    }

    /// The node `id`.
    pub fn node(&self, id: NodeId) -> &Node<D> {
        &self.nodes[id as usize]
    }

    /// The root node's id (0).
    pub fn root(&self) -> NodeId {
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

    /// `order()[i]` is the caller's index of the point at tree position `i`.
    pub fn order(&self) -> &[u32] {
        &self.order
    }

    /// The points in tree order (unit-cube coordinates).
    pub fn points(&self) -> &[Point<D>] {
        &self.points
    }

    /// Gives the tree up for its points (tree order) and [`order`](Self::order), freeing
    /// its nodes and Morton codes: for a caller that reads the points after its last query.
    pub fn into_points_and_order(self) -> (Vec<Point<D>>, Vec<u32>) {
        (self.points, self.order)
    }

    /// The Morton codes of the points, in tree order (sorted).
    pub fn codes(&self) -> &[u64] {
        &self.codes
    }

    /// The bytes this tree holds on the heap (nodes, order, points, codes), by capacity.
    pub fn heap_bytes(&self) -> usize {
        self.nodes.capacity() * std::mem::size_of::<Node>()
            + self.order.capacity() * 4
            + self.points.capacity() * std::mem::size_of::<Point<D>>()
            + self.codes.capacity() * 8
    }

    /// The caller's indices of the points in node `id`.
    pub fn node_indices(&self, id: NodeId) -> &[u32] {
        &self.order[self.node(id).range()]
    }

    /// The positions of the points in node `id`.
    pub fn node_points(&self, id: NodeId) -> &[Point<D>] {
        &self.points[self.node(id).range()]
    }

    /// The leaf whose cube contains `p` (clamped into the root cube).
    pub fn leaf_containing(&self, p: &Point<D>) -> NodeId {
        let code = morton::code_of(p);
        let mut id = 0u32;
        loop {
            let n = &self.nodes[id as usize];
            if n.is_leaf() {
                return id;
            }
            id = n.first_child + morton::child_slot_of::<D>(code, n.level as u32) as u32;
        }
    }

    /// Calls `f(i)` for the octree position `i` of every point within distance `radius` of
    /// `center` (closed ball), in octree order.
    pub fn for_each_in_sphere(&self, center: &Point<D>, radius: f64, mut f: impl FnMut(usize)) {
        if self.points.is_empty() {
            return;
        }
        let r2 = radius * radius;
        // Depth-first with a fixed stack: at most 2^D - 1 pending siblings per level.
        let mut stack = [0u32; 8 * (MAX_ANY_DEPTH + 1)];
        let mut top = 1usize;
        while top > 0 {
            top -= 1;
            let node = &self.nodes[stack[top] as usize];
            if node.count() == 0 {
                continue;
            }
            let mut cube = node.cube();
            if self.clamped {
                // Clamped points lie beyond the border cells: extend those to infinity.
                let last = (1u64 << node.level) as u32 - 1;
                for a in 0..D {
                    if node.cell[a] == 0 {
                        cube.min[a] = f64::NEG_INFINITY;
                    }
                    if node.cell[a] == last {
                        cube.max[a] = f64::INFINITY;
                    }
                }
            }
            if cube.distance_squared(center) > r2 {
                continue;
            }
            let far = farthest_corner_distance_squared(&cube, center);
            if far <= r2 || node.is_leaf() {
                let inside_all = far <= r2;
                for i in node.range() {
                    if inside_all || (self.points[i] - center).norm_squared() <= r2 {
                        f(i);
                    }
                }
                continue;
            }
            for c in (node.first_child..node.first_child + (1 << D)).rev() {
                stack[top] = c;
                top += 1;
            }
        }
    }

    /// Appends to `out` the caller's indices of the points within `radius` of `center`.
    pub fn points_in_sphere(&self, center: &Point<D>, radius: f64, out: &mut Vec<u32>) {
        self.for_each_in_sphere(center, radius, |i| out.push(self.order[i]));
    }

    /// The number of points within `radius` of `center`.
    pub fn count_in_sphere(&self, center: &Point<D>, radius: f64) -> usize {
        let mut n = 0;
        self.for_each_in_sphere(center, radius, |_| n += 1);
        n
    }

    /// The node ids in depth-first pre-order (children by slot).
    pub fn depth_first(&self) -> DepthFirst<'_, D> {
        DepthFirst {
            tree: self,
            stack: vec![0],
        }
    }
}

fn farthest_corner_distance_squared<const D: usize>(b: &Aabb<D>, p: &Point<D>) -> f64 {
    let mut d2 = 0.0;
    for a in 0..D {
        let d = (p[a] - b.min[a]).abs().max((b.max[a] - p[a]).abs());
        d2 += d * d;
    }
    d2
}

/// Depth-first pre-order traversal of a [`Tree`], from [`Tree::depth_first`].
#[derive(Debug)]
pub struct DepthFirst<'a, const D: usize = 3> {
    tree: &'a Tree<D>,
    stack: Vec<NodeId>,
}

impl<const D: usize> Iterator for DepthFirst<'_, D> {
    type Item = NodeId;
    fn next(&mut self) -> Option<NodeId> {
        let id = self.stack.pop()?;
        if let Some(ch) = self.tree.node(id).children() {
            self.stack.extend(ch.rev());
        }
        Some(id)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::Point3;

    #[test]
    fn sanity_check_passes_and_sees_broken_trees() {
        let pts = crate::datasets::clustered_cube(500, 4);
        for leaf in [1, 8] {
            let tree = Octree::with_leaf_size(&pts, leaf);
            assert_eq!(tree.sanity_check(), Ok(()));
            let mut t = tree.clone();
            t.codes.swap(0, 499);
            assert!(t.sanity_check().is_err(), "codes out of order");
            let mut t = tree.clone();
            t.leaf_size += 1000;
            assert!(
                t.sanity_check().is_err(),
                "split nodes that should be leaves"
            );
            let mut t = tree.clone();
            t.order[3] = t.order[4];
            assert!(t.sanity_check().is_err(), "order not a permutation");
            let mut t = tree.clone();
            let inner = t.nodes.iter().position(|n| !n.is_leaf()).unwrap();
            let c = t.nodes[inner].first_child as usize;
            t.nodes.swap(c, c + 1);
            assert!(t.sanity_check().is_err(), "children out of slot order");
        }
        assert_eq!(Octree::new(&[]).sanity_check(), Ok(()));
    }

    /// Every query `(centre, radius)` returns exactly the points a linear scan finds.
    pub(super) fn assert_queries_exact<const D: usize>(
        t: &Tree<D>,
        pts: &[Point<D>],
        queries: impl Iterator<Item = (Point<D>, f64)>,
    ) {
        for (q, (c, r)) in queries.enumerate() {
            let mut got = Vec::new();
            t.points_in_sphere(&c, r, &mut got);
            got.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| (pts[i as usize] - c).norm() <= r)
                .collect();
            assert_eq!(t.count_in_sphere(&c, r), want.len(), "query {q}");
            assert_eq!(got, want, "query {q}");
        }
    }

    /// Every point lies in the leaf `leaf_containing` names, inside its cell; the depth-first
    /// walk visits every node once, from the root.
    pub(super) fn assert_leaves_hold<const D: usize>(t: &Tree<D>, pts: &[Point<D>]) {
        for (i, p) in pts.iter().enumerate() {
            let leaf = t.leaf_containing(p);
            assert!(t.node_indices(leaf).contains(&(i as u32)));
            assert!(t.node(leaf).cube().contains(p));
        }
        let df: Vec<_> = t.depth_first().collect();
        assert_eq!(df.len(), t.nodes().len());
        assert_eq!(df[0], 0);
    }

    fn lcg(seed: &mut u64) -> f64 {
        *seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (*seed >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn sphere_query_matches_brute_force() {
        let mut s = 7;
        let pts: Vec<Point3> = (0..3000)
            .map(|_| Point3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s).powi(3)))
            .collect();
        let t = Octree::new(&pts);
        let queries = (0..50).map(|q| {
            let c = Point3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s));
            (c, 0.02 + 0.3 * (q as f64 / 50.0))
        });
        assert_queries_exact(&t, &pts, queries);
    }

    #[test]
    fn sphere_query_is_exact_for_points_outside_the_unit_cube() {
        // Clamped into the border cells: the query extends those cells to infinity.
        let mut s = 11;
        let pts: Vec<Point3> = (0..2000)
            .map(|_| Point3::new(1.4 * lcg(&mut s) - 0.2, lcg(&mut s), 1.2 * lcg(&mut s)))
            .collect();
        let t = Octree::with_leaf_size(&pts, 8);
        assert_eq!(t.sanity_check(), Ok(()));
        let queries = (0..40).map(|q| {
            let c = Point3::new(1.6 * lcg(&mut s) - 0.3, lcg(&mut s), 1.3 * lcg(&mut s));
            (c, 0.01 + 0.2 * (q as f64 / 40.0))
        });
        assert_queries_exact(&t, &pts, queries);
    }

    #[test]
    fn leaf_containing_holds_the_point() {
        let mut s = 3;
        let pts: Vec<Point3> = (0..500)
            .map(|_| Point3::new(lcg(&mut s), lcg(&mut s), lcg(&mut s)))
            .collect();
        assert_leaves_hold(&Octree::new(&pts), &pts);
    }

    #[test]
    fn depth_cap_keeps_near_coincident_points_together() {
        let mut pts = vec![
            Point3::new(0.5, 0.5, 0.5),
            Point3::new(0.5 + 1e-9, 0.5, 0.5),
            Point3::new(0.1, 0.2, 0.3),
            Point3::new(0.9, 0.2, 0.3),
        ];
        let t = Octree::new(&pts);
        let leaf = t.leaf_containing(&pts[0]);
        assert_eq!(t.node(leaf).level(), MAX_DEPTH);
        assert_eq!(t.node(leaf).count(), 2);
        pts[1].x = 0.5 + 1e-3;
        let t = Octree::with_max_depth(&pts, 4);
        assert!(t.depth() <= 4);
    }
}

#[cfg(test)]
mod plane_tests {
    use super::tests::{assert_leaves_hold, assert_queries_exact};
    use crate::datasets::Rng;
    use crate::plane::{Point2, Quadtree, QUADTREE_MAX_DEPTH};

    #[test]
    fn disc_query_matches_brute_force() {
        let mut r = Rng::new(7);
        let pts: Vec<Point2> = (0..3000)
            .map(|_| Point2::new(r.uniform(), r.uniform().powi(3)))
            .collect();
        let t = Quadtree::new(&pts);
        t.sanity_check().unwrap();
        let queries = (0..50).map(|q| {
            let c = Point2::new(r.uniform(), r.uniform());
            (c, 0.02 + 0.3 * (q as f64 / 50.0))
        });
        assert_queries_exact(&t, &pts, queries);
    }

    #[test]
    fn leaf_containing_holds_the_point() {
        let mut r = Rng::new(3);
        let pts: Vec<Point2> = (0..500)
            .map(|_| Point2::new(r.uniform(), r.uniform()))
            .collect();
        assert_leaves_hold(&Quadtree::new(&pts), &pts);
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
            t.points_in_sphere(&c, r, &mut got);
            got.sort_unstable();
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| (pts[i as usize] - c).norm() <= r)
                .collect();
            proptest::prop_assert_eq!(got, want);
        }
    }
}
