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
use isoscatter::core::datasets::{self, buckyball, head, silicium, Rng};
use isoscatter::{Aabb, Params, Point3, ScalarField, ScatteredData, Vector3};
use std::collections::HashMap;
use std::time::Instant;

/// Points on `truth = iso` inside `inner`: random starts in `bounds`, Newton onto the surface.
fn truth_points(
    truth: &dyn ScalarField,
    iso: f64,
    bounds: &Aabb,
    inner: &Aabb,
    n: usize,
) -> Vec<Point3> {
    let mut r = Rng::new(99);
    let l = (bounds.max - bounds.min).max();
    let mut out = Vec::with_capacity(n);
    let mut tries = 0;
    while out.len() < n && tries < 200 * n {
        tries += 1;
        let mut p = Point3::from([0, 1, 2].map(|a| r.range(bounds.min[a], bounds.max[a])));
        let start = p;
        let mut ok = false;
        for _ in 0..30 {
            let (f, g) = truth.value_and_gradient(&p);
            let g2 = g.norm_squared();
            if !(g2 > 0.0 && g2.is_finite()) {
                break;
            }
            if (f - iso).abs() <= 1e-10 * g2.sqrt() * l {
                ok = true;
                break;
            }
            p -= g * ((f - iso) / g2);
        }
        if ok && (p - start).norm() < 0.05 * l && inner.contains(&p) {
            out.push(p);
        }
    }
    out
}

struct Grid {
    cell: f64,
    map: HashMap<[i64; 3], Vec<Point3>>,
}

impl Grid {
    fn new(pts: impl Iterator<Item = Point3>, cell: f64) -> Self {
        let mut map: HashMap<[i64; 3], Vec<Point3>> = HashMap::new();
        for p in pts {
            map.entry(Self::key(&p, cell)).or_default().push(p);
        }
        Self { cell, map }
    }
    fn key(p: &Point3, cell: f64) -> [i64; 3] {
        [0, 1, 2].map(|a| (p[a] / cell).floor() as i64)
    }
    fn has_within(&self, p: &Point3, r: f64) -> bool {
        let k = Self::key(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.map.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if v.iter().any(|q| (q - p).norm() <= r) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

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
    let mut d: Vec<f64> = surface
        .points
        .iter()
        .map(|p| {
            let (f, g) = truth.value_and_gradient(&p.position);
            (f - iso).abs() / g.norm() / l
        })
        .collect();
    d.sort_by(|a, b| a.total_cmp(b));
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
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
