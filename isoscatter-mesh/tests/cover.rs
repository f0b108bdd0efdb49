//! Domain cover, tested by point queries (exact `orient3d`): on uniform, clustered,
//! lattice-subset, slab, shell and adversarial data, 100,000 random points of T each lie
//! - in at least one tetrahedron of some stencil built from data and filler points only (the
//!   cover theorem itself), and
//! - in exactly one owned box, whose stencil's tetrahedrization (with its corner points)
//!   contains it (the ownership rule);
//!
//! plus the negative control: non-overlapping 2×2×2 blocks on a 4×4×4 grid with 8 points
//! clustered at (2 ± 0.01)³ grid units leave points uncovered, and the same test sees it.

use isoscatter_core::analytic::Gyroid;
use isoscatter_core::datasets::{self, Rng};
use isoscatter_core::{BinningGrid, BinningRule, Dim, Octree, Point3, ScalarField};
use isoscatter_mesh::internals::axis_windows;
use isoscatter_mesh::{StencilPlan, Stencils};

mod support {
    pub mod cover;
}
use support::cover::{
    assert_covered, assert_gap_uncovered, assert_width_3_covers, boundary_queries, build_all,
    check_cover, queries, Exact, Failures,
};

const FIELD: Gyroid = Gyroid { period: 0.41 };
const QUERIES: usize = 100_000;

fn run(name: &str, pts: &[Point3], rule: &BinningRule, width: usize, seed: u64) {
    run_capped(name, pts, rule, width, None, seed)
}

fn run_capped(
    name: &str,
    pts: &[Point3],
    rule: &BinningRule,
    width: usize,
    cap: Option<usize>,
    seed: u64,
) {
    assert_covered(name, pts, &FIELD, rule, width, cap, QUERIES, seed);
}

#[test]
fn uniform_is_covered() {
    run(
        "uniform",
        &datasets::uniform_cube(4000, 1),
        &BinningRule::default(),
        3,
        100,
    );
}

#[test]
fn clustered_and_thinned_is_covered() {
    let pts = datasets::clustered_cube(4000, 2);
    run_capped(
        "clustered, thinned",
        &pts,
        &BinningRule::default(),
        3,
        Some(2),
        201,
    );
}

#[test]
fn clustered_is_covered() {
    run(
        "clustered",
        &datasets::clustered_cube(4000, 2),
        &BinningRule::default(),
        3,
        200,
    );
}

#[test]
fn slab_is_covered() {
    run(
        "slab",
        &datasets::slab(4000, 0.02, 3),
        &BinningRule::default(),
        3,
        300,
    );
}

#[test]
fn shell_is_covered() {
    run(
        "shell",
        &datasets::shell(4000, 4),
        &BinningRule::default(),
        3,
        400,
    );
}

/// Cell centres of a 16³ lattice, a random 40 % kept: cospherical and coplanar everywhere,
/// and the owned-box corner centres coincide with data points.
#[test]
fn lattice_subset_is_covered() {
    let mut r = Rng::new(5);
    let pts: Vec<Point3> = (0..16 * 16 * 16)
        .filter(|_| r.uniform() < 0.4)
        .map(|i| {
            Point3::new(
                ((i % 16) as f64 + 0.5) / 16.0,
                ((i / 16 % 16) as f64 + 0.5) / 16.0,
                ((i / 256) as f64 + 0.5) / 16.0,
            )
        })
        .collect();
    run("lattice subset", &pts, &BinningRule::fixed(4), 3, 500);
    run("lattice subset", &pts, &BinningRule::fixed(4), 4, 501);
}

/// Points pushed onto and next to the corners, edges and faces of the level-3 cells (half of
/// the cells empty): the clusters of the necessity argument, everywhere.
#[test]
fn adversarial_is_covered() {
    let mut r = Rng::new(6);
    let s = 1.0 / 8.0;
    let pts: Vec<Point3> = (0..700)
        .map(|_| {
            let cell = [0, 1, 2].map(|_| r.below(8) as f64);
            let kind = r.below(4); // 0: corner, 1: edge, 2: face, 3: near a corner
            let pushed = r.below(3);
            Point3::from([0, 1, 2].map(|a| {
                let on_lattice = match kind {
                    0 => true,
                    1 => a != pushed,
                    2 => a == pushed,
                    _ => true,
                };
                if on_lattice {
                    let side = r.below(2) as f64;
                    let eps = if kind == 3 {
                        [1e-9, -1e-9, 1e-12][r.below(3)]
                    } else {
                        0.0
                    };
                    ((cell[a] + side) * s + eps).clamp(0.0, 1.0)
                } else {
                    (cell[a] + r.uniform()) * s
                }
            }))
        })
        .collect();
    run("adversarial", &pts, &BinningRule::fixed(3), 3, 600);
    run("adversarial", &pts, &BinningRule::fixed(3), 2, 601);
}

