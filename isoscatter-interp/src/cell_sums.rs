//! [`CellSums`]: bounds of the number of data points in a ball, from the binning grid's cell
//! counts, for the placement over an octree of part of the data ([`crate::subset::Held`]).

use isoscatter_core::BinningGrid;

/// A binning grid's cell counts summed along each row of cells (`x`), and each cell's extent
/// along each axis: the cell's own, grown for the lattice's border cells to the data's
/// bounding box (points outside the unit cube are binned into them), and made monotone.
#[derive(Debug)]
pub(crate) struct CellSums {
    dims: [usize; 3],
    /// Per axis, per grid index: the interval that holds the cell's points.
    extent: [Vec<(f64, f64)>; 3],
    /// Row `(j, k)` at `(j + dims[1] k) (dims[0] + 1)`: the points of the row's cells `< i`.
    sums: Vec<u32>,
}

impl CellSums {
    /// The sums of `grid` (its point count below `2^32`, as its own indices).
    pub(crate) fn new(grid: &BinningGrid) -> Self {
        let dims = grid.dims();
        let w = dims[0] + 1;
        let mut sums = vec![0u32; w * dims[1] * dims[2]];
        for (row, out) in sums.chunks_exact_mut(w).enumerate() {
            for i in 0..dims[0] {
                out[i + 1] = out[i] + grid.count(i + dims[0] * row) as u32;
            }
        }
        let s = grid.cell_size();
        let side = 1i64 << grid.level();
        let data = grid.data_bounds();
        let extent = std::array::from_fn(|a| {
            let mut e: Vec<(f64, f64)> = (0..dims[a])
                .map(|g| {
                    let m = grid.origin()[a] + g as i64;
                    let (mut lo, mut hi) = (m as f64 * s, (m + 1) as f64 * s);
                    if m <= 0 {
                        lo = lo.min(data.min[a]);
                    }
                    if m >= side - 1 {
                        hi = hi.max(data.max[a]);
                    }
                    (lo, hi)
                })
                .collect();
            for g in (0..dims[a].saturating_sub(1)).rev() {
                e[g].0 = e[g].0.min(e[g + 1].0);
            }
            for g in 1..dims[a] {
                e[g].1 = e[g].1.max(e[g - 1].1);
            }
            e
        });
        Self { dims, extent, sums }
    }

    /// The grid indices along axis `a` of the cells whose extent lies in `[lo, hi]`.
    fn inside(&self, a: usize, lo: f64, hi: f64) -> Option<(usize, usize)> {
        let e = &self.extent[a];
        let first = e.partition_point(|x| x.0 < lo);
        let end = e.partition_point(|x| x.1 <= hi);
        (first < end).then(|| (first, end - 1))
    }

    /// The grid indices along axis `a` of the cells whose extent meets `[lo, hi]`.
    fn meeting(&self, a: usize, lo: f64, hi: f64) -> Option<(usize, usize)> {
        let e = &self.extent[a];
        let first = e.partition_point(|x| x.1 < lo);
        let end = e.partition_point(|x| x.0 <= hi);
        (first < end).then(|| (first, end - 1))
    }

    /// The squared distance from `c` to the farthest (`far`) or nearest point of cell `g`'s
    /// extent along axis `a`.
    fn d2(&self, a: usize, g: usize, c: f64, far: bool) -> f64 {
        let (lo, hi) = self.extent[a][g];
        let d = if far {
            (c - lo).abs().max((hi - c).abs())
        } else {
            (lo - c).max(0.0).max(c - hi)
        };
        d * d
    }

    /// The points of the cells of rows `(j, k)` in the ranges, `x` in what `span` gives a
    /// row from its `y`, `z` squared distance.
    fn sum(
        &self,
        rows: ((usize, usize), (usize, usize)),
        row_d2: impl Fn(usize, usize) -> f64,
        span: impl Fn(f64) -> Option<(usize, usize)>,
    ) -> u64 {
        let ((j0, j1), (k0, k1)) = rows;
        let w = self.dims[0] + 1;
        let mut total = 0u64;
        for k in k0..=k1 {
            for j in j0..=j1 {
                if let Some((i0, i1)) = span(row_d2(j, k)) {
                    let row = &self.sums[(j + self.dims[1] * k) * w..][..w];
                    total += u64::from(row[i1 + 1] - row[i0]);
                }
            }
        }
        total
    }

    /// At least the number of data points `p` with `|p - c|² <= r²`: those of the cells
    /// wholly inside the ball.
    ///
    /// # Runtime
    /// O(rows of cells the ball meets).
    pub(crate) fn at_least(&self, c: &[f64; 3], r: f64) -> u64 {
        // a ball inside the ball, with room for rounding
        let r = r * (1.0 - 1e-9);
        let r2 = r * r;
        let (Some(ys), Some(zs)) = (
            self.inside(1, c[1] - r, c[1] + r),
            self.inside(2, c[2] - r, c[2] + r),
        ) else {
            return 0;
        };
        self.sum(
            (ys, zs),
            |j, k| self.d2(1, j, c[1], true) + self.d2(2, k, c[2], true),
            |d2| {
                let h = (r2 - d2).sqrt(); // NaN below 0: no cell
                (d2 <= r2)
                    .then(|| self.inside(0, c[0] - h, c[0] + h))
                    .flatten()
            },
        )
    }

