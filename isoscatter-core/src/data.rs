//! [`ScatteredData`]: validated points with one scalar value each.

use crate::error::{DataError, Degeneracy};
use crate::geometry::{Aabb, Point, Point3};
use rayon::prelude::*;

/// The chunk of [`ScatteredData::thickness`]'s partial sums.
const THICKNESS_CHUNK: usize = 1 << 16;

/// What to do with points that share their coordinates but not their values.
///
/// Points with equal coordinates and equal values are always merged silently (and counted).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum DuplicatePolicy {
    /// Merge them into one point carrying the mean of their values (the default).
    #[default]
    Average,
    /// Keep the value of the first occurrence.
    KeepFirst,
    /// Refuse the data with [`DataError::ConflictingDuplicates`].
    Error,
}

/// What merging duplicate coordinates did. Never hidden: the pipeline's report carries it.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DuplicateReport {
    /// Points given by the caller.
    pub given: usize,
    /// Points removed by merging (given minus distinct).
    pub merged: usize,
    /// Groups of coincident points whose values differed.
    pub conflicting_groups: usize,
    /// The largest spread (max - min) of values within one group.
    pub max_value_spread: f64,
}

/// Scattered data: N distinct points in `D` dimensions (3 by default; the plane's
/// [`ScatteredData2`](crate::plane::ScatteredData2) is `D = 2`), each with a finite scalar value.
///
/// Built with [`ScatteredData::new`] (or [`from_slices`](Self::from_slices),
/// [`from_points`](Self::from_points)), which validates the input once: finite coordinates and
/// values, at least `D + 1` distinct points, a true `D`-dimensional extent (not all coplanar;
/// in the plane not all collinear; decided with exact predicates), and duplicate coordinates
/// merged under a [`DuplicatePolicy`]. Merged points keep the order of their first
/// occurrence.
///
/// # Examples
/// ```
/// use isoscatter_core::{Point3, ScatteredData};
/// let pts = vec![
///     Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0),
///     Point3::new(0.0, 1.0, 0.0), Point3::new(0.0, 0.0, 1.0),
///     Point3::new(0.0, 0.0, 1.0), // a duplicate, merged
/// ];
/// let data = ScatteredData::new(pts, vec![0.0, 1.0, 2.0, 3.0, 3.0])?;
/// assert_eq!(data.len(), 4);
/// assert_eq!(data.duplicates().merged, 1);
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
///
/// In the plane:
/// ```
/// use isoscatter_core::plane::{Point2, ScatteredData2};
/// let pts = vec![
///     Point2::new(0.0, 0.0), Point2::new(1.0, 0.0), Point2::new(0.0, 1.0),
///     Point2::new(0.0, 1.0), // a duplicate, merged
/// ];
/// let data = ScatteredData2::new(pts, vec![0.0, 1.0, 2.0, 4.0])?;
/// assert_eq!(data.len(), 3);
/// assert_eq!(data.values()[2], 3.0); // the mean of 2 and 4
/// # Ok::<(), isoscatter_core::DataError>(())
/// ```
///
/// # Runtime
/// O(n log n) (a sort for duplicate detection).
#[derive(Clone, Debug)]
pub struct ScatteredData<const D: usize = 3> {
    positions: Vec<Point<D>>,
    values: Vec<f64>,
    bounds: Aabb<D>,
    duplicates: DuplicateReport,
}

impl<const D: usize> ScatteredData<D> {
    /// Validates and builds the data with the default [`DuplicatePolicy::Average`].
    ///
    /// # Errors
    /// See [`with_policy`](Self::with_policy).
    pub fn new(positions: Vec<Point<D>>, values: Vec<f64>) -> Result<Self, DataError> {
        Self::with_policy(positions, values, DuplicatePolicy::default())
    }

