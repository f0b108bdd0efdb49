//! Integration tests of the blended field: interpolation, gradients, coverage, continuity,
//! the fallback outside the covered box, determinism, errors, and accuracy bounds.

use isoscatter_core::analytic::{Gyroid, MarschnerLobb, SphereDistance, TorusDistance};
use isoscatter_core::datasets::{clustered_cube, uniform_cube, Rng};
use isoscatter_core::{
    BinningGrid, HardyConstant, InWorld, Octree, Params, Point3, ScalarField, ScatteredData,
    Vector3,
};
use isoscatter_interp::{InterpError, Kernel, LocalMethod, MpuField, MpuOptions, Polynomial};
use proptest::prelude::*;

mod support;

fn smooth(p: &Point3) -> f64 {
    (6.0 * p.x).sin() * (4.0 * p.y).cos() + p.z * p.z
}

fn lattice(k: usize) -> Vec<Point3> {
    let h = 1.0 / (k - 1) as f64;
    let mut v = Vec::new();
    for i in 0..k {
        for j in 0..k {
            for l in 0..k {
                v.push(Point3::new(i as f64 * h, j as f64 * h, l as f64 * h));
            }
        }
    }
    v
}

/// Max |F(p) - f| / (value range) over the data points.
fn interpolation_error(pts: &[Point3], vals: &[f64], options: &MpuOptions, params: &Params) -> f64 {
    let m = MpuField::from_unit_points(pts, vals, params, options).unwrap();
    assert_eq!(m.sanity_check(), Ok(()));
    support::max_relative_error(&m, pts, vals)
}

/// [`interpolation_error`] of the `smooth` function's values.
fn smooth_error(pts: &[Point3], options: &MpuOptions, params: &Params) -> f64 {
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    interpolation_error(pts, &vals, options, params)
}

