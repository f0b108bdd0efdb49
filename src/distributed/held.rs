//! Each rank's own octree: the data points of its slab and a halo, from which it builds its
//! part of the interpolant, instead of the octree of all the points.
//!
//! The octree of all the points serves the binning grid only (every rank builds it, then
//! frees it before the interpolant). The part of the interpolant is then placed on an
//! octree of the points whose `z` lies in the rank's **held slab**: its region's reach grown
//! by [`HALO_CELLS`] binning cells on each side. A placement query whose ball leaves the
//! held slab, and on which a decision rests, stops the build before any fit
//! ([`InterpError::HeldTooSmall`], with the box it needed); the rank then grows its held
//! slab to that box, doubles the halo beyond it, and builds again. So the part is the one
//! the octree of all the points gives, bit for bit (the argument and the test are in
//! `isoscatter-interp/src/subset.rs`), and the octree a rank holds while it fits is about
//! `(1 + halo) / P` of the whole one.

use isoscatter_core::{Aabb, BinningGrid, Octree, Params, Point3, QUERY_LEAF_SIZE};
use isoscatter_interp::{FitProgressFn, Held, InterpError, MpuField, MpuOptions, Region};

/// Binning cells by which a rank's held slab first extends beyond its region's reach:
/// about the radius of the finest spheres of influence near the cut and the balls that
/// decide them.
pub const HALO_CELLS: f64 = 4.0;

/// What building a rank's part of the interpolant from its held slab took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct HeldBuild {
    /// Data points in the held slab of the last (successful) build.
    pub points: usize,
    /// Builds refused because a query needed points beyond the held slab.
    pub refusals: usize,
}

/// The indices of the points of `unit` (binned by `grid`) in `slab` or in one of `balls`
/// (`|p - c|² <= r²`, with a margin), ascending.
fn held_points(
    unit: &[Point3],
    grid: &BinningGrid,
    slab: &Aabb,
    balls: &[(Point3, f64)],
) -> Vec<u32> {
    let mut mark: Vec<bool> = unit.iter().map(|p| slab.contains(p)).collect();
    let s = grid.cell_size();
    let (origin, dims) = (grid.origin(), grid.dims());
    let side = 1i64 << grid.level();
    // the grid cells along axis `a` of the lattice cells of `[lo, hi]` (points outside the
    // unit cube are binned into the border cells: clamping keeps the order)
    let cells = |a: usize, lo: f64, hi: f64| {
        let m = |u: f64| (u / s).floor().clamp(0.0, (side - 1) as f64) as i64 - origin[a];
        let (first, last) = (m(lo).max(0), m(hi).min(dims[a] as i64 - 1));
        first as usize..(last + 1).max(first) as usize
    };
    for &(c, r) in balls {
        if !r.is_finite() {
            mark.fill(true);
            break;
        }
        let r2 = r * r * (1.0 + 1e-6);
        let [xs, ys, zs] = std::array::from_fn(|a| cells(a, c[a] - r, c[a] + r));
        for k in zs {
            for j in ys.clone() {
                for i in xs.clone() {
                    for &q in grid.cell_points([i, j, k]) {
                        if (unit[q as usize] - c).norm_squared() <= r2 {
                            mark[q as usize] = true;
                        }
                    }
                }
            }
        }
    }
    (0..unit.len() as u32)
        .filter(|&i| mark[i as usize])
        .collect()
}

/// The octree of the points `keep` of `unit`, and their values.
fn held_octree(unit: &[Point3], values: &[f64], keep: &[u32]) -> (Octree, Vec<f64>) {
    let pts: Vec<Point3> = keep.iter().map(|&i| unit[i as usize]).collect();
    let vals = keep.iter().map(|&i| values[i as usize]).collect();
    (Octree::with_leaf_size(&pts, QUERY_LEAF_SIZE), vals)
}

/// The `z` slab `[lo, hi]` (all `x` and `y`).
fn z_slab(lo: f64, hi: f64) -> Aabb {
    let inf = f64::INFINITY;
    Aabb::new(Point3::new(-inf, -inf, lo), Point3::new(inf, inf, hi))
}

/// The part of the interpolant for `region`, from octrees of the points of `unit` (the
/// whole data's, unit cube, binned by `grid`) in its held slab and in the balls the
/// placement asks for.
///
/// # Errors
/// The errors of [`MpuField::from_held_octree`] but [`InterpError::HeldTooSmall`].
pub fn build_part(
    unit: &[Point3],
    values: &[f64],
    params: &Params,
    options: &MpuOptions,
    mut progress: Option<&mut FitProgressFn<'_>>,
    region: &Region,
    grid: &BinningGrid,
) -> Result<(MpuField, HeldBuild), InterpError> {
    let halo = HALO_CELLS * grid.cell_size();
    let slab = z_slab(region.reach.min.z - halo, region.reach.max.z + halo);
    let mut balls: Vec<(Point3, f64)> = Vec::new();
    let mut refusals = 0;
    loop {
        let keep = held_points(unit, grid, &slab, &balls);
        let (tree, vals) = held_octree(unit, values, &keep);
        drop(keep);
        let held = Held {
            held: slab,
            balls: &balls,
            grid,
        };
        let built = MpuField::from_held_octree(
            &tree,
            &vals,
            params,
            options,
            progress.as_deref_mut(),
            region,
            &held,
        );
        let points = tree.len();
        match built {
            // each round holds the balls of one more level of the placement at least
            Err(InterpError::HeldTooSmall { needed }) => {
                refusals += 1;
                balls.extend(needed);
            }
            r => return r.map(|f| (f, HeldBuild { points, refusals })),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::{clustered_cube, Rng};
    use isoscatter_core::BinningRule;

    /// The points the grid finds in a slab and balls are those a scan of all finds (and
    /// points outside the unit cube, binned into border cells, are found too).
    #[test]
    fn held_points_are_those_of_the_slab_and_the_balls() {
        let mut pts = clustered_cube(5_000, 9);
        pts.push(Point3::new(-0.2, 0.5, 0.5));
        pts.push(Point3::new(0.5, 1.3, 0.1));
        let grid = BinningGrid::new(&Octree::new(&pts), &BinningRule::paper()).unwrap();
        let mut r = Rng::new(4);
        for round in 0..20 {
            let lo = r.range(0.0, 0.8);
            let slab = z_slab(lo, lo + r.range(0.0, 0.2));
            let balls: Vec<(Point3, f64)> = (0..round % 4)
                .map(|_| {
                    let c = Point3::new(r.range(-0.3, 1.3), r.range(-0.3, 1.3), r.range(-0.3, 1.3));
                    (c, r.range(0.01, 0.6))
                })
                .collect();
            let got = held_points(&pts, &grid, &slab, &balls);
            let want: Vec<u32> = (0..pts.len() as u32)
                .filter(|&i| {
                    let p = &pts[i as usize];
                    slab.contains(p) || balls.iter().any(|(c, rr)| (p - c).norm() <= *rr)
                })
                .collect();
            // the margin may add points at the balls' surfaces, none else
            assert!(
                want.iter().all(|i| got.binary_search(i).is_ok()),
                "round {round}"
            );
            assert!(got.len() <= want.len() + 2, "round {round}");
        }
        let everything = held_points(
            &pts,
            &grid,
            &slab_none(),
            &[(Point3::origin(), f64::INFINITY)],
        );
        assert_eq!(everything.len(), pts.len());
    }

    fn slab_none() -> Aabb {
        z_slab(2.0, 1.0)
    }
}
