//! Both directions of the surface's accuracy against the generators' exact fields:
//! output → truth (the first-order distance `|F(x) − iso| / |∇F(x)|` of every output point to
//! the true isosurface) and truth → output (the share of points sampled on the true
//! isosurface with an output point within `radius`), plus the points outside the data's box.
//!
//! `cargo run --release --example coverage -- [buckyball|silicium|head|sphere|torus|all]
//! [spacing] [radius]` (lengths in units of the data's longest side; defaults 0.005 and 0.01,
//! the figures of the "Complete surfaces" issue). Silicium's coverage counts only true points
//! at least 5 % of the domain from the box's faces (its field is periodic: the surface runs
//! into every face). `sphere` and `torus` are exact distance fields sampled at 20,000
//! uniform and 20,000 clustered points.

use isoscatter::core::analytic::{SphereDistance, TorusDistance};
use isoscatter::core::datasets::{self, buckyball, head, silicium};
use isoscatter::{Aabb, Params, Point3, ScalarField, ScatteredData, Vector3};
use std::time::Instant;

#[path = "../tests/support/truth.rs"]
mod truth;
use truth::{distances, rms, truth_points, Grid};

#[allow(clippy::too_many_arguments)]
fn run(
    name: &str,
    data: &ScatteredData,
    truth: &dyn ScalarField,
    iso: f64,
    spacing: f64,
    radius: f64,
    interior: f64,
) {
    let mut params = Params::default();
    params.spacing = Some(spacing);
    let t = Instant::now();
    let (surface, report) = isoscatter::extract(data, &[iso], &params).expect("extract");
    let wall = t.elapsed().as_secs_f64();
    let b = data.bounds();
    let l = (b.max - b.min).max();
    let d = distances(surface.points.iter().map(|p| &p.position), truth, iso, l);
    let rms = rms(&d);
    let p99 = d.get(d.len() * 99 / 100).copied().unwrap_or(0.0);
    let outside = surface
        .points
        .iter()
        .filter(|p| !b.contains(&p.position))
        .count();
    let m = interior * l;
    let inner = Aabb::new(b.min + Vector3::new(m, m, m), b.max - Vector3::new(m, m, m));
    let tp = truth_points(truth, iso, &b, &inner, 20_000);
    let grid = Grid::new(surface.points.iter().map(|p| p.position), radius * l);
    let missed = tp
        .iter()
        .filter(|p| !grid.has_within(p, radius * l))
        .count();
    println!(
        "{name:<18} points {:>8} | out→truth rms {rms:.2e} p99 {p99:.2e} | truth→out covered {:.2} % of {} (radius {radius}) | outside data box {outside} | {wall:.2} s",
        surface.len(),
        100.0 * (1.0 - missed as f64 / tp.len().max(1) as f64),
        tp.len()
    );
    let _ = report;
}

fn analytic(name: &str, f: &dyn ScalarField, clustered: bool, spacing: f64, radius: f64) {
    let pts = if clustered {
        datasets::clustered_cube(20_000, 5)
    } else {
        datasets::uniform_cube(20_000, 5)
    };
    let vals = pts.iter().map(|p| f.value(p)).collect();
    let data = ScatteredData::new(pts, vals).expect("data");
    let tag = format!("{name}/{}", if clustered { "clustered" } else { "uniform" });
    run(&tag, &data, f, 0.0, spacing, radius, 0.0);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let which = args.get(1).map(String::as_str).unwrap_or("all");
    let spacing: f64 = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0.005);
    let radius: f64 = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(0.01);
    let all = which == "all";
    if all || which == "buckyball" {
        let data = buckyball::generate(1);
        let f = buckyball::Buckyball::new();
        run(
            "buckyball",
            &data,
            &f,
            buckyball::ISOVALUE,
            spacing,
            radius,
            0.0,
        );
    }
    if all || which == "silicium" {
        let data = silicium::generate(1);
        let f = silicium::Silicium::new();
        run(
            "silicium",
            &data,
            &f,
            silicium::ISOVALUE,
            spacing,
            radius,
            0.05,
        );
    }
    if all || which == "sphere" {
        let s = SphereDistance {
            center: Point3::new(0.5, 0.5, 0.5),
            radius: 0.3,
        };
        analytic("sphere", &s, false, spacing, radius);
        analytic("sphere", &s, true, spacing, radius);
    }
    if all || which == "torus" {
        let t = TorusDistance {
            center: Point3::new(0.5, 0.5, 0.5),
            major: 0.28,
            minor: 0.11,
        };
        analytic("torus", &t, false, spacing, radius);
        analytic("torus", &t, true, spacing, radius);
    }
    if all || which == "head" {
        let data = head::generate(1);
        let f = head::SheppLogan::new();
        run("head", &data, &f, head::ISOVALUE, spacing, radius, 0.0);
    }
}
