//! Criterion benchmarks of the 2D blended field `MpuField2`: construction on 100,000 and
//! 1,000,000 points (uniform and clustered in the unit square, Franke's function) and
//! value-and-gradient throughput on one and two threads.

use criterion::{criterion_group, criterion_main, BatchSize, Criterion, Throughput};
use isoscatter_core::plane::analytic::Franke;
use isoscatter_core::plane::datasets::{clustered_square, uniform_square};
use isoscatter_core::plane::{Point2, ScatteredData2};
use isoscatter_core::Params;
use isoscatter_core::ScalarField;
use isoscatter_interp::plane::MpuField2;
use rayon::prelude::*;
use std::hint::black_box;
use std::time::Duration;

fn data(pts: Vec<Point2>) -> ScatteredData2 {
    let vals = pts.iter().map(|p| Franke.value(p)).collect();
    ScatteredData2::new(pts, vals).unwrap()
}

/// A seeded point-set generator of `isoscatter_core::plane::datasets`.
type Generator = fn(usize, u64) -> Vec<Point2>;

fn sets() -> Vec<(&'static str, Generator)> {
    vec![
        ("uniform", uniform_square as Generator),
        ("clustered", clustered_square),
    ]
}

fn construction(c: &mut Criterion) {
    let mut g = c.benchmark_group("plane_construction");
    let p = Params::default();
    for (name, gen) in sets() {
        for n in [100_000usize, 1_000_000] {
            let d = data(gen(n, 1));
            g.sample_size(10)
                .measurement_time(Duration::from_secs(if n > 100_000 { 20 } else { 5 }));
            g.bench_function(format!("{name}_{n}"), |b| {
                b.iter_batched(
                    || (),
                    |_| MpuField2::build(black_box(&d), &p).unwrap(),
                    BatchSize::PerIteration,
                )
            });
        }
    }
    g.finish();
}

fn evaluation(c: &mut Criterion) {
    let mut g = c.benchmark_group("plane_evaluation");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    for (name, gen) in sets() {
        for n in [100_000usize, 1_000_000] {
            // Test points from the data's distribution (the generator continued).
            let mut all = gen(n + 200_000, 1);
            let q: Vec<Point2> = all.split_off(n);
            let m = MpuField2::from_unit_points(
                &all,
                &all.iter().map(|p| Franke.value(p)).collect::<Vec<_>>(),
                &Params::default(),
                &Default::default(),
            )
            .unwrap();
            g.throughput(Throughput::Elements(q.len() as u64));
            for threads in [1usize, 2] {
                let pool = rayon::ThreadPoolBuilder::new()
                    .num_threads(threads)
                    .build()
                    .unwrap();
                g.bench_function(format!("{name}_{n}/threads_{threads}"), |b| {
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
    g.finish();
}

criterion_group!(benches, construction, evaluation);
criterion_main!(benches);
