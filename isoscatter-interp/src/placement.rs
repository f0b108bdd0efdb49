//! Placement of the interpolation nodes (MPU implicits, Ohtake et al. 2003; the paper's §5).
//!
//! Cells are cubes of the octree's lattice: level `l`, side `2^-l`, integer coordinates
//! `ijk` (which may lie outside the unit cube, so that the nodes cover the binning grid's
//! layer too). A cell's sphere of influence is centred at the cell centre with radius
//! `alpha × diagonal`. A cell whose sphere holds more than `N` data points is subdivided into
//! its 8 children (those that meet the domain box); otherwise it is an interpolation node. A
//! node whose sphere holds fewer than `N_min` points grows its radius to the distance of its
//! `N_min`-th nearest data point: the smallest radius with enough points, the limit of MPU's
//! stepwise growth. The same radius is used to fit and to blend, and every data point in the
//! closed ball is fitted, so the blend interpolates.
//!
//! Every point of the domain box lies in a leaf cell (the leaves partition the root cells
//! that meet the box), and a cell lies strictly inside its own sphere (half-diagonal <
//! `alpha` × diagonal for `alpha > 1/2`): the weights sum to a positive number everywhere in
//! the box.

use isoscatter_core::{Aabb, Octree, Point, Point3, MAX_DEPTH};
use rayon::prelude::*;

/// One cell of the placement tree.
#[derive(Clone, Debug)]
pub(crate) struct CellRec {
    pub center: [f64; 3],
    pub kind: CellKind,
}

/// Internal cell (children are `first..first + count` in the cell arena) or leaf.
#[derive(Clone, Copy, Debug)]
pub(crate) enum CellKind {
    Internal { first: u32, count: u32 },
    Leaf(u32),
}

/// An interpolation node: its sphere and the octree positions of the data points in it.
#[derive(Clone, Debug)]
pub(crate) struct LeafSpec {
    pub center: [f64; 3],
    pub radius: f64,
    pub positions: Vec<u32>,
    pub level: u8,
    pub grown: bool,
    pub oversized: bool,
    /// The cell lies inside the unit cube (the paper's octree); the others cover the layer.
    pub interior: bool,
}

/// The placement: a forest of cells (roots first) and the leaves in BFS order.
#[derive(Clone, Debug)]
pub(crate) struct Placement {
    pub cells: Vec<CellRec>,
    pub root_count: usize,
    pub leaves: Vec<LeafSpec>,
}

/// The parameters of [`place`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaceParams {
    pub alpha: f64,
    pub max_points: usize,
    pub min_points: usize,
    pub max_level: u8,
}

/// A cell of the placement's tree: level and integer coordinates (which may lie outside the
/// unit cube), in any dimension (the plane's placement uses `Cell<2>`).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Cell<const D: usize = 3> {
    pub level: u8,
    pub ijk: [i64; D],
}

impl<const D: usize> Cell<D> {
    pub fn side(&self) -> f64 {
        (-(self.level as f64)).exp2()
    }
    pub fn center(&self) -> [f64; D] {
        let s = self.side();
        self.ijk.map(|k| (k as f64 + 0.5) * s)
    }
    pub fn aabb(&self) -> Aabb<D> {
        let s = self.side();
        let min = self.ijk.map(|k| k as f64 * s);
        Aabb::new(Point::from(min), Point::from(min.map(|m| m + s)))
    }
    pub fn interior(&self) -> bool {
        let n = 1i64 << self.level.min(62);
        self.ijk.iter().all(|&k| (0..n).contains(&k))
    }
    /// Child `slot` (bit `a` set: the upper half along axis `a`).
    pub fn child(&self, slot: i64) -> Self {
        Cell {
            level: self.level + 1,
            ijk: std::array::from_fn(|a| self.ijk[a] * 2 + ((slot >> a) & 1)),
        }
    }
}

/// Whether the closed cell `a` and the box `b` share a part of positive volume (area in the
/// plane).
pub(crate) fn overlaps<const D: usize>(a: &Aabb<D>, b: &Aabb<D>) -> bool {
    (0..D).all(|k| a.min[k] < b.max[k] && a.max[k] > b.min[k])
}

/// `|p - c|²`, the one formula used for membership both here and in the evaluation.
#[inline]
pub(crate) fn dist2<const D: usize>(p: &[f64; D], c: &[f64; D]) -> f64 {
    let d = p[0] - c[0];
    let mut s = d * d;
    for a in 1..D {
        let d = p[a] - c[a];
        s += d * d;
    }
    s
}

