//! Integration tests of the 2D blended field `MpuField2`: interpolation, gradients, coverage,
//! continuity across disc boundaries, the fallbacks, determinism, errors, and accuracy bounds
//! on the circle's distance and Franke's function.

use isoscatter_core::datasets::Rng;
use isoscatter_core::plane::analytic::{CircleDistance, Franke};
use isoscatter_core::plane::datasets::{clustered_square, lattice_subset, uniform_square};
use isoscatter_core::plane::{
    Aabb2, BinningGrid2, InWorld2, Point2, Quadtree, ScatteredData2, Vector2,
};
use isoscatter_core::ScalarField;
use isoscatter_core::{HardyConstant, Params};
use isoscatter_interp::plane::MpuField2;
use isoscatter_interp::{InterpError, LocalMethod, MpuOptions, Polynomial};
use proptest::prelude::*;

mod support;

fn smooth(p: &Point2) -> f64 {
    (6.0 * p.x).sin() * (4.0 * p.y).cos() + p.y * p.y
}

fn lattice(k: usize) -> Vec<Point2> {
    let h = 1.0 / (k - 1) as f64;
    (0..k * k)
        .map(|i| Point2::new((i % k) as f64 * h, (i / k) as f64 * h))
        .collect()
}

/// Max |F(p) - f| / (value range) over the data points.
fn interpolation_error(pts: &[Point2], vals: &[f64], options: &MpuOptions, params: &Params) -> f64 {
    let m = MpuField2::from_unit_points(pts, vals, params, options).unwrap();
    assert_eq!(m.sanity_check(), Ok(()));
    support::max_relative_error(&m, pts, vals)
}

/// [`interpolation_error`] of the `smooth` function's values.
fn smooth_error(pts: &[Point2], options: &MpuOptions, params: &Params) -> f64 {
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    interpolation_error(pts, &vals, options, params)
}

