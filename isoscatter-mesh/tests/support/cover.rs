//! The cover check of `tests/cover.rs` (space) and `tests/plane_cover.rs` (the plane), written
//! once for both dimensions: exact point-in-simplex tests (`orient3d`, `orient2d`), a bucket
//! grid per built stencil, the candidate stencils of a query, the query sets, and the count of
//! the queries that are uncovered or fail the ownership rule.

use isoscatter_core::datasets::Rng;
use isoscatter_core::internals::grid_coords;
use isoscatter_core::{Aabb, BinningGrid, Dim, Point, ScalarField};
use isoscatter_mesh::{Meshing, Simplex, StencilPlan, Stencils};
use rayon::prelude::*;
use robust::{orient2d, orient3d, Coord, Coord3D};

/// The exact point-in-simplex test of a dimension, and the buckets per axis of a
/// [`Located`] stencil.
pub trait Exact<const D: usize>: Meshing<D> {
    /// Buckets per axis.
    const BUCKETS: usize;
    /// Whether `q` lies in the closed simplex `s` of `pts` (exact; orientation-independent;
    /// panics on a flat simplex).
    fn in_simplex(pts: &[Point<D>], s: &<Self as Meshing<D>>::Simplex, q: &Point<D>) -> bool;
}

impl Exact<3> for Dim<3> {
    const BUCKETS: usize = 5;
    fn in_simplex(pts: &[Point<3>], t: &[u32; 4], q: &Point<3>) -> bool {
        let c = |p: &Point<3>| Coord3D {
            x: p.x,
            y: p.y,
            z: p.z,
        };
        let v = t.map(|i| c(&pts[i as usize]));
        let o = orient3d(v[0], v[1], v[2], v[3]);
        assert!(o != 0.0, "a flat tetrahedron");
        let q = c(q);
        (0..4).all(|i| {
            let mut w = v;
            w[i] = q;
            let s = orient3d(w[0], w[1], w[2], w[3]);
            s == 0.0 || (s > 0.0) == (o > 0.0)
        })
    }
}

impl Exact<2> for Dim<2> {
    const BUCKETS: usize = 6;
    fn in_simplex(pts: &[Point<2>], t: &[u32; 3], q: &Point<2>) -> bool {
        let c = |p: &Point<2>| Coord { x: p.x, y: p.y };
        let v = t.map(|i| c(&pts[i as usize]));
        let o = orient2d(v[0], v[1], v[2]);
        assert!(o > 0.0, "a flat or clockwise triangle");
        let q = c(q);
        (0..3).all(|i| {
            let mut w = v;
            w[i] = q;
            orient2d(w[0], w[1], w[2]) >= 0.0
        })
    }
}

/// The cells of the box `lo..=hi` (x fastest).
fn cells_in<const D: usize>(lo: [usize; D], hi: [usize; D]) -> impl Iterator<Item = [usize; D]> {
    let shape: [usize; D] = std::array::from_fn(|a| hi[a] + 1 - lo[a]);
    (0..shape.iter().product::<usize>()).map(move |t| {
        let o = grid_coords(&shape, t);
        std::array::from_fn(|a| lo[a] + o[a])
    })
}

/// One built stencil, with a bucket grid over its simplices for fast point location.
pub struct Located<const D: usize>
where
    Dim<D>: Exact<D>,
{
    pub points: Vec<Point<D>>,
    pub simplices: Vec<Simplex<D>>,
    bounds: Aabb<D>,
    buckets: Vec<Vec<u32>>,
}

