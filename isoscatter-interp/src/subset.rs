//! [`Region`]: the part of an [`MpuField`](crate::MpuField) one process of a partitioned run
//! builds, and why that part evaluates, bit for bit, as the whole field does inside it.
//!
//! # The claim
//! Let `W` be the whole field of a data set and `S` the field built by
//! [`MpuField::from_octree_in_region`](crate::MpuField::from_octree_in_region) from the same
//! octree, values, parameters and options (and the whole field's kernel:
//! [`MpuField::set_kernel`](crate::MpuField::set_kernel)) for a region `R` (a union of closed
//! boxes, each meeting `W`'s domain box on every axis). Then for every `x` in `R`, `S(x)` and
//! `W(x)` have the same bits, value and gradient.
//!
//! # Why
//! 1. *Every cell `S` classifies is classified as in `W`.* The placement
//!    ([`crate::placement`]) decides a cell from sphere queries on the octree of **all** the
//!    points (the octree is replicated; only the placement below it is partitioned): the same
//!    queries give the same points in the same order, so the same decision, centre, radius
//!    and point list. The cells `S` classifies are the roots and children of split cells, as
//!    in `W`; `S` only leaves some out.
//! 2. *No node left out reaches `R`.* A leaf is left out only when its sphere misses `R`
//!    ([`sphere_meets`], with a margin). A child `C` of a split cell `P` is not made when no
//!    node of its subtree can have a sphere meeting `R` ([`subtree_may_reach`]): a node `D`
//!    of `C`'s subtree has its centre `d` in `C`'s cube (within `C`'s half-diagonal of `C`'s
//!    centre) and its radius is either the unexpanded `α √3 side(D) ≤ α √3 side(C)`, or,
//!    when grown, the distance `k(d)` to its `N_min`-th nearest point (times `1 + 4ε`). That
//!    distance is 1-Lipschitz in `d`, and `P` was split because its ball of radius
//!    `r0(P) = α √3 side(P)` holds more than `N ≥ N_min` points, so `k(c_P) ≤ r0(P)` and
//!    `k(d) ≤ r0(P) + |d - c_P| ≤ r0(P) + half-diagonal(P)`. So every sphere of `C`'s
//!    subtree lies within `half-diagonal(C) + r0(P) + half-diagonal(P)` of `C`'s centre.
//! 3. *So `S`'s nodes are `W`'s nodes that reach `R` (and a few more), in `W`'s order.* The
//!    hierarchy is laid out depth-first over the same children in the same order; leaving
//!    subtrees out keeps the relative order of the rest. The local fits take the same points
//!    in the same order (their coordinates and values: the fits do not see indices), so
//!    they have the same coefficients.
//! 4. *The blend at `x ∈ R` sums the same terms in the same order.* It sums over the nodes
//!    whose open ball holds `x`, in the hierarchy's order; by 2 they are all in `S`. The
//!    locator finds them from the leaf cell holding `x` (that cell's sphere holds `x`, so it
//!    is in `S`), or, where `S` has no such cell, the pruned walk finds them; both list the
//!    nodes of a box in increasing order. Outside the domain box the field extends from the
//!    nearest point of the box, which lies in the same box of `R` when that box meets the
//!    domain box on every axis (per axis, clamping into an interval that meets the box's
//!    interval stays in it).
//! 5. The kernel is chosen from the smallest `c²` of the nodes: a part's may be larger than
//!    the whole field's, so the caller gives the whole field's (the minimum over the parts,
//!    which cover every node when their regions cover the domain box).
//!
//! Tested: the value and gradient bits of `S` and `W` at random points of random slabs and
//! staircases (`tests` below, with proptest); the node counts of parts that partition space
//! by slabs and by a staircase.

use isoscatter_core::{Aabb, Point3};

/// The relative margin of the tests below (a superset is harmless: the blend tests each
/// node it finds).
const MARGIN: f64 = 1e-6;

/// The part of the field to build, and the part of it this process counts as its own: each
/// a union of boxes (a rank's stencil range is a staircase of at most five boxes of windows).
#[derive(Clone, Debug, PartialEq)]
pub struct Region {
    /// Closed boxes (unit-cube coordinates; infinite bounds allowed) in whose union the part
    /// must evaluate as the whole field does. Each must meet the field's domain box on every
    /// axis (the claim's point 4). None: the part is empty.
    pub reach: Vec<Aabb>,
    /// Half-open boxes `[min, max)` of node centres this part counts in
    /// [`MpuField::owned`](crate::MpuField::owned) (infinite bounds allowed): parts whose
    /// own boxes together partition space count every node once. The own boxes must lie in
    /// the union of `reach` (a node centred in them is then built).
    pub own: Vec<Aabb>,
}

