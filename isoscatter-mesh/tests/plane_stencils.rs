//! The plane's stencils and their spade triangulations: a brute-force Delaunay oracle
//! (counter-clockwise triangles, empty circumcircles by exact `incircle`, area equal to the
//! convex hull's), degenerate input without panics (collinear, duplicate, lattice,
//! tiny and non-finite coordinates), typed errors, determinism across thread counts,
//! `build_if` against `build`, and the stencils' point sets (fillers, corners, thinning).

use approx::assert_relative_eq;
use isoscatter_core::plane::analytic::{CircleDistance, Franke};
use isoscatter_core::plane::datasets::{self, Rng};
use isoscatter_core::plane::{BinningGrid2, Point2, Quadtree};
use isoscatter_core::BinningRule;
use isoscatter_core::ScalarField;
use isoscatter_mesh::internals::{lattice_triangles, straddles};
use isoscatter_mesh::plane::{MeshError2, StencilWorkspace2, Stencils2, Triangulator2};
use isoscatter_mesh::SYNTHETIC;
use robust::{incircle, orient2d, Coord};

fn c2(p: &Point2) -> Coord<f64> {
    Coord { x: p.x, y: p.y }
}

fn area(pts: &[Point2], t: &[u32; 3]) -> f64 {
    let [a, b, c] = t.map(|i| pts[i as usize]);
    0.5 * (b - a).perp(&(c - a))
}

/// The convex hull's area (Andrew's monotone chain with exact orientation).
fn hull_area(pts: &[Point2]) -> f64 {
    let mut p: Vec<Point2> = pts.to_vec();
    p.sort_by(|a, b| a.x.total_cmp(&b.x).then(a.y.total_cmp(&b.y)));
    p.dedup();
    if p.len() < 3 {
        return 0.0;
    }
    let mut h: Vec<Point2> = Vec::new();
    for pass in 0..2 {
        let start = h.len();
        let it: Box<dyn Iterator<Item = &Point2>> = if pass == 0 {
            Box::new(p.iter())
        } else {
            Box::new(p.iter().rev())
        };
        for q in it {
            while h.len() >= start + 2
                && orient2d(c2(&h[h.len() - 2]), c2(&h[h.len() - 1]), c2(q)) <= 0.0
            {
                h.pop();
            }
            h.push(*q);
        }
        h.pop();
    }
    let n = h.len();
    (0..n)
        .map(|i| h[i].coords.perp(&h[(i + 1) % n].coords))
        .sum::<f64>()
        / 2.0
}

/// The Delaunay oracle: every triangle counter-clockwise, no point strictly inside a
/// circumcircle, the triangles' area the hull's, every distinct point used (unless all are
/// collinear).
fn check_delaunay(pts: &[Point2], tris: &[[u32; 3]]) {
    for t in tris {
        let [a, b, c] = t.map(|i| c2(&pts[i as usize]));
        assert!(orient2d(a, b, c) > 0.0, "{t:?} not counter-clockwise");
        for q in pts {
            assert!(
                incircle(a, b, c, c2(q)) <= 0.0,
                "{q} inside the circle of {t:?}"
            );
        }
    }
    let sum: f64 = tris.iter().map(|t| area(pts, t)).sum();
    assert_relative_eq!(sum, hull_area(pts), max_relative = 1e-9, epsilon = 1e-12);
    if !tris.is_empty() {
        let mut used = vec![false; pts.len()];
        tris.iter().flatten().for_each(|&i| used[i as usize] = true);
        for (i, p) in pts.iter().enumerate() {
            let first = pts.iter().position(|q| q == p).unwrap();
            assert_eq!(used[i], first == i, "point {i}");
        }
    }
}

#[test]
fn random_points_give_the_delaunay_triangulation() {
    let mut t = Triangulator2::new();
    let mut r = Rng::new(1);
    for n in [3, 4, 10, 50, 300] {
        let pts: Vec<Point2> = (0..n)
            .map(|_| Point2::new(r.uniform(), r.uniform()))
            .collect();
        let tris = t.triangulate(&pts).unwrap().to_vec();
        check_delaunay(&pts, &tris);
        assert_eq!(t.duplicates(), 0);
    }
}