impl<const D: usize> Located<D>
where
    Dim<D>: Exact<D>,
{
    const B: usize = <Dim<D> as Exact<D>>::BUCKETS;

    pub fn new(points: Vec<Point<D>>, simplices: Vec<Simplex<D>>) -> Self {
        let bounds = Aabb::from_points(&points).unwrap();
        let mut buckets = vec![Vec::new(); Self::B.pow(D as u32)];
        for (si, s) in simplices.iter().enumerate() {
            let ids: &[u32] = s.as_ref();
            let sb = Aabb::from_points(ids.iter().map(|&i| &points[i as usize])).unwrap();
            let (lo, hi) = (
                Self::bucket(&bounds, &sb.min),
                Self::bucket(&bounds, &sb.max),
            );
            for c in cells_in(lo, hi) {
                buckets[Self::index(c)].push(si as u32);
            }
        }
        Self {
            points,
            simplices,
            bounds,
            buckets,
        }
    }

    fn index(c: [usize; D]) -> usize {
        (0..D).rev().fold(0, |i, a| i * Self::B + c[a])
    }

    fn bucket(b: &Aabb<D>, p: &Point<D>) -> [usize; D] {
        std::array::from_fn(|a| {
            let f = (p[a] - b.min[a]) / (b.max[a] - b.min[a]) * Self::B as f64;
            (f.floor().max(0.0) as usize).min(Self::B - 1)
        })
    }

    /// Whether some simplex holds `q` (the bucket of `q` lists every simplex whose bounding
    /// box meets it; a point on a bucket boundary goes to one side, and every simplex holding
    /// it touches that side too).
    pub fn contains(&self, q: &Point<D>) -> bool {
        if !self.bounds.contains(q) {
            return false;
        }
        self.buckets[Self::index(Self::bucket(&self.bounds, q))]
            .iter()
            .any(|&s| Dim::<D>::in_simplex(&self.points, &self.simplices[s as usize], q))
    }
}

/// Every stencil of `st`, built and located.
pub fn build_all<F: ScalarField<D>, const D: usize>(st: &Stencils<'_, F, D>) -> Vec<Located<D>>
where
    Dim<D>: Exact<D>,
{
    st.par_map(|v| Located::new(v.points.to_vec(), v.simplices.to_vec()))
        .expect("every stencil meshes")
}

/// The stencils whose window holds a cell whose closed box holds `q`: every stencil whose
/// hull can hold `q` (a hull lies in its window's cells).
pub fn candidates<const D: usize>(
    grid: &BinningGrid<D>,
    plan: &StencilPlan<D>,
    q: &Point<D>,
    out: &mut Vec<usize>,
) {
    let s = grid.cell_size();
    let o = grid.origin();
    let mut per_axis = [[usize::MAX; 2]; D];
    for a in 0..D {
        let u = q[a] / s - o[a] as f64;
        let k = u.floor() as usize;
        per_axis[a][0] = k.min(grid.dims()[a] - 1);
        if u == u.floor() && k > 0 {
            per_axis[a][1] = k - 1;
        }
    }
    out.clear();
    let mut tmp = Vec::new();
    for pick in cells_in([0; D], [1; D]) {
        let c: [usize; D] = std::array::from_fn(|a| per_axis[a][pick[a]]);
        if c.contains(&usize::MAX) {
            continue;
        }
        plan.stencils_containing(c, &mut tmp);
        out.extend_from_slice(&tmp);
    }
    out.sort_unstable();
    out.dedup();
}

/// `n` uniform random points of `t`.
pub fn queries<const D: usize>(t: &Aabb<D>, n: usize, seed: u64) -> Vec<Point<D>> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| Point::from(std::array::from_fn(|a| r.range(t.min[a], t.max[a]))))
        .collect()
}

/// Queries on the owned boxes' shared faces, edges and corners, and on ∂T.
pub fn boundary_queries<const D: usize>(
    plan: &StencilPlan<D>,
    t: &Aabb<D>,
    n: usize,
    seed: u64,
) -> Vec<Point<D>> {
    let mut r = Rng::new(seed);
    let planes: [Vec<f64>; D] = std::array::from_fn(|a| {
        let mut v: Vec<f64> = (0..plan.counts()[a])
            .map(|w| {
                let mut c = [0usize; D];
                c[a] = w;
                plan.owned_box(plan.id_of(c)).min[a]
            })
            .collect();
        v.push(t.max[a]);
        v
    });
    (0..n)
        .map(|_| {
            Point::from(std::array::from_fn(|a| {
                if r.uniform() < 0.6 {
                    planes[a][r.below(planes[a].len())]
                } else {
                    r.range(t.min[a], t.max[a])
                }
            }))
        })
        .collect()
}

/// Counts of the query points not covered by the cover stencils, and of those failing the
/// ownership rule.
#[derive(Debug, Default, PartialEq)]
pub struct Failures {
    pub uncovered: usize,
    pub no_single_owner: usize,
    pub owner_misses: usize,
}