impl Region {
    /// The slab `lo ≤ z ≤ hi` over all `x` and `y`, owning the node centres of
    /// `own[0] ≤ z < own[1]`.
    pub fn slab(lo: f64, hi: f64, own: [f64; 2]) -> Self {
        let inf = f64::INFINITY;
        let z = |a: f64, b: f64| Aabb::new(Point3::new(-inf, -inf, a), Point3::new(inf, inf, b));
        Self {
            reach: vec![z(lo, hi)],
            own: vec![z(own[0], own[1])],
        }
    }

    /// Whether the node centre `c` is this part's own.
    pub fn owns(&self, c: &[f64; 3]) -> bool {
        self.own
            .iter()
            .any(|b| (0..3).all(|a| b.min[a] <= c[a] && c[a] < b.max[a]))
    }

    /// Whether `p` lies in the union of [`reach`](Self::reach) (closed boxes).
    #[inline]
    pub fn contains(&self, p: &Point3) -> bool {
        self.reach.iter().any(|b| b.contains(p))
    }

    /// Whether a part for this region holds the node of centre `center` and radius `radius`
    /// (its sphere may meet the reach): the placement's own test, so that another part can
    /// tell which of its nodes this one holds.
    pub fn holds_node(&self, center: &[f64; 3], radius: f64) -> bool {
        sphere_meets(self, center, radius)
    }

    /// Whether every box of [`reach`](Self::reach) meets `domain` on every axis (closed
    /// intervals), the condition under which a part evaluates as the whole field does.
    pub fn meets_on_every_axis(&self, domain: &Aabb) -> bool {
        self.reach
            .iter()
            .all(|b| (0..3).all(|a| b.min[a] <= domain.max[a] && domain.min[a] <= b.max[a]))
    }

    /// The squared distance from `p` to the union of [`reach`](Self::reach) (`+∞` when it is
    /// empty).
    fn distance_squared(&self, p: &Point3) -> f64 {
        self.reach
            .iter()
            .map(|b| b.distance_squared(p))
            .fold(f64::INFINITY, f64::min)
    }
}

/// Whether a node's open sphere (`center`, `radius`) may meet the region's reach (with a
/// margin).
pub(crate) fn sphere_meets(r: &Region, center: &[f64; 3], radius: f64) -> bool {
    let d2 = r.distance_squared(&Point3::from(*center));
    d2 <= radius * radius * (1.0 + MARGIN)
}

/// Whether some node of the subtree of the child (centre `cc`, side `sc`) of a split cell of
/// side `sp` may have a sphere meeting `r`: the bound of the module's point 2.
pub(crate) fn subtree_may_reach(r: &Region, sp: f64, alpha: f64, cc: &[f64; 3], sc: f64) -> bool {
    let half_diag = |s: f64| 0.5 * 3f64.sqrt() * s;
    let r0_parent = alpha * sp * 3f64.sqrt();
    let reach = (half_diag(sc) + r0_parent + half_diag(sp)) * (1.0 + MARGIN);
    r.distance_squared(&Point3::from(*cc)) <= reach * reach
}