    /// At most the number of data points `p` with `|p - c|² <= r²`: those of the cells
    /// that meet the ball.
    ///
    /// # Runtime
    /// O(rows of cells the ball meets).
    pub(crate) fn at_most(&self, c: &[f64; 3], r: f64) -> u64 {
        // a ball around the ball, with room for rounding
        let r = r * (1.0 + 1e-9) + 1e-12;
        let r2 = r * r;
        let (Some(ys), Some(zs)) = (
            self.meeting(1, c[1] - r, c[1] + r),
            self.meeting(2, c[2] - r, c[2] + r),
        ) else {
            return 0;
        };
        self.sum(
            (ys, zs),
            |j, k| self.d2(1, j, c[1], false) + self.d2(2, k, c[2], false),
            |d2| {
                (d2 <= r2)
                    .then(|| {
                        let h = (r2 - d2).sqrt();
                        self.meeting(0, c[0] - h, c[0] + h)
                    })
                    .flatten()
            },
        )
    }

    /// A radius (at least `r0`, infinite if none) whose ball around `c` holds at least `k`
    /// data points by [`at_least`](Self::at_least), within 1 % of the smallest such radius
    /// found by doubling from `r0` and bisection: an upper bound of the distance to the
    /// `k`-th nearest data point.
    pub(crate) fn radius_holding(&self, c: &[f64; 3], k: usize, r0: f64) -> f64 {
        let k = k as u64;
        let mut hi = if r0.is_finite() && r0 > 0.0 {
            r0
        } else {
            1.0 / 64.0
        };
        let mut lo = 0.0;
        let mut doublings = 0;
        while self.at_least(c, hi) < k {
            doublings += 1;
            if doublings > 64 {
                return f64::INFINITY;
            }
            lo = hi;
            hi *= 2.0;
        }
        while hi - lo > 0.01 * hi {
            let mid = 0.5 * (lo + hi);
            if self.at_least(c, mid) >= k {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::placement::dist2;
    use isoscatter_core::datasets::{clustered_cube, Rng};
    use isoscatter_core::{BinningRule, Octree};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]
        /// The bounds hold the ball's count between them (points outside the unit cube too),
    /// and the radius holding `k` points holds them.
        #[test]
        fn at_least_bounds_the_count_of_a_ball(seed in 0u64..500, r in 0.01f64..1.5) {
            let mut pts = clustered_cube(3_000, seed);
            // points outside the unit cube, binned into border cells
            pts.push(isoscatter_core::Point3::new(-0.4, 0.5, 0.5));
            pts.push(isoscatter_core::Point3::new(0.5, 1.2, -0.1));
            let grid = BinningGrid::new(&Octree::new(&pts), &BinningRule::paper()).unwrap();
            let sums = CellSums::new(&grid);
            let mut rng = Rng::new(seed);
            for _ in 0..20 {
                let c = [rng.range(-0.5, 1.3), rng.range(-0.3, 1.3), rng.range(-0.3, 1.3)];
                let count = pts
                    .iter()
                    .filter(|p| dist2(&[p.x, p.y, p.z], &c) <= r * r)
                    .count() as u64;
                let bound = sums.at_least(&c, r);
                prop_assert!(bound <= count, "{bound} > {count} at {c:?}, r {r}");
                let above = sums.at_most(&c, r);
                prop_assert!(above >= count, "{above} < {count} at {c:?}, r {r}");
                let k = 1 + (seed as usize % 40);
                let rk = sums.radius_holding(&c, k, 0.01);
                let within = pts.iter().filter(|p| dist2(&[p.x, p.y, p.z], &c) <= rk * rk).count();
                prop_assert!(within >= k, "{within} < {k} within {rk}");
            }
        }
    }

    /// For uniform points, a ball holding the cube's cells bounds all the points, a small
    /// ball inside a cell bounds nothing, and a ball whose inscribed cube misses the points
    /// but whose cap holds many bounds them.
    #[test]
    fn at_least_counts_the_cells_inside() {
        let pts = isoscatter_core::datasets::uniform_cube(20_000, 3);
        let grid = BinningGrid::new(&Octree::new(&pts), &BinningRule::paper()).unwrap();
        let sums = CellSums::new(&grid);
        let s = grid.cell_size();
        // the unit cube's corners lie within 0.87 of its centre
        assert_eq!(sums.at_least(&[0.5; 3], 0.9), pts.len() as u64);
        // a small ball inside one cell meets that cell only
        let c = [0.5 + 0.5 * s, 0.5 + 0.5 * s, 0.5 + 0.5 * s];
        let cell = grid.cell_of(&isoscatter_core::Point3::from(c)).unwrap();
        assert_eq!(
            sums.at_most(&c, 0.1 * s),
            grid.count(grid.index(cell)) as u64
        );
        assert_eq!(sums.at_least(&[0.5; 3], 0.5 * s), 0);
        // below the cube: the inscribed cube reaches z = -0.5 + 0.75 = 0.25 only
        let below = sums.at_least(&[0.5, 0.5, -0.5], 1.3);
        let inscribed = pts.iter().filter(|p| p.z < 0.25).count() as u64;
        assert!(2 * below > 3 * inscribed, "{below} against {inscribed}");
    }
}