#[test]
fn degenerate_point_sets_do_not_panic() {
    let mut t = Triangulator2::new();
    // Collinear: no triangle, no error.
    let line: Vec<Point2> = (0..20)
        .map(|i| Point2::new(0.1 * i as f64, 0.3 * i as f64))
        .collect();
    let exact_line: Vec<Point2> = (0..20)
        .map(|i| Point2::new(i as f64, 2.0 * i as f64))
        .collect();
    assert!(t.triangulate(&exact_line).unwrap().is_empty());
    let tris = t.triangulate(&line).unwrap().to_vec();
    check_delaunay(&line, &tris); // 0.1 i, 0.3 i are not exactly collinear: whatever is exact
                                  // Collinear and one point off the line: a fan.
    let mut fan = exact_line.clone();
    fan.push(Point2::new(5.0, -1.0));
    let tris = t.triangulate(&fan).unwrap().to_vec();
    assert_eq!(tris.len(), 19);
    check_delaunay(&fan, &tris);
    // Duplicates, all the same point, one or two points, nothing.
    let p = Point2::new(0.5, 0.5);
    assert!(t.triangulate(&[p; 7]).unwrap().is_empty());
    assert_eq!(t.duplicates(), 6);
    assert!(t.triangulate(&[p]).unwrap().is_empty());
    assert!(t.triangulate(&[]).unwrap().is_empty());
    let mut r = Rng::new(2);
    let mut dup: Vec<Point2> = (0..40)
        .map(|_| Point2::new(r.below(5) as f64 / 4.0, r.below(5) as f64 / 4.0))
        .collect();
    dup.extend_from_slice(&dup.clone());
    let tris = t.triangulate(&dup).unwrap().to_vec();
    check_delaunay(&dup, &tris);
    // A full lattice (cocircular everywhere) and its template.
    let lat: Vec<Point2> = (0..7 * 5)
        .map(|i| Point2::new((i % 7) as f64 * 0.125, (i / 7) as f64 * 0.125))
        .collect();
    let tris = t.triangulate(&lat).unwrap().to_vec();
    check_delaunay(&lat, &tris);
    assert_eq!(tris.len(), 2 * 6 * 4);
    check_delaunay(&lat, &lattice_triangles([7, 5]));
    // Tiny coordinates are rounded to 0, not refused.
    let tiny = [
        Point2::new(0.0, 0.0),
        Point2::new(1e-300, 0.0),
        Point2::new(0.0, 1.0),
        Point2::new(1.0, 1.0),
    ];
    assert!(!t.triangulate(&tiny).unwrap().is_empty());
    // Non-finite coordinates are an error naming the point.
    let mut bad = fan.clone();
    bad[3].y = f64::NAN;
    assert_eq!(t.triangulate(&bad).unwrap_err().0, 3);
    bad[3].y = f64::INFINITY;
    assert_eq!(t.triangulate(&bad).unwrap_err().0, 3);
}

fn stencils_of<'a>(
    grid: &'a BinningGrid2,
    pts: &'a [Point2],
    vals: &'a [f64],
) -> Stencils2<'a, Franke> {
    Stencils2::new(grid, pts, vals, &Franke, 3).unwrap()
}

/// Raw degenerate data (no validation by `ScatteredData2`): collinear, all duplicates,
/// lattice points; every stencil builds, and its triangles pass the oracle.
#[test]
fn degenerate_data_builds_every_stencil() {
    let line: Vec<Point2> = (0..200)
        .map(|i| Point2::new(i as f64 / 199.0, 0.25 + i as f64 / 398.0))
        .collect();
    let same = vec![Point2::new(0.3, 0.7); 50];
    let mut dups = datasets::uniform_square(300, 3);
    dups.extend_from_slice(&dups.clone());
    let lattice = datasets::lattice_subset(16, 1.0, 4);
    for (name, pts, rule) in [
        ("collinear", line, BinningRule::default()),
        ("coincident", same, BinningRule::default()),
        ("duplicates", dups, BinningRule::default()),
        ("lattice", lattice.clone(), BinningRule::fixed(4)),
        ("lattice, coarse", lattice, BinningRule::fixed(3)),
    ] {
        let grid = BinningGrid2::new(&Quadtree::new(&pts), &rule).unwrap();
        let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
        let st = stencils_of(&grid, &pts, &vals);
        let mut ws = StencilWorkspace2::new();
        for id in 0..st.len() {
            let v = st.build(id, &mut ws).unwrap();
            check_delaunay(v.points, v.simplices);
            assert!(!v.simplices.is_empty(), "{name}: stencil {id}");
            assert_eq!(v.points.len(), st.point_count(id));
        }
        eprintln!("{name}: {}", st.stats());
    }
}

