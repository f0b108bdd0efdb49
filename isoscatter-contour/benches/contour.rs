//! Benchmarks of the contouring stage on analytic fields over Kuhn stencils (no Delaunay, no
//! interpolant): the marching stencil end to end, and the projection at several tolerances.

use criterion::{criterion_group, criterion_main, Criterion};
use isoscatter_contour::{run, ContourParams, KuhnStencils, Surface};
use isoscatter_core::analytic::Gyroid;
use isoscatter_core::{Aabb, Normalization, Point3};
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let field = Gyroid { period: 0.5 };
    let cube = Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0));
    let cells = 32;
    let stencils = KuhnStencils::new(&field, cube, [cells; 3], 2);
    let mut g = c.benchmark_group("contour");
    g.sample_size(10).measurement_time(Duration::from_secs(4));
    for tol in [1e-2, 1e-5, 1e-8] {
        let mut p = ContourParams::for_cell_size(1.0 / cells as f64);
        p.tolerance = tol;
        g.bench_function(format!("gyroid_32^3_tol_{tol:e}"), |b| {
            b.iter(|| {
                let mut s = Surface::new();
                run(
                    &stencils,
                    &field,
                    &[0.0],
                    &p,
                    &Normalization::identity(),
                    &mut s,
                    None,
                )
                .unwrap()
            })
        });
    }
    let mut p = ContourParams::for_cell_size(1.0 / cells as f64);
    p.mesh = true;
    g.bench_function("gyroid_32^3_with_mesh", |b| {
        b.iter(|| {
            let mut s = Surface::new();
            run(
                &stencils,
                &field,
                &[0.0],
                &p,
                &Normalization::identity(),
                &mut s,
                None,
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
