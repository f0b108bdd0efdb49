//! Isolines of analytic 2D fields over overlapping spade triangulations: projection
//! tolerance, distance to the exact isoline, no gaps, polylines, determinism.

mod plane_support;

use isoscatter_contour::plane::{run, IsolineParams, IsolineReport, Isolines};
use isoscatter_core::plane::analytic::{CircleDistance, Franke};
use isoscatter_core::plane::{Normalization2, Point2};
use isoscatter_core::ScalarField;
use plane_support::{scattered, SpadeStencils};

fn circle() -> CircleDistance {
    CircleDistance {
        center: Point2::new(0.47, 0.52),
        radius: 0.31,
    }
}

fn contour<F: ScalarField<2>>(
    field: &F,
    n: usize,
    blocks: usize,
    isovalues: &[f64],
    params: &IsolineParams,
) -> (Isolines, IsolineReport) {
    let src = SpadeStencils::new(scattered(n, 7), field, blocks);
    run(
        &src,
        field,
        isovalues,
        params,
        &Normalization2::identity(),
        None,
    )
    .unwrap()
}

/// Cell size of the test's "binning": about 3 points per cell.
fn params_for(n: usize) -> IsolineParams {
    IsolineParams::for_cell_size((3.0 / n as f64).sqrt())
}