#[test]
fn bad_input_gives_typed_errors() {
    let pts = datasets::uniform_square(500, 5);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    assert!(matches!(
        Stencils2::new(&grid, &pts, &vals[1..], &Franke, 3),
        Err(MeshError2::LengthMismatch { .. })
    ));
    assert!(matches!(
        Stencils2::new(&grid, &pts, &vals, &Franke, 1),
        Err(MeshError2::InvalidWidth(1))
    ));
    assert!(matches!(
        Stencils2::new(&grid, &pts[..100], &vals[..100], &Franke, 3),
        Err(MeshError2::PointIndexOutOfRange { len: 100, .. })
    ));
    struct Nan;
    impl isoscatter_core::ScalarField<2> for Nan {
        fn value_and_gradient(&self, _: &Point2) -> (f64, isoscatter_core::plane::Vector2) {
            (f64::NAN, isoscatter_core::plane::Vector2::zeros())
        }
    }
    let e = Stencils2::new(&grid, &pts, &vals, &Nan, 3).err().unwrap();
    let first = grid.coords(grid.empty_cells()[0] as usize);
    assert!(
        matches!(e, MeshError2::NonFiniteFieldValue { cell, value } if cell == first && value.is_nan()),
        "{e}"
    );
    let st = stencils_of(&grid, &pts, &vals);
    let mut ws = StencilWorkspace2::new();
    assert!(matches!(
        st.build(st.len(), &mut ws),
        Err(MeshError2::StencilOutOfRange { .. })
    ));
    // A NaN position (raw data): the quadtree and grid take it, its stencil says where.
    let mut nan = pts.clone();
    nan[7].x = f64::NAN;
    let grid = BinningGrid2::new(&Quadtree::new(&nan), &BinningRule::default()).unwrap();
    let st = stencils_of(&grid, &nan, &vals);
    let e = st.par_map(|v| v.simplices.len()).unwrap_err();
    assert!(matches!(e, MeshError2::Triangulation { .. }), "{e}");
}

#[test]
fn par_map_is_deterministic_and_matches_build() {
    let pts = datasets::clustered_square(20_000, 9);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            stencils_of(&grid, &pts, &vals)
                .par_map(|v| (v.points.to_vec(), v.values.to_vec(), v.simplices.to_vec()))
                .unwrap()
        })
    };
    let a = run(1);
    assert_eq!(a, run(3));
    let st = stencils_of(&grid, &pts, &vals);
    let mut ws = StencilWorkspace2::new();
    let mut lattices = 0;
    for (id, (p, v, t)) in a.iter().enumerate().step_by(5) {
        let view = st.build(id, &mut ws).unwrap();
        assert_eq!(
            (view.points, view.values, view.simplices),
            (&p[..], &v[..], &t[..])
        );
        check_delaunay(view.points, view.simplices);
        if view.synthetic.iter().all(|&s| s) {
            lattices += 1;
        }
    }
    assert!(lattices > 0);
}

/// The points of a stencil: data of its cells with their values and indices, a filler valued
/// by the field at each empty cell's centre, the owned rectangle's 4 corners present (as data,
/// filler or corner point), nothing else.
#[test]
fn stencil_points_are_data_fillers_and_corners() {
    let pts = datasets::clustered_square(5_000, 11);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
    let field = CircleDistance {
        center: Point2::new(0.5, 0.5),
        radius: 0.3,
    };
    let vals: Vec<f64> = pts.iter().map(|p| field.value(p)).collect();
    let st = Stencils2::new(&grid, &pts, &vals, &field, 3)
        .unwrap()
        .without_thinning();
    let mut ws = StencilWorkspace2::new();
    for id in 0..st.len() {
        let v = st.build(id, &mut ws).unwrap();
        let [rx, ry] = st.plan().window(id);
        let mut data = 0;
        for j in ry.clone() {
            for i in rx.clone() {
                data += grid.cell_points([i, j]).len();
            }
        }
        let mut seen = 0;
        for k in 0..v.points.len() {
            let c = grid.cell_of(&v.points[k]).unwrap();
            assert!(rx.contains(&c[0]) && ry.contains(&c[1]));
            if v.indices[k] == SYNTHETIC {
                assert!(v.synthetic[k]);
                assert_eq!(v.points[k], grid.cell_center(c));
                assert_eq!(v.values[k], field.value(&v.points[k]));
            } else {
                let i = v.indices[k] as usize;
                assert_eq!((v.points[k], v.values[k]), (pts[i], vals[i]));
                seen += 1;
            }
        }
        assert_eq!(seen, data); // every data point of its cells, once
        for corner in [
            v.owned.min,
            v.owned.max,
            Point2::new(v.owned.min.x, v.owned.max.y),
            Point2::new(v.owned.max.x, v.owned.min.y),
        ] {
            let k = v
                .points
                .iter()
                .position(|p| *p == corner)
                .expect("a corner");
            assert!(v.simplices.iter().any(|t| t.contains(&(k as u32))));
        }
        assert_eq!(st.owned_box(id), v.owned);
    }
    // Thinning keeps at most k data points per cell, and counts the rest.
    let thin = Stencils2::new(&grid, &pts, &vals, &field, 3)
        .unwrap()
        .with_max_points_per_cell(2);
    let s = thin.stats();
    assert!(s.thinned_points > 0);
    let want: usize = (0..grid.cell_count())
        .map(|i| grid.count(i).saturating_sub(2))
        .sum();
    assert_eq!(s.thinned_points, want);
    assert!(s.max_points <= 9 * 2 + 4);
    assert_eq!(
        Stencils2::new(&grid, &pts, &vals, &field, 3)
            .unwrap()
            .without_thinning()
            .stats()
            .thinned_points,
        0
    );
}

