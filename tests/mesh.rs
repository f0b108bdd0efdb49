//! The welded mesh end to end, over Delaunay stencils and the MPU interpolant: the buckyball
//! analog (closed surfaces inside the data) and a gyroid cut by the data's box (a surface
//! with boundary on the box). Edge-manifold up to the box, no self-intersection, the area
//! against the true field's own mesh, the distance to the truth, and the bytes with 1 and 2
//! threads.

use isoscatter::contour::{check_mesh, self_intersections};
use isoscatter::core::analytic::Gyroid;
use isoscatter::core::datasets::{self, buckyball};
use isoscatter::{extract_into, extract_with_field, Options, Params, ScalarField, ScatteredData};
use isoscatter::{Surface, SurfacePoint};

fn meshed(data: &ScatteredData, iso: f64, params: &Params) -> Surface {
    let mut s = Surface::new();
    let mut o = Options::default();
    o.mesh = true;
    extract_into(data, &[iso], params, &mut s, o).unwrap();
    s
}

fn truth_meshed<F: ScalarField>(data: &ScatteredData, f: &F, iso: f64, params: &Params) -> Surface {
    let mut s = Surface::new();
    let mut o = Options::default();
    o.mesh = true;
    extract_with_field(data, f, &[iso], params, &mut s, o).unwrap();
    s
}

/// The area-weighted RMS of the first-order distance to `truth = iso`, sampled at the
/// faces' centroids, in units of `scale`.
fn area_rms<F: ScalarField>(s: &Surface, truth: &F, iso: f64, scale: f64) -> f64 {
    let m = s.mesh(0);
    let (mut sum, mut area) = (0.0, 0.0);
    for f in &m.faces {
        let v = f.map(|i| m.vertices[i as usize].position);
        let a = 0.5 * (v[1] - v[0]).cross(&(v[2] - v[0])).norm();
        let c = isoscatter::Point3::from((v[0].coords + v[1].coords + v[2].coords) / 3.0);
        let (fv, g) = truth.value_and_gradient(&c);
        let d = (fv - iso).abs() / g.norm() / scale;
        sum += a * d * d;
        area += a;
    }
    (sum / area).sqrt()
}

fn point_rms<F: ScalarField>(s: &Surface, truth: &F, iso: f64, scale: f64) -> f64 {
    let d2: f64 = s
        .points
        .iter()
        .map(|p: &SurfacePoint| {
            let (fv, g) = truth.value_and_gradient(&p.position);
            ((fv - iso).abs() / g.norm() / scale).powi(2)
        })
        .sum();
    (d2 / s.len() as f64).sqrt()
}

#[test]
fn the_buckyball_mesh_is_closed_oriented_and_embedded() {
    let data = buckyball::generate(1);
    let truth = buckyball::Buckyball::new();
    let b = data.bounds();
    let l = (b.max - b.min).max();
    let mut params = Params::default();
    params.spacing = Some(0.01);
    let s = meshed(&data, buckyball::ISOVALUE, &params);
    let m = s.mesh(0);
    let c = check_mesh(&m, Some((&b, 1e-9 * l)));
    eprintln!("buckyball: {c:?}");
    assert!(c.is_watertight(), "{c:?}");
    assert_eq!(self_intersections(&m, 0.02 * l), 0);
    for p in &s.points {
        assert!(b.contains(&p.position), "a point outside the data's box");
    }
    // The true field's own mesh over the same lattice: the area of the interpolant's
    // surface is within 0.5 % of it (measured +0.061 %; the mesh of an exact field is within
    // 0.011 % of the true area at this step, see the contour crate's tests). The cage has
    // genus 31 (32 rings): Euler characteristic -60.
    let t = truth_meshed(&data, &truth, buckyball::ISOVALUE, &params);
    let ct = check_mesh(&t.mesh(0), Some((&b, 1e-9 * l)));
    assert!(ct.is_watertight(), "{ct:?}");
    let ratio = c.area / ct.area;
    eprintln!("area {} vs the truth's {} ({ratio})", c.area, ct.area);
    assert!((ratio - 1.0).abs() < 0.005, "{ratio}");
    assert_eq!(c.euler, -60, "{c:?}");
    // The faces lie no farther from the truth than the points do (area-weighted).
    let (ar, pr) = (
        area_rms(&s, &truth, buckyball::ISOVALUE, l),
        point_rms(&s, &truth, buckyball::ISOVALUE, l),
    );
    eprintln!("distance to the truth: faces {ar:.3e}, points {pr:.3e}");
    assert!(ar <= 1.1 * pr, "{ar} vs {pr}");
}

#[test]
fn a_gyroid_cut_by_the_box_has_its_boundary_on_the_box_only() {
    let g = Gyroid { period: 0.5 };
    let pts = datasets::uniform_cube(20_000, 3);
    let vals = pts.iter().map(|p| g.value(p)).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let b = data.bounds();
    let mut params = Params::default();
    params.spacing = Some(0.01);
    let s = meshed(&data, 0.0, &params);
    let m = s.mesh(0);
    let c = check_mesh(&m, Some((&b, 1e-12)));
    eprintln!("gyroid: {c:?}");
    assert!(c.is_watertight(), "{c:?}");
    assert!(c.boundary_edges > 100, "the box cuts the gyroid");
    assert_eq!(self_intersections(&m, 0.02), 0);
    let t = truth_meshed(&data, &g, 0.0, &params);
    let ct = check_mesh(&t.mesh(0), Some((&b, 1e-12)));
    let ratio = c.area / ct.area;
    eprintln!("area {} vs the truth's {} ({ratio})", c.area, ct.area);
    // Within 0.5 % (measured -0.083 %).
    assert!((ratio - 1.0).abs() < 0.005, "{ratio}");
}

#[test]
fn mesh_bytes_do_not_depend_on_threads() {
    let data = buckyball::generate(2);
    let params = Params::default();
    let pool = |k| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    let a = pool(1).install(|| meshed(&data, 0.5, &params));
    let b = pool(2).install(|| meshed(&data, 0.5, &params));
    assert_eq!(a, b);
    assert!(!a.faces.is_empty());
}
