//! The contouring on analytic fields over hand-made Kuhn stencils (no Delaunay, no RBFs):
//! accuracy against the exact distance, normals, coverage (no holes), duplicates, ties,
//! several isovalues, triangles, determinism across thread counts, cancellation and sink
//! errors.

use isoscatter_contour::{
    run, ContourError, ContourParams, KuhnStencils, Sink, SinkError, Surface, SurfacePoint,
};
use isoscatter_core::analytic::{SphereDistance, TorusDistance};
use isoscatter_core::datasets::Rng;
use isoscatter_core::{Aabb, FnField, Normalization, Point3, ScalarField, Vector3};
use std::collections::HashMap;
use std::ops::ControlFlow;

const CELLS: usize = 24;

fn cube() -> Aabb {
    Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0))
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

fn params() -> ContourParams {
    ContourParams::for_cell_size(1.0 / CELLS as f64)
}

fn extract<F: ScalarField>(
    f: &F,
    isos: &[f64],
    p: &ContourParams,
) -> (Surface, isoscatter_contour::ContourReport) {
    let st = KuhnStencils::new(f, cube(), [CELLS; 3], 2);
    let mut s = Surface::new();
    let r = run(&st, f, isos, p, &Normalization::identity(), &mut s, None).unwrap();
    (s, r)
}

/// A uniform hash grid for nearest-neighbour queries within a radius.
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
    /// The distance to the nearest stored point if it is below `self.cell`, excluding `p`
    /// itself when `exclude_self`.
    fn nearest(&self, p: &Point3, exclude_self: bool) -> Option<f64> {
        let k = Self::key(p, self.cell);
        let mut best = f64::INFINITY;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.map.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        for q in v {
                            let d = (q - p).norm();
                            if exclude_self && q == p {
                                continue;
                            }
                            best = best.min(d);
                        }
                    }
                }
            }
        }
        (best < self.cell).then_some(best)
    }
}

fn on_sphere(n: usize, seed: u64) -> Vec<Vector3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| Vector3::new(r.normal(), r.normal(), r.normal()).normalize())
        .collect()
}

#[test]
fn sphere_points_are_within_tolerance_with_true_normals() {
    let s = sphere();
    let p = params();
    let (surf, rep) = extract(&s, &[0.0], &p);
    assert!(surf.len() > 1000);
    assert_eq!(rep.projected as usize, surf.len());
    assert_eq!(rep.dropped.total(), 0, "{:?}", rep.dropped);
    for q in &surf.points {
        let d = q.position - s.center;
        assert!((d.norm() - s.radius).abs() <= p.tolerance, "{}", d.norm());
        assert!((q.normal - d.normalize()).norm() < 1e-9);
        assert!(q.radius >= 0.7 * p.spacing && q.radius <= 1.23 * p.spacing);
    }
    // Density: about 1/h² to 1/(√3 h²) per area (sampling), area 4πr².
    let area = 4.0 * std::f64::consts::PI * s.radius * s.radius;
    let n = surf.len() as f64 * p.spacing * p.spacing / area;
    assert!((0.55..=1.05).contains(&n), "{n}");
}

#[test]
fn torus_points_are_within_tolerance_with_true_normals() {
    let t = torus();
    let p = params();
    let (surf, rep) = extract(&t, &[0.0], &p);
    assert!(surf.len() > 1000);
    assert_eq!(rep.dropped.total(), 0, "{:?}", rep.dropped);
    for q in &surf.points {
        let (f, g) = t.value_and_gradient(&q.position);
        assert!(f.abs() <= p.tolerance);
        assert!((q.normal - g).norm() < 1e-9);
    }
}

/// No holes: every point of the true surface has an output point within 2h; no duplicates:
/// the sampling lattice keeps samples of one projection axis h apart, and only where the axis
/// changes between neighbouring triangles may two samples come closer: we bound the fraction
/// of points with a neighbour closer than h/10 by 2 %, and forbid any closer than 1e-9.
fn check_cover_and_duplicates(surf: &Surface, truth: &[Point3], h: f64) {
    let grid = Grid::new(surf.points.iter().map(|p| p.position), 2.0 * h);
    for (i, t) in truth.iter().enumerate() {
        assert!(
            grid.nearest(t, false).is_some(),
            "hole at true point {i}: {t:?}"
        );
    }
    let near = Grid::new(surf.points.iter().map(|p| p.position), h);
    let mut close = 0;
    for p in &surf.points {
        if let Some(d) = near.nearest(&p.position, true) {
            assert!(d > 1e-9, "duplicate at {:?}", p.position);
            if d < 0.1 * h {
                close += 1;
            }
        }
    }
    let frac = close as f64 / surf.len() as f64;
    eprintln!(
        "{} points, {close} with a neighbour closer than h/10 ({:.2} %)",
        surf.len(),
        100.0 * frac
    );
    assert!(
        frac < 0.02,
        "{close} of {} points have a neighbour closer than h/10",
        surf.len()
    );
}