fn params_with(c: HardyConstant) -> Params {
    let mut p = Params::default();
    p.hardy_c = c;
    p
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn interpolates_random_points(
        n in 20usize..700,
        seed in 0u64..1000,
        nn in any::<bool>(),
        portable in any::<bool>(),
    ) {
        let pts = uniform_cube(n, seed);
        let c = if nn { HardyConstant::NearestNeighbour(0.815) } else { HardyConstant::Fixed(0.025) };
        let kernel = if portable { Kernel::Portable } else { Kernel::Auto };
        let o = MpuOptions { kernel, ..MpuOptions::default() };
        let e = smooth_error(&pts, &o, &params_with(c));
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn interpolates_clustered_points(n in 100usize..1500, seed in 0u64..1000) {
        let pts = clustered_cube(n, seed);
        let e = smooth_error(&pts, &MpuOptions::default(), &Params::default());
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn interpolates_lattices(k in 3usize..10, poly in 0usize..3) {
        let pts = lattice(k);
        let polynomial = [Polynomial::None, Polynomial::Constant, Polynomial::Linear][poly];
        let o = MpuOptions { polynomial, ..MpuOptions::default() };
        let e = smooth_error(&pts, &o, &Params::default());
        prop_assert!(e < 1e-6, "error {e}");
    }

    #[test]
    fn shepard_variant_interpolates(n in 20usize..500, seed in 0u64..1000) {
        let pts = uniform_cube(n, seed);
        let o = MpuOptions { local: LocalMethod::ModifiedShepard, ..MpuOptions::default() };
        let e = smooth_error(&pts, &o, &Params::default());
        prop_assert!(e < 1e-12, "error {e}");
    }
}

fn field(n: usize, seed: u64) -> (MpuField, Vec<Point3>) {
    let pts = clustered_cube(n, seed);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let m = MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    (m, pts)
}

fn random_in(b: &isoscatter_core::Aabb, r: &mut Rng) -> Point3 {
    Point3::new(
        r.range(b.min.x, b.max.x),
        r.range(b.min.y, b.max.y),
        r.range(b.min.z, b.max.z),
    )
}

#[test]
fn gradient_matches_central_differences() {
    let (m, _) = field(3000, 1);
    let mut r = Rng::new(2);
    let d = *m.domain();
    let mut checked = 0;
    for _ in 0..400 {
        let p = random_in(&d, &mut r);
        let h = 1e-7;
        let inside = (0..3).all(|a| p[a] - h > d.min[a] && p[a] + h < d.max[a]);
        if !inside {
            continue;
        }
        let (_, g) = m.value_and_gradient(&p);
        for a in 0..3 {
            let mut e = Vector3::zeros();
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
    assert!(checked > 300);
}

#[test]
fn weights_are_positive_on_the_whole_binning_grid_box() {
    for (n, seed) in [(2000, 3), (5000, 4)] {
        let pts = clustered_cube(n, seed);
        let vals: Vec<f64> = pts.iter().map(smooth).collect();
        let m = MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
            .unwrap();
        let tree = Octree::new(&pts);
        let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
        let b = grid.bounds();
        assert_eq!(*m.domain(), b);
        let mut r = Rng::new(seed);
        for _ in 0..20_000 {
            let p = random_in(&b, &mut r);
            assert!(m.weight_sum(&p) > 0.0, "uncovered {p:?}");
        }
        // Every corner and the centre of every layer cell (where the filler points go).
        for i in 0..8 {
            let c = Point3::new(
                if i & 1 == 0 { b.min.x } else { b.max.x },
                if i & 2 == 0 { b.min.y } else { b.max.y },
                if i & 4 == 0 { b.min.z } else { b.max.z },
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
fn continuous_across_sphere_boundaries() {
    let (m, _) = field(3000, 5);
    let spheres: Vec<(Point3, f64)> = m.node_spheres().collect();
    assert!(spheres.len() > 50);
    let mut r = Rng::new(6);
    let mut crossed = 0;
    for (c, rad) in spheres.iter().step_by(spheres.len() / 50) {
        let dir = Vector3::new(r.normal(), r.normal(), r.normal()).normalize();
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
    let (p, q) = (Point3::new(0.05, 0.1, 0.2), Point3::new(0.95, 0.8, 0.7));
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
    let (m, _) = field(2000, 7);
    let d = *m.domain();
    let q = Point3::new(
        d.max.x,
        0.5 * (d.min.y + d.max.y),
        0.5 * (d.min.z + d.max.z),
    );
    let (v0, g0) = m.value_and_gradient(&q);
    let out = q + Vector3::new(0.3, 0.0, 0.0);
    let (v, g) = m.value_and_gradient(&out);
    approx::assert_relative_eq!(v, v0 + 0.3 * g0.x, epsilon = 1e-12);
    assert_eq!(g, g0);
    let just = m.value(&(q + Vector3::new(1e-12, 0.0, 0.0)));
    assert!((just - v0).abs() < 1e-9);
    for far in [Point3::new(-5.0, 7.0, 100.0), Point3::new(1e6, -1e6, 0.5)] {
        let (v, g) = m.value_and_gradient(&far);
        assert!(v.is_finite() && g.iter().all(|x| x.is_finite()));
    }
}

#[test]
fn build_is_deterministic_whatever_the_thread_count() {
    let pts = clustered_cube(4000, 8);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let build = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
                    .unwrap()
            })
    };
    let (a, b) = (build(1), build(2));
    assert_eq!(a.stats().local_count, b.stats().local_count);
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
fn bad_input_gets_typed_errors() {
    let p = Params::default();
    let o = MpuOptions::default();
    let pts = uniform_cube(10, 1);
    assert!(matches!(
        MpuField::from_unit_points(&pts, &[0.0; 9], &p, &o),
        Err(InterpError::LengthMismatch {
            points: 10,
            values: 9
        })
    ));
    let mut vals = vec![0.0; 10];
    vals[3] = f64::NAN;
    assert!(matches!(
        MpuField::from_unit_points(&pts, &vals, &p, &o),
        Err(InterpError::NonFinite { index: 3, .. })
    ));
    let mut out = pts.clone();
    out[2].x = 1.5;
    assert!(matches!(
        MpuField::from_unit_points(&out, &[0.0; 10], &p, &o),
        Err(InterpError::Data(_))
    ));
    let mut bad = Params::default();
    bad.alpha = -1.0;
    assert!(MpuField::from_unit_points(&pts, &[0.0; 10], &bad, &o).is_err());
    assert!(matches!(
        MpuField::from_unit_points(&[] as &[Point3], &[], &p, &o),
        Err(InterpError::Empty)
    ));
}

#[test]
fn node_placement_matches_the_paper_on_uniform_data() {
    // The paper's buckyball: 20,000 uniform points, 4,096 local RBFs (16³ cells of level 4).
    let pts = uniform_cube(20_000, 1);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let m = MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    let s = m.stats();
    assert_eq!(s.interior_local_count, 4096);
    assert_eq!(s.max_level, 4);
    assert!(s.sizes.max <= 100.0 && s.sizes.min >= 15.0);
    assert_eq!(s.fallbacks, 0);
}

type Case = (&'static str, Box<dyn ScalarField>);

/// The analytic fields on [-1, 1]³.
fn cases() -> Vec<Case> {
    vec![
        (
            "sphere",
            Box::new(SphereDistance {
                center: Point3::origin(),
                radius: 0.6,
            }),
        ),
        (
            "torus",
            Box::new(TorusDistance {
                center: Point3::origin(),
                major: 0.5,
                minor: 0.2,
            }),
        ),
        ("gyroid", Box::new(Gyroid { period: 1.0 })),
        ("marschner-lobb", Box::new(MarschnerLobb::default())),
    ]
}

/// RMS and max error measured with the default parameters (example `measure`), per field in
/// the order of [`cases`]; the tests assert 1.5 times these.
const MEASURED_20K: [(f64, f64); 4] = [
    (1.679e-4, 2.509e-2),
    (6.273e-4, 2.503e-2),
    (4.005e-3, 9.759e-2),
    (8.036e-2, 7.493e-1),
];
const MEASURED_200K: [(f64, f64); 4] = [
    (2.004e-5, 2.197e-3),
    (1.353e-4, 8.977e-3),
    (6.457e-4, 1.490e-2),
    (5.163e-3, 1.223e-1),
];

fn accuracy(n: usize, measured: &[(f64, f64); 4]) {
    let mut r = Rng::new(99);
    let test: Vec<Point3> = (0..100_000)
        .map(|_| Point3::new(r.range(-1.0, 1.0), r.range(-1.0, 1.0), r.range(-1.0, 1.0)))
        .collect();
    for ((name, f), &(rms_bound, max_bound)) in cases().into_iter().zip(measured) {
        let pts: Vec<Point3> = uniform_cube(n, 1)
            .into_iter()
            .map(|p| Point3::from(p.coords * 2.0 - Vector3::repeat(1.0)))
            .collect();
        let vals: Vec<f64> = pts.iter().map(|p| f.value(p)).collect();
        let data = ScatteredData::new(pts, vals).unwrap();
        let m = MpuField::build(&data, &Params::default()).unwrap();
        let w = InWorld {
            field: &m,
            map: *m.normalization(),
        };
        let e: Vec<f64> = test
            .iter()
            .map(|p| (w.value(p) - f.value(p)).abs())
            .collect();
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        let max = e.iter().cloned().fold(0.0, f64::max);
        println!("{name} n={n}: rms {rms:.3e} max {max:.3e}");
        assert!(rms < 1.5 * rms_bound, "{name}: rms {rms}");
        assert!(max < 1.5 * max_bound, "{name}: max {max}");
    }
}

#[test]
fn accuracy_on_analytic_fields_20k() {
    accuracy(20_000, &MEASURED_20K);
}

#[test]
fn accuracy_on_analytic_fields_200k() {
    accuracy(200_000, &MEASURED_200K);
}

/// The field with the fastest kernel of this CPU and with the portable one: the same field
/// up to rounding, at random points of the binning-grid box and beyond it, value and
/// gradient; the value alone is bitwise the value with the gradient for each kernel.
#[test]
fn kernels_give_the_same_field_up_to_rounding() {
    let pts = clustered_cube(20_000, 4);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let build = |kernel| {
        let o = MpuOptions {
            kernel,
            ..MpuOptions::default()
        };
        MpuField::from_unit_points(&pts, &vals, &Params::default(), &o).unwrap()
    };
    let (fast, portable) = (build(Kernel::Auto), build(Kernel::Portable));
    assert_eq!(portable.stats().kernel, Kernel::Portable);
    assert_eq!(fast.stats().kernel, Kernel::Auto.resolve());
    if fast.stats().kernel == Kernel::Portable {
        eprintln!("note: no faster kernel on this CPU; comparing the portable kernel with itself");
    }
    let mut r = Rng::new(8);
    let mut b = *fast.domain();
    b.min -= Vector3::repeat(0.1);
    b.max += Vector3::repeat(0.1);
    let (mut worst_v, mut worst_g) = (0.0f64, 0.0f64);
    for _ in 0..20_000 {
        let p = random_in(&b, &mut r);
        let (v, g) = fast.value_and_gradient(&p);
        let (pv, pg) = portable.value_and_gradient(&p);
        worst_v = worst_v.max((v - pv).abs());
        worst_g = worst_g.max((g - pg).norm() / pg.norm().max(1.0));
        assert_eq!(fast.value(&p).to_bits(), v.to_bits());
        assert_eq!(portable.value(&p).to_bits(), pv.to_bits());
    }
    // Measured on AVX-512 (Zen 4): 6.6e-10 in value, 2.0e-9 in gradient (value range 2.2):
    // both kernels round each term within a few ulp, and the sums of the densest nodes
    // cancel terms of about 1e5. Bounds with a 15x margin.
    assert!(worst_v < 1e-8, "values differ by {worst_v:e}");
    assert!(worst_g < 3e-8, "gradients differ by {worst_g:e} (relative)");
    eprintln!("kernels differ by {worst_v:.2e} in value and {worst_g:.2e} in gradient");
}

#[test]
fn the_field_is_send_and_sync() {
    fn assert_sync<T: Send + Sync>() {}
    assert_sync::<MpuField>();
    assert_sync::<isoscatter_interp::HardyRbf>();
}

#[test]
fn near_coincident_points_are_counted_and_never_nan() {
    let mut pts = uniform_cube(400, 11);
    let vals: Vec<f64> = pts
        .iter()
        .enumerate()
        .map(|(i, p)| smooth(p) + if i == 1 { 5.0 } else { 0.0 })
        .collect();
    // Point 1 almost on top of point 0, with a very different value: a hopeless local system.
    pts[1] = pts[0] + Vector3::new(1e-13, 0.0, 0.0);
    let m = MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    let s = m.stats();
    assert!(
        s.fallbacks + s.solved_refined + s.solved_rescued > 0,
        "{s:?}"
    );
    let mut r = Rng::new(12);
    for _ in 0..5000 {
        let (v, g) = m.value_and_gradient(&random_in(m.domain(), &mut r));
        assert!(v.is_finite() && g.iter().all(|x| x.is_finite()));
    }
    // The fallback still interpolates.
    for (p, v) in pts.iter().zip(&vals) {
        assert!((m.value(p) - v).abs() < 1e-6 * 8.0, "{p:?}");
    }
}

/// A Hardy constant far too large for the data (30 × the point spacing) makes local systems
/// fail; each is retried with Hardy's rule, which passes: none falls back to Shepard, the
/// retries are counted, and the field still interpolates.
#[test]
fn failed_fits_are_retried_with_hardys_rule_before_the_fallback() {
    let pts = uniform_cube(3000, 17);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let params = params_with(HardyConstant::NearestNeighbour(30.0));
    let m = MpuField::from_unit_points(&pts, &vals, &params, &MpuOptions::default()).unwrap();
    let s = m.stats();
    assert!(s.retried > 10, "{s:?}");
    assert_eq!(s.fallbacks, 0, "{s:?}");
    assert!(s.solved_rescued >= s.retried, "{s:?}");
    assert_eq!(
        s.solved_direct + s.solved_refined + s.solved_rescued + s.fallbacks,
        s.local_count
    );
    let e = interpolation_error(&pts, &vals, &MpuOptions::default(), &params);
    assert!(e < 1e-6, "error {e}");
}

/// Near-coincident points with different values: no constant makes the system solvable, the
/// retry fails too, and the node falls back to Shepard; counted as retried and as a fallback.
#[test]
fn hopeless_fits_are_counted_as_retried_fallbacks() {
    let mut pts = uniform_cube(400, 11);
    let mut vals: Vec<f64> = pts.iter().map(smooth).collect();
    pts[1] = pts[0] + Vector3::new(1e-15, 0.0, 0.0);
    vals[1] = vals[0] + 5.0;
    let m = MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    let s = m.stats();
    assert!(s.fallbacks > 0, "{s:?}");
    assert!(s.retried >= s.fallbacks, "{s:?}");
}

#[test]
fn alpha_at_most_one_half_is_rejected() {
    let pts = uniform_cube(500, 3);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    for (alpha, ok) in [(0.3, false), (0.5, false), (0.45, false), (0.51, true)] {
        let mut p = Params::default();
        p.alpha = alpha;
        let r = MpuField::from_unit_points(&pts, &vals, &p, &MpuOptions::default());
        assert_eq!(r.is_ok(), ok, "alpha {alpha}");
        if let Ok(m) = r {
            // Just above 1/2 the spheres still cover the whole box.
            let mut rng = Rng::new(4);
            for _ in 0..20_000 {
                assert!(m.weight_sum(&random_in(m.domain(), &mut rng)) > 0.0);
            }
        }
    }
}

/// `max_level` above 30 is rejected; at 30, clusters of coincident and near-coincident points
/// drive the nodes to the cap and the weight sum stays at least `b(1) = 1/8` (alpha 0.75) at
/// the points and around them.
#[test]
fn max_level_is_capped_and_deep_nodes_keep_their_weights() {
    let mut pts = uniform_cube(300, 5);
    let c = Point3::new(0.3, 0.6, 0.2);
    for i in 0..150 {
        pts.push(c);
        pts.push(c + Vector3::new(i as f64 * 1e-12, 0.0, -(i as f64) * 3e-13));
    }
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let over = MpuOptions {
        max_level: isoscatter_interp::MAX_LEVEL + 1,
        ..MpuOptions::default()
    };
    assert!(matches!(
        MpuField::from_unit_points(&pts, &vals, &Params::default(), &over),
        Err(InterpError::Data(_))
    ));
    let m = MpuField::from_unit_points(&pts, &vals, &Params::default(), &MpuOptions::default())
        .unwrap();
    assert_eq!(m.stats().max_level, isoscatter_interp::MAX_LEVEL);
    assert!(m.stats().oversized > 0);
    let mut r = Rng::new(6);
    for p in &pts {
        assert!(
            m.weight_sum(p) >= 0.125 * (1.0 - 1e-9),
            "{}",
            m.weight_sum(p)
        );
        for _ in 0..4 {
            let q = p + Vector3::new(r.range(-1e-9, 1e-9), r.range(-1e-9, 1e-9), 0.0);
            assert!(m.weight_sum(&q) >= 0.125 * (1.0 - 1e-9));
        }
        assert!(m.value(p).is_finite());
    }
}

/// A Hardy constant so small that `c²` is subnormal (`Fixed(1e-160)`): the fast kernels'
/// reciprocal-square-root estimates would give NaN at the data points; the field takes the
/// portable kernel and interpolates.
#[test]
fn a_subnormal_c2_uses_the_portable_kernel_and_interpolates() {
    let pts = uniform_cube(2000, 9);
    let vals: Vec<f64> = pts.iter().map(smooth).collect();
    let params = params_with(HardyConstant::Fixed(1e-160));
    let m = MpuField::from_unit_points(&pts, &vals, &params, &MpuOptions::default()).unwrap();
    assert_eq!(m.stats().kernel, Kernel::Portable);
    for (p, v) in pts.iter().zip(&vals) {
        let (f, g) = m.value_and_gradient(p);
        assert!(g.iter().all(|x| x.is_finite()));
        assert!((f - v).abs() < 1e-6, "{f} vs {v}");
    }
    // Just above each fast kernel's guard it keeps that kernel.
    let m = MpuField::from_unit_points(
        &pts,
        &vals,
        &params_with(HardyConstant::Fixed(1e-149)),
        &MpuOptions::default(),
    )
    .unwrap();
    let expect = if Kernel::Auto.resolve() == Kernel::Avx2 {
        Kernel::Portable
    } else {
        Kernel::Auto.resolve()
    };
    assert_eq!(m.stats().kernel, expect);
    for (p, v) in pts.iter().zip(&vals).take(500) {
        assert!((m.value(p) - v).abs() < 1e-6);
    }
}
