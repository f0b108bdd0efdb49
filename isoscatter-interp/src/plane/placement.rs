//! Placement of the interpolation nodes in the plane: the quadtree of cells of
//! [`MpuField2`](super::MpuField2), the 2D twin of the octree placement (MPU implicits, Ohtake
//! et al. 2003; the paper's §5 and Figure 3).
//!
//! Cells are squares of the quadtree lattice: level `l`, side `2^-l`, integer coordinates `ij`
//! (outside the unit square too, so that the nodes cover a domain box larger than the data).
//! A cell's disc of influence is centred at the cell centre with radius `alpha × diagonal`. A
//! cell whose disc holds more than `N` data points is subdivided into its 4 children (those
//! that meet the domain box); otherwise it is an interpolation node. A node whose disc holds
//! fewer than `N_min` points grows its radius to the distance of its `N_min`-th nearest data
//! point (the limit of MPU's stepwise growth). The same radius fits and blends, and every data
//! point of the closed disc is fitted, so the blend interpolates.
//!
//! # Disc queries without a spatial index
//! The cells are visited depth first (children in parallel), each carrying a chain of
//! *scopes*: the point lists of its ancestors' discs, each complete for its disc (the root
//! scope is every point, complete for the whole plane). For `alpha >= 1/2` a child's disc lies
//! inside its parent's, so a child filters the parent's list: about `4 × 3.5 n` distance tests
//! per level for `n` uniform points. A query whose disc is not inside the nearest scope (a
//! grown disc, or a small `alpha`) walks up the chain to the first scope that contains it
//! (exact: the `k`-th nearest point among a scope's list is the true one when the disc of
//! that radius lies inside the scope).

use crate::placement::{dist2, overlaps, Cell};
use isoscatter_core::plane::Aabb2;
use rayon::prelude::*;

/// An interpolation node: its disc and the indices of the data points in it.
#[derive(Clone, Debug)]
pub(crate) struct LeafSpec {
    pub center: [f64; 2],
    pub radius: f64,
    pub positions: Vec<u32>,
    pub level: u8,
    pub grown: bool,
    pub oversized: bool,
    /// The cell lies inside the unit square; the others cover the margin of the domain.
    pub interior: bool,
}

/// The placement tree: internal cells (centre, children in the quadrant order) and nodes.
#[derive(Clone, Debug)]
pub(crate) enum Tree {
    Internal {
        center: [f64; 2],
        children: Vec<Tree>,
    },
    Leaf(LeafSpec),
}

impl Tree {
    /// The cell's centre.
    pub fn center(&self) -> [f64; 2] {
        match self {
            Tree::Internal { center, .. } => *center,
            Tree::Leaf(l) => l.center,
        }
    }

    /// Appends the leaves in depth-first order.
    pub fn leaves<'a>(&'a self, out: &mut Vec<&'a LeafSpec>) {
        match self {
            Tree::Leaf(l) => out.push(l),
            Tree::Internal { children, .. } => {
                for c in children {
                    c.leaves(out);
                }
            }
        }
    }
}

/// The parameters of [`place`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct PlaceParams {
    pub alpha: f64,
    pub max_points: usize,
    pub min_points: usize,
    pub max_level: u8,
}

/// A point list complete for a disc (every point `p` with `dist2(p, center) <= r²` is in
/// it), and the scope it was filtered from.
struct Scope<'a> {
    list: &'a [u32],
    center: [f64; 2],
    /// The disc's radius; infinite for the root scope (every point).
    radius: f64,
    parent: Option<&'a Scope<'a>>,
}

impl Scope<'_> {
    /// Whether the closed disc `(c, r)` lies inside this scope's disc, with a margin for
    /// rounding (a point at the query's boundary is certainly inside the scope's).
    fn contains(&self, c: &[f64; 2], r: f64) -> bool {
        self.radius == f64::INFINITY
            || (dist2(c, &self.center).sqrt() + r) * (1.0 + 1e-12) <= self.radius
    }

    /// The nearest scope of the chain that contains the disc `(c, r)`.
    fn containing(&self, c: &[f64; 2], r: f64) -> &Scope<'_> {
        let mut s = self;
        while !s.contains(c, r) {
            // The root scope contains every disc, so the chain never runs out.
            s = s.parent.expect("the root scope contains every disc");
        }
        s
    }
}

