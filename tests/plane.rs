//! The 2D pipeline end to end: scattered (x, y, value) data to isolines in the caller's
//! coordinates, with the interpolant and with an analytic field.

use isoscatter::core::plane::analytic::{CircleDistance, Franke};
use isoscatter::core::plane::datasets;
use isoscatter::plane::{
    extract_isolines, extract_isolines_with_field, Isolines, PlaneError, Point2, ScatteredData2,
    Vector2,
};
use isoscatter::Params;
use isoscatter::ScalarField;

const SCALE: f64 = 100.0;

fn world(p: &Point2) -> Point2 {
    Point2::new(SCALE * p.x + 3.0, SCALE * p.y - 7.0)
}

fn unit(p: &Point2) -> Point2 {
    Point2::new((p.x - 3.0) / SCALE, (p.y + 7.0) / SCALE)
}

fn franke_data(n: usize, seed: u64) -> ScatteredData2 {
    let pts = datasets::uniform_square(n, seed);
    let vals = pts.iter().map(|p| Franke.value(p)).collect();
    ScatteredData2::new(pts.iter().map(world).collect(), vals).unwrap()
}

fn check_polylines(lines: &Isolines) {
    let mut seen = vec![0u8; lines.len()];
    for l in &lines.polylines {
        for &i in &l.points {
            seen[i as usize] += 1;
            assert_eq!(lines.points[i as usize].iso, l.iso);
        }
    }
    assert!(
        seen.iter().all(|&s| s == 1),
        "a point outside or in two polylines"
    );
}

#[test]
fn franke_with_the_interpolant_is_close_to_the_exact_isolines() {
    let data = franke_data(20_000, 11);
    let isos = [0.3, 0.6, 0.9];
    let (lines, rep) = extract_isolines(&data, &isos, &Params::default()).unwrap();
    assert!(rep.local_rbfs > 0);
    assert_eq!(rep.contour.projected as usize, lines.len());
    // Only samples at the domain's edge may leave it (measured: 1 of 1,368 with the linear
    // term of the local fits, 0 without); nothing else is dropped.
    let d = &rep.contour.dropped;
    assert_eq!(d.total(), d.left_domain, "{rep:?}");
    assert!(d.left_domain * 500 <= rep.contour.samples, "{rep:?}");
    let mut worst = 0.0f64;
    let mut sum2 = 0.0;
    for q in &lines.points {
        let u = unit(&q.position);
        let (v, g) = Franke.value_and_gradient(&u);
        // First-order distance to the exact isoline, unit-square units.
        let d = (v - isos[q.iso as usize]).abs() / g.norm();
        worst = worst.max(d);
        sum2 += d * d;
        // The normal points uphill of the exact field too (the interpolant is close).
        assert!(q.normal.dot(&g) > 0.0);
    }
    let rms = (sum2 / lines.len() as f64).sqrt();
    eprintln!(
        "Franke 20k: rms {rms:.2e}, worst {worst:.2e} unit; {:?}",
        rep.contour
    );
    assert!(rms < 1e-3, "{rms}");
    assert!(worst < 1e-2, "{worst}");
    check_polylines(&lines);
    assert_eq!(rep.contour.unmatched_ends, 0, "{:?}", rep.contour);
    assert!(lines.polylines.iter().any(|l| l.closed));
}

#[test]
fn an_analytic_field_in_world_coordinates_gives_one_closed_circle() {
    let c = CircleDistance {
        center: Point2::new(52.0, 40.0),
        radius: 27.0,
    };
    let pts: Vec<Point2> = datasets::clustered_square(8000, 5)
        .iter()
        .map(world)
        .collect();
    let vals = pts.iter().map(|p| c.value(p)).collect();
    let data = ScatteredData2::new(pts, vals).unwrap();
    let p = Params::default();
    let (lines, rep) =
        extract_isolines_with_field(&data, &c, &[0.0], &p, Default::default()).unwrap();
    for q in &lines.points {
        // newton_tol in unit-square units: times the world length of the unit side.
        let d = ((q.position - c.center).norm() - c.radius).abs();
        assert!(d <= p.newton_tol * SCALE * 1.0001, "{d}");
    }
    assert_eq!(lines.polylines.len(), 1, "{:?}", rep.contour);
    assert!(lines.polylines[0].closed);
    // No gaps: every point of the circle within 2h (world) of an output point.
    let h = rep.spacing * SCALE;
    for k in 0..1000 {
        let t = k as f64 / 1000.0 * std::f64::consts::TAU;
        let x = c.center + c.radius * Vector2::new(t.cos(), t.sin());
        let near = lines
            .points
            .iter()
            .map(|q| (q.position - x).norm())
            .fold(f64::INFINITY, f64::min);
        assert!(near <= 2.0 * h, "gap {near} > {}", 2.0 * h);
    }
}

#[test]
fn the_output_does_not_depend_on_the_thread_count() {
    let data = franke_data(6000, 4);
    let run = |n| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n)
            .build()
            .unwrap()
            .install(|| {
                extract_isolines(&data, &[0.4, 0.8], &Params::default())
                    .unwrap()
                    .0
            })
    };
    let (a, b) = (run(1), run(2));
    assert!(a.len() > 100);
    assert_eq!(a, b);
}

#[test]
fn out_of_range_isovalues_and_bad_data() {
    let data = franke_data(2000, 1);
    let (lines, rep) = extract_isolines(&data, &[5.0], &Params::default()).unwrap();
    assert!(lines.is_empty() && lines.polylines.is_empty());
    assert!(
        rep.messages[0].contains("outside the data's range"),
        "{:?}",
        rep.messages
    );
    let err = ScatteredData2::new(vec![Point2::new(f64::NAN, 0.0)], vec![1.0]).unwrap_err();
    let e: PlaneError = err.into();
    assert!(e.to_string().starts_with("data:"));
    let r = extract_isolines(&data, &[f64::NAN], &Params::default());
    assert!(matches!(r, Err(PlaneError::Contour(_))));
}
