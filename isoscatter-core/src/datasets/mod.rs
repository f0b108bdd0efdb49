//! Seeded point-set generators for tests, examples and benchmarks.
//!
//! Everything here is deterministic: the same seed gives the same points on every machine.

use crate::geometry::Point3;

pub mod buckyball;
pub mod head;
pub mod silicium;

pub use buckyball::Buckyball;
pub use head::SheppLogan;
pub use silicium::Silicium;

/// SplitMix64: a small, fast, seedable generator (Steele, Lea & Flood 2014). Not for
/// cryptography; here so that every crate's tests and benchmarks draw the same points.
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// A generator with this seed.
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E3779B97F4A7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58476D1CE4E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D049BB133111EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in `[lo, hi)`.
    pub fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.uniform()
    }
    /// Standard normal (Box–Muller).
    pub fn normal(&mut self) -> f64 {
        let u = 1.0 - self.uniform();
        let v = self.uniform();
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
    /// A uniform integer in `0..n`.
    pub fn below(&mut self, n: usize) -> usize {
        ((self.next_u64() as u128 * n as u128) >> 64) as usize
    }
}

/// `n` points uniform in the unit cube.
pub fn uniform_cube(n: usize, seed: u64) -> Vec<Point3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| Point3::new(r.uniform(), r.uniform(), r.uniform()))
        .collect()
}

/// `n` points strongly clustered in the unit cube: 90 % in 20 Gaussian clusters (σ from 0.002
/// to 0.03), 10 % uniform background. Points outside the cube are folded back in.
pub fn clustered_cube(n: usize, seed: u64) -> Vec<Point3> {
    let mut r = Rng::new(seed);
    let centers: Vec<(Point3, f64)> = (0..20)
        .map(|_| {
            let c = Point3::new(r.range(0.1, 0.9), r.range(0.1, 0.9), r.range(0.1, 0.9));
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
                Point3::new(r.uniform(), r.uniform(), r.uniform())
            } else {
                let (c, s) = centers[r.below(centers.len())];
                Point3::new(
                    fold(c.x + s * r.normal()),
                    fold(c.y + s * r.normal()),
                    fold(c.z + s * r.normal()),
                )
            }
        })
        .collect()
}

/// `n` points on a thin spherical shell (centre 0.5, radius 0.4, thickness 0.01): the data that
/// collapses the paper's median rule.
pub fn shell(n: usize, seed: u64) -> Vec<Point3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            let (x, y, z) = (r.normal(), r.normal(), r.normal());
            let l = (x * x + y * y + z * z).sqrt().max(1e-300);
            let rad = 0.4 + 0.01 * (r.uniform() - 0.5);
            Point3::new(0.5 + rad * x / l, 0.5 + rad * y / l, 0.5 + rad * z / l)
        })
        .collect()
}

/// `n` points in a slab `[0, 1] × [0, 1] × [0.5 - t/2, 0.5 + t/2]`.
pub fn slab(n: usize, thickness: f64, seed: u64) -> Vec<Point3> {
    let mut r = Rng::new(seed);
    (0..n)
        .map(|_| {
            Point3::new(
                r.uniform(),
                r.uniform(),
                0.5 + thickness * (r.uniform() - 0.5),
            )
        })
        .collect()
}