#[test]
fn sphere_has_no_holes_and_no_duplicates() {
    let s = sphere();
    let p = params();
    let (surf, _) = extract(&s, &[0.0], &p);
    let truth: Vec<Point3> = on_sphere(20_000, 7)
        .iter()
        .map(|d| s.center + d * s.radius)
        .collect();
    check_cover_and_duplicates(&surf, &truth, p.spacing);
}

#[test]
fn torus_has_no_holes_and_no_duplicates() {
    let t = torus();
    let p = params();
    let (surf, _) = extract(&t, &[0.0], &p);
    let mut r = Rng::new(11);
    let truth: Vec<Point3> = (0..20_000)
        .map(|_| {
            let (u, v) = (
                r.range(0.0, std::f64::consts::TAU),
                r.range(0.0, std::f64::consts::TAU),
            );
            let rho = t.major + t.minor * v.cos();
            t.center + Vector3::new(rho * u.cos(), rho * u.sin(), t.minor * v.sin())
        })
        .collect();
    check_cover_and_duplicates(&surf, &truth, p.spacing);
}

#[test]
fn a_plane_through_lattice_points_is_sampled_exactly_once() {
    // z = 9/16 passes exactly through lattice points (vertex values exactly at the isovalue:
    // the tie rule) and the diagonal edges of the Kuhn cubes pass through sample lattice
    // points (the top-left rule). The plane inside the cube must get exactly one sample per
    // lattice point of the 48 × 48 sample lattice: no crack, no duplicate.
    let plane = FnField::new(|p: &Point3| p.z - 9.0 / 16.0, |_: &Point3| Vector3::z());
    let st = KuhnStencils::new(&plane, cube(), [16; 3], 2);
    let p = ContourParams::for_cell_size(1.0 / 16.0);
    let mut s = Surface::new();
    let rep = run(
        &st,
        &plane,
        &[0.0],
        &p,
        &Normalization::identity(),
        &mut s,
        None,
    )
    .unwrap();
    assert_eq!(s.len(), 48 * 48, "{rep:?}");
    let mut keys: Vec<(i64, i64)> = s
        .points
        .iter()
        .map(|q| {
            assert_eq!(q.position.z, 9.0 / 16.0);
            (
                (q.position.x * 96.0).round() as i64,
                (q.position.y * 96.0).round() as i64,
            )
        })
        .collect();
    keys.sort_unstable();
    keys.dedup();
    assert_eq!(keys.len(), 48 * 48);
}

#[test]
fn several_isovalues_in_one_pass() {
    let s = sphere();
    let p = params();
    let isos = [-0.1, 0.0, 0.1];
    let (surf, rep) = extract(&s, &isos, &p);
    assert_eq!(surf.isovalues, isos);
    for (i, iso) in isos.iter().enumerate() {
        let r = s.radius + iso;
        let pts: Vec<&SurfacePoint> = surf.points_of(i as u32).collect();
        assert_eq!(pts.len() as u64, rep.points_per_isovalue[i]);
        for q in &pts {
            assert!(((q.position - s.center).norm() - r).abs() <= p.tolerance);
        }
    }
    // Counts grow with the area (r²) within the sampling's density spread.
    let ratio = rep.points_per_isovalue[2] as f64 / rep.points_per_isovalue[0] as f64;
    assert!((ratio / 4.0 - 1.0).abs() < 0.15, "{ratio}");
}

#[test]
fn triangles_have_projected_vertices() {
    let t = torus();
    let mut p = params();
    p.triangles = true;
    let (surf, rep) = extract(&t, &[0.0], &p);
    assert!(!surf.triangles.is_empty());
    assert_eq!(rep.triangles_emitted as usize, surf.triangles.len());
    for tri in &surf.triangles {
        for v in &tri.vertices {
            assert!(t.value(v).abs() <= p.tolerance);
        }
        let n = (tri.vertices[1] - tri.vertices[0]).cross(&(tri.vertices[2] - tri.vertices[0]));
        let c = Point3::from(
            (tri.vertices[0].coords + tri.vertices[1].coords + tri.vertices[2].coords) / 3.0,
        );
        if n.norm() > 1e-12 {
            assert!(n.dot(&t.gradient(&c)) > 0.0, "triangle faces downhill");
        }
    }
    // The triangle soup covers about the torus's area (2π R · 2π r).
    let area: f64 = surf
        .triangles
        .iter()
        .map(|t| {
            0.5 * (t.vertices[1] - t.vertices[0])
                .cross(&(t.vertices[2] - t.vertices[0]))
                .norm()
        })
        .sum();
    let truth = 4.0 * std::f64::consts::PI.powi(2) * t.major * t.minor;
    assert!((area / truth - 1.0).abs() < 0.05, "{area} vs {truth}");
}

