//! The trust region: the part of the domain close enough to the data for the interpolant to
//! be believed (the paper's "non-convex domains" future work).
//!
//! The method and its guarantees are documented on [`TrustRegion`].

use crate::binning::BinningGrid;
use crate::geometry::Point3;

/// The largest factor `k` a trust region takes: beyond it the test searches far and excludes
/// almost nothing (use the data's box instead).
pub const MAX_TRUST_FACTOR: f64 = 4.0;

/// Points within `k` local spacings of the data.
///
/// A point `p` is trusted when it lies within `k · s(q)` of some data point `q`, where
/// `s(q)` is the local data spacing at `q`: for `n` data points in the 3×3×3 binning cells
/// around `q`'s cell (of side `w`), `s = w · (27 / n)^(1/3)`, the side of a cube holding one
/// point at that density. In a hole of the data or beyond a non-convex boundary the nearest
/// data point lies many spacings away, and the interpolant there is extrapolation; the
/// region reaches `k` spacings (of the data at its edge) into it.
///
/// # Examples
/// ```
/// use isoscatter_core::{datasets, BinningGrid, Octree, Params, Point3, TrustRegion};
/// // Uniform points in the unit cube, but none where x > 0.6.
/// // (and a thin strip along the x axis, so that the grid spans the cube).
/// let pts: Vec<Point3> = datasets::uniform_cube(20_000, 3)
///     .into_iter()
///     .filter(|p| p.x <= 0.6 || (p.y < 0.02 && p.z < 0.02))
///     .collect();
/// let tree = Octree::new(&pts);
/// let grid = BinningGrid::new(&tree, &Params::default().binning)?;
/// let trust = TrustRegion::new(&grid, &pts, 1.0);
/// assert!(trust.contains(&Point3::new(0.3, 0.5, 0.5)));
/// assert!(!trust.contains(&Point3::new(0.9, 0.5, 0.5)));
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
#[derive(Clone, Copy, Debug)]
pub struct TrustRegion<'a> {
    grid: &'a BinningGrid,
    points: &'a [Point3],
    k: f64,
}

impl<'a> TrustRegion<'a> {
    /// The region of `k` spacings around `points` (unit-cube coordinates, the points `grid`
    /// bins). `k` is clamped to `(0, MAX_TRUST_FACTOR]`; validate it in the caller's
    /// parameters.
    pub fn new(grid: &'a BinningGrid, points: &'a [Point3], k: f64) -> Self {
        Self {
            grid,
            points,
            k: k.clamp(f64::MIN_POSITIVE, MAX_TRUST_FACTOR),
        }
    }

    /// The local spacing `s` at binning cell `c` (see [`TrustRegion`]; `n` counted at least
    /// 1).
    pub fn spacing_at(&self, c: [usize; 3]) -> f64 {
        let d = self.grid.dims();
        let mut n = 0usize;
        for k in c[2].saturating_sub(1)..(c[2] + 2).min(d[2]) {
            for j in c[1].saturating_sub(1)..(c[1] + 2).min(d[1]) {
                for i in c[0].saturating_sub(1)..(c[0] + 2).min(d[0]) {
                    n += self.grid.count(self.grid.index([i, j, k]));
                }
            }
        }
        self.grid.cell_size() * (27.0 / n.max(1) as f64).cbrt()
    }

    /// Whether `p` (unit-cube coordinates) lies within `k · s(q)` of some data point `q`,
    /// `s(q)` the spacing at `q`'s cell. Points outside the binning grid are not trusted.
    pub fn contains(&self, p: &Point3) -> bool {
        let Some(c) = self.grid.cell_of(p) else {
            return false;
        };
        let w = self.grid.cell_size();
        let d = self.grid.dims();
        // s <= 3 w (a cell holding q has n >= 1): no point beyond k · 3 w counts.
        let rings = (self.k * 3.0).ceil() as usize + 1;
        for ring in 0..=rings {
            // Every cell of this ring lies at least (ring - 1) w from p.
            if (ring as f64 - 1.0) * w > self.k * 3.0 * w {
                break;
            }
            let lo = c.map(|x| x.saturating_sub(ring));
            let hi = [0, 1, 2].map(|a| (c[a] + ring).min(d[a] - 1));
            for k in lo[2]..=hi[2] {
                for j in lo[1]..=hi[1] {
                    for i in lo[0]..=hi[0] {
                        let cell = [i, j, k];
                        let on_ring = cell.iter().zip(&c).any(|(&x, &y)| x.abs_diff(y) == ring);
                        let pts = self.grid.cell_points(cell);
                        if !on_ring || pts.is_empty() {
                            continue;
                        }
                        let r = self.k * self.spacing_at(cell);
                        let r2 = r * r;
                        let hit = pts.iter().any(|&q| {
                            self.points
                                .get(q as usize)
                                .is_some_and(|q| (q - p).norm_squared() <= r2)
                        });
                        if hit {
                            return true;
                        }
                    }
                }
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use crate::tree::Octree;
    use proptest::prelude::*;

    fn lattice_points(n: usize, keep: impl Fn(&Point3) -> bool) -> Vec<Point3> {
        let mut v = Vec::new();
        for k in 0..n {
            for j in 0..n {
                for i in 0..n {
                    let p = Point3::new(
                        (i as f64 + 0.5) / n as f64,
                        (j as f64 + 0.5) / n as f64,
                        (k as f64 + 0.5) / n as f64,
                    );
                    if keep(&p) {
                        v.push(p);
                    }
                }
            }
        }
        v
    }

    #[test]
    fn spacing_is_the_lattice_step_on_a_lattice() {
        let pts = lattice_points(32, |_| true);
        let tree = Octree::new(&pts);
        let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
        let t = TrustRegion::new(&grid, &pts, 1.0);
        let c = grid.cell_of(&Point3::new(0.5, 0.5, 0.5)).unwrap();
        approx::assert_relative_eq!(t.spacing_at(c), 1.0 / 32.0, max_relative = 1e-12);
    }

    proptest! {
        /// The test is the exact rule: some point within k·s, by brute force.
        #[test]
        fn contains_is_the_nearest_distance_rule(
            x in 0.0f64..1.0, y in 0.0f64..1.0, z in 0.0f64..1.0, k in 0.25f64..=4.0
        ) {
            // Data with a spherical hole of radius 0.3 around the centre.
            let pts = lattice_points(20, |p| (p - Point3::new(0.5, 0.5, 0.5)).norm() > 0.3);
            let tree = Octree::new(&pts);
            let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
            let t = TrustRegion::new(&grid, &pts, k);
            let p = Point3::new(x, y, z);
            prop_assume!(grid.cell_of(&p).is_some());
            let brute = pts.iter().any(|q| {
                let r = k * t.spacing_at(grid.cell_of(q).unwrap());
                (q - p).norm() <= r
            });
            prop_assert_eq!(t.contains(&p), brute);
        }
    }

    #[test]
    fn outside_the_grid_is_not_trusted() {
        let pts = lattice_points(8, |_| true);
        let tree = Octree::new(&pts);
        let grid = BinningGrid::new(&tree, &Params::default().binning).unwrap();
        let t = TrustRegion::new(&grid, &pts, MAX_TRUST_FACTOR);
        assert!(!t.contains(&Point3::new(3.0, 0.5, 0.5)));
        assert!(!t.contains(&Point3::new(f64::NAN, 0.5, 0.5)));
    }
}