fn params_with(c: HardyConstant) -> Params {
    let mut p = Params::default();
    p.hardy_c = c;
    p
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, ..ProptestConfig::default() })]

    #[test]
    fn interpolates_random_points(n in 5usize..1500, seed in 0u64..1000, rule in 0usize..3) {
        let pts = uniform_square(n, seed);
        let c = [
            HardyConstant::NearestNeighbour(3.0),
            HardyConstant::NearestNeighbour(0.815),
            HardyConstant::Fixed(0.025),
        ][rule];
        let e = smooth_error(&pts, &MpuOptions::default(), &params_with(c));
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn interpolates_clustered_points(n in 100usize..3000, seed in 0u64..1000) {
        let pts = clustered_square(n, seed);
        let e = smooth_error(&pts, &MpuOptions::default(), &Params::default());
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn interpolates_lattices(k in 3usize..40, poly in 0usize..3) {
        let pts = lattice(k);
        let polynomial = [Polynomial::None, Polynomial::Constant, Polynomial::Linear][poly];
        let o = MpuOptions { polynomial, ..MpuOptions::default() };
        let e = smooth_error(&pts, &o, &Params::default());
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn interpolates_lattice_subsets(k in 5usize..60, keep in 0.2f64..1.0, seed in 0u64..100) {
        let pts = lattice_subset(k, keep, seed);
        prop_assume!(pts.len() >= 2);
        let e = smooth_error(&pts, &MpuOptions::default(), &Params::default());
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn shepard_variant_interpolates(n in 20usize..800, seed in 0u64..1000) {
        let pts = uniform_square(n, seed);
        let o = MpuOptions { local: LocalMethod::ModifiedShepard, ..MpuOptions::default() };
        let e = smooth_error(&pts, &o, &Params::default());
        prop_assert!(e < 1e-12, "error {e}");
    }
}

fn field(n: usize, seed: u64) -> MpuField2 {
    let pts = clustered_square(n, seed);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default()).unwrap()
}

fn random_in(b: &Aabb2, r: &mut Rng) -> Point2 {
    Point2::new(r.range(b.min.x, b.max.x), r.range(b.min.y, b.max.y))
}

#[test]
fn gradient_matches_central_differences() {
    for m in [field(3000, 1), {
        let pts = uniform_square(2000, 11);
        let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
        MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
            .unwrap()
    }] {
        let mut r = Rng::new(2);
        let d = *m.domain();
        let mut checked = 0;
        for _ in 0..500 {
            let p = random_in(&d, &mut r);
            // Not smaller: the sums of the sparse nodes' large-c multiquadrics carry rounding
            // noise of about 1e-11 in the value (cancellation), which h = 1e-7 amplifies to
            // 1e-4 in the difference quotient.
            let h = 1e-5;
            let inside = (0..2).all(|a| p[a] - h > d.min[a] && p[a] + h < d.max[a]);
            if !inside {
                continue;
            }
            let (v, g) = m.value_and_gradient(&p);
            assert_eq!(v.to_bits(), m.value(&p).to_bits(), "value paths differ");
            for a in 0..2 {
                let mut e = Vector2::zeros();
                e[a] = h;
                let fd = (m.value(&(p + e)) - m.value(&(p - e))) / (2.0 * h);
                assert!(
                    (fd - g[a]).abs() <= 1e-4 * (1.0 + g.norm()),
                    "at {p:?} axis {a}: fd {fd} vs {}",
                    g[a]
                );
            }
            checked += 1;
        }
        assert!(checked > 400);
    }
}

#[test]
fn weights_are_positive_on_the_whole_binning_grid_box() {
    for (n, seed) in [(2000, 3), (20_000, 4)] {
        let pts = clustered_square(n, seed);
        let vals: Vec<f64> = pts.iter().map(smooth).collect();
        let m =
            MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
                .unwrap();
        let tree = Quadtree::new(&pts);
        let grid = BinningGrid2::new(&tree, &Params::default().binning).unwrap();
        let b = grid.bounds();
        assert_eq!(*m.domain(), b);
        let mut r = Rng::new(seed);
        for _ in 0..50_000 {
            let p = random_in(&b, &mut r);
            assert!(m.weight_sum(&p) > 0.0, "uncovered {p:?}");
        }
        // Every corner and the centre of every empty cell (where the filler points go).
        for i in 0..4 {
            let c = Point2::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
            );
            assert!(m.weight_sum(&c) > 0.0);
        }
        for &e in grid.empty_cells() {
            let c = grid.cell_center(grid.coords(e as usize));
            assert!(m.weight_sum(&c) > 0.0);
        }
    }
}

#[test]
fn continuous_across_disc_boundaries() {
    let m = field(3000, 5);
    let discs: Vec<(Point2, f64)> = m.node_discs().collect();
    assert!(discs.len() > 50);
    let mut r = Rng::new(6);
    let mut crossed = 0;
    for (c, rad) in discs.iter().step_by(discs.len() / 60) {
        let phi = r.range(0.0, std::f64::consts::TAU);
        let dir = Vector2::new(phi.cos(), phi.sin());
        let on = c + dir * *rad;
        if !m.domain().contains(&on) {
            continue;
        }
        let eps = 1e-9;
        let (a, ga) = m.value_and_gradient(&(c + dir * (rad - eps)));
        let (b, gb) = m.value_and_gradient(&(c + dir * (rad + eps)));
        let scale = 1.0 + ga.norm().max(gb.norm());
        assert!((a - b).abs() < 1e-6 * scale, "jump {} at {on:?}", a - b);
        // C¹: the gradients agree too (the B-spline is C¹ at its support's end).
        assert!((ga - gb).norm() < 1e-4 * scale, "gradient jump at {on:?}");
        crossed += 1;
    }
    assert!(crossed > 20);
    // And along a long segment: no jump larger than the gradient allows.
    let (p, q) = (Point2::new(0.02, 0.1), Point2::new(0.97, 0.85));
    let steps = 200_000;
    let h = (q - p).norm() / steps as f64;
    let mut prev = m.value_and_gradient(&p);
    for k in 1..=steps {
        let x = p + (q - p) * (k as f64 / steps as f64);
        let cur = m.value_and_gradient(&x);
        let bound = 2.0 * h * (1.0 + prev.1.norm().max(cur.1.norm()));
        assert!((cur.0 - prev.0).abs() <= bound, "jump at {x:?}");
        prev = cur;
    }
}

#[test]
fn outside_the_box_the_field_extends_linearly_and_continuously() {
    let m = field(2000, 7);
    let d = *m.domain();
    let q = Point2::new(d.max.x, 0.5 * (d.min.y + d.max.y));
    let (v0, g0) = m.value_and_gradient(&q);
    let out = q + Vector2::new(0.3, 0.0);
    let (v, g) = m.value_and_gradient(&out);
    approx::assert_relative_eq!(v, v0 + 0.3 * g0.x, epsilon = 1e-12);
    assert_eq!(g, g0);
    assert_eq!(m.value(&out).to_bits(), v.to_bits());
    let just = m.value(&(q + Vector2::new(1e-12, 0.0)));
    assert!((just - v0).abs() < 1e-9);
    for far in [Point2::new(-5.0, 100.0), Point2::new(1e6, -1e6)] {
        let (v, g) = m.value_and_gradient(&far);
        assert!(v.is_finite() && g.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn alpha_at_most_one_half_is_rejected_and_just_above_it_the_discs_cover() {
    // At alpha <= 1/2 the discs no longer cover their cells' corners (measured in 3D: F jumps
    // by 0.27 across 1e-7 at alpha 0.45), so such an alpha is an error.
    let pts = uniform_square(3000, 12);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    for (alpha, ok) in [(0.4, false), (0.5, false), (0.52, true)] {
        let mut p = Params::default();
        p.alpha = alpha;
        let r = MpuField2::from_unit_points(&pts, &vals, &p, &MpuOptions::default());
        assert_eq!(r.is_ok(), ok, "alpha {alpha}");
        if let Ok(m) = r {
            let mut rng = Rng::new(13);
            for _ in 0..20_000 {
                let x = random_in(
                    &Aabb2::new(Point2::new(0.0, 0.0), Point2::new(1.0, 1.0)),
                    &mut rng,
                );
                assert!(m.weight_sum(&x) > 0.0, "uncovered at {x:?}");
            }
            for (q, v) in pts.iter().zip(&vals) {
                assert!((m.value(q) - v).abs() < 1e-6);
            }
        }
    }
}

#[test]
fn build_is_deterministic_whatever_the_thread_count() {
    let pts = clustered_square(6000, 8);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let build = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
                    .unwrap()
            })
    };
    let (a, b) = (build(1), build(2));
    assert_eq!(a.stats().local_count, b.stats().local_count);
    assert!(a.node_discs().eq(b.node_discs()));
    let mut r = Rng::new(9);
    for _ in 0..2000 {
        let p = random_in(a.domain(), &mut r);
        let (va, ga) = a.value_and_gradient(&p);
        let (vb, gb) = b.value_and_gradient(&p);
        assert_eq!(va.to_bits(), vb.to_bits());
        assert_eq!(ga, gb);
    }
}

#[test]
fn node_sizes_follow_the_rules() {
    let m = field(20_000, 10);
    let s = m.stats();
    assert_eq!(s.points, 20_000);
    assert!(s.local_count > 100);
    assert!(s.sizes.min >= 15.0, "{:?}", s.sizes);
    assert!(s.sizes.max <= 100.0 || s.oversized > 0, "{:?}", s.sizes);
    assert!(s.grown > 0);
    assert_eq!(s.fallbacks, 0);
    assert_eq!(s.size_histogram.iter().sum::<usize>(), s.local_count);
    // Each disc centre lies in the domain's quadtree cells: inside the domain, grown by a
    // level-0 cell at most.
    let d = m.domain();
    for (c, r) in m.node_discs() {
        assert!(r > 0.0 && r.is_finite());
        assert!(c.x > d.min.x - 1.0 && c.x < d.max.x + 1.0);
    }
}

#[test]
fn coincident_and_near_coincident_points_never_give_nan() {
    let mut pts = uniform_square(500, 14);
    // 150 copies of one point with one value (more than N in every disc around it), and a
    // pair 1e-13 apart with different values.
    for _ in 0..150 {
        pts.push(Point2::new(0.5, 0.5));
    }
    pts.push(Point2::new(0.25, 0.25));
    pts.push(Point2::new(0.25 + 1e-13, 0.25));
    let mut vals: Vec<f64> = pts.iter().map(smooth).collect();
    let k = vals.len();
    vals[k - 1] = vals[k - 2] + 1.0;
    let m = MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    assert!(m.stats().oversized > 0);
    // Coincident points make singular systems: Shepard nodes, counted.
    assert!(m.stats().fallbacks > 0);
    let mut r = Rng::new(15);
    for _ in 0..5000 {
        let p = random_in(m.domain(), &mut r);
        let (v, g) = m.value_and_gradient(&p);
        assert!(v.is_finite() && g.iter().all(|c| c.is_finite()), "at {p:?}");
    }
    assert!((m.value(&Point2::new(0.5, 0.5)) - smooth(&Point2::new(0.5, 0.5))).abs() < 1e-6);
}

#[test]
fn world_coordinates_round_trip() {
    let mut r = Rng::new(16);
    let pts: Vec<Point2> = (0..3000)
        .map(|_| Point2::new(r.range(-300.0, 500.0), r.range(20.0, 120.0)))
        .collect();
    let f = |p: &Point2| (p.x / 100.0).sin() + p.y / 50.0;
    let vals: Vec<f64> = pts.iter().map(f).collect();
    let data = ScatteredData2::new(pts.clone(), vals.clone()).unwrap();
    let m = MpuField2::build(&data, &Params::default()).unwrap();
    let w = InWorld2 {
        field: &m,
        map: *m.normalization(),
    };
    for (p, v) in pts.iter().zip(&vals).take(500) {
        assert!((w.value(p) - v).abs() < 1e-6);
    }
    let p = Point2::new(100.0, 70.0);
    let (v, g) = w.value_and_gradient(&p);
    assert!((v - f(&p)).abs() < 1e-3);
    let exact = Vector2::new((p.x / 100.0).cos() / 100.0, 1.0 / 50.0);
    assert!(
        (g - exact).norm() < 1e-2 * exact.norm(),
        "{g:?} vs {exact:?}"
    );
}

#[test]
fn bad_input_is_a_typed_error() {
    let pts = uniform_square(50, 17);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let o = MpuOptions::default();
    let p = Params::default();
    assert!(matches!(
        MpuField2::from_unit_points(&pts, &vals[..49], &p, &o),
        Err(InterpError::LengthMismatch { .. })
    ));
    assert!(matches!(
        MpuField2::from_unit_points(&[], &[], &p, &o),
        Err(InterpError::Empty)
    ));
    let mut bad = vals.clone();
    bad[7] = f64::NAN;
    assert!(matches!(
        MpuField2::from_unit_points(&pts, &bad, &p, &o),
        Err(InterpError::NonFinite { index: 7, .. })
    ));
    let mut out = pts.clone();
    out[3].x = 1.5;
    assert!(matches!(
        MpuField2::from_unit_points(&out, &vals, &p, &o),
        Err(InterpError::Data(_))
    ));
    let mut q = Params::default();
    q.alpha = -1.0;
    assert!(matches!(
        MpuField2::from_unit_points(&pts, &vals, &q, &o),
        Err(InterpError::Data(_))
    ));
    let tree = Quadtree::new(&pts);
    let flat = Aabb2::new(Point2::new(0.0, 0.0), Point2::new(1.0, 0.0));
    assert!(matches!(
        MpuField2::from_quadtree_covering(&tree, &vals, &p, &o, flat),
        Err(InterpError::BadDomain)
    ));
}

#[test]
fn from_quadtree_takes_values_in_the_callers_order() {
    let pts = clustered_square(4000, 18);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let tree = Quadtree::new(&pts);
    let a =
        MpuField2::from_quadtree(&tree, &vals, &Params::default(), &MpuOptions::default()).unwrap();
    let b = MpuField2::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    let mut r = Rng::new(19);
    for _ in 0..500 {
        let p = random_in(a.domain(), &mut r);
        assert_eq!(a.value(&p).to_bits(), b.value(&p).to_bits());
    }
    for (p, v) in pts.iter().zip(&vals).take(500) {
        assert!((a.value(p) - v).abs() < 1e-6);
    }
}

/// RMS and max error of the field of `f` sampled at `data` against `f`, at `test` points.
fn accuracy(f: &dyn ScalarField<2>, data: &[Point2], test: &[Point2]) -> (f64, f64) {
    let vals: Vec<f64> = data.iter().map(|p| f.value(p)).collect();
    let m = MpuField2::from_unit_points(data, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    // A rare node of very uneven spacing fails its solve check: refitted, not Shepard.
    assert_eq!(m.stats().fallbacks, 0);
    let (mut s2, mut max) = (0.0f64, 0.0f64);
    for p in test {
        let e = (m.value(p) - f.value(p)).abs();
        s2 += e * e;
        max = max.max(e);
    }
    ((s2 / test.len() as f64).sqrt(), max)
}

/// Bounds measured with the default parameters (this test's output), with margin ×2: a
/// regression in the placement, the fit or the blend fails them.
#[test]
fn accuracy_on_the_circle_and_franke() {
    let circle = CircleDistance {
        center: Point2::new(0.5, 0.5),
        radius: 0.3,
    };
    let fields: [(&str, &dyn ScalarField<2>); 2] = [("circle", &circle), ("franke", &Franke)];
    let test_uniform = uniform_square(100_000, 99);
    // (set, n, field, rms bound, max bound)
    let bounds: [(&str, usize, &str, f64, f64); 8] = [
        ("uniform", 2_000, "circle", 2.9e-4, 1.0e-2),
        ("uniform", 2_000, "franke", 5.9e-4, 3.2e-2),
        ("uniform", 20_000, "circle", 9.4e-6, 1.6e-3),
        ("uniform", 20_000, "franke", 1.9e-5, 1.0e-3),
        ("clustered", 2_000, "circle", 1.7e-3, 6.4e-2),
        ("clustered", 2_000, "franke", 1.7e-3, 8.0e-2),
        ("clustered", 20_000, "circle", 7.6e-5, 1.2e-2),
        ("clustered", 20_000, "franke", 1.4e-4, 4.3e-3),
    ];
    for (set, n, name, rms_bound, max_bound) in bounds {
        let (data, test) = if set == "uniform" {
            (uniform_square(n, 1), test_uniform.clone())
        } else {
            // Test points from the data's distribution: the generator continued (its cluster
            // centres depend on the seed).
            let mut all = clustered_square(n + 100_000, 1);
            let test = all.split_off(n);
            (all, test)
        };
        let f = fields.iter().find(|f| f.0 == name).unwrap().1;
        let (rms, max) = accuracy(f, &data, &test);
        println!("{set} {n} {name}: rms {rms:.3e} max {max:.3e}");
        assert!(
            rms < rms_bound,
            "{set} {n} {name}: rms {rms:.3e} >= {rms_bound:.1e}"
        );
        assert!(
            max < max_bound,
            "{set} {n} {name}: max {max:.3e} >= {max_bound:.1e}"
        );
    }
}
