//! Seeded 2D point-set generators for tests, examples and benchmarks (the plane's twin of
//! [`crate::datasets`], with the same [`Rng`]): deterministic on every machine.

pub use crate::datasets::Rng;
use crate::geometry::Point2;

/// `n` points uniform in the unit square.
pub fn uniform_square(n: usize, seed: u64) -> Vec<Point2> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| Point2::new(r.uniform(), r.uniform()))
        .collect()
}

/// `n` points strongly clustered in the unit square: 90 % in 20 Gaussian clusters (σ from
/// 0.002 to 0.03), 10 % uniform background; points outside the square are folded back in
/// (as [`clustered_cube`](crate::datasets::clustered_cube)).
pub fn clustered_square(n: usize, seed: u64) -> Vec<Point2> {
    let mut r = Rng::new(seed);
    let centers: Vec<(Point2, f64)> = (0..20)
        .map(|_| {
            let c = Point2::new(r.range(0.1, 0.9), r.range(0.1, 0.9));
            (c, 0.002 * 15f64.powf(r.uniform()))
        })
        .collect();
    let fold = |x: f64| {
        let x = x.rem_euclid(2.0);
        if x > 1.0 {
            2.0 - x
        } else {
            x
        }
    };
    (0..n)
        .map(|_| {
            if r.uniform() < 0.1 {
                Point2::new(r.uniform(), r.uniform())
            } else {
                let (c, s) = centers[r.below(centers.len())];
                Point2::new(fold(c.x + s * r.normal()), fold(c.y + s * r.normal()))
            }
        })
        .collect()
}

/// `n` points on a thin ring (centre 0.5, radius 0.4, the given `thickness`): the hollow data
/// that collapses the paper's median rule in the plane, as a spherical shell does in space.
pub fn ring(n: usize, thickness: f64, seed: u64) -> Vec<Point2> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let phi = r.range(0.0, std::f64::consts::TAU);
            let rad = 0.4 + thickness * (r.uniform() - 0.5);
            Point2::new(0.5 + rad * phi.cos(), 0.5 + rad * phi.sin())
        })
        .collect()
}

/// A `k × k` lattice of cell centres `((i + ½)/k, (j + ½)/k)`, each kept with probability
/// `keep`: cocircular and collinear everywhere, the worst case for Delaunay predicates.
pub fn lattice_subset(k: usize, keep: f64, seed: u64) -> Vec<Point2> {
    let mut r = Rng::new(seed);
    (0..k * k)
        .filter(|_| r.uniform() < keep)
        .map(|i| {
            Point2::new(
                ((i % k) as f64 + 0.5) / k as f64,
                ((i / k) as f64 + 0.5) / k as f64,
            )
        })
        .collect()
}
