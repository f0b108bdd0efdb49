//! Degenerate corpus for `Delaunay3`: lattices, cospherical, coplanar and thin sets,
//! duplicates and random sets, each checked by `sanity_check` and by counts that must hold.

use isoscatter_core::datasets::{uniform_cube, Rng};
use isoscatter_core::{Degeneracy, Point3};
use isoscatter_mesh::{Delaunay3, DelaunayError};

fn p(x: f64, y: f64, z: f64) -> Point3 {
    Point3::new(x, y, z)
}

/// Tetrahedrizes, checks every invariant, and returns the tets.
fn run(pts: &[Point3]) -> Vec<[u32; 4]> {
    let mut dt = Delaunay3::new();
    dt.triangulate(pts).expect("triangulate");
    dt.sanity_check(pts)
        .unwrap_or_else(|e| panic!("sanity: {e}"));
    dt.tets().to_vec()
}

fn volume(pts: &[Point3], tets: &[[u32; 4]]) -> f64 {
    tets.iter()
        .map(|t| {
            let [a, b, c, d] = t.map(|i| pts[i as usize]);
            (b - a).dot(&(c - a).cross(&(d - a))) / 6.0
        })
        .sum()
}

fn lattice(n: usize, step: f64, offset: f64) -> Vec<Point3> {
    let mut v = Vec::new();
    for k in 0..n {
        for j in 0..n {
            for i in 0..n {
                v.push(p(
                    (i as f64 + offset) * step,
                    (j as f64 + offset) * step,
                    (k as f64 + offset) * step,
                ));
            }
        }
    }
    v
}

#[test]
fn cube_corners() {
    let pts = lattice(2, 1.0, 0.0);
    let t = run(&pts);
    // A cube splits into 5 or 6 tetrahedra; the total volume is 1.
    assert!(t.len() == 5 || t.len() == 6, "{} tets", t.len());
    approx::assert_relative_eq!(volume(&pts, &t), 1.0, epsilon = 1e-12);
}

#[test]
fn cube_corners_with_centre() {
    let mut pts = lattice(2, 1.0, 0.0);
    pts.push(p(0.5, 0.5, 0.5));
    let t = run(&pts);
    assert_eq!(t.len(), 12);
    assert!(t.iter().all(|t| t.contains(&8)));
    approx::assert_relative_eq!(volume(&pts, &t), 1.0, epsilon = 1e-12);
}

#[test]
fn lattices_3_to_10() {
    let mut dt = Delaunay3::new();
    for n in 3..=10 {
        let pts = lattice(n, 1.0, 0.0);
        dt.triangulate(&pts).unwrap();
        dt.sanity_check(&pts)
            .unwrap_or_else(|e| panic!("{n}³: {e}"));
        let side = (n - 1) as f64;
        approx::assert_relative_eq!(volume(&pts, dt.tets()), side.powi(3), max_relative = 1e-12);
        // Each unit cube holds 5 or 6 tets.
        let cubes = (n - 1).pow(3);
        assert!(dt.tets().len() >= 5 * cubes && dt.tets().len() <= 6 * cubes);
        assert_eq!(dt.num_vertices(), n * n * n);
    }
}

#[test]
fn voxel_centres() {
    // (i + ½)·0.1 is rounded: the 8 corners of a voxel are only nearly cospherical.
    for n in [3, 5, 7] {
        let pts = lattice(n, 0.1, 0.5);
        let t = run(&pts);
        let side = (n - 1) as f64 * 0.1;
        approx::assert_relative_eq!(volume(&pts, &t), side.powi(3), max_relative = 1e-9);
    }
}

#[test]
fn partial_lattices_plus_random() {
    let mut rng = Rng::new(7);
    for trial in 0..20 {
        let mut pts: Vec<Point3> = lattice(5, 0.25, 0.0)
            .into_iter()
            .filter(|_| rng.uniform() < 0.6)
            .collect();
        for _ in 0..10 + trial {
            pts.push(p(rng.uniform(), rng.uniform(), rng.uniform()));
        }
        run(&pts);
    }
}

#[test]
fn coplanar_grid_with_points_above() {
    let mut pts = Vec::new();
    for j in 0..6 {
        for i in 0..6 {
            pts.push(p(i as f64, j as f64, 0.0));
        }
    }
    // A single point above first, then more, some coplanar with each other.
    pts.push(p(2.5, 2.5, 1.0));
    run(&pts);
    pts.push(p(0.0, 0.0, 2.0));
    pts.push(p(5.0, 5.0, 2.0));
    pts.push(p(0.0, 5.0, 2.0));
    pts.push(p(2.0, 3.0, 2.0));
    run(&pts);
    // The same points with the off-plane one first (the initial simplex then is not planar-first).
    pts.rotate_right(5);
    run(&pts);
}

