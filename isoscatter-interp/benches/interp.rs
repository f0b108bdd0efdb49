//! Criterion benchmarks of `isoscatter-interp`: the local factorizations, the construction of
//! the blended field on the paper-sized data sets, and evaluation throughput.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use isoscatter_core::analytic::Gyroid;
use isoscatter_core::datasets::{clustered_cube, uniform_cube, Rng};
use isoscatter_core::{Params, Point3, ScalarField, ScatteredData};
use isoscatter_interp::{Factorization, HardyOptions, HardyRbf, Kernel, MpuField, MpuOptions};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

fn data(pts: Vec<Point3>) -> ScatteredData {
    let g = Gyroid { period: 0.25 };
    let vals = pts.iter().map(|p| g.value(p)).collect();
    ScatteredData::new(pts, vals).unwrap()
}

/// Local systems as the MPU builds them: points of a ball, at the densities of the data sets.
fn factorization(c: &mut Criterion) {
    let mut g = c.benchmark_group("factorization");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for n in [30usize, 60, 100] {
        let mut r = Rng::new(n as u64);
        let pts: Vec<Point3> = (0..n)
            .map(|_| Point3::new(r.range(0.0, 0.1), r.range(0.0, 0.1), r.range(0.0, 0.1)))
            .collect();
        let vals: Vec<f64> = pts.iter().map(|p| (20.0 * p.x).sin() + p.y).collect();
        for f in [
            Factorization::Lblt,
            Factorization::PartialPivLu,
            Factorization::FullPivLu,
            Factorization::NullSpace,
        ] {
            let o = HardyOptions {
                factorization: f,
                ..HardyOptions::default()
            };
            g.bench_function(format!("{f:?}/{n}"), |b| {
                b.iter(|| HardyRbf::fit(black_box(&pts), black_box(&vals), &o).unwrap())
            });
        }
    }
    g.finish();
}

