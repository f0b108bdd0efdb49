//! The contouring on analytic fields over hand-made Kuhn stencils (no Delaunay, no RBFs):
//! accuracy against the exact distance, normals, coverage both ways (no holes), the welded
//! mesh (watertight, oriented, Euler characteristic, area, no self-intersection), seams
//! (the output does not depend on how the domain is cut into blocks), ties, several
//! isovalues, determinism across thread counts, cancellation and sink errors.

use isoscatter_contour::{check_mesh, self_intersections};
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
    let mut p = ContourParams::for_cell_size(1.0 / CELLS as f64);
    p.mesh = true;
    p
}

fn extract<F: ScalarField>(
    f: &F,
    isos: &[f64],
    p: &ContourParams,
) -> (Surface, isoscatter_contour::ContourReport) {
    extract_blocks(f, isos, p, 2)
}

fn extract_blocks<F: ScalarField>(
    f: &F,
    isos: &[f64],
    p: &ContourParams,
    block: usize,
) -> (Surface, isoscatter_contour::ContourReport) {
    let st = KuhnStencils::new(f, cube(), [CELLS; 3], block);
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

fn torus_points(t: &TorusDistance, n: usize, seed: u64) -> Vec<Point3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            // Area-uniform on the torus: accept v with probability (R + r cos v) / (R + r).
            loop {
                let (u, v) = (
                    r.range(0.0, std::f64::consts::TAU),
                    r.range(0.0, std::f64::consts::TAU),
                );
                let rho = t.major + t.minor * v.cos();
                if r.range(0.0, t.major + t.minor) <= rho {
                    break t.center + Vector3::new(rho * u.cos(), rho * u.sin(), t.minor * v.sin());
                }
            }
        })
        .collect()
}

/// Coverage both ways: every true surface point has an output point within `h` (the splat
/// radius: every point of the mesh is within `h` of a vertex), and every output point lies
/// within the tolerance of the truth (checked by the caller).
fn check_cover(surf: &Surface, truth: &[Point3], h: f64) {
    let grid = Grid::new(surf.points.iter().map(|p| p.position), h);
    let holes = truth
        .iter()
        .filter(|t| grid.nearest(t, false).is_none())
        .count();
    assert_eq!(
        holes,
        0,
        "{holes} of {} true points without an output point within h",
        truth.len()
    );
    // No point twice: the weld emits each lattice edge's vertex once.
    let mut keys: Vec<[u64; 3]> = surf
        .points
        .iter()
        .map(|p| [p.position.x, p.position.y, p.position.z].map(f64::to_bits))
        .collect();
    keys.sort_unstable();
    let n = keys.len();
    keys.dedup();
    assert_eq!(keys.len(), n, "a point was emitted twice");
}

#[test]
fn sphere_vertices_are_within_tolerance_with_true_normals() {
    let s = sphere();
    let p = params();
    let (surf, rep) = extract(&s, &[0.0], &p);
    assert!(surf.len() > 1000);
    assert_eq!(rep.projected as usize, surf.len());
    assert_eq!(rep.unconverged_vertices, 0);
    for q in &surf.points {
        let d = q.position - s.center;
        assert!((d.norm() - s.radius).abs() <= p.tolerance, "{}", d.norm());
        assert!((q.normal - d.normalize()).norm() < 1e-9);
        assert!((q.radius - rep.lattice_step).abs() < 1e-15);
    }
    // Density: about 4.5 vertices per h² (the 7 Kuhn edge directions), area 4πr².
    let area = 4.0 * std::f64::consts::PI * s.radius * s.radius;
    let n = surf.len() as f64 * rep.lattice_step.powi(2) / area;
    assert!((3.5..=5.5).contains(&n), "{n}");
}

#[test]
fn torus_vertices_are_within_tolerance_with_true_normals() {
    let t = torus();
    let p = params();
    let (surf, rep) = extract(&t, &[0.0], &p);
    assert!(surf.len() > 1000);
    assert_eq!(rep.unconverged_vertices, 0);
    for q in &surf.points {
        let (f, g) = t.value_and_gradient(&q.position);
        assert!(f.abs() <= p.tolerance);
        assert!((q.normal - g).norm() < 1e-9);
    }
}

