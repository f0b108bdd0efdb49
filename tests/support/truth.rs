//! Two-sided surface measures against a known true field, shared by `tests/coverage.rs`
//! and `examples/coverage.rs`: points sampled on the true isosurface, and a hash grid that
//! answers "is an output point within r".

use isoscatter::core::datasets::Rng;
use isoscatter::{Aabb, Point3, ScalarField};
use std::collections::HashMap;

/// Points on `truth = iso` inside `inner`: random starts in `bounds`, Newton onto the surface.
pub fn truth_points(
    truth: &dyn ScalarField,
    iso: f64,
    bounds: &Aabb,
    inner: &Aabb,
    n: usize,
) -> Vec<Point3> {
    let mut r = Rng::new(99);
    let l = (bounds.max - bounds.min).max();
    let mut out = Vec::with_capacity(n);
    let mut tries = 0;
    while out.len() < n && tries < 200 * n {
        tries += 1;
        let mut p = Point3::from([0, 1, 2].map(|a| r.range(bounds.min[a], bounds.max[a])));
        let start = p;
        let mut ok = false;
        for _ in 0..30 {
            let (f, g) = truth.value_and_gradient(&p);
            let g2 = g.norm_squared();
            if !(g2 > 0.0 && g2.is_finite()) {
                break;
            }
            if (f - iso).abs() <= 1e-10 * g2.sqrt() * l {
                ok = true;
                break;
            }
            p -= g * ((f - iso) / g2);
        }
        if ok && (p - start).norm() < 0.05 * l && inner.contains(&p) {
            out.push(p);
        }
    }
    out
}

pub struct Grid {
    cell: f64,
    map: HashMap<[i64; 3], Vec<Point3>>,
}

/// Points hashed into cubes of one side.
impl Grid {
    pub fn new(pts: impl Iterator<Item = Point3>, cell: f64) -> Self {
        let mut map: HashMap<[i64; 3], Vec<Point3>> = HashMap::new();
        for p in pts {
            map.entry(Self::key(&p, cell)).or_default().push(p);
        }
        Self { cell, map }
    }
    fn key(p: &Point3, cell: f64) -> [i64; 3] {
        [0, 1, 2].map(|a| (p[a] / cell).floor() as i64)
    }
    pub fn has_within(&self, p: &Point3, r: f64) -> bool {
        let k = Self::key(p, self.cell);
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(v) = self.map.get(&[k[0] + dx, k[1] + dy, k[2] + dz]) {
                        if v.iter().any(|q| (q - p).norm() <= r) {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

/// The first-order distances `|truth − iso| / |∇truth|` of `points`, in units of `scale`,
/// sorted ascending.
pub fn distances<'a>(
    points: impl Iterator<Item = &'a Point3>,
    truth: &dyn ScalarField,
    iso: f64,
    scale: f64,
) -> Vec<f64> {
    let mut d: Vec<f64> = points
        .map(|p| {
            let (f, g) = truth.value_and_gradient(p);
            (f - iso).abs() / g.norm() / scale
        })
        .collect();
    d.sort_by(|a, b| a.total_cmp(b));
    d
}

/// The root mean square of `d`.
pub fn rms(d: &[f64]) -> f64 {
    (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt()
}