/// The counts of a part's own nodes ([`Region::own`]): summed over parts whose own boxes
/// partition space (and whose regions cover the domain box), the whole field's
/// [`MpuStats`](crate::MpuStats) counts of the same names.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct OwnedCounts {
    /// Interpolation nodes (`local_count`).
    pub local: usize,
    /// Nodes that fell back to Shepard's method (`fallbacks`).
    pub fallbacks: usize,
    /// Solves rescued (`solved_rescued`).
    pub rescued: usize,
    /// Fits that needed the Hardy retry (`retried`).
    pub retried: usize,
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{MpuField, MpuOptions};
    use isoscatter_core::datasets::{clustered_cube, Rng};
    use isoscatter_core::{Octree, Params, ScalarField, QUERY_LEAF_SIZE};
    use proptest::prelude::*;

    const INF: f64 = f64::INFINITY;

    fn slab(lo: f64, hi: f64, own: [f64; 2]) -> Region {
        Region::slab(lo, hi, own)
    }

    fn boxed(min: [f64; 3], max: [f64; 3]) -> Aabb {
        Aabb::new(Point3::from(min), Point3::from(max))
    }

    /// Two parts cut by a staircase at `z = a`, `z = b` and `y = c` (a rank's range ending
    /// inside a layer of windows): the lower part owns `z < a` and the part of `a ≤ z < b`
    /// with `y < c`; each reaches `margin` beyond what it owns.
    fn staircase(a: f64, b: f64, c: f64, margin: f64) -> [Region; 2] {
        let m = margin;
        [
            Region {
                reach: vec![
                    boxed([-INF, -INF, -INF], [INF, INF, a + m]),
                    boxed([-INF, -INF, a - m], [INF, c + m, b + m]),
                ],
                own: vec![
                    boxed([-INF, -INF, -INF], [INF, INF, a]),
                    boxed([-INF, -INF, a], [INF, c, b]),
                ],
            },
            Region {
                reach: vec![
                    boxed([-INF, c - m, a - m], [INF, INF, b + m]),
                    boxed([-INF, -INF, b - m], [INF, INF, INF]),
                ],
                own: vec![
                    boxed([-INF, c, a], [INF, INF, b]),
                    boxed([-INF, -INF, b], [INF, INF, INF]),
                ],
            },
        ]
    }

    struct Fixture {
        tree: Octree,
        vals: Vec<f64>,
        whole: MpuField,
    }

    fn fixture() -> &'static Fixture {
        static F: std::sync::OnceLock<Fixture> = std::sync::OnceLock::new();
        F.get_or_init(|| {
            // clustered: nodes of many levels, grown nodes in the sparse parts
            let pts = clustered_cube(6_000, 5);
            let vals: Vec<f64> = pts
                .iter()
                .map(|p| (3.0 * p.x).sin() + p.y * p.z - 0.4 * p.z)
                .collect();
            let tree = Octree::with_leaf_size(&pts, QUERY_LEAF_SIZE);
            let whole =
                MpuField::from_octree(&tree, &vals, &Params::default(), &MpuOptions::default())
                    .unwrap();
            Fixture { tree, vals, whole }
        })
    }

    fn part(r: &Region) -> MpuField {
        let f = fixture();
        let o = MpuOptions::default();
        let mut s =
            MpuField::from_octree_in_region(&f.tree, &f.vals, &Params::default(), &o, None, r)
                .unwrap();
        s.set_kernel(o.kernel, f.whole.smallest_c2());
        s
    }

    fn same_bits(s: &MpuField, w: &MpuField, p: &Point3) {
        let (a, ga) = s.value_and_gradient(p);
        let (b, gb) = w.value_and_gradient(p);
        assert_eq!(a.to_bits(), b.to_bits(), "value at {p:?}");
        for k in 0..3 {
            assert_eq!(ga[k].to_bits(), gb[k].to_bits(), "gradient at {p:?}");
        }
        assert_eq!(
            s.value(p).to_bits(),
            w.value(p).to_bits(),
            "value() at {p:?}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(12))]
        /// A part evaluates as the whole field, bit for bit, at random points of its region
        /// (and on its faces), and holds fewer nodes when the region is thin.
        #[test]
        fn a_part_evaluates_as_the_whole_field_in_its_region(
            lo in -0.1f64..0.9, width in 0.02f64..0.6, seed in 0u64..1000,
        ) {
            let f = fixture();
            let hi = lo + width;
            let d = *f.whole.domain();
            // The claim's condition for points beyond the domain box: the region meets the
            // box on every axis (a slab below the box extends from points outside it).
            prop_assume!(hi >= d.min.z && lo <= d.max.z);
            let s = part(&slab(lo, hi, [lo, hi]));
            prop_assert!(s.stats().local_count <= f.whole.stats().local_count);
            if width < 0.2 {
                prop_assert!(s.stats().local_count < f.whole.stats().local_count);
                prop_assert!(s.memory().points < f.whole.memory().points);
            }
            let mut r = Rng::new(seed);
            for k in 0..400 {
                let z = match k % 8 { 0 => lo, 1 => hi, _ => r.range(lo, hi) };
                // points beyond the domain box too: the extension from the box
                let p = Point3::new(
                    r.range(d.min.x - 0.1, d.max.x + 0.1),
                    r.range(d.min.y - 0.1, d.max.y + 0.1),
                    z,
                );
                same_bits(&s, &f.whole, &p);
            }
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(8))]
        /// A part cut by a staircase evaluates as the whole field at random points of each of
        /// its boxes, and holds no more nodes than the slab over the same `z` extent.
        #[test]
        fn a_staircase_part_evaluates_as_the_whole_field(
            a in 0.2f64..0.6, h in 0.05f64..0.2, c in 0.2f64..0.8, seed in 0u64..1000,
        ) {
            let f = fixture();
            let d = *f.whole.domain();
            let b = a + h;
            let m = 0.02;
            for (k, r) in staircase(a, b, c, m).into_iter().enumerate() {
                let s = part(&r);
                let (lo, hi) = if k == 0 { (-INF, b + m) } else { (a - m, INF) };
                let wide = part(&slab(lo, hi, [lo, hi]));
                prop_assert!(s.stats().local_count <= wide.stats().local_count);
                let mut rng = Rng::new(seed + k as u64);
                for bx in &r.reach {
                    let lo = bx.min.coords.zip_map(&d.min.coords, |b, d| b.max(d - 0.1));
                    let hi = bx.max.coords.zip_map(&d.max.coords, |b, d| b.min(d + 0.1));
                    for j in 0..150 {
                        let mut p = Point3::new(
                            rng.range(lo.x, hi.x),
                            rng.range(lo.y, hi.y),
                            rng.range(lo.z, hi.z),
                        );
                        // on the box's faces too
                        match j % 6 {
                            0 => p.y = lo.y,
                            1 => p.y = hi.y,
                            2 => p.z = lo.z,
                            3 => p.z = hi.z,
                            _ => {}
                        }
                        prop_assert!(r.contains(&p));
                        same_bits(&s, &f.whole, &p);
                    }
                }
            }
        }
    }

    /// Parts that fit only the nodes they own and take the others' fits from the parts that
    /// own them evaluate as the whole field, bit for bit, and none is left pending; a stream
    /// of fits cut short, or one too long, is refused.
    #[test]
    fn parts_sharing_their_fits_evaluate_as_the_whole_field() {
        let f = fixture();
        let o = MpuOptions::default();
        let regions = staircase(0.35, 0.5, 0.6, 0.03);
        let mut parts: Vec<MpuField> = regions
            .iter()
            .map(|r| {
                let own = |c: &[f64; 3]| r.owns(c);
                MpuField::from_octree_in_region_sharing(
                    &f.tree,
                    &f.vals,
                    &Params::default(),
                    &o,
                    None,
                    r,
                    &own,
                )
                .unwrap()
            })
            .collect();
        for (p, r) in parts.iter().zip(&regions) {
            assert!(p.pending_fits() > 0);
            assert_eq!(p.owned(), part(r).owned());
        }
        // what part k sends part q: the nodes k owns that q holds
        let send = |k: usize, q: usize| {
            parts[k].export_fits(|c, rad| regions[k].owns(c) && regions[q].holds_node(c, rad))
        };
        let (to1, to0) = (send(0, 1), send(1, 0));
        let regions = &regions;
        let from = |q: usize| move |c: &[f64; 3], _: f64| regions[q].owns(c);
        // refused: short, long
        let mut spoiled = to0.clone();
        spoiled.pop();
        assert!(parts[0].import_fits(from(1), &spoiled).is_err());
        let mut p0 = MpuField::from_octree_in_region_sharing(
            &f.tree,
            &f.vals,
            &Params::default(),
            &o,
            None,
            &regions[0],
            &|c: &[f64; 3]| regions[0].owns(c),
        )
        .unwrap();
        let mut long = to0.clone();
        long.push(0);
        assert!(p0.import_fits(from(1), &long).is_err());
        assert_eq!(
            p0.pending_fits(),
            parts[0].pending_fits(),
            "a refused stream changes nothing"
        );
        let n = p0.import_fits(from(1), &to0).unwrap();
        assert!(n > 0);
        parts[0] = p0;
        parts[1].import_fits(from(0), &to1).unwrap();
        let d = *f.whole.domain();
        let mut rng = Rng::new(7);
        for (p, r) in parts.iter_mut().zip(regions) {
            assert_eq!(p.pending_fits(), 0);
            p.set_kernel(o.kernel, f.whole.smallest_c2());
            for bx in &r.reach {
                let lo = bx.min.coords.zip_map(&d.min.coords, |b, d| b.max(d - 0.1));
                let hi = bx.max.coords.zip_map(&d.max.coords, |b, d| b.min(d + 0.1));
                for _ in 0..300 {
                    let x = Point3::new(
                        rng.range(lo.x, hi.x),
                        rng.range(lo.y, hi.y),
                        rng.range(lo.z, hi.z),
                    );
                    same_bits(p, &f.whole, &x);
                }
            }
        }
    }

    /// An octree given to the build (which frees it as it goes) builds the field a lent one
    /// builds, bit for bit: the whole field, a part and a part that shares its fits.
    #[test]
    fn a_given_octree_builds_the_field_a_lent_one_builds() {
        let f = fixture();
        let o = MpuOptions::default();
        let p = Params::default();
        let given = MpuField::from_octree(f.tree.clone(), &f.vals, &p, &o).unwrap();
        assert_eq!(given.memory(), f.whole.memory());
        assert_eq!(given.stats().local_count, f.whole.stats().local_count);
        let regions = staircase(0.35, 0.5, 0.6, 0.03);
        let r = &regions[1];
        let own = |c: &[f64; 3]| r.owns(c);
        let lent_part = part(r);
        let mut given_part =
            MpuField::from_octree_in_region(f.tree.clone(), &f.vals, &p, &o, None, r).unwrap();
        given_part.set_kernel(o.kernel, f.whole.smallest_c2());
        let lent_sharing =
            MpuField::from_octree_in_region_sharing(&f.tree, &f.vals, &p, &o, None, r, &own)
                .unwrap();
        let given_sharing =
            MpuField::from_octree_in_region_sharing(f.tree.clone(), &f.vals, &p, &o, None, r, &own)
                .unwrap();
        assert_eq!(given_part.memory(), lent_part.memory());
        assert_eq!(
            given_sharing.export_fits(|c, _| r.owns(c)),
            lent_sharing.export_fits(|c, _| r.owns(c))
        );
        let d = *f.whole.domain();
        let mut rng = Rng::new(11);
        for _ in 0..400 {
            let x = Point3::new(
                rng.range(d.min.x, d.max.x),
                rng.range(d.min.y, d.max.y),
                rng.range(d.min.z, d.max.z),
            );
            same_bits(&given, &f.whole, &x);
            if r.contains(&x) {
                same_bits(&given_part, &lent_part, &x);
            }
        }
    }

    /// A region whose reach misses the domain box on an axis is refused (its part would
    /// extend the field from points outside the region); touching the box is enough.
    #[test]
    fn a_region_beyond_the_domain_box_is_refused() {
        let f = fixture();
        let d = *f.whole.domain();
        let o = MpuOptions::default();
        let build = |r: &Region| {
            MpuField::from_octree_in_region(&f.tree, &f.vals, &Params::default(), &o, None, r)
        };
        let beyond = slab(d.max.z + 0.01, d.max.z + 0.2, [d.max.z, d.max.z + 0.2]);
        assert_eq!(build(&beyond).err(), Some(crate::InterpError::BadRegion));
        let touching = slab(d.max.z, d.max.z + 0.2, [d.max.z, d.max.z + 0.2]);
        assert!(build(&touching).is_ok());
    }

    /// Parts whose own boxes partition space and whose regions cover the domain count every
    /// node once, and their smallest `c²` is the whole field's; a region holding everything
    /// builds the whole field.
    #[test]
    fn parts_count_every_node_once() {
        let f = fixture();
        let w = f.whole.stats();
        let cuts = [-INF, 0.2, 0.45, 0.5, 0.8, INF];
        let mut sum = OwnedCounts::default();
        let mut c2 = INF;
        for k in 0..cuts.len() - 1 {
            let (lo, hi) = (cuts[k].max(-0.5), cuts[k + 1].min(1.5));
            let s = part(&slab(lo, hi, [cuts[k], cuts[k + 1]]));
            let o = s.owned();
            sum.local += o.local;
            sum.fallbacks += o.fallbacks;
            sum.rescued += o.rescued;
            sum.retried += o.retried;
            c2 = c2.min(s.smallest_c2());
        }
        assert_eq!(sum.local, w.local_count);
        assert_eq!(sum.fallbacks, w.fallbacks);
        assert_eq!(sum.rescued, w.solved_rescued);
        assert_eq!(sum.retried, w.retried);
        assert_eq!(c2.to_bits(), f.whole.smallest_c2().to_bits());
        // and parts cut by a staircase
        let mut sum = OwnedCounts::default();
        for r in staircase(0.35, 0.5, 0.6, 0.03) {
            let o = part(&r).owned();
            sum.local += o.local;
            sum.fallbacks += o.fallbacks;
            sum.rescued += o.rescued;
            sum.retried += o.retried;
        }
        assert_eq!(sum.local, w.local_count);
        assert_eq!(sum.fallbacks, w.fallbacks);
        assert_eq!(sum.rescued, w.solved_rescued);
        assert_eq!(sum.retried, w.retried);
        // an empty region builds an empty part
        let none = part(&Region {
            reach: Vec::new(),
            own: Vec::new(),
        });
        assert_eq!(none.stats().local_count, 0);
        assert_eq!(none.owned(), OwnedCounts::default());
        let all = part(&slab(-INF, INF, [-INF, INF]));
        assert_eq!(all.stats().local_count, w.local_count);
        assert_eq!(all.owned(), f.whole.owned());
        assert_eq!(all.stats().stored_terms, w.stored_terms);
    }
}
