//! 1,000,000 scattered 2D points (Franke's function) to isolines at five isovalues, in one
//! run: isoscatter's pipeline (quadtree, binning grid by the median rule, 3×3 stencils with
//! local spade triangulations, marching triangles, samples, Newton projection onto the exact
//! field, polylines joined across stencils) next to one global spade Delaunay triangulation
//! of all the points with linear marching triangles on its edges (segments, no projection).
//!
//! The field is analytic here (the contour crate never depends on the interpolant); the
//! interpolant's own build time for 1M points is measured in `isoscatter-interp`.
//! `cargo bench -p isoscatter-contour --bench plane`.

use criterion::{criterion_group, criterion_main, Criterion};
use isoscatter_contour::plane::{run, IsolineParams};
use isoscatter_core::plane::analytic::Franke;
use isoscatter_core::plane::{datasets, BinningGrid2, Normalization2, Point2, Quadtree};
use isoscatter_core::BinningRule;
use isoscatter_core::ScalarField;
use isoscatter_mesh::plane::Stencils2;
use spade::{DelaunayTriangulation, HasPosition, Triangulation};
use std::hint::black_box;
use std::time::Duration;

const N: usize = 1_000_000;
const ISOS: [f64; 5] = [0.2, 0.4, 0.6, 0.8, 1.0];

struct V {
    p: spade::Point2<f64>,
    v: f64,
}

impl HasPosition for V {
    type Scalar = f64;
    fn position(&self) -> spade::Point2<f64> {
        self.p
    }
}

/// Ours: points to joined polylines of projected points. Returns (points, polylines).
fn ours(pts: &[Point2], vals: &[f64]) -> (usize, usize) {
    let tree = Quadtree::new(pts);
    let grid = BinningGrid2::new(&tree, &BinningRule::default()).unwrap();
    let stencils = Stencils2::new(&grid, pts, vals, &Franke, 3).unwrap();
    let params = IsolineParams::for_cell_size(grid.cell_size());
    let (lines, _) = run(
        &stencils,
        &Franke,
        &ISOS,
        &params,
        &Normalization2::identity(),
        None,
    )
    .unwrap();
    (lines.len(), lines.polylines.len())
}

/// Spade over all points: one Delaunay triangulation, linear crossings on its edges.
/// Returns the number of segments.
fn global(pts: &[Point2], vals: &[f64]) -> usize {
    let verts: Vec<V> = pts
        .iter()
        .zip(vals)
        .map(|(p, &v)| V {
            p: spade::Point2::new(p.x, p.y),
            v,
        })
        .collect();
    let dt = DelaunayTriangulation::<V>::bulk_load(verts).unwrap();
    let mut segs: Vec<[Point2; 2]> = Vec::new();
    for f in dt.inner_faces() {
        let vs = f.vertices();
        let p = vs.map(|v| Point2::new(v.data().p.x, v.data().p.y));
        let val = vs.map(|v| v.data().v);
        for iso in ISOS {
            let mut ends = [Point2::origin(); 2];
            let mut k = 0;
            for e in 0..3 {
                let (a, b) = (e, (e + 1) % 3);
                if (val[a] >= iso) != (val[b] >= iso) && k < 2 {
                    let t = (iso - val[a]) / (val[b] - val[a]);
                    ends[k] = p[a] + (p[b] - p[a]) * t;
                    k += 1;
                }
            }
            if k == 2 {
                segs.push(ends);
            }
        }
    }
    segs.len()
}

fn bench(c: &mut Criterion) {
    let pts = datasets::uniform_square(N, 1);
    let vals: Vec<f64> = pts.iter().map(|p| Franke.value(p)).collect();
    let (np, nl) = ours(&pts, &vals);
    let ns = global(&pts, &vals);
    eprintln!("1M points, 5 isovalues: ours {np} projected points in {nl} polylines; spade global {ns} linear segments");
    let mut g = c.benchmark_group("plane_1m");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("isoscatter_stencils_projected", |b| {
        b.iter(|| black_box(ours(&pts, &vals)))
    });
    g.bench_function("spade_global_linear", |b| {
        b.iter(|| black_box(global(&pts, &vals)))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
