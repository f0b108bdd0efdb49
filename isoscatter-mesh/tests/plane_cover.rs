//! The plane's domain cover, tested by point queries (exact `orient2d`): on uniform, clustered,
//! ring, lattice-subset and adversarial data, random points of T (and points on the owned
//! rectangles' shared sides and corners) each lie
//! - in at least one triangle of some stencil built from data and filler points only (the
//!   cover theorem itself), and
//! - in exactly one owned rectangle, whose stencil's triangulation (with its corner points)
//!   contains it (the ownership rule);
//!
//! plus the negative controls: non-overlapping 2×2 blocks (no alternate-cell overlap) with 4
//! points clustered at (2 ± 0.01)² grid units, and the "odd centres only" rule that drops the
//! last window on an even side, both leave points uncovered and the same test sees it; and
//! without the corner points, owned rectangles stick out of their own stencil's triangulation.

use isoscatter_core::plane::analytic::Franke;
use isoscatter_core::plane::datasets::{self, Rng};
use isoscatter_core::plane::{BinningGrid2, Point2, Quadtree};
use isoscatter_core::BinningRule;
use isoscatter_core::ScalarField;
use isoscatter_mesh::internals::axis_windows;
use isoscatter_mesh::plane::{StencilPlan2, Stencils2};

mod support {
    pub mod cover;
}
use support::cover::{
    assert_covered, assert_gap_uncovered, assert_width_3_covers, boundary_queries, check_cover,
    queries, Failures,
};

const FIELD: Franke = Franke;
const QUERIES: usize = 60_000;

fn run(
    name: &str,
    pts: &[Point2],
    rule: &BinningRule,
    width: usize,
    cap: Option<usize>,
    seed: u64,
) {
    assert_covered(name, pts, &FIELD, rule, width, cap, QUERIES, seed);
}

#[test]
fn uniform_is_covered() {
    let pts = datasets::uniform_square(20_000, 1);
    run("uniform", &pts, &BinningRule::default(), 3, None, 100);
    run("uniform", &pts, &BinningRule::default(), 4, None, 101);
}

#[test]
fn clustered_is_covered() {
    let pts = datasets::clustered_square(20_000, 2);
    run("clustered", &pts, &BinningRule::default(), 3, None, 200);
    run(
        "clustered, thinned",
        &pts,
        &BinningRule::default(),
        3,
        Some(2),
        201,
    );
}

#[test]
fn ring_is_covered() {
    let pts = datasets::ring(8_000, 0.01, 3);
    run("ring", &pts, &BinningRule::default(), 3, None, 300);
}

/// Cell centres of a 32² lattice, a random 40 % kept: cocircular and collinear everywhere, and
/// the owned-box corner centres coincide with data points.
#[test]
fn lattice_subset_is_covered() {
    let pts = datasets::lattice_subset(32, 0.4, 5);
    run("lattice subset", &pts, &BinningRule::fixed(5), 3, None, 500);
    run("lattice subset", &pts, &BinningRule::fixed(5), 4, None, 501);
    run("lattice subset", &pts, &BinningRule::fixed(4), 3, None, 502);
}

/// Points pushed onto and next to the corners and sides of the level-4 cells (many cells
/// empty): the clusters of the necessity argument, everywhere.
#[test]
fn adversarial_is_covered() {
    let pts = adversarial(1200, 6);
    run("adversarial", &pts, &BinningRule::fixed(4), 3, None, 600);
    run("adversarial", &pts, &BinningRule::fixed(4), 2, None, 601);
}

fn adversarial(n: usize, seed: u64) -> Vec<Point2> {
    let mut r = Rng::new(seed);
    let s = 1.0 / 16.0;
    (0..n)
        .map(|_| {
            let cell = [0, 1].map(|_| r.below(16) as f64);
            let kind = r.below(3); // 0: on a corner, 1: on a side, 2: next to a corner
            let pushed = r.below(2);
            Point2::from([0, 1].map(|a| {
                if kind == 1 && a == pushed {
                    (cell[a] + r.uniform()) * s
                } else {
                    let side = r.below(2) as f64;
                    let eps = if kind == 2 {
                        [1e-9, -1e-9, 1e-13][r.below(3)]
                    } else {
                        0.0
                    };
                    ((cell[a] + side) * s + eps).clamp(0.0, 1.0)
                }
            }))
        })
        .collect()
}

