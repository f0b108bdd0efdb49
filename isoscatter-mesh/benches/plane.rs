//! Criterion benchmark of the plane's geometry on 1,000,000 uniform 2D points: quadtree +
//! binning grid, the stencils (regularization fillers + every local spade triangulation; width
//! 3, and 4 for comparison), and the whole of it; next to one global spade Delaunay
//! triangulation of all points (bulk load), in the same run. Sizes are printed once. A second
//! group compares the local triangulation strategies on 200,000 points.

use criterion::{criterion_group, criterion_main, Criterion};
use isoscatter_core::plane::analytic::Franke;
use isoscatter_core::plane::{datasets, BinningGrid2, Point2, Quadtree};
use isoscatter_core::BinningRule;
use isoscatter_core::ScalarField;
use isoscatter_mesh::plane::Stencils2;
use spade::{DelaunayTriangulation, Triangulation};
use std::hint::black_box;
use std::time::{Duration, Instant};

const N: usize = 1_000_000;

fn geometry(pts: &[Point2], vals: &[f64]) -> usize {
    let tree = Quadtree::new(pts);
    let grid = BinningGrid2::new(&tree, &BinningRule::default()).unwrap();
    let st = Stencils2::new(&grid, pts, vals, &Franke, 3).unwrap();
    st.par_map(|v| v.simplices.len()).unwrap().iter().sum()
}

fn bench(c: &mut Criterion) {
    let pts = datasets::uniform_square(N, 1);
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let t0 = Instant::now();
    let tree = Quadtree::new(&pts);
    let grid = BinningGrid2::new(&tree, &BinningRule::default()).unwrap();
    let t1 = Instant::now();
    let st = Stencils2::new(&grid, &pts, &vals, &Franke, 3).unwrap();
    let t2 = Instant::now();
    let tris = st.par_map(|v| v.simplices.len()).unwrap();
    let t3 = Instant::now();
    eprintln!(
        "{N} uniform points: quadtree {} nodes depth {}; {}; triangles total {}, per stencil mean {:.1} max {}; \
         tree+grid {:.3} s, regularization {:.3} s, triangulations {:.3} s (one run, {} threads)",
        tree.nodes().len(),
        tree.depth(),
        st.stats(),
        tris.iter().sum::<usize>(),
        tris.iter().sum::<usize>() as f64 / tris.len() as f64,
        tris.iter().max().unwrap(),
        (t1 - t0).as_secs_f64(),
        (t2 - t1).as_secs_f64(),
        (t3 - t2).as_secs_f64(),
        rayon::current_num_threads(),
    );

    let mut g = c.benchmark_group("plane_1M_uniform");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("quadtree+grid", |b| {
        b.iter(|| {
            let t = Quadtree::new(black_box(&pts));
            BinningGrid2::new(&t, &BinningRule::default())
                .unwrap()
                .cell_count()
        })
    });
    g.bench_function("stencils (fillers + triangulations)", |b| {
        b.iter(|| {
            let st = Stencils2::new(&grid, black_box(&pts), &vals, &Franke, 3).unwrap();
            st.par_map(|v| v.simplices.len()).unwrap().len()
        })
    });
    g.bench_function("stencils width 4", |b| {
        b.iter(|| {
            let st = Stencils2::new(&grid, black_box(&pts), &vals, &Franke, 4).unwrap();
            st.par_map(|v| v.simplices.len()).unwrap().len()
        })
    });
    g.bench_function("quadtree+grid+stencils", |b| {
        b.iter(|| geometry(black_box(&pts), &vals))
    });
    g.bench_function("global spade bulk_load (1 thread)", |b| {
        b.iter(|| {
            let v: Vec<spade::Point2<f64>> =
                pts.iter().map(|p| spade::Point2::new(p.x, p.y)).collect();
            let dt = DelaunayTriangulation::<spade::Point2<f64>>::bulk_load(v).unwrap();
            dt.num_inner_faces()
        })
    });
    g.finish();
}

/// The local triangulations alone on the stencil point sets of 200,000 uniform points, one
/// thread: `Triangulator2` (incremental insertion into reused buffers) against spade's
/// `bulk_load` (a new triangulation per stencil), to choose the strategy.
fn strategies(c: &mut Criterion) {
    let pts = datasets::uniform_square(200_000, 2);
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let grid = BinningGrid2::new(&Quadtree::new(&pts), &BinningRule::default()).unwrap();
    let st = Stencils2::new(&grid, &pts, &vals, &Franke, 3).unwrap();
    let mut ws = isoscatter_mesh::plane::StencilWorkspace2::new();
    let sets: Vec<Vec<Point2>> = (0..st.len())
        .map(|id| {
            st.gather(id, &mut ws).unwrap();
            ws.points.clone()
        })
        .collect();
    let mut g = c.benchmark_group("plane_local_triangulations_200k");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.bench_function("Triangulator2 (incremental, reused)", |b| {
        let mut t = isoscatter_mesh::plane::Triangulator2::new();
        b.iter(|| {
            sets.iter()
                .map(|s| t.triangulate(s).unwrap().len())
                .sum::<usize>()
        })
    });
    g.bench_function("spade bulk_load per stencil", |b| {
        b.iter(|| {
            sets.iter()
                .map(|s| {
                    let v: Vec<spade::Point2<f64>> =
                        s.iter().map(|p| spade::Point2::new(p.x, p.y)).collect();
                    DelaunayTriangulation::<spade::Point2<f64>>::bulk_load(v)
                        .unwrap()
                        .num_inner_faces()
                })
                .sum::<usize>()
        })
    });
    g.finish();
}

criterion_group!(benches, strategies, bench);
criterion_main!(benches);