/// Checks every query against the stencils of `cover` (coverage) and, when given, the
/// ownership rule on the stencils of `owned`; returns the counts and the uncovered queries
/// (ascending).
pub fn check_cover<F: ScalarField<D>, const D: usize>(
    grid: &BinningGrid<D>,
    cover: &Stencils<'_, F, D>,
    owned: Option<&Stencils<'_, F, D>>,
    qs: &[Point<D>],
) -> (Failures, Vec<usize>)
where
    Dim<D>: Exact<D>,
{
    let bare = build_all(cover);
    let with_corners = owned.map(build_all);
    let plan = cover.plan();
    let per_query: Vec<Failures> = qs
        .par_iter()
        .map_init(Vec::new, |cand, q| {
            let mut f = Failures::default();
            candidates(grid, plan, q, cand);
            if !cand.iter().any(|&id| bare[id].contains(q)) {
                f.uncovered = 1;
            }
            if let (Some(st), Some(built)) = (owned, &with_corners) {
                let owners: Vec<usize> = cand
                    .iter()
                    .copied()
                    .filter(|&id| st.plan().owns(id, q))
                    .collect();
                if owners.len() != 1 || st.plan().owner_of(q) != Some(owners[0]) {
                    f.no_single_owner = 1;
                } else if !built[owners[0]].contains(q) {
                    f.owner_misses = 1;
                }
            }
            f
        })
        .collect();
    let total = per_query.iter().fold(Failures::default(), |a, b| Failures {
        uncovered: a.uncovered + b.uncovered,
        no_single_owner: a.no_single_owner + b.no_single_owner,
        owner_misses: a.owner_misses + b.owner_misses,
    });
    let uncovered = (0..qs.len())
        .filter(|&i| per_query[i].uncovered > 0)
        .collect();
    (total, uncovered)
}

/// The paper's plan (windows of width 3) on `grid` and the data covers every query, and
/// every query has one owner whose stencil holds it (the negative controls' positive twin).
pub fn assert_width_3_covers<F: ScalarField<D>, const D: usize>(
    grid: &BinningGrid<D>,
    pts: &[Point<D>],
    vals: &[f64],
    field: &F,
    qs: &[Point<D>],
) where
    Dim<D>: Exact<D>,
{
    let good = Stencils::new(grid, pts, vals, field, 3).unwrap();
    let bare = Stencils::new(grid, pts, vals, field, 3)
        .unwrap()
        .without_corner_points();
    assert_eq!(
        check_cover(grid, &bare, Some(&good), qs).0,
        Failures::default()
    );
}

/// Every query for which `in_gap` holds is among the `uncovered` (ascending indices into
/// `qs`).
pub fn assert_gap_uncovered<const D: usize>(
    qs: &[Point<D>],
    uncovered: &[usize],
    in_gap: impl Fn(&Point<D>) -> bool,
) {
    assert!(qs
        .iter()
        .enumerate()
        .all(|(i, q)| !in_gap(q) || uncovered.binary_search(&i).is_ok()));
}

/// The cover theorem and the ownership rule on `pts` valued by `field`: `n` random queries of
/// T, a tenth as many on the owned boxes' shared faces, and up to 5,000 of the data points
/// themselves, all covered by the stencils without corner points and each owned once by a
/// stencil whose mesh holds it.
#[allow(clippy::too_many_arguments)]
pub fn assert_covered<F: ScalarField<D>, const D: usize>(
    name: &str,
    pts: &[Point<D>],
    field: &F,
    rule: &isoscatter_core::BinningRule,
    width: usize,
    cap: Option<usize>,
    n: usize,
    seed: u64,
) where
    Dim<D>: Exact<D>,
{
    let grid = BinningGrid::new(&isoscatter_core::Tree::new(pts), rule).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| field.value(p)).collect();
    let mut owned = Stencils::new(&grid, pts, &vals, field, width).unwrap();
    let mut bare = Stencils::new(&grid, pts, &vals, field, width)
        .unwrap()
        .without_corner_points();
    if let Some(k) = cap {
        owned = owned.with_max_points_per_cell(k);
        bare = bare.with_max_points_per_cell(k);
    }
    assert_eq!(owned.plan().uncovered_block(), None);
    let t = grid.covered_box();
    let mut qs = queries(&t, n, seed);
    qs.extend(boundary_queries(owned.plan(), &t, n / 10, seed + 1));
    qs.extend(pts.iter().copied().filter(|p| t.contains(p)).take(5000));
    let (f, _) = check_cover(&grid, &bare, Some(&owned), &qs);
    eprintln!(
        "{name} (w {width}): {}, {} queries: {f:?}",
        owned.stats(),
        qs.len()
    );
    assert_eq!(f, Failures::default(), "{name} w {width}");
}