#[test]
fn build_if_skips_what_it_is_told_to() {
    let pts = datasets::uniform_square(5_000, 12);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let st = stencils_of(&grid, &pts, &vals);
    let (mut a, mut b) = (StencilWorkspace2::new(), StencilWorkspace2::new());
    let mut kept = 0;
    for id in 0..st.len() {
        let full = st.build(id, &mut a).unwrap();
        let keep = straddles(full.values, &[0.5]);
        match st
            .build_if(id, &mut b, |w| straddles(&w.values, &[0.5]))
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

/// The workspace's buffers stop growing once every stencil has been built once: the hot loop
/// allocates nothing in them after warm-up.
#[test]
fn workspace_buffers_do_not_grow_after_warm_up() {
    let pts = datasets::clustered_square(10_000, 13);
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let st = stencils_of(&grid, &pts, &vals);
    let mut ws = StencilWorkspace2::new();
    let caps = |ws: &StencilWorkspace2| {
        [
            ws.points.capacity(),
            ws.values.capacity(),
            ws.indices.capacity(),
            ws.lattice.capacity(),
        ]
    };
    for id in 0..st.len() {
        st.build(id, &mut ws).unwrap();
    }
    let warm = caps(&ws);
    for id in 0..st.len() {
        st.build(id, &mut ws).unwrap();
        assert_eq!(caps(&ws), warm, "stencil {id}");
    }
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(64))]
    /// For any grid shape and width: every 2×2 block of cells in some window, the owned
    /// rectangles tile T (areas add up, every stencil's corners are corner-cell centres), and
    /// `stencils_containing` agrees with the windows.
    #[test]
    fn plans_cover_and_tile(
        level in 1u8..6,
        corner in (0u32..32, 0u32..32),
        width in 2usize..6,
    ) {
        let s = 1.0 / 32.0;
        let pts = vec![
            Point2::new(0.0, 0.0),
            Point2::new((corner.0 as f64 + 0.5) * s, (corner.1 as f64 + 0.5) * s),
            Point2::new(0.5, 1.0),
        ];
        let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::fixed(level)).unwrap();
        let plan = isoscatter_mesh::plane::StencilPlan2::new(&grid, width);
        proptest::prop_assert_eq!(plan.uncovered_block(), None);
        // The plan's own invariants (cover and tiling), shared with 3D's plan.
        proptest::prop_assert_eq!(plan.sanity_check(), Ok(()));
        let t = grid.covered_box();
        let total: f64 = (0..plan.len())
            .map(|id| {
                let b = plan.owned_box(id);
                (b.max.x - b.min.x) * (b.max.y - b.min.y)
            })
            .sum();
        approx::assert_relative_eq!(total, (t.max.x - t.min.x) * (t.max.y - t.min.y), max_relative = 1e-12);
        let mut out = Vec::new();
        for i in 0..grid.cell_count() {
            let c = grid.coords(i);
            plan.stencils_containing(c, &mut out);
            let want: Vec<usize> = (0..plan.len())
                .filter(|&id| {
                    let w = plan.window(id);
                    w[0].contains(&c[0]) && w[1].contains(&c[1])
                })
                .collect();
            proptest::prop_assert_eq!(&out, &want);
        }
        for id in 0..plan.len() {
            let b = plan.owned_box(id);
            let cc = plan.corner_cells(id);
            proptest::prop_assert_eq!(grid.cell_center(cc[0]), b.min);
            proptest::prop_assert_eq!(grid.cell_center(cc[3]), b.max);
            proptest::prop_assert!(plan.owns(id, &b.min));
            proptest::prop_assert_eq!(plan.owner_of(&b.center()), Some(id));
        }
    }
}
