//! The trust region (`Params::trust`) on a non-convex data set: uniform points in the unit
//! cube with one quarter column removed (x > 0.55 and y > 0.55), the isosurface a sphere
//! that passes through the removed part. Without the region the surface is extrapolated
//! there; with it, every vertex lies near the data, the cut is a subset of the full mesh, and
//! the mesh is edge-manifold with its boundary counted.

use isoscatter::contour::check_mesh;
use isoscatter::core::analytic::SphereDistance;
use isoscatter::core::datasets;
use isoscatter::core::{BinningGrid, Normalization, Octree, TrustRegion};
use isoscatter::{extract_into, Options, Params, Point3, ScalarField, ScatteredData, Surface};
use std::collections::{HashMap, HashSet};

const K: f64 = 1.5;

fn data() -> ScatteredData {
    let sphere = SphereDistance {
        center: Point3::new(0.5, 0.5, 0.5),
        radius: 0.35,
    };
    let pts: Vec<Point3> = datasets::uniform_cube(30_000, 7)
        .into_iter()
        .filter(|p| !(p.x > 0.55 && p.y > 0.55))
        .collect();
    let vals = pts.iter().map(|p| sphere.value(p)).collect();
    ScatteredData::new(pts, vals).unwrap()
}

fn extract(data: &ScatteredData, trust: Option<f64>) -> (Surface, isoscatter::Report) {
    let mut params = Params::default();
    params.trust = trust;
    let mut o = Options::default();
    o.mesh = true;
    let mut s = Surface::new();
    let r = extract_into(data, &[0.0], &params, &mut s, o).unwrap();
    (s, r)
}

/// The distance from `p` to the nearest data point (brute force).
fn nearest(data: &ScatteredData, p: &Point3) -> f64 {
    data.positions()
        .iter()
        .map(|q| (q - p).norm())
        .fold(f64::INFINITY, f64::min)
}

fn bits(p: &Point3) -> [u64; 3] {
    [p.x.to_bits(), p.y.to_bits(), p.z.to_bits()]
}

#[test]
fn the_trust_region_cuts_the_extrapolated_surface_and_only_it() {
    let data = data();
    let (full, rf) = extract(&data, None);
    let (cut, rc) = extract(&data, Some(K));

    // The largest local spacing of the data (unit cube = world here, up to the fit's scale).
    let norm = Normalization::fit(&data.bounds());
    let unit: Vec<Point3> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
    let tree = Octree::new(&unit);
    let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
    let t = TrustRegion::new(&grid, &unit, K);
    let s_max = (0..grid.cell_count())
        .filter(|&i| grid.count(i) > 0)
        .map(|i| t.spacing_at(grid.coords(i)))
        .fold(0.0, f64::max);
    let h = rc.contour.lattice_step;
    let bound = norm.length_to_world(K * s_max + 0.5 * 3f64.sqrt() * h) * (1.0 + 1e-9);
    eprintln!(
        "spacing max {s_max:.4}, step {h:.4}, bound {bound:.4}; points {} -> {}, cells cut {}, \
         boundary edges {}",
        full.len(),
        cut.len(),
        rc.contour.cells_cut,
        rc.contour.boundary_edges
    );

    // Without the region, the sphere is extrapolated deep into the removed quarter.
    let far = |s: &Surface| {
        s.points
            .iter()
            .filter(|p| nearest(&data, &p.position) > bound)
            .count()
    };
    assert!(
        far(&full) > 50,
        "the full surface should reach into the hole: {}",
        far(&full)
    );
    assert_eq!(rf.contour.cells_cut, 0);
    // With it, no vertex lies farther from the data than the region allows.
    assert_eq!(far(&cut), 0);
    assert!(rc.contour.cells_cut > 0);
    assert!(cut.len() < full.len());
    // Elsewhere the surface is unchanged: every face of the cut mesh is a face of the full one.
    let faces = |s: &Surface| -> HashSet<[[u64; 3]; 3]> {
        let m = s.mesh(0);
        m.faces
            .iter()
            .map(|f| f.map(|i| bits(&m.vertices[i as usize].position)))
            .collect()
    };
    let (ff, fc) = (faces(&full), faces(&cut));
    assert!(fc.is_subset(&ff));
    assert!(fc.len() < ff.len());
    // Edge-manifold: every edge in one or two faces, the one-face edges counted by the report.
    let m = cut.mesh(0);
    let mut uses: HashMap<(u32, u32), u32> = HashMap::new();
    for f in &m.faces {
        for k in 0..3 {
            let (a, b) = (f[k], f[(k + 1) % 3]);
            *uses.entry((a.min(b), a.max(b))).or_default() += 1;
        }
    }
    assert!(uses.values().all(|&n| n <= 2));
    let open = uses.values().filter(|&&n| n == 1).count() as u64;
    assert!(open > 0);
    assert_eq!(open, rc.contour.boundary_edges);
    let c = check_mesh(&m, None);
    assert_eq!(c.boundary_edges as u64, open, "{c:?}");
}

#[test]
fn a_trust_factor_out_of_range_is_refused() {
    let data = data();
    for k in [0.0, -1.0, 4.5, f64::NAN, f64::INFINITY] {
        let mut params = Params::default();
        params.trust = Some(k);
        let mut s = Surface::new();
        let e = extract_into(&data, &[0.0], &params, &mut s, Options::default());
        assert!(e.is_err(), "trust {k} accepted");
        assert!(s.is_empty());
    }
}