/// Appends the octree positions of the points with `dist2(p, c) <= r²`.
pub(crate) fn collect(tree: &Octree, c: &[f64; 3], r: f64, out: &mut Vec<u32>) {
    let r2 = r * r;
    let pts = tree.points();
    tree.for_each_in_sphere(&Point3::from(*c), r * (1.0 + 1e-9), |i| {
        let p = &pts[i];
        if dist2(&[p.x, p.y, p.z], c) <= r2 {
            out.push(i as u32);
        }
    });
}

/// The squared distance from `c` to its `k`-th nearest point (`k >= 1`, at most the number of
/// points): best-first descent of the octree, nearest node first.
fn kth_nearest_d2(tree: &Octree, c: &[f64; 3], k: usize) -> f64 {
    let mut best = Vec::with_capacity(k + 1);
    k_nearest_d2(tree, c, k, &mut best);
    best.last().copied().unwrap_or(0.0)
}

/// The `k` smallest squared distances from `c` to the tree's points, ascending, into `best`
/// (cleared first; fewer when the tree holds fewer): best-first descent of the octree.
pub(crate) fn k_nearest_d2(tree: &Octree, c: &[f64; 3], k: usize, best: &mut Vec<f64>) {
    use std::cmp::Reverse;
    use std::collections::BinaryHeap;
    struct Key(f64, u32);
    impl PartialEq for Key {
        fn eq(&self, o: &Self) -> bool {
            self.cmp(o).is_eq()
        }
    }
    impl Eq for Key {}
    impl PartialOrd for Key {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Key {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            self.0.total_cmp(&o.0).then(self.1.cmp(&o.1))
        }
    }
    let cp = Point3::from(*c);
    best.clear();
    if k == 0 || tree.is_empty() {
        return;
    }
    let mut heap = BinaryHeap::new();
    heap.push(Reverse(Key(0.0, tree.root())));
    while let Some(Reverse(Key(bd, id))) = heap.pop() {
        if best.len() == k && bd > best[k - 1] {
            break;
        }
        let node = tree.node(id);
        match node.children() {
            Some(children) => {
                for ch in children {
                    let n = tree.node(ch);
                    if n.count() > 0 {
                        heap.push(Reverse(Key(n.cube().distance_squared(&cp), ch)));
                    }
                }
            }
            None => {
                for p in tree.node_points(id) {
                    let d2 = dist2(&[p.x, p.y, p.z], c);
                    if best.len() < k || d2 < best[k - 1] {
                        let at = best.partition_point(|&b| b <= d2);
                        best.insert(at, d2);
                        best.truncate(k);
                    }
                }
            }
        }
    }
}

enum Decision {
    Split,
    Leaf(LeafSpec),
}

/// [`collect`] that stops as soon as more than `cap` positions are collected (then `out`
/// holds `cap + 1` of them); `out` is cleared first. The same points in the same order as
/// `collect` when it does not stop: the ball's octree nodes depth-first in octree order, each
/// point tested with `dist2(p, c) <= r²`.
fn collect_capped(tree: &Octree, c: &[f64; 3], r: f64, cap: usize, out: &mut Vec<u32>) {
    out.clear();
    let r2 = r * r;
    let rs = r * (1.0 + 1e-9);
    let rs2 = rs * rs;
    let pts = tree.points();
    // Start at the deepest node whose cube holds the whole ball (its points are the only
    // candidates: a point's node is its lattice cell, `floor(u 2^l)`, and the ball lies in
    // the cell); no test is needed above it.
    let mut start = tree.root();
    loop {
        let node = tree.node(start);
        let Some(children) = node.children() else {
            break;
        };
        let (min, s) = node_cube(node);
        let half = 0.5 * s;
        let mut slot = 0u32;
        let mut inside = true;
        for a in 0..3 {
            let mid = min[a] + half;
            let upper = c[a] >= mid;
            let (lo, hi) = if upper {
                (mid, min[a] + s)
            } else {
                (min[a], mid)
            };
            inside &= c[a] - rs >= lo && c[a] + rs < hi;
            slot |= u32::from(upper) << a;
        }
        if !inside {
            break;
        }
        start = children.start + slot;
    }
    let mut stack = [0u32; 8 * (MAX_DEPTH as usize + 2)];
    stack[0] = start;
    let mut top = 1usize;
    while top > 0 {
        top -= 1;
        let id = stack[top];
        let node = tree.node(id);
        if node.count() == 0 {
            continue;
        }
        let (min, s) = node_cube(node);
        let mut near = 0.0;
        let mut far = 0.0;
        for a in 0..3 {
            let (lo, hi) = (min[a], min[a] + s);
            let d = (lo - c[a]).max(0.0).max(c[a] - hi);
            near += d * d;
            let f = (c[a] - lo).abs().max((hi - c[a]).abs());
            far += f * f;
        }
        if near > rs2 {
            continue;
        }
        match node.children() {
            Some(ch) if far > rs2 => {
                for k in ch.rev() {
                    stack[top] = k;
                    top += 1;
                }
            }
            _ => {
                for i in node.range() {
                    let p = &pts[i];
                    if dist2(&[p.x, p.y, p.z], c) <= r2 {
                        out.push(i as u32);
                    }
                }
                if out.len() > cap {
                    return;
                }
            }
        }
    }
}