/// The negative control of the issue: on a 4×4×4 grid (one layer around 2×2×2 interior
/// cells), 8 points at (2 ± 0.01)³ grid units, one per interior cell, and windows of
/// non-overlapping 2×2×2 blocks. Each block's hull spans little more than the unit cube of its
/// own cell centres; in particular no block holds a point with |x − 2| < 0.01, so the slabs
/// 1.99 < x < 2.01 (and their siblings in y and z) are uncovered whatever else is. The same
/// check that passes on the real plan must see it.
#[test]
fn negative_control_is_detected_as_uncovered() {
    let s = 0.25; // level 2: grid units are quarter unit-cube units, origin 0
    let pts: Vec<Point3> = (0..8)
        .map(|b| {
            Point3::from([0, 1, 2].map(|a| {
                let sign = if b >> a & 1 == 1 { 1.0 } else { -1.0 };
                (2.0 + 0.01 * sign) * s
            }))
        })
        .collect();
    let tree = Octree::new(&pts);
    let grid = BinningGrid::new(&tree, &BinningRule::fixed(2)).unwrap();
    assert_eq!(grid.dims(), [4, 4, 4]);
    assert_eq!(grid.origin(), [0, 0, 0]);
    assert_eq!(grid.interior_empty_count(), 0);
    let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
    let t = grid.covered_box();
    let mut qs = queries(&t, QUERIES, 700);
    // Make sure some queries fall in the slabs that must be uncovered.
    let mut r = Rng::new(701);
    for _ in 0..1000 {
        let mut q = Point3::from([0, 1, 2].map(|a| r.range(t.min[a], t.max[a])));
        q[r.below(3)] = (2.0 + r.range(-0.0099, 0.0099)) * s;
        qs.push(q);
    }
    let in_slab = |q: &Point3| (0..3).any(|a| (q[a] / s - 2.0).abs() < 0.01);
    let must_fail = qs.iter().filter(|q| in_slab(q)).count();
    assert!(must_fail >= 1000);

    let blocks = vec![0..2, 2..4];
    let broken =
        StencilPlan::from_windows(&grid, [blocks.clone(), blocks.clone(), blocks]).unwrap();
    assert!(broken.uncovered_block().is_some());
    for with_corners in [false, true] {
        let mut st = Stencils::with_plan(&grid, &pts, &vals, &FIELD, broken.clone()).unwrap();
        if !with_corners {
            st = st.without_corner_points();
        }
        let (f, uncovered) = check_cover(&grid, &st, None, &qs);
        eprintln!(
            "negative control (corner points {with_corners}): {} of {} queries uncovered",
            f.uncovered,
            qs.len()
        );
        // A brute force over every tetrahedron of every stencil (no candidate search, no
        // buckets) agrees with `check_cover` on a sample of each side.
        let all = build_all(&st);
        let covered_by_brute_force = |q: &Point3| {
            all.iter().any(|s| {
                s.simplices
                    .iter()
                    .any(|t| Dim::<3>::in_simplex(&s.points, t, q))
            })
        };
        let step = |n: usize| (n / 200).max(1);
        for &i in uncovered.iter().step_by(step(uncovered.len())) {
            assert!(!covered_by_brute_force(&qs[i]), "query {i} is covered");
        }
        let covered: Vec<usize> = (0..qs.len())
            .filter(|i| uncovered.binary_search(i).is_err())
            .collect();
        assert!(!covered.is_empty());
        for &i in covered.iter().step_by(step(covered.len())) {
            assert!(covered_by_brute_force(&qs[i]), "query {i} is uncovered");
        }
        // Every query in the slabs is reported uncovered; and far more than those.
        assert_gap_uncovered(&qs, &uncovered, in_slab);
        assert!(f.uncovered > qs.len() / 4, "{f:?}");
    }
    // The owned boxes of the broken plan leave gaps.
    assert!(qs.iter().any(|q| broken.owner_of(q).is_none()));

    // The real plan on the same grid and data: covered, also in the slabs.
    assert_eq!(axis_windows(4, 3), vec![0..3, 2..4]);
    assert_width_3_covers(&grid, &pts, &vals, &FIELD, &qs);
}