    /// Validates and builds the data, merging duplicates by `policy`.
    ///
    /// # Errors
    /// [`DataError::LengthMismatch`], [`DataError::NonFiniteCoordinate`],
    /// [`DataError::NonFiniteValue`] (naming the first bad point), [`DataError::ConflictingDuplicates`]
    /// (with [`DuplicatePolicy::Error`]), [`DataError::TooFewPoints`] (in the plane
    /// [`DataError::TooFewPoints2`]), [`DataError::Degenerate`] (in the plane
    /// [`DataError::Degenerate2`]) and [`DataError::ExtentOutOfRange`].
    pub fn with_policy(
        positions: Vec<Point<D>>,
        values: Vec<f64>,
        policy: DuplicatePolicy,
    ) -> Result<Self, DataError> {
        if positions.len() != values.len() {
            return Err(DataError::LengthMismatch {
                positions: positions.len(),
                values: values.len(),
            });
        }
        let coords = |p: &Point<D>| -> [f64; D] { std::array::from_fn(|a| p[a]) };
        check_finite(positions.iter().map(coords), &values)?;
        let given = positions.len();
        let (positions, values, duplicates) = merge_duplicates(positions, values, policy, key)?;
        // the invariant, whatever merging did: every value is finite
        check_finite(positions.iter().map(coords), &values)?;
        let distinct = positions.len();
        if distinct < D + 1 {
            return Err(if D == 2 {
                DataError::TooFewPoints2 { given, distinct }
            } else {
                DataError::TooFewPoints { given, distinct }
            });
        }
        if let Some(d) = degeneracy(&positions) {
            return Err(if D == 2 {
                DataError::Degenerate2(d)
            } else {
                DataError::Degenerate(d)
            });
        }
        let bounds = Aabb::from_points(&positions).expect("at least D + 1 points");
        check_extent(bounds.extent().max())?;
        Ok(Self {
            positions,
            values,
            bounds,
            duplicates,
        })
    }

    /// Builds the data from coordinate tuples and values.
    ///
    /// # Errors
    /// As [`with_policy`](Self::with_policy).
    pub fn from_slices(coords: &[[f64; D]], values: &[f64]) -> Result<Self, DataError> {
        Self::new(
            coords.iter().map(|&c| Point::from(c)).collect(),
            values.to_vec(),
        )
    }

    /// Builds the data from an iterator of `(position, value)` pairs.
    ///
    /// # Errors
    /// As [`with_policy`](Self::with_policy).
    pub fn from_points<I: IntoIterator<Item = (Point<D>, f64)>>(
        points: I,
    ) -> Result<Self, DataError> {
        let (p, v): (Vec<_>, Vec<_>) = points.into_iter().unzip();
        Self::new(p, v)
    }

    /// Number of (distinct) points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Always false: valid data holds at least `D + 1` points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The positions, in the caller's coordinates.
    pub fn positions(&self) -> &[Point<D>] {
        &self.positions
    }

    /// The values, one per position.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The bounding box of the positions.
    pub fn bounds(&self) -> Aabb<D> {
        self.bounds
    }

    /// What merging duplicates did.
    pub fn duplicates(&self) -> DuplicateReport {
        self.duplicates
    }

    /// The bytes these data hold on the heap (positions and values), by capacity.
    pub fn heap_bytes(&self) -> usize {
        self.positions.capacity() * std::mem::size_of::<Point<D>>() + self.values.capacity() * 8
    }

    /// The smallest and largest value.
    pub fn value_range(&self) -> (f64, f64) {
        self.values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &v| {
                (lo.min(v), hi.max(v))
            })
    }
}