#[test]
fn thin_slab() {
    let mut rng = Rng::new(11);
    let pts: Vec<Point3> = (0..300)
        .map(|_| p(rng.uniform(), rng.uniform(), 1e-9 * rng.uniform()))
        .collect();
    let t = run(&pts);
    assert!(!t.is_empty());
}

#[test]
fn integer_points_on_one_sphere() {
    // All integer points with x² + y² + z² = 50 (radius √50): many cospherical quintuples.
    let mut pts = Vec::new();
    for x in -8i32..=8 {
        for y in -8i32..=8 {
            for z in -8i32..=8 {
                if x * x + y * y + z * z == 50 {
                    pts.push(p(x as f64, y as f64, z as f64));
                }
            }
        }
    }
    assert!(pts.len() > 50);
    let t = run(&pts);
    assert!(!t.is_empty());
    // With the centre added, every tet is a cone from the centre.
    pts.push(p(0.0, 0.0, 0.0));
    let c = (pts.len() - 1) as u32;
    let t = run(&pts);
    assert!(t.iter().all(|t| t.contains(&c)));
}

#[test]
fn exact_duplicates() {
    let mut pts = uniform_cube(60, 5);
    let base = pts.len();
    for i in 0..20 {
        pts.push(pts[i * 3]);
    }
    pts.push(p(-0.0, 0.0, 0.0));
    pts.push(p(0.0, -0.0, 0.0));
    let mut dt = Delaunay3::new();
    dt.triangulate(&pts).unwrap();
    dt.sanity_check(&pts).unwrap();
    assert_eq!(dt.num_vertices(), base + 1);
    let used: std::collections::BTreeSet<u32> = dt.tets().iter().flatten().copied().collect();
    assert!(used
        .iter()
        .all(|&i| (i as usize) < base || i as usize == base + 20));
    assert_eq!(used.len(), base + 1);
    assert_eq!(dt.representative(base + 3), Some(9));
    assert_eq!(dt.representative(base + 21), Some(base as u32 + 20));
}

#[test]
fn random_sets_of_50_and_300() {
    let mut dt = Delaunay3::new();
    for seed in 0..20 {
        for n in [50, 300] {
            let pts = uniform_cube(n, seed);
            dt.triangulate(&pts).unwrap();
            dt.sanity_check(&pts).unwrap();
            assert_eq!(dt.num_vertices(), n);
        }
    }
}

#[test]
fn lower_dimensional_input_is_an_error() {
    let mut dt = Delaunay3::new();
    let e = |pts: &[Point3], dt: &mut Delaunay3| dt.triangulate(pts).unwrap_err();
    use DelaunayError::NotThreeDimensional as N;
    assert_eq!(e(&[], &mut dt), N(Degeneracy::Coincident));
    assert_eq!(
        e(&[p(1.0, 2.0, 3.0); 5], &mut dt),
        N(Degeneracy::Coincident)
    );
    let line: Vec<_> = (0..9).map(|i| p(i as f64, 2.0 * i as f64, 1.0)).collect();
    assert_eq!(e(&line, &mut dt), N(Degeneracy::Collinear));
    let plane: Vec<_> = (0..30)
        .map(|i| p((i % 7) as f64, (i / 7) as f64, 3.0))
        .collect();
    assert_eq!(e(&plane, &mut dt), N(Degeneracy::Coplanar));
    assert!(dt.tets().is_empty());
    assert!(dt.sanity_check(&plane).is_err());
    let mut bad = uniform_cube(10, 1);
    bad[4].y = f64::NAN;
    assert_eq!(e(&bad, &mut dt), DelaunayError::NonFinite { index: 4 });
    // The object is still usable afterwards.
    let good = uniform_cube(10, 1);
    dt.triangulate(&good).unwrap();
    dt.sanity_check(&good).unwrap();
}

#[test]
fn large_sets_use_brio_and_stay_valid() {
    let mut dt = Delaunay3::new();
    let pts = uniform_cube(20_000, 3);
    dt.triangulate(&pts).unwrap();
    dt.sanity_check(&pts).unwrap();
    let mut lat = lattice(12, 1.0, 0.0);
    lat.extend(
        uniform_cube(500, 9)
            .iter()
            .map(|q| p(11.0 * q.x, 11.0 * q.y, 11.0 * q.z)),
    );
    dt.triangulate(&lat).unwrap();
    dt.sanity_check(&lat).unwrap();
}

#[test]
fn deterministic() {
    let pts = uniform_cube(3000, 21);
    let mut a = Delaunay3::new();
    let mut b = Delaunay3::new();
    a.triangulate(&uniform_cube(100, 1)).unwrap(); // a different history
    a.triangulate(&pts).unwrap();
    b.triangulate(&pts).unwrap();
    assert_eq!(a.tets(), b.tets());
}