/// `par_map` gives the same tetrahedra whatever the thread count, every local
/// tetrahedrization passes the Delaunay checker, and the owned box's corners are vertices.
#[test]
fn stencils_are_deterministic_and_sane() {
    let pts = datasets::clustered_cube(3000, 9);
    let tree = Octree::new(&pts);
    let grid = BinningGrid::new(&tree, &BinningRule::default()).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
            st.par_map(|v| (v.points.to_vec(), v.simplices.to_vec()))
                .unwrap()
        })
    };
    let a = run(1);
    assert_eq!(a, run(3));
    let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
    let mut d = isoscatter_mesh::Delaunay3::new();
    let mut lattices = 0;
    for (id, (points, tets)) in a.iter().enumerate().step_by(7) {
        let mut ws = isoscatter_mesh::StencilWorkspace::new();
        let v = st.build(id, &mut ws).unwrap();
        if v.synthetic.iter().all(|&s| s) {
            // A lattice of fillers: the Kuhn template, which is Delaunay too; the same volume.
            let shape = st.plan().window(id).map(|r| r.len());
            assert_eq!(tets, &isoscatter_mesh::internals::kuhn_lattice_tets(shape));
            d.triangulate(points).unwrap();
            let vol = |ts: &[[u32; 4]]| -> f64 {
                ts.iter()
                    .map(|t| {
                        let [p, q, r, s] = t.map(|i| points[i as usize]);
                        (q - p).dot(&(r - p).cross(&(s - p))) / 6.0
                    })
                    .sum()
            };
            approx::assert_relative_eq!(vol(tets), vol(d.tets()), max_relative = 1e-12);
            lattices += 1;
            continue;
        }
        d.triangulate(points).unwrap();
        assert_eq!(d.tets(), &tets[..]);
        d.sanity_check(points).unwrap();
        let b = st.plan().owned_box(id);
        for corner in [b.min, b.max] {
            let i = points.iter().position(|p| *p == corner).unwrap() as u32;
            assert!(tets.iter().any(|t| t.contains(&i)));
        }
    }
    assert!(lattices > 0);
    // The sequential iterator yields the same stencils.
    let seq: Vec<_> = st.iter().map(|s| s.unwrap()).collect();
    assert_eq!(seq.len(), a.len());
    assert!(seq
        .iter()
        .zip(&a)
        .all(|(s, (p, t))| &s.points == p && &s.simplices == t));
}

/// `build_if` tetrahedrizes exactly the stencils its predicate keeps, as `build` would, and
/// `straddles` follows the `>= iso` tie rule.
#[test]
fn build_if_skips_what_it_is_told_to() {
    use isoscatter_mesh::internals::straddles;
    use isoscatter_mesh::StencilWorkspace;
    assert!(straddles(&[0.0, 1.0], &[1.0]));
    assert!(!straddles(&[1.0, 1.0], &[1.0]));
    assert!(!straddles(&[0.0, 0.5], &[1.0]));
    assert!(straddles(&[0.0, 0.5], &[1.0, 0.25]));
    assert!(!straddles(&[], &[0.0]));
    let pts = datasets::clustered_cube(3000, 10);
    let tree = Octree::new(&pts);
    let grid = BinningGrid::new(&tree, &BinningRule::default()).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
    let st = Stencils::new(&grid, &pts, &vals, &FIELD, 3).unwrap();
    let (mut a, mut b) = (StencilWorkspace::new(), StencilWorkspace::new());
    let mut kept = 0;
    for id in 0..st.len() {
        let full = st.build(id, &mut a).unwrap();
        let keep = straddles(full.values, &[0.3]);
        match st
            .build_if(id, &mut b, |w| straddles(&w.values, &[0.3]))
            .unwrap()
        {
            Some(v) => {
                assert!(keep);
                assert_eq!((v.points, v.simplices), (full.points, full.simplices));
                kept += 1;
            }
            None => assert!(!keep),
        }
    }
    assert!(kept > 0 && kept < st.len());
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(48))]
    /// Small random data on a coarse lattice of coordinates (exact ties with cell faces,
    /// corners and centres, and near-ties), random level and width: covered, one owner each.
    #[test]
    fn random_small_data_is_covered(
        raw in proptest::collection::vec((0u32..33, 0u32..33, 0u32..33, 0u32..3), 4..80),
        level in 2u8..4,
        width in 2usize..5,
        seed in 0u64..1000,
    ) {
        let nudge = [0.0, 1e-9, -1e-12];
        let pts: Vec<Point3> = raw
            .iter()
            .map(|&(x, y, z, e)| {
                let c = |k: u32| (k as f64 / 32.0 + nudge[e as usize]).clamp(0.0, 1.0);
                Point3::new(c(x), c(y), c(z))
            })
            .collect();
        let tree = Octree::new(&pts);
        let grid = BinningGrid::new(&tree, &BinningRule::fixed(level)).unwrap();
        let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
        let owned = Stencils::new(&grid, &pts, &vals, &FIELD, width).unwrap();
        let bare = Stencils::new(&grid, &pts, &vals, &FIELD, width)
            .unwrap()
            .without_corner_points();
        let t = grid.covered_box();
        let mut qs = queries(&t, 1500, seed);
        qs.extend(boundary_queries(owned.plan(), &t, 300, seed + 1));
        qs.extend(pts.iter().copied().filter(|p| t.contains(p)));
        let (f, _) = check_cover(&grid, &bare, Some(&owned), &qs);
        proptest::prop_assert_eq!(f, Failures::default());
    }
}
