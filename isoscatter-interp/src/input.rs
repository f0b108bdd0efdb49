//! The checks of points and values at the crate's boundary, shared by the local fits and the
//! blended field.

use crate::error::InterpError;
use isoscatter_core::Point3;

/// Checks points and values at the boundary: same length, non-empty, finite.
pub(crate) fn validate(points: &[Point3], values: &[f64]) -> Result<(), InterpError> {
    if points.len() != values.len() {
        return Err(InterpError::LengthMismatch {
            points: points.len(),
            values: values.len(),
        });
    }
    if points.is_empty() {
        return Err(InterpError::Empty);
    }
    for (index, (p, v)) in points.iter().zip(values).enumerate() {
        if !(p.x.is_finite() && p.y.is_finite() && p.z.is_finite()) {
            return Err(InterpError::NonFinite {
                index,
                what: "coordinate",
            });
        }
        if !v.is_finite() {
            return Err(InterpError::NonFinite {
                index,
                what: "value",
            });
        }
    }
    Ok(())
}