impl ScatteredData<3> {
    /// How thin the data are across their best-fitting plane, relative to their extent: the
    /// square root of the ratio of the smallest to the largest eigenvalue of the covariance of
    /// the positions (a uniform slab of thickness `t` and side 1 gives about `t`; data filling
    /// a cube about 1). Data with a 3D extent can still be nearly planar: the interpolant is
    /// then extrapolated across the thin direction.
    ///
    /// # Performance
    /// O(n).
    pub fn thickness(&self) -> f64 {
        let b = self.bounds;
        // halves, so that neither the centre nor the differences overflow
        let c = [0, 1, 2].map(|a| 0.5 * b.min[a] + 0.5 * b.max[a]);
        let half = [0, 1, 2]
            .map(|a| 0.5 * b.max[a] - 0.5 * b.min[a])
            .into_iter()
            .fold(0.0, f64::max);
        if !(half > 0.0 && half.is_finite()) {
            return f64::NAN;
        }
        let n = self.positions.len() as f64;
        let u = |p: &Point3| [0, 1, 2].map(|a| (0.5 * p[a] - 0.5 * c[a]) / half);
        // Partial sums over fixed chunks, added in chunk order: the same bits at any
        // number of threads.
        let chunks = || self.positions.par_chunks(THICKNESS_CHUNK);
        let partial_means: Vec<[f64; 3]> = chunks()
            .map(|c| {
                let mut mean = [0.0; 3];
                for p in c {
                    let q = u(p);
                    for a in 0..3 {
                        mean[a] += q[a] / n;
                    }
                }
                mean
            })
            .collect();
        let mut mean = [0.0; 3];
        for m in partial_means {
            for a in 0..3 {
                mean[a] += m[a];
            }
        }
        let partial_covs: Vec<nalgebra::Matrix3<f64>> = chunks()
            .map(|c| {
                let mut cov = nalgebra::Matrix3::<f64>::zeros();
                for p in c {
                    let q = u(p);
                    let d = nalgebra::Vector3::new(q[0] - mean[0], q[1] - mean[1], q[2] - mean[2]);
                    cov += d * d.transpose() / n;
                }
                cov
            })
            .collect();
        let cov: nalgebra::Matrix3<f64> = partial_covs.into_iter().sum();
        let e = cov.symmetric_eigenvalues();
        let (lo, hi) = e
            .iter()
            .fold((f64::INFINITY, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
        if hi > 0.0 {
            (lo.max(0.0) / hi).sqrt()
        } else {
            f64::NAN
        }
    }
}

/// The first point with a NaN or infinite coordinate or value, point by point (shared by the
/// 3D and the 2D data; axes are named `'x'`, `'y'`, `'z'`).
pub(crate) fn check_finite<const D: usize>(
    coords: impl Iterator<Item = [f64; D]>,
    values: &[f64],
) -> Result<(), DataError> {
    for (index, (c, &v)) in coords.zip(values).enumerate() {
        for (a, axis) in ['x', 'y', 'z'].into_iter().enumerate().take(D) {
            if !c[a].is_finite() {
                return Err(DataError::NonFiniteCoordinate {
                    index,
                    axis,
                    value: c[a],
                });
            }
        }
        if !v.is_finite() {
            return Err(DataError::NonFiniteValue { index, value: v });
        }
    }
    Ok(())
}

/// Refuses an extent whose reciprocal (the normalization's scale) or itself is not finite.
pub(crate) fn check_extent(extent: f64) -> Result<(), DataError> {
    if extent.is_finite() && (1.0 / extent).is_finite() {
        Ok(())
    } else {
        Err(DataError::ExtentOutOfRange { extent })
    }
}

/// The bit pattern used to compare coordinates exactly (`-0.0` equals `0.0`): the key
/// [`merge_duplicates`] groups the data's points by.
pub fn key<const D: usize>(p: &Point<D>) -> [u64; D] {
    std::array::from_fn(|a| (p[a] + 0.0).to_bits())
}

/// [`merge_duplicates`]' result: the kept positions and values, in the caller's order, and
/// what was merged.
pub type Merged<P> = (Vec<P>, Vec<f64>, DuplicateReport);

/// Merges points of equal `key` by `policy` (shared by the 3D and the 2D data): groups of equal
/// keys are found by a sort, each keeps its first occurrence, in the caller's order.
pub fn merge_duplicates<P: Sync, K: Ord + Copy + Send + Sync>(
    positions: Vec<P>,
    values: Vec<f64>,
    policy: DuplicatePolicy,
    key: impl Fn(&P) -> K + Sync,
) -> Result<Merged<P>, DataError> {
    let n = positions.len();
    // (key, index) pairs sorted in parallel: the pairs are distinct (the indices are), so the
    // unstable sort's order is the one total order, whatever the threads
    let mut keyed: Vec<(K, u32)> = positions
        .par_iter()
        .enumerate()
        .map(|(i, p)| (key(p), i as u32))
        .collect();
    keyed.par_sort_unstable();
    let order: Vec<u32> = keyed.par_iter().map(|&(_, i)| i).collect();
    let mut report = DuplicateReport {
        given: n,
        ..Default::default()
    };
    // representative[i] = index of the first occurrence of point i's coordinates.
    let mut keep = vec![true; n];
    let mut merged_value: Vec<(usize, f64)> = Vec::new();
    let mut g = 0;
    while g < n {
        let first = order[g] as usize;
        let k = keyed[g].0;
        let mut e = g + 1;
        while e < n && keyed[e].0 == k {
            e += 1;
        }
        if e - g > 1 {
            let group = &order[g..e];
            let (mut lo, mut hi, mut sum) = (f64::INFINITY, f64::NEG_INFINITY, 0.0);
            for &i in group {
                let v = values[i as usize];
                lo = lo.min(v);
                hi = hi.max(v);
                sum += v;
            }
            if hi > lo {
                report.conflicting_groups += 1;
                report.max_value_spread = report.max_value_spread.max(hi - lo);
                match policy {
                    DuplicatePolicy::Error => {
                        let second = group
                            .iter()
                            .map(|&i| i as usize)
                            .find(|&i| values[i] != values[first])
                            .expect("a differing value exists");
                        return Err(DataError::ConflictingDuplicates {
                            first,
                            second,
                            first_value: values[first],
                            second_value: values[second],
                        });
                    }
                    DuplicatePolicy::Average => {
                        merged_value.push((first, mean(group, &values, sum, lo, hi)))
                    }
                    DuplicatePolicy::KeepFirst => {}
                }
            }
            for &i in &group[1..] {
                keep[i as usize] = false;
            }
            report.merged += group.len() - 1;
        }
        g = e;
    }
    if report.merged == 0 {
        return Ok((positions, values, report));
    }
    let mut values = values;
    for (i, v) in merged_value {
        values[i] = v;
    }
    let (p, v) = positions
        .into_iter()
        .zip(values)
        .zip(keep)
        .filter_map(|(pv, k)| k.then_some(pv))
        .unzip();
    Ok((p, v, report))
}

/// The mean of the values of `group` (whose sum is `sum`, smallest `lo`, largest `hi`), without
/// overflow: the plain `sum / n` when the sum is finite (the common case, unchanged), else the
/// sum of `v / n`; clamped to `[lo, hi]`, where the mean lies, against rounding.
fn mean(group: &[u32], values: &[f64], sum: f64, lo: f64, hi: f64) -> f64 {
    let n = group.len() as f64;
    let m = if sum.is_finite() {
        sum / n
    } else {
        group.iter().map(|&i| values[i as usize] / n).sum()
    };
    m.clamp(lo, hi)
}

/// `x · 2^e`, exact unless the result is subnormal (as `ldexp`).
pub(crate) fn ldexp(mut x: f64, mut e: i32) -> f64 {
    let p = |k: i32| f64::from_bits(((k + 1023) as u64) << 52);
    while e > 1000 {
        x *= p(1000);
        e -= 1000;
    }
    while e < -1000 {
        x *= p(-1000);
        e += 1000;
    }
    x * p(e)
}

/// The power of two `e` such that `max_abs · 2^e` lies in `(0.5, 1]`, about (0 for 0).
/// Multiplying coordinates by `2^e` is exact, and brings them to a scale where the exact
/// predicates neither underflow (coordinates of 1e-300) nor overflow (1e300).
pub(crate) fn unit_exponent(max_abs: f64) -> i32 {
    if max_abs > 0.0 && max_abs.is_finite() {
        -(max_abs.log2().ceil() as i32)
    } else {
        0
    }
}

/// Whether the (distinct) points fail to span `D` dimensions (in the plane: all coincident
/// or collinear), decided with exact predicates on the coordinates scaled by a power of two
/// to the unit scale (exact, and so the same answer as at the raw scale where that one does
/// not underflow).
pub(crate) fn degeneracy<const D: usize>(points: &[Point<D>]) -> Option<Degeneracy> {
    degeneracy_at(points, max_abs(points))
}

/// The largest absolute coordinate of `points` (0 for none).
pub fn max_abs<const D: usize>(points: &[Point<D>]) -> f64 {
    points
        .iter()
        .flat_map(|p| p.iter().map(|c| c.abs()))
        .fold(0.0, f64::max)
}

/// As the data's degeneracy check, with the coordinates scaled as for a set whose largest
/// absolute coordinate is `max_abs` (a set that holds `points`): how the check of a set held
/// in parts ends, on the union of the parts' [`affine_span`]s.
pub fn degeneracy_at<const D: usize>(points: &[Point<D>], max_abs: f64) -> Option<Degeneracy> {
    match affine_span(points, max_abs).len() {
        0 | 1 => Some(Degeneracy::Coincident),
        2 => Some(Degeneracy::Collinear),
        3 if D == 3 => Some(Degeneracy::Coplanar),
        _ => None,
    }
}

/// The points that span the affine hull of `points`, as the degeneracy check finds them (at
/// most `D + 1`: the first, the first other, the first off their line, and in space the
/// first off their plane), decided with exact predicates on the coordinates scaled as for a
/// set whose largest absolute coordinate is `max_abs`. The predicates are exact, so the
/// spans of the parts of a set span together the whole set's hull: the union of the parts'
/// spans ([`degeneracy_at`] with the whole set's `max_abs`) is degenerate exactly when the
/// whole set is.
pub fn affine_span<const D: usize>(points: &[Point<D>], max_abs: f64) -> Vec<Point<D>> {
    let e = unit_exponent(max_abs);
    let s = |p: &Point<D>| p.map(|c| ldexp(c, e));
    let Some(first) = points.first() else {
        return Vec::new();
    };
    let p0 = s(first);
    let mut span = vec![*first];
    let Some(p1) = points.iter().find(|p| s(p) != p0) else {
        return span;
    };
    span.push(*p1);
    let p1 = s(p1);
    let proj = |p: &Point<D>, a: usize, b: usize| robust::Coord { x: p[a], y: p[b] };
    // The coordinate planes a line must be degenerate in: the plane itself, or all three.
    let planes: &[(usize, usize)] = if D == 2 {
        &[(0, 1)]
    } else {
        &[(0, 1), (1, 2), (2, 0)]
    };
    let collinear = |q: &Point<D>| {
        planes
            .iter()
            .all(|&(a, b)| robust::orient2d(proj(&p0, a, b), proj(&p1, a, b), proj(q, a, b)) == 0.0)
    };
    let Some(p2) = points.iter().find(|q| !collinear(&s(q))) else {
        return span;
    };
    span.push(*p2);
    if D == 3 {
        let p2 = s(p2);
        let c3 = |p: &Point<D>| robust::Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        if let Some(p3) = points
            .iter()
            .find(|q| robust::orient3d(c3(&p0), c3(&p1), c3(&p2), c3(&s(q))) != 0.0)
        {
            span.push(*p3);
        }
    }
    span
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tet() -> Vec<Point3> {
        vec![
            Point3::new(0.0, 0.0, 0.0),
            Point3::new(1.0, 0.0, 0.0),
            Point3::new(0.0, 1.0, 0.0),
            Point3::new(0.0, 0.0, 1.0),
        ]
    }

    #[test]
    fn rejects_non_finite() {
        let mut p = tet();
        p[2].y = f64::NAN;
        let e = ScatteredData::new(p, vec![0.0; 4]).unwrap_err();
        assert!(matches!(
            e,
            DataError::NonFiniteCoordinate {
                index: 2,
                axis: 'y',
                ..
            }
        ));
        let e = ScatteredData::new(tet(), vec![0.0, 1.0, f64::INFINITY, 0.0]).unwrap_err();
        assert!(matches!(e, DataError::NonFiniteValue { index: 2, .. }));
    }

    #[test]
    fn rejects_too_few_and_mismatch() {
        let e = ScatteredData::new(tet()[..3].to_vec(), vec![0.0; 3]).unwrap_err();
        assert_eq!(
            e,
            DataError::TooFewPoints {
                given: 3,
                distinct: 3
            }
        );
        let mut p = tet();
        p[3] = p[0];
        let e = ScatteredData::new(p, vec![0.0; 4]).unwrap_err();
        assert_eq!(
            e,
            DataError::TooFewPoints {
                given: 4,
                distinct: 3
            }
        );
        let e = ScatteredData::new(tet(), vec![0.0; 3]).unwrap_err();
        assert!(matches!(e, DataError::LengthMismatch { .. }));
    }

    #[test]
    fn rejects_degenerate() {
        let line: Vec<_> = (0..10)
            .map(|i| Point3::new(i as f64, 2.0 * i as f64, 0.5))
            .collect();
        let e = ScatteredData::new(line, vec![0.0; 10]).unwrap_err();
        assert_eq!(e, DataError::Degenerate(Degeneracy::Collinear));
        // A tilted plane with non-representable coefficients: exact predicates decide it.
        let plane: Vec<_> = (0..5)
            .flat_map(|i| {
                (0..5)
                    .map(move |j| Point3::new(i as f64 * 0.1, j as f64 * 0.1, (i + j) as f64 * 0.1))
            })
            .collect();
        let n = plane.len();
        let mut pl = plane.clone();
        pl[0] = Point3::new(0.0, 0.0, 0.0);
        let r = ScatteredData::new(pl, vec![0.0; n]);
        // 0.1*(i+j) is not exactly 0.1*i + 0.1*j in binary, so this "plane" is slightly curved:
        // whatever the answer, it must be the exact one.
        let exact = degeneracy(&plane);
        assert_eq!(r.is_err(), exact.is_some());
        let flat: Vec<_> = (0..4)
            .flat_map(|i| (0..4).map(move |j| Point3::new(i as f64, j as f64, (i + j) as f64)))
            .collect();
        let e = ScatteredData::new(flat, vec![0.0; 16]).unwrap_err();
        assert_eq!(e, DataError::Degenerate(Degeneracy::Coplanar));
    }

    proptest::proptest! {
        /// The union of the parts' spans, at the whole set's scale, is degenerate exactly as
        /// the whole set is: points on a line, on a plane or in space, cut into parts.
        #[test]
        fn the_parts_spans_decide_as_the_whole(
            raw in proptest::collection::vec((-4i32..4, -4i32..4, -4i32..4), 1..40),
            kind in 0usize..4,
            cuts in proptest::collection::vec(0usize..40, 0..4),
            scale in -60i32..60,
        ) {
            let s = ldexp(1.0, scale);
            let pts: Vec<Point3> = raw
                .iter()
                .map(|&(a, b, c)| {
                    let (a, b, c) = (f64::from(a), f64::from(b), f64::from(c));
                    let q = match kind {
                        0 => Point3::new(0.5, 0.25, 0.125),
                        1 => Point3::new(a, 2.0 * a + 1.0, -a),
                        2 => Point3::new(a, b, 3.0 * a - b + 0.5),
                        _ => Point3::new(a, b, c),
                    };
                    q * s
                })
                .collect();
            let mut cuts: Vec<usize> = cuts.into_iter().map(|c| c.min(pts.len())).collect();
            cuts.push(0);
            cuts.push(pts.len());
            cuts.sort_unstable();
            let m = max_abs(&pts);
            let union: Vec<Point3> = cuts
                .windows(2)
                .flat_map(|w| affine_span(&pts[w[0]..w[1]], m))
                .collect();
            proptest::prop_assert!(union.len() <= 4 * (cuts.len() - 1));
            proptest::prop_assert_eq!(degeneracy_at(&union, m), degeneracy(&pts));
            let want = [Some(Degeneracy::Coincident), Some(Degeneracy::Collinear),
                        Some(Degeneracy::Coplanar), None][kind];
            // few points may span less than their kind allows, never more
            let rank = |d: Option<Degeneracy>| match d {
                Some(Degeneracy::Coincident) => 0,
                Some(Degeneracy::Collinear) => 1,
                Some(Degeneracy::Coplanar) => 2,
                None => 3,
            };
            proptest::prop_assert!(rank(degeneracy(&pts)) <= rank(want));
        }
    }

    #[test]
    fn degeneracy_is_scale_invariant() {
        // a tetrahedron with some jitter, scaled from 1e-310 to 1e300: never degenerate
        let base: Vec<Point3> = (0..20)
            .map(|i| {
                let t = i as f64;
                Point3::new((t * 0.37).sin(), (t * 0.71).cos(), (t * 1.3).sin() * 0.5)
            })
            .collect();
        for s in [1e-300, 1e-200, 1e-110, 1.0, 1e100, 1e200, 1e300] {
            let p: Vec<Point3> = base.iter().map(|q| q * s).collect();
            let d = ScatteredData::new(p, vec![1.0; 20]);
            assert!(d.is_ok(), "scale {s}: {:?}", d.err());
        }
        // subnormal coordinates: not coplanar, but too small to normalize: said so
        let p: Vec<Point3> = base.iter().map(|q| q * 1e-310).collect();
        let e = degeneracy(&p);
        assert_eq!(e, None);
        let e = ScatteredData::new(p, vec![1.0; 20]).unwrap_err();
        assert!(matches!(e, DataError::ExtentOutOfRange { .. }), "{e}");
        let p: Vec<Point3> = base.iter().map(|q| q * 1.7e308).collect();
        let e = ScatteredData::new(p, vec![1.0; 20]).unwrap_err();
        assert!(matches!(e, DataError::ExtentOutOfRange { .. }), "{e}");
        // a plane stays a plane at every scale (powers of two keep it exactly planar)
        for s in [ldexp(1.0, -1000), ldexp(1.0, -365), 1.0, ldexp(1.0, 995)] {
            let flat: Vec<_> = (0..4)
                .flat_map(|i| {
                    (0..4).map(move |j| Point3::new(i as f64 * s, j as f64 * s, (i + j) as f64 * s))
                })
                .collect();
            let e = ScatteredData::new(flat, vec![0.0; 16]).unwrap_err();
            assert_eq!(e, DataError::Degenerate(Degeneracy::Coplanar), "scale {s}");
        }
        assert_eq!(ldexp(3.0, 0), 3.0);
        assert_eq!(ldexp(ldexp(1e-310, 1100), -1100), 1e-310);
    }

    #[test]
    fn averaging_huge_duplicates_stays_finite() {
        let mut p = tet();
        p.push(p[1]);
        p.push(p[1]);
        let v = vec![0.0, 1.7e308, 2.0, 3.0, 1.6e308, 1.75e308];
        let d = ScatteredData::new(p.clone(), v).unwrap();
        let m = d.values()[1];
        assert!(m.is_finite() && (1.6e308..=1.75e308).contains(&m), "{m}");
        assert!((m - 1.6833333333333333e308).abs() < 1e294, "{m}");
        let v = vec![0.0, -1.7e308, 2.0, 3.0, -1.7e308, -1.7e308];
        let d = ScatteredData::new(p.clone(), v).unwrap();
        assert_eq!(d.values()[1], -1.7e308);
        // ordinary values: the plain mean, bit for bit
        let v = vec![0.0, 0.1, 2.0, 3.0, 0.2, 0.7];
        let d = ScatteredData::new(p, v).unwrap();
        assert_eq!(d.values()[1], (0.1 + 0.2 + 0.7) / 3.0);
        assert!(d.values().iter().all(|v| v.is_finite()));
    }

    #[test]
    fn thickness_tells_slabs_from_volumes() {
        let cube: Vec<Point3> = (0..1000)
            .map(|i| Point3::new((i % 10) as f64, ((i / 10) % 10) as f64, (i / 100) as f64))
            .collect();
        let d = ScatteredData::new(cube.clone(), vec![0.0; 1000]).unwrap();
        assert!(d.thickness() > 0.9, "{}", d.thickness());
        let slab: Vec<Point3> = cube
            .iter()
            .map(|p| Point3::new(p.x, p.y, p.z * 1e-5))
            .collect();
        let d = ScatteredData::new(slab, vec![0.0; 1000]).unwrap();
        assert!(
            d.thickness() < 1e-4 && d.thickness() > 1e-7,
            "{}",
            d.thickness()
        );
        let huge: Vec<Point3> = cube.iter().map(|p| p * 1e300).collect();
        let d = ScatteredData::new(huge, vec![0.0; 1000]).unwrap();
        assert!(d.thickness() > 0.9, "{}", d.thickness());
    }

    #[test]
    fn merges_duplicates_by_policy() {
        let mut p = tet();
        p.push(p[1]);
        p.push(p[1]);
        p.push(Point3::new(-0.0, 0.0, 0.0)); // -0.0 equals 0.0
        let v = vec![0.0, 1.0, 2.0, 3.0, 2.0, 3.0, 0.0];
        let d = ScatteredData::new(p.clone(), v.clone()).unwrap();
        assert_eq!(d.len(), 4);
        assert_eq!(d.duplicates().merged, 3);
        assert_eq!(d.duplicates().conflicting_groups, 1);
        assert_eq!(d.values()[1], 2.0);
        assert_eq!(d.duplicates().max_value_spread, 2.0);
        let k =
            ScatteredData::with_policy(p.clone(), v.clone(), DuplicatePolicy::KeepFirst).unwrap();
        assert_eq!(k.values()[1], 1.0);
        let e = ScatteredData::with_policy(p, v, DuplicatePolicy::Error).unwrap_err();
        assert!(matches!(
            e,
            DataError::ConflictingDuplicates {
                first: 1,
                second: 4,
                ..
            }
        ));
    }
}

#[cfg(test)]
mod plane_tests {
    use super::*;
    use crate::plane::{Point2, ScatteredData2};

    fn tri() -> Vec<Point2> {
        vec![
            Point2::new(0.0, 0.0),
            Point2::new(1.0, 0.0),
            Point2::new(0.0, 1.0),
        ]
    }

    #[test]
    fn rejects_non_finite_and_mismatch() {
        let mut p = tri();
        p[1].y = f64::NAN;
        let e = ScatteredData2::new(p, vec![0.0; 3]).unwrap_err();
        assert!(matches!(
            e,
            DataError::NonFiniteCoordinate {
                index: 1,
                axis: 'y',
                ..
            }
        ));
        let e = ScatteredData2::new(tri(), vec![0.0, f64::NEG_INFINITY, 0.0]).unwrap_err();
        assert!(matches!(e, DataError::NonFiniteValue { index: 1, .. }));
        let e = ScatteredData2::new(tri(), vec![0.0; 2]).unwrap_err();
        assert!(matches!(e, DataError::LengthMismatch { .. }));
    }

    #[test]
    fn rejects_too_few_and_degenerate() {
        let mut p = tri();
        p[2] = p[0];
        let e = ScatteredData2::new(p, vec![0.0; 3]).unwrap_err();
        assert_eq!(
            e,
            DataError::TooFewPoints2 {
                given: 3,
                distinct: 2
            }
        );
        // 0.1 i is not exactly representable: whatever the answer, it is the exact one.
        let line: Vec<_> = (0..10)
            .map(|i| Point2::new(i as f64, 3.0 * i as f64))
            .collect();
        let e = ScatteredData2::new(line, vec![0.0; 10]).unwrap_err();
        assert_eq!(e, DataError::Degenerate2(Degeneracy::Collinear));
        let near: Vec<_> = (0..10)
            .map(|i| Point2::new(0.1 * i as f64, 0.3 * i as f64))
            .collect();
        let r = ScatteredData2::new(near.clone(), vec![0.0; 10]);
        assert_eq!(r.is_err(), degeneracy(&near).is_some());
        let mut off = tri();
        off[2] = Point2::new(2.0, 1e-300);
        assert!(ScatteredData2::new(off, vec![0.0; 3]).is_ok());
    }

    #[test]
    fn merges_duplicates_by_policy() {
        let mut p = tri();
        p.push(p[1]);
        p.push(Point2::new(-0.0, 0.0));
        let v = vec![0.0, 1.0, 2.0, 3.0, 0.0];
        let d = ScatteredData2::new(p.clone(), v.clone()).unwrap();
        assert_eq!(d.len(), 3);
        assert_eq!(d.duplicates().merged, 2);
        assert_eq!(d.duplicates().conflicting_groups, 1);
        assert_eq!(d.values()[1], 2.0);
        let k =
            ScatteredData2::with_policy(p.clone(), v.clone(), DuplicatePolicy::KeepFirst).unwrap();
        assert_eq!(k.values()[1], 1.0);
        let e = ScatteredData2::with_policy(p, v, DuplicatePolicy::Error).unwrap_err();
        assert!(matches!(
            e,
            DataError::ConflictingDuplicates {
                first: 1,
                second: 3,
                ..
            }
        ));
    }
}
