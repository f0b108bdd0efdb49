//! End-to-end tests of the facade: scattered data → MpuField → stencils → surface, measured
//! against the true surfaces (sphere, Marschner–Lobb), the guarantee against the interpolant
//! itself, determinism across thread counts, the user-field form, errors and the report.

use isoscatter::core::analytic::{MarschnerLobb, TorusDistance};
use isoscatter::core::datasets::{self, Rng};
use isoscatter::{
    extract, extract_into, extract_with_field, Error, InWorld, MpuField, Options, Params, Point3,
    ScalarField, ScatteredData, Surface, Vector3,
};
use std::ops::ControlFlow;

fn sphere_data(n: usize, seed: u64) -> ScatteredData {
    let c = Point3::new(0.5, 0.5, 0.5);
    let pts = datasets::uniform_cube(n, seed);
    let vals = pts.iter().map(|p| (p - c).norm()).collect();
    ScatteredData::new(pts, vals).unwrap()
}

fn rms_p99(mut d: Vec<f64>) -> (f64, f64) {
    d.sort_by(f64::total_cmp);
    let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
    (rms, d[d.len() * 99 / 100])
}

#[test]
fn sphere_from_scattered_samples() {
    let data = sphere_data(20_000, 1);
    let params = Params::default();
    let (surf, rep) = extract(&data, &[0.3], &params).unwrap();
    let c = Point3::new(0.5, 0.5, 0.5);
    assert!(surf.len() > 2000, "{}", surf.len());
    let (rms, p99) = rms_p99(
        surf.points
            .iter()
            .map(|p| ((p.position - c).norm() - 0.3).abs())
            .collect(),
    );
    eprintln!("sphere: rms {rms:.2e} p99 {p99:.2e}, {} points", surf.len());
    // The interpolant's own error dominates (the projection is exact to newton_tol).
    assert!(rms < 1e-3 && p99 < 3e-3, "rms {rms}, p99 {p99}");
    // Normals agree with the sphere's.
    for p in &surf.points {
        assert!(p.normal.dot(&(p.position - c).normalize()) > 0.99);
    }
    // Every point carries the guarantee on the interpolant itself (unit-cube units).
    let field = MpuField::build(&data, &params).unwrap();
    let map = *field.normalization();
    for p in &surf.points {
        let (f, g) = field.value_and_gradient(&map.to_unit(&p.position));
        assert!((f - 0.3).abs() <= params.newton_tol * g.norm() * (1.0 + 1e-9));
    }
    // No holes: 20 000 points on the true sphere each have an output point within 2h.
    let h = rep.spacing; // unit-cube units = world units here (data span ~1)
    let h_world = map.length_to_world(h);
    let mut r = Rng::new(5);
    let pts: Vec<Point3> = surf.points.iter().map(|p| p.position).collect();
    let cell = 2.0 * h_world;
    let mut grid = std::collections::HashMap::<[i64; 3], Vec<Point3>>::new();
    let key = |p: &Point3| [0, 1, 2].map(|a| (p[a] / cell).floor() as i64);
    for p in &pts {
        grid.entry(key(p)).or_default().push(*p);
    }
    for _ in 0..20_000 {
        let d = Vector3::new(r.normal(), r.normal(), r.normal()).normalize();
        let t = c + d * 0.3;
        let k = key(&t);
        let mut found = false;
        'o: for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = grid.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if v.iter().any(|q| (q - t).norm() <= cell) {
                            found = true;
                            break 'o;
                        }
                    }
                }
            }
        }
        assert!(found, "hole near {t:?}");
    }
    assert_eq!(rep.contour.dropped.total(), 0, "{:?}", rep.contour.dropped);
}

#[test]
fn marschner_lobb_from_scattered_samples() {
    // 60 000 uniform samples of Marschner–Lobb on [-1, 1]³, isovalue 0.5.
    let ml = MarschnerLobb::default();
    let pts: Vec<Point3> = datasets::uniform_cube(60_000, 3)
        .iter()
        .map(|p| Point3::from(p.coords * 2.0 - Vector3::repeat(1.0)))
        .collect();
    let vals = pts.iter().map(|p| ml.value(p)).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let (surf, rep) = extract(&data, &[0.5], &Params::default()).unwrap();
    assert!(surf.len() > 2000);
    let (rms, p99) = rms_p99(
        surf.points
            .iter()
            .map(|p| {
                let (f, g) = ml.value_and_gradient(&p.position);
                (f - 0.5).abs() / g.norm()
            })
            .collect(),
    );
    eprintln!(
        "ML: rms {rms:.2e} p99 {p99:.2e} (world units, domain side 2), {} points, {:?}",
        surf.len(),
        rep.contour.dropped
    );
    // Measured rms 2.0e-2 to 3.1e-2, p99 about 9e-2 (world units, the domain's side is 2):
    // 60 000 samples resolve the ripples (wavelength 1/6) with about three samples per
    // wavelength, so the interpolant's surface is rough; the bound is 2.5 % and 10 % of
    // the domain.
    assert!(rms < 0.05 && p99 < 0.2, "rms {rms}, p99 {p99}");
}