/// The negative control: on a 4×4 grid (a layer around 2×2 interior cells), 4 points at
/// (2 ± 0.01)² grid units, one per interior cell, and windows of non-overlapping 2×2 blocks
/// (no shared row of cells: the alternate-cell rule broken). No block holds a point with
/// |x − 2| < 0.01, so the strips 1.99 < x < 2.01 (and in y) are uncovered, whatever else is.
#[test]
fn negative_control_without_overlap_is_detected() {
    let s = 0.25; // level 2: grid units are quarter unit-square units, origin 0
    let pts: Vec<Point2> = (0..4)
        .map(|b| {
            Point2::from([0, 1].map(|a| {
                let sign = if b >> a & 1 == 1 { 1.0 } else { -1.0 };
                (2.0 + 0.01 * sign) * s
            }))
        })
        .collect();
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::fixed(2)).unwrap();
    assert_eq!(grid.dims(), [4, 4]);
    assert_eq!(grid.origin(), [0, 0]);
    let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
    let t = grid.covered_box();
    let mut qs = queries(&t, QUERIES, 700);
    let mut r = Rng::new(701);
    for _ in 0..1000 {
        let mut q = Point2::new(r.range(t.min.x, t.max.x), r.range(t.min.y, t.max.y));
        q[r.below(2)] = (2.0 + r.range(-0.0099, 0.0099)) * s;
        qs.push(q);
    }
    let in_strip = |q: &Point2| (0..2).any(|a| (q[a] / s - 2.0).abs() < 0.01);
    assert!(qs.iter().filter(|q| in_strip(q)).count() >= 1000);

    let blocks = vec![0..2, 2..4];
    let broken = StencilPlan2::from_windows(&grid, [blocks.clone(), blocks]).unwrap();
    assert!(broken.uncovered_block().is_some());
    assert!(
        broken.sanity_check().is_err(),
        "the plan's check sees the gap too"
    );
    for with_corners in [false, true] {
        let mut st = Stencils2::with_plan(&grid, &pts, &vals, &FIELD, broken.clone()).unwrap();
        if !with_corners {
            st = st.without_corner_points();
        }
        let (f, uncovered) = check_cover(&grid, &st, None, &qs);
        eprintln!(
            "negative control (corner points {with_corners}): {} of {} queries uncovered",
            f.uncovered,
            qs.len()
        );
        assert_gap_uncovered(&qs, &uncovered, in_strip);
        assert!(f.uncovered > qs.len() / 10, "{f:?}");
    }
    assert!(qs.iter().any(|q| broken.owner_of(q).is_none()));

    // The real plan on the same grid and data: covered, also in the strips.
    assert_eq!(axis_windows(4, 3), vec![0..3, 2..4]);
    assert_width_3_covers(&grid, &pts, &vals, &FIELD, &qs);
}

/// The second negative control: the plain "3×3 windows centred at odd cells" loop, which on
/// an even side drops the last window instead of truncating it, leaves the last row of cell
/// pairs in no window, and points there uncovered.
#[test]
fn negative_control_dropping_the_last_window_is_detected() {
    let pts = datasets::uniform_square(3000, 8);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::fixed(4)).unwrap();
    let [nx, ny] = grid.dims();
    assert_eq!((nx % 2, ny % 2), (0, 0), "{nx}×{ny}: even sides");
    let odd = |n: usize| -> Vec<_> { (1..n - 1).step_by(2).map(|c| c - 1..c + 2).collect() };
    let dropped = StencilPlan2::from_windows(&grid, [odd(nx), odd(ny)]).unwrap();
    assert!(dropped.uncovered_block().is_some());
    let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
    let st = Stencils2::with_plan(&grid, &pts, &vals, &FIELD, dropped)
        .unwrap()
        .without_corner_points();
    let t = grid.covered_box();
    let qs = queries(&t, QUERIES, 800);
    let (f, uncovered) = check_cover(&grid, &st, None, &qs);
    eprintln!(
        "odd centres only: {} of {} uncovered",
        f.uncovered,
        qs.len()
    );
    // Everything beyond the centre of cell n − 2 is in no hull: about 1.5 of n − 1 cells.
    let beyond = |q: &Point2| (0..2).any(|a| q[a] > grid.cell_center([nx - 2, ny - 2])[a]);
    assert!(uncovered.iter().all(|&i| beyond(&qs[i])));
    assert!(f.uncovered > 0 && f.uncovered >= qs.iter().filter(|q| beyond(q)).count() / 2);
    // The truncated rule on the same grid: covered.
    let good = Stencils2::new(&grid, &pts, &vals, &FIELD, 3)
        .unwrap()
        .without_corner_points();
    assert_eq!(check_cover(&grid, &good, None, &qs).0.uncovered, 0);
}

/// Without the corner points the cover theorem still holds, but owned rectangles stick out of
/// their own stencil's triangulation (what the corner points are for).
#[test]
fn without_corner_points_ownership_breaks() {
    let pts = adversarial(1200, 9);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::fixed(4)).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
    let bare = Stencils2::new(&grid, &pts, &vals, &FIELD, 3)
        .unwrap()
        .without_corner_points();
    let t = grid.covered_box();
    let qs = queries(&t, QUERIES, 900);
    let (f, _) = check_cover(&grid, &bare, Some(&bare), &qs);
    eprintln!("without corner points: {f:?}");
    assert_eq!(f.uncovered, 0);
    assert_eq!(f.no_single_owner, 0);
    assert!(f.owner_misses > 0, "{f:?}");
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// Small random data on a coarse lattice of coordinates (exact ties with cell sides,
    /// corners and centres, and near-ties), random level and width: covered, one owner each.
    #[test]
    fn random_small_data_is_covered(
        raw in proptest::collection::vec((0u32..33, 0u32..33, 0u32..3), 3..80),
        level in 2u8..5,
        width in 2usize..5,
        seed in 0u64..1000,
    ) {
        let nudge = [0.0, 1e-9, -1e-12];
        let pts: Vec<Point2> = raw
            .iter()
            .map(|&(x, y, e)| {
                let c = |k: u32| (k as f64 / 32.0 + nudge[e as usize]).clamp(0.0, 1.0);
                Point2::new(c(x), c(y))
            })
            .collect();
        let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::fixed(level)).unwrap();
        let vals: Vec<f64> = pts.iter().map(|p| FIELD.value(p)).collect();
        let owned = Stencils2::new(&grid, &pts, &vals, &FIELD, width).unwrap();
        let bare = Stencils2::new(&grid, &pts, &vals, &FIELD, width)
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