/// An octree node's cube: its lowest corner and side (`Node::cube`'s values without its
/// division: `2^-level` from the exponent bits).
#[inline]
fn node_cube(node: &isoscatter_core::Node) -> ([f64; 3], f64) {
    let s = f64::from_bits((1023 - u64::from(node.level())) << 52);
    let cell = node.cell();
    (cell.map(|k| f64::from(k) * s), s)
}

/// [`kth_nearest_d2`] from balls around `c`: the points within `1.3 r0`, then within twice
/// that radius and so on until there are `k` (the `k`-th smallest `dist2` among them is the
/// `k`-th nearest of all); `r0` is a radius known to hold fewer than `k` points. No
/// allocation beyond the scratch buffers. Also returns the last ball's radius, whose points
/// `buf` then holds (`collect`'s, in its order), or 0 when it fell back to
/// [`kth_nearest_d2`].
fn kth_nearest_d2_balls(
    tree: &Octree,
    c: &[f64; 3],
    k: usize,
    r0: f64,
    buf: &mut Vec<u32>,
    d2: &mut Vec<f64>,
) -> (f64, f64) {
    let pts = tree.points();
    let mut r = r0 * 1.3;
    for _ in 0..64 {
        collect_capped(tree, c, r, usize::MAX, buf);
        if buf.len() >= k {
            d2.clear();
            d2.extend(buf.iter().map(|&i| {
                let p = &pts[i as usize];
                dist2(&[p.x, p.y, p.z], c)
            }));
            let (_, kth, _) = d2.select_nth_unstable_by(k - 1, f64::total_cmp);
            return (*kth, r);
        }
        r *= 2.0;
    }
    buf.clear();
    (kth_nearest_d2(tree, c, k), 0.0)
}

/// A cell's sphere of influence before any growth: `alpha` × its diagonal.
pub(crate) fn ball_radius(cell: &Cell, p: &PlaceParams) -> f64 {
    p.alpha * cell.side() * 3f64.sqrt()
}

/// Whether a cell whose ball holds `count` points (any count above `max_points` means
/// more) is split.
pub(crate) fn splits(count: usize, level: u8, p: &PlaceParams) -> bool {
    count > p.max_points && level < p.max_level
}

/// The points a node's sphere must hold (grown to them when fewer), of `n` in all.
pub(crate) fn wanted(p: &PlaceParams, n: usize) -> usize {
    p.min_points.min(n).max(1)
}

/// The radius of a grown sphere whose `k`-th nearest point lies at squared distance `kth`.
pub(crate) fn grown_radius(kth: f64, r0: f64) -> f64 {
    (kth.sqrt() * (1.0 + 4.0 * f64::EPSILON)).max(r0)
}

/// How many points lie in the closed ball (`dist2 <= r²`), counting stops once more than
/// `cap` are found (it then returns some count above `cap`); `buf` is scratch.
pub(crate) fn count_capped(
    tree: &Octree,
    c: &[f64; 3],
    r: f64,
    cap: usize,
    buf: &mut Vec<u32>,
) -> usize {
    collect_capped(tree, c, r, cap, buf);
    buf.len()
}

/// The roots of the placement over `domain`: the level-0 cells that meet it.
pub(crate) fn roots(domain: &Aabb) -> Vec<Cell> {
    let lo = [0, 1, 2].map(|a| domain.min[a].floor() as i64);
    let hi = [0, 1, 2].map(|a| domain.max[a].ceil() as i64);
    let mut out = Vec::new();
    for k in lo[2]..hi[2].max(lo[2] + 1) {
        for j in lo[1]..hi[1].max(lo[1] + 1) {
            for i in lo[0]..hi[0].max(lo[0] + 1) {
                let cell = Cell {
                    level: 0,
                    ijk: [i, j, k],
                };
                if overlaps(&cell.aabb(), domain) {
                    out.push(cell);
                }
            }
        }
    }
    out
}

