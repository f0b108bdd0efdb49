//! The partition-of-unity blend over the flat hierarchy of interpolation nodes, in any
//! dimension: what [`MpuField`](crate::MpuField) (space) and
//! [`MpuField2`](crate::plane::MpuField2) (the plane) share of their evaluation.
//!
//! A field lays its nodes out as a depth-first array of [`HNode`]s (each with the squared
//! reach of its subtree and the index past it, so a walk prunes whole subtrees) over the
//! [`Leaf`]s that carry the local interpolants. What differs per dimension is how a point finds
//! its candidate nodes (each field's locator) and how a local interpolant is summed (the 3D
//! SIMD kernels, the plane's blocks): the two required methods of [`Blend`].

use crate::bspline::weight;
use crate::placement::dist2;
use isoscatter_core::{Aabb, Point, Vector};

/// The `leaf` of an internal [`HNode`].
pub(crate) const NO_LEAF: u32 = u32::MAX;

/// A node of the flat evaluation hierarchy (depth-first order).
#[derive(Clone, Copy, Debug)]
pub(crate) struct HNode<const D: usize> {
    pub center: [f64; D],
    /// Squared reach: the node's ball (leaf) or a bound on its descendants' balls.
    pub r2: f64,
    /// Index of the next node outside this node's subtree.
    pub skip: u32,
    pub leaf: u32,
}

/// One interpolation node's local interpolant.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Leaf<const D: usize> {
    pub center: [f64; D],
    /// `radius²`, the membership bound (`|x - center|² < r2`, the open ball).
    pub r2: f64,
    pub radius: f64,
    pub c2: f64,
    /// The local interpolant's constant at `center`.
    pub offset: f64,
    /// The gradient of its linear term `slope·(x - center)` (zero without one).
    pub slope: [f64; D],
    /// Points `start..end` of the field's point arrays.
    pub start: u32,
    pub end: u32,
    pub shepard: bool,
}

impl<const D: usize> Leaf<D> {
    /// The linear term of the node's interpolant at `x`, `slope·(x - center)`.
    #[inline]
    pub fn linear(&self, x: &[f64; D]) -> f64 {
        let mut s = self.slope[0] * (x[0] - self.center[0]);
        for a in 1..D {
            s += self.slope[a] * (x[a] - self.center[a]);
        }
        s
    }
}

/// `x - c` as a vector.
#[inline]
fn offset<const D: usize>(x: &[f64; D], c: &[f64; D]) -> Vector<D> {
    Vector::<D>::from_fn(|a, _| x[a] - c[a])
}

/// Calls `f(leaf, x - c, |x - c|²)` for every node of `hier` whose open ball holds `x`, in the
/// hierarchy's depth-first order, pruning every subtree whose reach misses `x`.
#[inline]
pub(crate) fn walk<const D: usize>(
    hier: &[HNode<D>],
    leaves: &[Leaf<D>],
    x: &[f64; D],
    mut f: impl FnMut(&Leaf<D>, &Vector<D>, f64),
) {
    let mut i = 0usize;
    while i < hier.len() {
        let node = &hier[i];
        let d2 = dist2(x, &node.center);
        if d2 < node.r2 {
            if node.leaf != NO_LEAF {
                f(&leaves[node.leaf as usize], &offset(x, &node.center), d2);
            }
            i += 1;
        } else {
            i = node.skip as usize;
        }
    }
}

/// Calls `f(leaf, x - c, |x - c|²)` for the nodes among `candidates` (leaf indices) whose open
/// ball holds `x`, in the candidates' order.
#[inline]
pub(crate) fn for_each_candidate<const D: usize>(
    leaves: &[Leaf<D>],
    candidates: &[u32],
    x: &[f64; D],
    mut f: impl FnMut(&Leaf<D>, &Vector<D>, f64),
) {
    for &l in candidates {
        let leaf = &leaves[l as usize];
        let d2 = dist2(x, &leaf.center);
        if d2 < leaf.r2 {
            f(leaf, &offset(x, &leaf.center), d2);
        }
    }
}

/// The squared distance from `c` to the closed box `[lo, hi]`.
#[inline]
pub(crate) fn box_d2<const D: usize>(lo: &[f64; D], hi: &[f64; D], c: &[f64; D]) -> f64 {
    (0..D)
        .map(|a| {
            let d = (lo[a] - c[a]).max(0.0).max(c[a] - hi[a]);
            d * d
        })
        .sum::<f64>()
}

