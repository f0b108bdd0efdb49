//! Octree and binning-grid construction on uniform and clustered point sets.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use isoscatter_core::{datasets, BinningGrid, BinningRule, Normalization, Octree, Point3};
use std::time::Duration;

fn unit(points: Vec<Point3>) -> Vec<Point3> {
    let b = isoscatter_core::Aabb::from_points(&points).unwrap();
    let n = Normalization::fit(&b);
    points.iter().map(|p| n.to_unit(p)).collect()
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("octree");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    for &n in &[20_000usize, 345_452, 2_000_000] {
        for (kind, pts) in [
            ("uniform", unit(datasets::uniform_cube(n, 1))),
            ("clustered", unit(datasets::clustered_cube(n, 2))),
        ] {
            g.bench_with_input(
                BenchmarkId::new(format!("build/{kind}"), n),
                &pts,
                |b, p| b.iter(|| Octree::new(p)),
            );
            let tree = Octree::new(&pts);
            g.bench_with_input(
                BenchmarkId::new(format!("binning/{kind}"), n),
                &tree,
                |b, t| b.iter(|| BinningGrid::new(t, &BinningRule::default()).unwrap()),
            );
            let grid = BinningGrid::new(&tree, &BinningRule::default()).unwrap();
            eprintln!(
                "{kind} {n}: octree nodes {}, depth {}, l_b {} (median {}), grid {:?}, max/cell {}, empty interior {}",
                tree.nodes().len(), tree.depth(), grid.level(), grid.median_level(), grid.dims(),
                grid.max_cell_count(), grid.interior_empty_count()
            );
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
