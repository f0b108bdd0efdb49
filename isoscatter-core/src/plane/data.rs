//! [`ScatteredData2`]: validated points in the plane with one scalar value each.

use crate::data::{check_finite, merge_duplicates, DuplicatePolicy, DuplicateReport};
use crate::error::{DataError, Degeneracy};
use crate::geometry::{Aabb2, Point2};

/// Scattered data in the plane: N distinct points `(x, y)`, each with a finite scalar value.
/// The 2D twin of [`ScatteredData`](crate::ScatteredData).
///
/// Built with [`ScatteredData2::new`] (or [`with_policy`](Self::with_policy),
/// [`from_slices`](Self::from_slices), [`from_points`](Self::from_points)), which validates the
/// input once: finite coordinates and values, at least 3 distinct points, a true 2D extent (not
/// all collinear, decided with exact predicates), and duplicate coordinates merged under a
/// [`DuplicatePolicy`] (shared with 3D). Merged points keep the order of their first occurrence.
///
/// # Examples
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
/// # Errors
/// [`DataError::LengthMismatch`], [`DataError::NonFiniteCoordinate`] (axis `'x'` or `'y'`),
/// [`DataError::NonFiniteValue`], [`DataError::ConflictingDuplicates`],
/// [`DataError::TooFewPoints2`] and [`DataError::Degenerate2`].
///
/// # Performance
/// O(n log n) (a sort for duplicate detection).
#[derive(Clone, Debug)]
pub struct ScatteredData2 {
    positions: Vec<Point2>,
    values: Vec<f64>,
    bounds: Aabb2,
    duplicates: DuplicateReport,
}

impl ScatteredData2 {
    /// Validates and builds the data with the default [`DuplicatePolicy::Average`].
    ///
    /// # Errors
    /// See [`with_policy`](Self::with_policy).
    pub fn new(positions: Vec<Point2>, values: Vec<f64>) -> Result<Self, DataError> {
        Self::with_policy(positions, values, DuplicatePolicy::default())
    }

    /// Validates and builds the data, merging duplicates by `policy`.
    ///
    /// # Errors
    /// [`DataError::LengthMismatch`], [`DataError::NonFiniteCoordinate`],
    /// [`DataError::NonFiniteValue`] (naming the first bad point),
    /// [`DataError::ConflictingDuplicates`] (with [`DuplicatePolicy::Error`]),
    /// [`DataError::TooFewPoints2`] and [`DataError::Degenerate2`].
    pub fn with_policy(
        positions: Vec<Point2>,
        values: Vec<f64>,
        policy: DuplicatePolicy,
    ) -> Result<Self, DataError> {
        if positions.len() != values.len() {
            return Err(DataError::LengthMismatch {
                positions: positions.len(),
                values: values.len(),
            });
        }
        check_finite(positions.iter().map(|p| [p.x, p.y]), &values)?;
        let given = positions.len();
        let (positions, values, duplicates) = merge_duplicates(positions, values, policy, key)?;
        check_finite(positions.iter().map(|p| [p.x, p.y]), &values)?;
        if positions.len() < 3 {
            return Err(DataError::TooFewPoints2 {
                given,
                distinct: positions.len(),
            });
        }
        if let Some(d) = degeneracy2(&positions) {
            return Err(DataError::Degenerate2(d));
        }
        let bounds = Aabb2::from_points(&positions).expect("at least 3 points");
        crate::data::check_extent(bounds.extent().max())?;
        Ok(Self {
            positions,
            values,
            bounds,
            duplicates,
        })
    }

    /// Builds the data from coordinate pairs and values.
    ///
    /// # Errors
    /// As [`with_policy`](Self::with_policy).
    pub fn from_slices(xy: &[[f64; 2]], values: &[f64]) -> Result<Self, DataError> {
        Self::new(
            xy.iter().map(|&c| Point2::from(c)).collect(),
            values.to_vec(),
        )
    }

    /// Builds the data from an iterator of `(position, value)` pairs.
    ///
    /// # Errors
    /// As [`with_policy`](Self::with_policy).
    pub fn from_points<I: IntoIterator<Item = (Point2, f64)>>(
        points: I,
    ) -> Result<Self, DataError> {
        let (p, v): (Vec<_>, Vec<_>) = points.into_iter().unzip();
        Self::new(p, v)
    }

    /// Number of (distinct) points.
    pub fn len(&self) -> usize {
        self.positions.len()
    }

    /// Always false: valid data holds at least 3 points.
    pub fn is_empty(&self) -> bool {
        self.positions.is_empty()
    }

    /// The positions, in the caller's coordinates.
    pub fn positions(&self) -> &[Point2] {
        &self.positions
    }

    /// The values, one per position.
    pub fn values(&self) -> &[f64] {
        &self.values
    }

    /// The bounding rectangle of the positions.
    pub fn bounds(&self) -> Aabb2 {
        self.bounds
    }

    /// What merging duplicates did.
    pub fn duplicates(&self) -> DuplicateReport {
        self.duplicates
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

/// The bit pattern used to compare coordinates exactly (`-0.0` equals `0.0`).
fn key(p: &Point2) -> [u64; 2] {
    [0, 1].map(|a| (p[a] + 0.0).to_bits())
}

/// Whether the (distinct) points fail to span the plane, decided with exact predicates.
/// The coordinates are scaled by a power of two to the unit scale first (exact; as the 3D
/// degeneracy test), so that tiny or huge coordinates do not underflow.
pub(crate) fn degeneracy2(points: &[Point2]) -> Option<Degeneracy> {
    let m = points
        .iter()
        .flat_map(|p| [p.x.abs(), p.y.abs()])
        .fold(0.0, f64::max);
    let e = crate::data::unit_exponent(m);
    let c = |p: &Point2| robust::Coord {
        x: crate::data::ldexp(p.x, e),
        y: crate::data::ldexp(p.y, e),
    };
    let p0 = points[0];
    let Some(p1) = points.iter().find(|p| **p != p0) else {
        return Some(Degeneracy::Coincident);
    };
    if points
        .iter()
        .all(|q| robust::orient2d(c(&p0), c(p1), c(q)) == 0.0)
    {
        return Some(Degeneracy::Collinear);
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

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
        assert_eq!(r.is_err(), degeneracy2(&near).is_some());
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
