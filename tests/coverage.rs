//! Both directions of the surface's accuracy, end to end (Delaunay stencils, the MPU
//! interpolant, the lattice mesh), on exact sphere and torus distance fields sampled at
//! 20,000 uniform and 20,000 clustered points, at the default lattice step: output → truth
//! (the RMS first-order distance of the points to the true surface) and truth → output (the
//! share of points sampled on the true surface with an output point within one step).

mod support;
use support::truth::{distances, rms, truth_points, Grid};

use isoscatter::core::analytic::{SphereDistance, TorusDistance};
use isoscatter::core::datasets;
use isoscatter::{extract, Params, Point3, ScalarField, ScatteredData};

fn check(name: &str, f: &dyn ScalarField, clustered: bool, max_rms: f64, min_cover: f64) {
    let pts = if clustered {
        datasets::clustered_cube(20_000, 5)
    } else {
        datasets::uniform_cube(20_000, 5)
    };
    let vals = pts.iter().map(|p| f.value(p)).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let (surface, report) = extract(&data, &[0.0], &Params::default()).unwrap();
    let b = data.bounds();
    let l = (b.max - b.min).max();
    let h = report.contour.lattice_step * l;
    let d = distances(surface.points.iter().map(|p| &p.position), f, 0.0, l);
    let truth = truth_points(f, 0.0, &b, &b, 5_000);
    let grid = Grid::new(surface.points.iter().map(|p| p.position), h);
    let covered = truth.iter().filter(|p| grid.has_within(p, h)).count();
    let cover = covered as f64 / truth.len() as f64;
    eprintln!(
        "{name} {}: {} points, out→truth rms {:.2e}, truth→out {:.2} % of {} within h = {h:.4}",
        if clustered { "clustered" } else { "uniform" },
        surface.len(),
        rms(&d),
        100.0 * cover,
        truth.len()
    );
    assert!(truth.len() > 4_000);
    assert!(rms(&d) <= max_rms, "{name}: out→truth rms {:.2e}", rms(&d));
    assert!(cover >= min_cover, "{name}: truth→out {:.4}", cover);
    assert!(surface.points.iter().all(|p| b.contains(&p.position)));
}

fn sphere() -> SphereDistance {
    SphereDistance {
        center: Point3::new(0.5, 0.5, 0.5),
        radius: 0.3,
    }
}

fn torus() -> TorusDistance {
    TorusDistance {
        center: Point3::new(0.5, 0.5, 0.5),
        major: 0.28,
        minor: 0.11,
    }
}

#[test]
fn sphere_uniform_both_ways() {
    check("sphere", &sphere(), false, 2e-4, 1.0); // measured 4.9e-5, 100 %
}

#[test]
fn sphere_clustered_both_ways() {
    check("sphere", &sphere(), true, 2e-3, 0.995); // measured 7.8e-4, 100 %
}

#[test]
fn torus_uniform_both_ways() {
    check("torus", &torus(), false, 4e-4, 1.0); // measured 1.3e-4, 100 %
}

#[test]
fn torus_clustered_both_ways() {
    check("torus", &torus(), true, 7e-3, 0.99); // measured 3.3e-3, 99.92 %
}