#[test]
fn one_and_two_threads_give_identical_output() {
    let data = sphere_data(8_000, 9);
    let pool = |k| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(k)
            .build()
            .unwrap()
    };
    let run = || extract(&data, &[0.2, 0.35], &Params::default()).unwrap();
    let (a, ra) = pool(1).install(run);
    let (b, rb) = pool(2).install(run);
    assert!(!a.is_empty());
    assert_eq!(a.to_bits(), b.to_bits());
    assert_eq!(ra.contour.samples, rb.contour.samples);
    assert_eq!(ra.contour.dropped, rb.contour.dropped);
}

#[test]
fn a_user_field_is_used_for_projection() {
    let t = TorusDistance {
        center: Point3::new(2.0, -1.0, 0.5),
        major: 1.0,
        minor: 0.35,
    };
    let mut r = Rng::new(4);
    let pts: Vec<Point3> = (0..8000)
        .map(|_| Point3::new(r.range(0.5, 3.5), r.range(-2.5, 0.5), r.range(-0.5, 1.5)))
        .collect();
    let vals = pts.iter().map(|p| t.value(p)).collect();
    let data = ScatteredData::new(pts, vals).unwrap();
    let params = Params::default();
    let mut surf = Surface::new();
    let mut o = Options::default();
    o.mesh = true;
    let rep = extract_with_field(&data, &t, &[0.0], &params, &mut surf, o).unwrap();
    assert_eq!(rep.local_rbfs, 0);
    assert!(surf.len() > 1000 && !surf.faces.is_empty());
    // World span 3: the unit-cube tolerance is 3 × newton_tol in world units.
    for p in &surf.points {
        assert!(t.value(&p.position).abs() <= 3.0 * params.newton_tol * (1.0 + 1e-9));
    }
    // The welded mesh over Delaunay stencils: a closed torus (Euler characteristic 0); the
    // data's box [0.5, 3.5] × [-2.5, 0.5] × [-0.5, 1.5] (up to the sampling) holds it whole.
    let mesh = surf.mesh(0);
    let c = isoscatter::contour::check_mesh(&mesh, None);
    assert!(c.is_watertight() && c.boundary_edges == 0, "{c:?}");
    assert_eq!((c.components, c.euler), (1, 0), "{c:?}");
    assert_eq!(isoscatter::contour::self_intersections(&mesh, 0.1), 0);
    // No holes: 20 000 true points each within 2h of an output point; no point twice.
    let h = 3.0 * rep.spacing; // world units: the data's longest side is 3
    let pts: Vec<Point3> = surf.points.iter().map(|p| p.position).collect();
    let grid_of = |r: f64| {
        let mut grid = std::collections::HashMap::<[i64; 3], Vec<Point3>>::new();
        for p in &pts {
            grid.entry([0, 1, 2].map(|a| (p[a] / r).floor() as i64))
                .or_default()
                .push(*p);
        }
        grid
    };
    let g2 = grid_of(2.0 * h);
    let gh = grid_of(h);
    let nearest =
        |g: &std::collections::HashMap<[i64; 3], Vec<Point3>>, r: f64, q: &Point3, skip: bool| {
            let k = [0, 1, 2].map(|a| (q[a] / r).floor() as i64);
            let mut best = f64::INFINITY;
            for dx in -1..=1 {
                for dy in -1..=1 {
                    for dz in -1..=1 {
                        for p in g
                            .get(&[k[0] + dx, k[1] + dy, k[2] + dz])
                            .into_iter()
                            .flatten()
                        {
                            if !(skip && p == q) {
                                best = best.min((p - q).norm());
                            }
                        }
                    }
                }
            }
            best
        };
    let mut r = Rng::new(12);
    for _ in 0..20_000 {
        let (u, v) = (
            r.range(0.0, std::f64::consts::TAU),
            r.range(0.0, std::f64::consts::TAU),
        );
        let rho = t.major + t.minor * v.cos();
        let q = t.center + Vector3::new(rho * u.cos(), rho * u.sin(), t.minor * v.sin());
        assert!(
            nearest(&g2, 2.0 * h, &q, false) <= 2.0 * h,
            "hole near {q:?}"
        );
    }
    let twice = pts
        .iter()
        .filter(|q| nearest(&gh, h, q, true) == 0.0)
        .count();
    assert_eq!(twice, 0, "points emitted twice");
}