fn bits(s: &Surface) -> Vec<u64> {
    s.points
        .iter()
        .flat_map(|p| {
            [
                p.position.x,
                p.position.y,
                p.position.z,
                p.normal.x,
                p.normal.y,
                p.normal.z,
                p.radius,
            ]
            .map(f64::to_bits)
            .into_iter()
            .chain([p.iso as u64])
        })
        .collect()
}

#[test]
fn output_does_not_depend_on_threads_or_batches() {
    let t = torus();
    let mut p = params();
    p.triangles = true;
    let pool = |k| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    let (a, ra) = pool(1).install(|| extract(&t, &[0.0, 0.02], &p));
    let (b, rb) = pool(2).install(|| extract(&t, &[0.0, 0.02], &p));
    p.batch_size = 7;
    let (c, _) = pool(2).install(|| extract(&t, &[0.0, 0.02], &p));
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(bits(&a), bits(&c));
    assert_eq!(a.triangles, b.triangles);
    assert_eq!(
        (ra.samples, ra.projected, ra.dropped),
        (rb.samples, rb.projected, rb.dropped)
    );
}

#[test]
fn world_coordinates_scale_positions_and_radii() {
    let s = sphere();
    let map = Normalization {
        origin: Point3::new(10.0, -5.0, 2.0),
        scale: 0.5,
    };
    let st = KuhnStencils::new(&s, cube(), [CELLS; 3], 2);
    let p = params();
    let mut surf = Surface::new();
    run(&st, &s, &[0.0], &p, &map, &mut surf, None).unwrap();
    let world_center = map.to_world(&s.center);
    for q in &surf.points {
        assert!(((q.position - world_center).norm() - 0.6).abs() < 1e-5);
        assert!(q.radius >= 1.4 * p.spacing);
    }
}

#[test]
fn progress_can_cancel() {
    let s = sphere();
    let st = KuhnStencils::new(&s, cube(), [CELLS; 3], 2);
    let mut p = params();
    p.batch_size = 100;
    let mut calls = Vec::new();
    let mut cb = |pr: &isoscatter_contour::Progress| {
        calls.push(pr.stencils_done);
        if pr.stencils_done >= 300 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let mut surf = Surface::new();
    let r = run(
        &st,
        &s,
        &[0.0],
        &p,
        &Normalization::identity(),
        &mut surf,
        Some(&mut cb),
    );
    assert!(
        matches!(
            r,
            Err(ContourError::Cancelled {
                stencils_done: 300,
                stencils_total: 1728
            })
        ),
        "{r:?}"
    );
    assert_eq!(calls, vec![100, 200, 300]);
}

struct Failing(usize);
impl Sink for Failing {
    fn points(&mut self, pts: &[SurfacePoint]) -> Result<(), SinkError> {
        self.0 += pts.len();
        if self.0 > 100 {
            return Err("disk full".into());
        }
        Ok(())
    }
}

#[test]
fn sink_errors_stop_the_run() {
    let s = sphere();
    let st = KuhnStencils::new(&s, cube(), [CELLS; 3], 2);
    let r = run(
        &st,
        &s,
        &[0.0],
        &params(),
        &Normalization::identity(),
        &mut Failing(0),
        None,
    );
    match r {
        Err(ContourError::Sink { source, .. }) => assert_eq!(source.to_string(), "disk full"),
        other => panic!("{other:?}"),
    }
    let bad = run(
        &st,
        &s,
        &[f64::NAN],
        &params(),
        &Normalization::identity(),
        &mut Surface::new(),
        None,
    );
    assert!(matches!(
        bad,
        Err(ContourError::NonFiniteIsovalue { index: 0, .. })
    ));
}

#[test]
fn an_isovalue_outside_the_range_gives_an_empty_surface() {
    let s = sphere();
    let (surf, rep) = extract(&s, &[5.0], &params());
    assert!(surf.is_empty());
    assert_eq!(rep.triangles, 0);
    assert_eq!(rep.stencils, 1728);
    assert_eq!(rep.stencils_skipped, 1728);
    assert_eq!(rep.tets, 0);
}