#[test]
fn sphere_and_torus_are_covered_both_ways() {
    let s = sphere();
    let p = params();
    let (surf, rep) = extract(&s, &[0.0], &p);
    let truth: Vec<Point3> = on_sphere(20_000, 7)
        .iter()
        .map(|d| s.center + d * s.radius)
        .collect();
    check_cover(&surf, &truth, rep.lattice_step);
    let t = torus();
    let (surf, rep) = extract(&t, &[0.0], &p);
    check_cover(&surf, &torus_points(&t, 20_000, 11), rep.lattice_step);
}

/// The welded mesh: watertight, oriented toward increasing value, the right Euler
/// characteristic, no self-intersection, and the true area within 0.5 % at spacing 0.01.
#[test]
fn sphere_and_torus_meshes_are_closed_manifolds_of_the_right_area() {
    let mut p = params();
    p.spacing = 0.01;
    let s = sphere();
    let t = torus();
    let pi = std::f64::consts::PI;
    for (name, field, euler, area) in [
        (
            "sphere",
            &s as &dyn ScalarField,
            2,
            4.0 * pi * s.radius * s.radius,
        ),
        (
            "torus",
            &t as &dyn ScalarField,
            0,
            4.0 * pi * pi * t.major * t.minor,
        ),
    ] {
        let st = KuhnStencils::new(field, cube(), [CELLS; 3], 2);
        let mut surf = Surface::new();
        let rep = run(
            &st,
            field,
            &[0.0],
            &p,
            &Normalization::identity(),
            &mut surf,
            None,
        )
        .unwrap();
        let mesh = surf.mesh(0);
        let c = check_mesh(&mesh, None);
        eprintln!("{name}: {c:?}");
        assert!(c.is_watertight(), "{name}: {c:?}");
        assert_eq!(c.boundary_edges, 0);
        assert_eq!(rep.boundary_edges, 0);
        assert_eq!(c.components, 1, "{name}");
        assert_eq!(c.euler, euler, "{name}");
        assert!(
            (c.area / area - 1.0).abs() < 0.005,
            "{name}: area {} vs {area}",
            c.area
        );
        assert_eq!(self_intersections(&mesh, 0.02), 0, "{name}");
        // Oriented toward increasing value: the faces' normals agree with the gradient, but
        // for slivers near lattice nodes (vertices close together on the edges at a node),
        // whose normals are a fold of no area.
        let (mut down, mut down_area) = (0, 0.0);
        for f in &mesh.faces {
            let v = f.map(|i| mesh.vertices[i as usize].position);
            let n = (v[1] - v[0]).cross(&(v[2] - v[0]));
            let c = Point3::from((v[0].coords + v[1].coords + v[2].coords) / 3.0);
            if n.dot(&field.gradient(&c)) <= 0.0 {
                down += 1;
                down_area += 0.5 * n.norm();
            }
        }
        eprintln!("{name}: {down} faces downhill, area {down_area:e}");
        assert!(
            down_area < 1e-6 * c.area,
            "{name}: {down} faces downhill, area {down_area}"
        );
        assert_eq!(rep.faces as usize, mesh.faces.len());
    }
}

/// Seams: the output does not depend on how the domain is cut into blocks. One block for
/// the whole lattice (no seam) and blocks of 2 cells (seams everywhere) give the same
/// points, bit for bit, and the same triangles.
#[test]
fn seams_change_nothing_against_a_single_block() {
    let t = torus();
    let p = params();
    let (a, _) = extract_blocks(&t, &[0.0], &p, 2);
    let (b, _) = extract_blocks(&t, &[0.0], &p, CELLS);
    let (c, _) = extract_blocks(&t, &[0.0], &p, 5);
    let set = |s: &Surface| {
        let pos = |i: u32| {
            let q = s.points[i as usize].position;
            [q.x, q.y, q.z].map(f64::to_bits)
        };
        let mut pts: Vec<[u64; 3]> = (0..s.len() as u32).map(pos).collect();
        pts.sort_unstable();
        let mut faces: Vec<[[u64; 3]; 3]> = s
            .faces
            .iter()
            .map(|f| {
                // Rotate so the smallest vertex comes first (orientation kept).
                let v = f.vertices.map(pos);
                let k = (0..3).min_by_key(|&k| v[k]).unwrap();
                [v[k], v[(k + 1) % 3], v[(k + 2) % 3]]
            })
            .collect();
        faces.sort_unstable();
        (pts, faces)
    };
    let (sa, sb, sc) = (set(&a), set(&b), set(&c));
    assert!(!sa.0.is_empty());
    assert_eq!(
        sa.0, sb.0,
        "points differ between 2-cell blocks and one block"
    );
    assert_eq!(
        sa.1, sb.1,
        "faces differ between 2-cell blocks and one block"
    );
    assert_eq!(sa, sc);
}