fn construction(c: &mut Criterion) {
    let mut g = c.benchmark_group("construction");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    let uniform = data(uniform_cube(20_000, 1));
    let clustered = data(clustered_cube(345_452, 1));
    let p = Params::default();
    g.bench_function("uniform_20000", |b| {
        b.iter(|| MpuField::build(black_box(&uniform), &p).unwrap())
    });
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("clustered_345452", |b| {
        b.iter_batched(
            || (),
            |_| MpuField::build(&clustered, &p).unwrap(),
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

/// Random points of the binning-grid box, in random order (every evaluation misses the
/// caches of the previous one) and sorted along the Morton curve (the order the contouring
/// asks in: stencil after stencil, each a small box).
fn queries(d: &isoscatter_core::Aabb, n: usize) -> (Vec<Point3>, Vec<Point3>) {
    use isoscatter_core::internals::morton::{encode, lattice, MORTON_BITS};
    let mut r = Rng::new(5);
    let random: Vec<Point3> = (0..n)
        .map(|_| {
            Point3::new(
                r.range(d.min.x, d.max.x),
                r.range(d.min.y, d.max.y),
                r.range(d.min.z, d.max.z),
            )
        })
        .collect();
    let e = d.extent().max();
    let mut keyed: Vec<(u64, Point3)> = random
        .iter()
        .map(|p| {
            let u = (p - d.min) / e;
            (encode([u.x, u.y, u.z].map(|v| lattice(v, MORTON_BITS))), *p)
        })
        .collect();
    keyed.sort_by_key(|k| k.0);
    (random, keyed.into_iter().map(|k| k.1).collect())
}

fn evaluation(c: &mut Criterion) {
    let mut g = c.benchmark_group("evaluation");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    for (name, pts) in [
        ("uniform_20000", uniform_cube(20_000, 1)),
        ("clustered_345452", clustered_cube(345_452, 1)),
    ] {
        let d = data(pts);
        let mut queries_of = None;
        for kernel in [Kernel::Portable, Kernel::Avx2, Kernel::Avx512] {
            if kernel.resolve() != kernel {
                eprintln!("{kernel:?}: not on this CPU, skipped");
                continue;
            }
            let opts = MpuOptions {
                kernel,
                ..MpuOptions::default()
            };
            let m = MpuField::build_with(&d, &Params::default(), &opts).unwrap();
            let (random, coherent) = queries_of
                .get_or_insert_with(|| queries(m.domain(), 200_000))
                .clone();
            g.throughput(Throughput::Elements(random.len() as u64));
            for (order, q) in [("random", &random), ("morton", &coherent)] {
                for threads in [1usize, 2] {
                    let pool = rayon::ThreadPoolBuilder::new()
                        .num_threads(threads)
                        .build()
                        .unwrap();
                    let id = format!("{name}/{kernel:?}/{order}/threads_{threads}");
                    g.bench_function(id, |b| {
                        b.iter(|| {
                            pool.install(|| {
                                q.par_iter()
                                    .map(|p| {
                                        let (v, gr) = m.value_and_gradient(p);
                                        v + gr.x
                                    })
                                    .sum::<f64>()
                            })
                        })
                    });
                }
            }
        }
    }
    g.finish();
}

/// The interpolant's construction on the buckyball analog under the previous rule
/// (`NearestNeighbour(3.0)`, no polynomial), the default (`NearestNeighbour(4.0)` + linear) and
/// per-node cross-validation; before the timings, `|F - f|` between the data points (RMS and
/// 99th percentile at random points near the isosurface) and the largest error at the data
/// points, printed once per rule (the example `measure between` has every data set).
fn local_rules(c: &mut Criterion) {
    use isoscatter_core::datasets::buckyball;
    use isoscatter_core::HardyConstant;
    use isoscatter_interp::Polynomial;
    let mut g = c.benchmark_group("local_rules");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    let data = buckyball::generate(7);
    let truth = buckyball::Buckyball::new();
    let mut r = Rng::new(3);
    let mut test = Vec::new();
    while test.len() < 20_000 {
        let p = Point3::new(
            r.range(0.0, 128.0),
            r.range(0.0, 128.0),
            r.range(0.0, 128.0),
        );
        let (v, gr) = truth.value_and_gradient(&p);
        if (v - buckyball::ISOVALUE).abs() <= 1.28 * gr.norm() {
            test.push(p);
        }
    }
    let mut previous = Params::default();
    previous.hardy_c = HardyConstant::NearestNeighbour(3.0);
    let mut cv = Params::default();
    cv.hardy_c = HardyConstant::CrossValidated {
        min: 1.0,
        max: 8.0,
        steps: 4,
    };
    let none = MpuOptions {
        polynomial: Polynomial::None,
        ..MpuOptions::default()
    };
    let rules = [
        ("previous", previous, none),
        ("default", Params::default(), MpuOptions::default()),
        ("cross_validated", cv, MpuOptions::default()),
    ];
    for (name, params, opts) in &rules {
        let m = MpuField::build_with(&data, params, opts).unwrap();
        let n = *m.normalization();
        let mut e: Vec<f64> = test
            .par_iter()
            .map(|p| (m.value(&n.to_unit(p)) - truth.value(p)).abs())
            .collect();
        e.sort_by(f64::total_cmp);
        let rms = (e.iter().map(|x| x * x).sum::<f64>() / e.len() as f64).sqrt();
        let at = data
            .positions()
            .iter()
            .zip(data.values())
            .map(|(p, v)| (m.value(&n.to_unit(p)) - v).abs())
            .fold(0.0, f64::max);
        eprintln!(
            "local_rules/{name}: between the points RMS {rms:.3e} p99 {:.3e}; at the points max {at:.1e}",
            e[e.len() * 99 / 100]
        );
        g.bench_function(*name, |b| {
            b.iter(|| MpuField::build_with(black_box(&data), params, opts).unwrap())
        });
    }
    g.finish();
}

criterion_group!(
    benches,
    factorization,
    construction,
    evaluation,
    local_rules
);
criterion_main!(benches);