/// Appends, in increasing order, the nodes of `hier` whose ball meets the closed box
/// `[lo, hi]` (with a relative slack of 1e-9 on the squared radius: a superset), for the
/// locators' lists.
pub(crate) fn nodes_meeting<const D: usize>(
    hier: &[HNode<D>],
    lo: &[f64; D],
    hi: &[f64; D],
    out: &mut Vec<u32>,
) {
    let mut i = 0usize;
    while i < hier.len() {
        let node = &hier[i];
        if box_d2(lo, hi, &node.center) <= node.r2 * (1.0 + 1e-9) {
            if node.leaf != NO_LEAF {
                out.push(node.leaf);
            }
            i += 1;
        } else {
            i = node.skip as usize;
        }
    }
}

/// The blended field `F(x) = Σ w_i(x) H_i(x) / Σ w_i(x)` of a node hierarchy, with its exact
/// gradient (quotient rule), and its first-order extension beyond the covered box.
pub(crate) trait Blend<const D: usize> {
    /// The hierarchy and its leaves.
    fn nodes(&self) -> (&[HNode<D>], &[Leaf<D>]);
    /// The box the nodes cover.
    fn covered(&self) -> &Aabb<D>;
    /// Calls `f(leaf, x - c, |x - c|²)` for every node whose open ball holds `x`, in a fixed
    /// order whichever path finds them (the locator's lists, or [`walk`]).
    fn for_each_node(&self, x: &[f64; D], f: impl FnMut(&Leaf<D>, &Vector<D>, f64));
    /// The local interpolant of `leaf` at `x` and its gradient.
    fn local(&self, leaf: &Leaf<D>, x: &[f64; D]) -> (f64, Vector<D>);
    /// The local interpolant's value alone.
    fn local_value(&self, leaf: &Leaf<D>, x: &[f64; D]) -> f64;

    /// The blended value alone, or `None` where no node's ball holds `x`.
    #[inline]
    fn blend_value(&self, x: &[f64; D]) -> Option<f64> {
        let (mut sw, mut swh) = (0.0, 0.0);
        self.for_each_node(x, |leaf, d, d2| {
            let (w, _) = weight(d, d2, leaf.radius);
            if w > 0.0 {
                sw += w;
                swh += w * self.local_value(leaf, x);
            }
        });
        (sw > 0.0).then(|| swh / sw)
    }

    /// The blend at `x`, or `None` where no node's ball holds `x`.
    #[inline]
    fn blend(&self, x: &[f64; D]) -> Option<(f64, Vector<D>)> {
        let (mut sw, mut swh) = (0.0, 0.0);
        let (mut sgw, mut sg) = (Vector::<D>::zeros(), Vector::<D>::zeros());
        self.for_each_node(x, |leaf, d, d2| {
            let (w, gw) = weight(d, d2, leaf.radius);
            if w > 0.0 {
                let (h, gh) = self.local(leaf, x);
                sw += w;
                swh += w * h;
                sgw += gw;
                sg += gw * h + gh * w;
            }
        });
        if sw > 0.0 {
            let v = swh / sw;
            Some((v, (sg - sgw * v) / sw))
        } else {
            None
        }
    }

    /// The local interpolant of the node whose ball is nearest to `x` (for points that no ball
    /// reaches: never in the covered box when `alpha > 1/2`; here so that the field answers
    /// regardless).
    fn nearest_node(&self, x: &[f64; D]) -> (f64, Vector<D>) {
        let (hier, leaves) = self.nodes();
        let mut best = (f64::INFINITY, 0usize);
        for node in hier {
            if node.leaf != NO_LEAF {
                let leaf = &leaves[node.leaf as usize];
                let gap = dist2(x, &node.center).sqrt() - leaf.radius;
                if gap < best.0 {
                    best = (gap, node.leaf as usize);
                }
            }
        }
        self.local(&leaves[best.1], x)
    }

    /// The blend, or the nearest node where no ball reaches.
    fn inside(&self, x: &[f64; D]) -> (f64, Vector<D>) {
        self.blend(x).unwrap_or_else(|| self.nearest_node(x))
    }

    /// `F` and `∇F` at `p`: the blend in the covered box, beyond it the first-order extension
    /// from the nearest point `q` of the box, `F(q) + ∇F(q)·(p - q)` with gradient `∇F(q)`.
    fn field_value_and_gradient(&self, p: &Point<D>) -> (f64, Vector<D>) {
        let x: [f64; D] = p.coords.into();
        let b = self.covered();
        if b.contains(p) {
            return self.inside(&x);
        }
        let q: [f64; D] = std::array::from_fn(|a| p[a].clamp(b.min[a], b.max[a]));
        let (v, g) = self.inside(&q);
        (v + g.dot(&offset(&x, &q)), g)
    }

    /// `F` alone at `p` (the value path of the blend in the covered box).
    fn field_value(&self, p: &Point<D>) -> f64 {
        if self.covered().contains(p) {
            let x: [f64; D] = p.coords.into();
            return self
                .blend_value(&x)
                .unwrap_or_else(|| self.nearest_node(&x).0);
        }
        self.field_value_and_gradient(p).0
    }
}