#[test]
fn a_plane_through_lattice_nodes_is_meshed_once_and_closed_up_to_the_box() {
    // z = 9/16 passes exactly through lattice nodes (values exactly at the isovalue: the tie
    // rule puts them inside). The mesh must be one sheet, its boundary on the box, area 1.
    let plane = FnField::new(|p: &Point3| p.z - 9.0 / 16.0, |_: &Point3| Vector3::z());
    let st = KuhnStencils::new(&plane, cube(), [16; 3], 2);
    let mut p = ContourParams::for_cell_size(1.0 / 16.0);
    p.spacing = 1.0 / 16.0;
    p.mesh = true;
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
    let mesh = s.mesh(0);
    let c = check_mesh(&mesh, Some((&cube(), 1e-12)));
    assert!(c.is_watertight(), "{c:?}");
    assert_eq!(c.components, 1);
    assert!(c.boundary_edges > 0);
    assert_eq!(c.boundary_edges as u64, rep.boundary_edges);
    assert!((c.area - 1.0).abs() < 1e-6, "{}", c.area);
    for q in &s.points {
        assert!((q.position.z - 9.0 / 16.0).abs() <= p.tolerance);
    }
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
        let c = check_mesh(&surf.mesh(i as u32), None);
        assert!(
            c.is_watertight() && c.boundary_edges == 0 && c.euler == 2,
            "{iso}: {c:?}"
        );
    }
    // Counts grow with the area (r²).
    let ratio = rep.points_per_isovalue[2] as f64 / rep.points_per_isovalue[0] as f64;
    assert!((ratio / 4.0 - 1.0).abs() < 0.15, "{ratio}");
}

#[test]
fn output_does_not_depend_on_threads_or_batches() {
    let t = torus();
    let mut p = params();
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
    assert_eq!(a.to_bits(), b.to_bits());
    assert_eq!(a.to_bits(), c.to_bits());
    assert_eq!(a.faces, b.faces);
    assert_eq!(a.faces, c.faces);
    assert_eq!(
        (ra.samples, ra.projected, ra.faces, ra.seeds),
        (rb.samples, rb.projected, rb.faces, rb.seeds)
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
    let rep = run(&st, &s, &[0.0], &p, &map, &mut surf, None).unwrap();
    let world_center = map.to_world(&s.center);
    for q in &surf.points {
        assert!(((q.position - world_center).norm() - 0.6).abs() <= 2.0 * p.tolerance);
        assert!((q.radius - 2.0 * rep.lattice_step).abs() < 1e-15);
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
                stencils_total: 3456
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
    assert_eq!(rep.faces, 0);
}

/// The optional seeds where `F` departs from the linear sheets: checked, and on a surface
/// the tracking already finds whole, they change nothing.
#[test]
fn nonlinear_seeds_are_checked_and_change_nothing_on_a_connected_surface() {
    let t = torus();
    let p = params();
    let (a, ra) = extract(&t, &[0.0], &p);
    let mut q = p.clone();
    q.nonlinear_seeds = true;
    let (b, rb) = extract(&t, &[0.0], &q);
    assert_eq!(ra.nonlinear_checks, 0);
    assert!(rb.nonlinear_checks > 0);
    assert!(rb.seeds >= ra.seeds);
    assert_eq!(a.to_bits(), b.to_bits());
    assert_eq!(a.faces, b.faces);
}
