//! Criterion benchmarks of the whole marching stencil (regularization fillers + every local
//! tetrahedrization) on 20,000 uniform and 345,452 clustered points (the paper's buckyball and
//! HighResHead sizes), stencil widths 3 and 4. Sizes (stencils, points and tetrahedra per
//! stencil) are printed once per case.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use isoscatter_core::analytic::Gyroid;
use isoscatter_core::{datasets, BinningGrid, Octree, Params, Point3, ScalarField};
use isoscatter_mesh::internals::straddles;
use isoscatter_mesh::{StencilWorkspace, Stencils};
use rayon::prelude::*;
use std::hint::black_box;
use std::time::{Duration, Instant};

const FIELD: Gyroid = Gyroid { period: 0.3 };

struct Case {
    name: &'static str,
    pts: Vec<Point3>,
    vals: Vec<f64>,
    grid: BinningGrid,
}

fn case(name: &'static str, pts: Vec<Point3>) -> Case {
    let vals = pts.iter().map(|p| FIELD.value(p)).collect();
    let tree = Octree::new(&pts);
    let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
    Case {
        name,
        pts,
        vals,
        grid,
    }
}

/// Builds every stencil once and prints its sizes.
fn report(c: &Case, width: usize) {
    let t0 = Instant::now();
    let st = Stencils::new(&c.grid, &c.pts, &c.vals, &FIELD, width).unwrap();
    let t_reg = t0.elapsed();
    let t1 = Instant::now();
    let tets = st.par_map(|v| v.simplices.len()).unwrap();
    let t_tet = t1.elapsed();
    let total: usize = tets.iter().sum();
    let s = st.stats();
    eprintln!(
        "{} w {width}: {s}; tets total {total}, per stencil mean {:.1} max {}; \
         regularization {:.3} s, tetrahedrizations {:.3} s (one run)",
        c.name,
        total as f64 / tets.len() as f64,
        tets.iter().max().unwrap(),
        t_reg.as_secs_f64(),
        t_tet.as_secs_f64(),
    );
    // Only the stencils that marching tetrahedra needs for the isovalue 0.
    let t2 = Instant::now();
    let kept = (0..st.len())
        .into_par_iter()
        .map_init(StencilWorkspace::new, |ws, id| {
            st.build_if(id, ws, |w| straddles(&w.values, &[0.0]))
                .unwrap()
                .map_or(0, |v| v.simplices.len())
        })
        .collect::<Vec<usize>>();
    eprintln!(
        "{} w {width}: straddling iso 0: {} stencils, {} tets, {:.3} s (one run)",
        c.name,
        kept.iter().filter(|&&n| n > 0).count(),
        kept.iter().sum::<usize>(),
        t2.elapsed().as_secs_f64()
    );
}

fn bench(cr: &mut Criterion) {
    let cases = [
        case("uniform_20k", datasets::uniform_cube(20_000, 1)),
        case("clustered_345k", datasets::clustered_cube(345_452, 2)),
    ];
    for c in &cases {
        for w in [3, 4] {
            report(c, w);
        }
    }
    let mut g = cr.benchmark_group("marching_stencil");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(4));
    for c in &cases {
        for w in [3, 4] {
            g.bench_with_input(
                BenchmarkId::new(format!("regularize/{}", c.name), w),
                &w,
                |b, &w| {
                    b.iter(|| {
                        let st = Stencils::new(&c.grid, &c.pts, &c.vals, &FIELD, w).unwrap();
                        black_box(st.regularization().evaluations())
                    })
                },
            );
            g.bench_with_input(
                BenchmarkId::new(format!("whole/{}", c.name), w),
                &w,
                |b, &w| {
                    b.iter(|| {
                        let st = Stencils::new(&c.grid, &c.pts, &c.vals, &FIELD, w).unwrap();
                        let tets = st.par_map(|v| v.simplices.len()).unwrap();
                        black_box(tets.iter().sum::<usize>())
                    })
                },
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