#[test]
fn circle_points_are_on_the_exact_circle_without_gaps_in_one_closed_polyline() {
    let c = circle();
    let n = 4000;
    let p = params_for(n);
    let h = p.contour.spacing;
    let (lines, rep) = contour(&c, n, 12, &[0.0], &p);
    assert_eq!(rep.dropped.total(), 0, "{rep:?}");
    assert!(lines.len() > 100);
    for q in &lines.points {
        // |grad| = 1: the guarantee is a distance.
        let d = ((q.position - c.center).norm() - c.radius).abs();
        assert!(d <= p.contour.tolerance, "{d}");
        let radial = (q.position - c.center).normalize();
        approx::assert_relative_eq!(q.normal, radial, epsilon = 1e-9);
    }
    // No gaps: every point of the exact circle within 2h of an output point.
    for k in 0..2000 {
        let t = k as f64 / 2000.0 * std::f64::consts::TAU;
        let x = c.center + c.radius * isoscatter_core::plane::Vector2::new(t.cos(), t.sin());
        let near = lines
            .points
            .iter()
            .map(|q| (q.position - x).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(
            near <= 2.0 * h,
            "gap at angle {t}: {near} > 2h = {}",
            2.0 * h
        );
    }
    // One closed polyline through every point, clockwise (higher values, outside, on the
    // left), with steps no longer than about 2h.
    assert_eq!(lines.polylines.len(), 1, "{rep:?}");
    let line = &lines.polylines[0];
    assert!(line.closed);
    assert_eq!(rep.unmatched_ends, 0);
    let mut all = line.points.clone();
    all.sort_unstable();
    assert_eq!(all, (0..lines.len() as u32).collect::<Vec<_>>());
    let pos: Vec<Point2> = lines.positions(line).collect();
    let mut area2 = 0.0;
    for i in 0..pos.len() {
        let (a, b) = (pos[i], pos[(i + 1) % pos.len()]);
        area2 += a.x * b.y - b.x * a.y;
        assert!((b - a).norm() <= 2.5 * h, "step {} at {i}", (b - a).norm());
    }
    assert!(area2 < 0.0, "clockwise expected");
    approx::assert_relative_eq!(
        -area2 / 2.0,
        std::f64::consts::PI * c.radius * c.radius,
        max_relative = 1e-3
    );
}

/// A fine reference of Franke's isoline: marching squares on a 1024² lattice, each crossing
/// refined by bisection along its lattice edge to 1e-12.
fn franke_reference(iso: f64) -> Vec<Point2> {
    let m = 1024;
    let f =
        |i: usize, j: usize| Franke.value(&Point2::new(i as f64 / m as f64, j as f64 / m as f64));
    let mut out = Vec::new();
    let mut refine = |a: Point2, b: Point2| {
        let (mut a, mut b) = (a, b);
        let fa = Franke.value(&a) - iso;
        for _ in 0..60 {
            let mid = nalgebra::center(&a, &b);
            if (Franke.value(&mid) - iso).signum() == fa.signum() {
                a = mid;
            } else {
                b = mid;
            }
        }
        out.push(nalgebra::center(&a, &b));
    };
    for j in 0..=m {
        for i in 0..=m {
            let p = Point2::new(i as f64 / m as f64, j as f64 / m as f64);
            let v = f(i, j) >= iso;
            if i < m && (f(i + 1, j) >= iso) != v {
                refine(p, Point2::new((i + 1) as f64 / m as f64, p.y));
            }
            if j < m && (f(i, j + 1) >= iso) != v {
                refine(p, Point2::new(p.x, (j + 1) as f64 / m as f64));
            }
        }
    }
    out
}

#[test]
fn franke_isolines_meet_the_tolerance_and_the_fine_reference() {
    let n = 6000;
    let p = params_for(n);
    let h = p.contour.spacing;
    let isos = [0.2, 0.5, 0.9];
    let (lines, rep) = contour(&Franke, n, 14, &isos, &p);
    assert!(rep.projected > 0);
    assert_eq!(rep.projected as usize, lines.len());
    let mut worst = 0.0f64;
    for (k, &iso) in isos.iter().enumerate() {
        let reference = franke_reference(iso);
        let ours: Vec<Point2> = lines.points_of(k as u32).map(|q| q.position).collect();
        assert!(ours.len() > 20, "iso {iso}: {} points", ours.len());
        for q in &ours {
            let (v, g) = Franke.value_and_gradient(q);
            assert!((v - iso).abs() <= p.contour.tolerance * g.norm());
            // Distance to the reference isoline: to the tangent line at the nearest
            // reference point (the reference points are 1/1024 apart; the tangent's error
            // is then below 1e-5 for the curvature of Franke's isolines).
            let r = reference
                .iter()
                .min_by(|a, b| (*a - q).norm().total_cmp(&(*b - q).norm()))
                .unwrap();
            assert!((r - q).norm() <= 1.0 / 1024.0);
            let nrm = Franke.gradient(r).normalize();
            let d = (q - r).dot(&nrm).abs();
            worst = worst.max(d);
            assert!(d <= p.contour.tolerance + 1e-5, "iso {iso}: {d}");
        }
        // No gaps: every reference point inside the covered square within 2h of ours
        // (away from the square's boundary, where the isoline leaves the domain).
        for r in &reference {
            if r.x < 0.01 || r.y < 0.01 || r.x > 0.99 || r.y > 0.99 {
                continue;
            }
            let d = ours
                .iter()
                .map(|q| (q - r).norm())
                .fold(f64::INFINITY, f64::min);
            assert!(d <= 2.0 * h, "iso {iso}: gap at {r:?}: {d}");
        }
    }
    eprintln!("Franke: worst distance to the 1024² reference {worst:.2e}; {rep:?}");
}

#[test]
fn output_is_identical_whatever_the_thread_count_and_batch_size() {
    let p = params_for(3000);
    let runs: Vec<Isolines> = [(1, 256), (2, 256), (2, 3)]
        .iter()
        .map(|&(threads, batch)| {
            let mut p = p.clone();
            p.contour.batch_size = batch;
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| contour(&Franke, 3000, 9, &[0.3, 0.6], &p).0)
        })
        .collect();
    assert!(runs[0].len() > 50);
    assert_eq!(runs[0], runs[1]);
    assert_eq!(runs[0], runs[2]);
}

#[test]
fn every_point_lies_in_exactly_one_polyline_and_open_lines_end_on_the_boundary() {
    let p = params_for(4000);
    let (lines, rep) = contour(&Franke, 4000, 12, &[0.4, 0.7], &p);
    let mut seen = vec![0u32; lines.len()];
    for l in &lines.polylines {
        for &i in &l.points {
            seen[i as usize] += 1;
            assert_eq!(lines.points[i as usize].iso, l.iso);
        }
        if !l.closed {
            // An open isoline of Franke's function leaves the unit square at both ends.
            for &i in [l.points[0], *l.points.last().unwrap()].iter() {
                let q = lines.points[i as usize].position;
                let edge = q.x.min(q.y).min(1.0 - q.x).min(1.0 - q.y);
                assert!(
                    edge <= 2.0 * p.contour.spacing,
                    "open end inside at {q:?}; {rep:?}"
                );
            }
        }
    }
    assert!(seen.iter().all(|&s| s == 1));
    assert_eq!(rep.unmatched_ends, 0, "{rep:?}");
}