fn classify(
    tree: &Octree,
    cell: Cell,
    p: &PlaceParams,
    (buf, d2): &mut (Vec<u32>, Vec<f64>),
) -> Decision {
    let c = cell.center();
    let r0 = ball_radius(&cell, p);
    // The points of the ball, up to one more than a leaf may hold: the split decision, and
    // a leaf's points without a second query.
    collect_capped(tree, &c, r0, p.max_points, buf);
    let count = buf.len();
    if splits(count, cell.level, p) {
        return Decision::Split;
    }
    let want = wanted(p, tree.len());
    let mut radius = r0;
    let mut grown = false;
    let mut ball = 0.0;
    if count < want {
        grown = true;
        let kth;
        (kth, ball) = kth_nearest_d2_balls(tree, &c, want, r0, buf, d2);
        radius = grown_radius(kth, r0);
    }
    let positions = if grown && radius <= ball {
        // The points of the grown sphere are those of the larger ball within it.
        let pts = tree.points();
        let r2 = radius * radius;
        let mut positions = Vec::with_capacity(want);
        positions.extend(buf.iter().copied().filter(|&i| {
            let q = &pts[i as usize];
            dist2(&[q.x, q.y, q.z], &c) <= r2
        }));
        positions
    } else if grown || count > p.max_points {
        let mut positions = Vec::with_capacity(count.max(p.min_points));
        collect(tree, &c, radius, &mut positions);
        positions
    } else {
        buf.clone()
    };
    Decision::Leaf(LeafSpec {
        center: c,
        radius,
        oversized: positions.len() > p.max_points,
        positions,
        level: cell.level,
        grown,
        interior: cell.interior(),
    })
}

/// Places the interpolation nodes over `domain` (unit-cube coordinates) for the points of
/// `tree`. Deterministic: the parallel classification of each level is collected in order.
///
/// With a `region`, only the part of the placement that can reach it ([`crate::subset`]): a
/// split cell's children that no descendant sphere of which can meet the region are not
/// made, and a leaf whose sphere misses it is left out (its cell is kept as an internal cell
/// without children). Every cell that is classified is classified as in the whole placement
/// (same tree, same queries), so the leaves kept are the whole placement's leaves whose
/// sphere meets the region (and a few more), in the same relative order.
pub(crate) fn place(
    tree: &Octree,
    domain: &Aabb,
    p: &PlaceParams,
    region: Option<&crate::subset::Region>,
) -> Placement {
    let mut frontier = roots(domain);
    let root_count = frontier.len();
    let mut cells: Vec<CellRec> = frontier
        .iter()
        .map(|c| CellRec {
            center: c.center(),
            kind: CellKind::Leaf(u32::MAX),
        })
        .collect();
    let mut ids: Vec<u32> = (0..root_count as u32).collect();
    let mut leaves = Vec::new();
    while !frontier.is_empty() {
        let decisions: Vec<Decision> = frontier
            .par_iter()
            .map_init(
                || (Vec::new(), Vec::new()),
                |buf, &c| classify(tree, c, p, buf),
            )
            .collect();
        let mut next = Vec::new();
        let mut next_ids = Vec::new();
        for ((cell, id), d) in frontier.iter().zip(&ids).zip(decisions) {
            match d {
                Decision::Leaf(spec)
                    if region.is_some_and(|r| {
                        !crate::subset::sphere_meets(r, &spec.center, spec.radius)
                    }) =>
                {
                    cells[*id as usize].kind = CellKind::Internal { first: 0, count: 0 };
                }
                Decision::Leaf(spec) => {
                    cells[*id as usize].kind = CellKind::Leaf(leaves.len() as u32);
                    leaves.push(spec);
                }
                Decision::Split => {
                    let first = cells.len() as u32;
                    for slot in 0..8i64 {
                        let child = cell.child(slot);
                        let reaches = || {
                            region.is_none_or(|r| {
                                crate::subset::subtree_may_reach(
                                    r,
                                    cell.side(),
                                    p.alpha,
                                    &child.center(),
                                    child.side(),
                                )
                            })
                        };
                        if overlaps(&child.aabb(), domain) && reaches() {
                            next_ids.push(cells.len() as u32);
                            cells.push(CellRec {
                                center: child.center(),
                                kind: CellKind::Leaf(u32::MAX),
                            });
                            next.push(child);
                        }
                    }
                    let count = cells.len() as u32 - first;
                    cells[*id as usize].kind = CellKind::Internal { first, count };
                }
            }
        }
        frontier = next;
        ids = next_ids;
    }
    // The arrays live through the fits: no doubling slack (at 10 M points it was half of
    // the leaves' 268 MB).
    cells.shrink_to_fit();
    leaves.shrink_to_fit();
    Placement {
        cells,
        root_count,
        leaves,
    }
}