struct Ctx<'a> {
    pts: &'a [[f64; 2]],
    domain: Aabb2,
    p: PlaceParams,
}

impl Ctx<'_> {
    /// The indices of the points with `dist2(p, c) <= r²`, in the scope's order.
    fn collect(&self, scope: &Scope<'_>, c: &[f64; 2], r: f64) -> Vec<u32> {
        let s = scope.containing(c, r);
        let r2 = r * r;
        s.list
            .iter()
            .copied()
            .filter(|&i| dist2(&self.pts[i as usize], c) <= r2)
            .collect()
    }

    /// The squared distance from `c` to its `k`-th nearest point (`1 <= k <= n`).
    fn kth_nearest_d2(&self, scope: &Scope<'_>, c: &[f64; 2], k: usize) -> f64 {
        let mut s = scope;
        let mut d2: Vec<f64> = Vec::new();
        loop {
            if s.list.len() >= k {
                d2.clear();
                d2.extend(s.list.iter().map(|&i| dist2(&self.pts[i as usize], c)));
                let (_, kth, _) = d2.select_nth_unstable_by(k - 1, f64::total_cmp);
                let kth = *kth;
                if s.contains(c, kth.sqrt()) {
                    return kth;
                }
            }
            match s.parent {
                Some(p) => s = p,
                None => return d2.iter().copied().fold(0.0, f64::max),
            }
        }
    }

    fn node(&self, cell: Cell<2>, scope: &Scope<'_>) -> Tree {
        let c = cell.center();
        let r0 = self.p.alpha * cell.side() * std::f64::consts::SQRT_2;
        let positions = self.collect(scope, &c, r0);
        if positions.len() > self.p.max_points && cell.level < self.p.max_level {
            let inner = Scope {
                list: &positions,
                center: c,
                radius: r0,
                parent: Some(scope),
            };
            let children: Vec<Cell<2>> = (0..4i64)
                .map(|slot| cell.child(slot))
                .filter(|ch| overlaps(&ch.aabb(), &self.domain))
                .collect();
            let children = children
                .par_iter()
                .map(|&ch| self.node(ch, &inner))
                .collect();
            return Tree::Internal {
                center: c,
                children,
            };
        }
        let want = self.p.min_points.min(self.pts.len()).max(1);
        let (radius, positions, grown) = if positions.len() < want {
            let kth = self.kth_nearest_d2(scope, &c, want);
            let radius = (kth.sqrt() * (1.0 + 4.0 * f64::EPSILON)).max(r0);
            (radius, self.collect(scope, &c, radius), true)
        } else {
            (r0, positions, false)
        };
        Tree::Leaf(LeafSpec {
            center: c,
            radius,
            oversized: positions.len() > self.p.max_points,
            positions,
            level: cell.level,
            grown,
            interior: cell.interior(),
        })
    }
}

/// Places the interpolation nodes over `domain` (unit-square coordinates) for the points
/// `pts`: one tree per level-0 cell meeting the domain, in row order. Deterministic whatever
/// the thread count (children are collected in order).
pub(crate) fn place(pts: &[[f64; 2]], domain: &Aabb2, p: &PlaceParams) -> Vec<Tree> {
    let lo = [0, 1].map(|a| domain.min[a].floor() as i64);
    let hi = [0, 1].map(|a| domain.max[a].ceil() as i64);
    let mut roots = Vec::new();
    for j in lo[1]..hi[1].max(lo[1] + 1) {
        for i in lo[0]..hi[0].max(lo[0] + 1) {
            let cell = Cell {
                level: 0,
                ijk: [i, j],
            };
            if overlaps(&cell.aabb(), domain) {
                roots.push(cell);
            }
        }
    }
    let all: Vec<u32> = (0..pts.len() as u32).collect();
    let root = Scope {
        list: &all,
        center: [0.0; 2],
        radius: f64::INFINITY,
        parent: None,
    };
    let ctx = Ctx {
        pts,
        domain: *domain,
        p: *p,
    };
    roots.par_iter().map(|&c| ctx.node(c, &root)).collect()
}
