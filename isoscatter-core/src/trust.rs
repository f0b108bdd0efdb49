//! The trust region: the part of the domain close enough to the data for the interpolant to
//! be believed (the paper's "non-convex domains" future work).
//!
//! The method and its guarantees are documented on [`TrustRegion`].

use crate::binning::{grid_coords, BinningGrid};
use crate::geometry::Point;

/// The largest factor `k` a trust region takes: beyond it the test searches far and excludes
/// almost nothing (use the data's box instead).
pub const MAX_TRUST_FACTOR: f64 = 4.0;

/// Points within `k` local spacings of the data.
///
/// A point `p` is trusted when it lies within `k · s(q)` of some data point `q`, where
/// `s(q)` is the local data spacing at `q`: for `n` data points in the 3×3×3 binning cells
/// around `q`'s cell (of side `w`), `s = w · (27 / n)^(1/3)`, the side of a cube holding one
/// point at that density (in the plane, `D = 2`: the 3×3 cells and `w · (9 / n)^(1/2)`). In a hole of the data or beyond a non-convex boundary the nearest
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
pub struct TrustRegion<'a, const D: usize = 3> {
    grid: &'a BinningGrid<D>,
    points: &'a [Point<D>],
    k: f64,
}

/// Calls `f` on every cell of the box `lo..=hi` (x fastest) until it returns `true`; whether
/// it did.
fn any_cell<const D: usize>(
    lo: [usize; D],
    hi: [usize; D],
    mut f: impl FnMut([usize; D]) -> bool,
) -> bool {
    let shape: [usize; D] = std::array::from_fn(|a| hi[a] + 1 - lo[a]);
    (0..shape.iter().product::<usize>()).any(|t| {
        let o = grid_coords(&shape, t);
        f(std::array::from_fn(|a| lo[a] + o[a]))
    })
}

impl<'a, const D: usize> TrustRegion<'a, D> {
    /// The region of `k` spacings around `points` (unit-cube coordinates, the points `grid`
    /// bins). `k` is clamped to `(0, MAX_TRUST_FACTOR]`; validate it in the caller's
    /// parameters.
    pub fn new(grid: &'a BinningGrid<D>, points: &'a [Point<D>], k: f64) -> Self {
        Self {
            grid,
            points,
            k: k.clamp(f64::MIN_POSITIVE, MAX_TRUST_FACTOR),
        }
    }

    /// The local spacing `s` at binning cell `c` (see [`TrustRegion`]; `n` counted at least
    /// 1).
    pub fn spacing_at(&self, c: [usize; D]) -> f64 {
        let d = self.grid.dims();
        let lo = c.map(|x| x.saturating_sub(1));
        let hi: [usize; D] = std::array::from_fn(|a| (c[a] + 1).min(d[a] - 1));
        let mut n = 0usize;
        any_cell(lo, hi, |cell| {
            n += self.grid.count(self.grid.index(cell));
            false
        });
        let cells_per_point = 3f64.powi(D as i32) / n.max(1) as f64;
        let side = match D {
            3 => cells_per_point.cbrt(),
            2 => cells_per_point.sqrt(),
            _ => cells_per_point.powf(1.0 / D as f64),
        };
        self.grid.cell_size() * side
    }

    /// Whether `p` (unit-cube coordinates) lies within `k · s(q)` of some data point `q`,
    /// `s(q)` the spacing at `q`'s cell. Points outside the binning grid are not trusted.
    pub fn contains(&self, p: &Point<D>) -> bool {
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
            let hi: [usize; D] = std::array::from_fn(|a| (c[a] + ring).min(d[a] - 1));
            let hit = any_cell(lo, hi, |cell| {
                let on_ring = cell.iter().zip(&c).any(|(&x, &y)| x.abs_diff(y) == ring);
                let pts = self.grid.cell_points(cell);
                if !on_ring || pts.is_empty() {
                    return false;
                }
                let r = self.k * self.spacing_at(cell);
                let r2 = r * r;
                pts.iter().any(|&q| {
                    self.points
                        .get(q as usize)
                        .is_some_and(|q| (q - p).norm_squared() <= r2)
                })
            });
            if hit {
                return true;
            }
        }
        false
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::{Point2, Point3};
    use crate::params::Params;
    use crate::plane::Quadtree;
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

    fn square_lattice(n: usize, keep: impl Fn(&Point2) -> bool) -> Vec<Point2> {
        (0..n * n)
            .map(|t| Point2::new((t % n) as f64 + 0.5, (t / n) as f64 + 0.5) / n as f64)
            .filter(|p| keep(p))
            .collect()
    }

    #[test]
    fn spacing_is_the_lattice_step_on_a_square_lattice() {
        let pts = square_lattice(64, |_| true);
        let grid = BinningGrid::new(&Quadtree::new(&pts), &Params::default().binning).unwrap();
        let t = TrustRegion::new(&grid, &pts, 1.0);
        let c = grid.cell_of(&Point2::new(0.5, 0.5)).unwrap();
        approx::assert_relative_eq!(t.spacing_at(c), 1.0 / 64.0, max_relative = 1e-12);
    }

    proptest! {
        /// The plane's test is the same exact rule as in space.
        #[test]
        fn contains_is_the_nearest_distance_rule_in_the_plane(
            x in 0.0f64..1.0, y in 0.0f64..1.0, k in 0.25f64..=4.0
        ) {
            let pts = square_lattice(40, |p| (p - Point2::new(0.5, 0.5)).norm() > 0.3);
            let grid = BinningGrid::new(&Quadtree::new(&pts), &Params::default().binning).unwrap();
            let t = TrustRegion::new(&grid, &pts, k);
            let p = Point2::new(x, y);
            prop_assume!(grid.cell_of(&p).is_some());
            let brute = pts.iter().any(|q| {
                (q - p).norm() <= k * t.spacing_at(grid.cell_of(q).unwrap())
            });
            prop_assert_eq!(t.contains(&p), brute);
        }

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