#[test]
fn errors_messages_and_cancellation() {
    let data = sphere_data(3000, 2);
    let mut bad = Params::default();
    bad.newton_tol = -1.0;
    assert!(matches!(extract(&data, &[0.3], &bad), Err(Error::Data(_))));
    let e = extract(&data, &[f64::NAN], &Params::default()).unwrap_err();
    assert!(matches!(e, Error::Contour(_)));
    assert!(std::error::Error::source(&e).is_some());
    // Outside the range: empty, with a message.
    let (s, rep) = extract(&data, &[7.0], &Params::default()).unwrap();
    assert!(s.is_empty());
    assert_eq!(rep.messages.len(), 1);
    // Cancellation from the progress callback.
    let mut cb = |_: &isoscatter::Progress| ControlFlow::Break(());
    let mut o = Options::default();
    o.progress = Some(&mut cb);
    let mut c = isoscatter::contour::ContourParams::for_cell_size(0.1);
    c.batch_size = 1;
    o.contour = Some(c);
    let r = extract_into(&data, &[0.3], &Params::default(), &mut Surface::new(), o);
    assert!(
        matches!(
            r,
            Err(Error::Contour(
                isoscatter::contour::ContourError::Cancelled { .. }
            ))
        ),
        "{r:?}"
    );
}

#[test]
fn the_report_has_table_1_and_serializes() {
    let data = sphere_data(5000, 8);
    let (s, rep) = extract(&data, &[0.3], &Params::default()).unwrap();
    assert_eq!(rep.data_points, 5000);
    assert!(rep.local_rbfs > 0);
    assert_eq!(rep.contour.projected as usize, s.len());
    assert!(rep.contour.samples >= rep.contour.dropped.total());
    assert!(rep.contour.stencils > 0 && rep.contour.tets > 0 && rep.contour.triangles > 0);
    assert!(rep.contour.seeds > 0 && rep.contour.faces > 0);
    assert_eq!(rep.contour.points_per_isovalue, vec![s.len() as u64]);
    assert_eq!(
        rep.contour.boundary_edges, 0,
        "the sphere lies inside the data"
    );
    let t = &rep.timings;
    assert!((t.preprocess - (t.octree + t.local_rbf + t.regularization)).abs() < 1e-9);
    let json = serde_json::to_value(&rep).unwrap();
    for k in [
        "timings",
        "data_points",
        "local_rbfs",
        "empty_cells",
        "binning_level",
        "contour",
    ] {
        assert!(json.get(k).is_some(), "{k}");
    }
    assert!(json["contour"]["dropped"].get("not_converged").is_some());
    // InWorld is re-exported for users who evaluate the interpolant themselves.
    let f = MpuField::build(&data, &Params::default()).unwrap();
    let w = InWorld {
        field: &f,
        map: *f.normalization(),
    };
    let v = w.value(&data.positions()[0]);
    assert!((v - data.values()[0]).abs() < 1e-6);
}

#[test]
fn the_local_fits_report_progress_and_cancel() {
    let data = sphere_data(20_000, 21);
    let (plain, _) = extract(&data, &[0.3], &Params::default()).unwrap();
    // Reports: 0 first, then increasing to the total; the surface does not depend on them.
    let mut seen = Vec::new();
    let mut cb = |p: &isoscatter::FitProgress| {
        seen.push((p.done, p.total));
        ControlFlow::Continue(())
    };
    let mut o = Options::default();
    o.fit_progress = Some(&mut cb);
    let mut watched = Surface::new();
    let rep = extract_into(&data, &[0.3], &Params::default(), &mut watched, o).unwrap();
    assert!(seen.len() >= 3, "several batches: {seen:?}");
    assert_eq!(seen[0].0, 0);
    assert!(seen.windows(2).all(|w| w[0].0 < w[1].0 && w[0].1 == w[1].1));
    assert_eq!(*seen.last().unwrap(), (rep.local_rbfs, rep.local_rbfs));
    assert_eq!(watched.points, plain.points);
    // Cancelled after the first batch: an error naming the fits done, nothing emitted.
    let mut stop = |p: &isoscatter::FitProgress| {
        if p.done > 0 {
            ControlFlow::Break(())
        } else {
            ControlFlow::Continue(())
        }
    };
    let mut o = Options::default();
    o.fit_progress = Some(&mut stop);
    let mut cut = Surface::new();
    let r = extract_into(&data, &[0.3], &Params::default(), &mut cut, o);
    match r {
        Err(Error::Interp(isoscatter::InterpError::Cancelled { done, total })) => {
            assert_eq!((done, total), (seen[1].0, rep.local_rbfs));
            assert!(done < total);
        }
        other => panic!("expected a cancellation, got {other:?}"),
    }
    assert!(cut.is_empty());
}
