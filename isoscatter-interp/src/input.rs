//! The checks of points and values at the crate's boundary, shared by the local fits and the
//! blended field.

use crate::error::InterpError;
use isoscatter_core::{Normalization, Point, ScatteredData, Tree};
use std::time::{Duration, Instant};

/// Checks points and values at the boundary: same length, non-empty, finite (in any
/// dimension).
pub(crate) fn validate<const D: usize>(
    points: &[Point<D>],
    values: &[f64],
) -> Result<(), InterpError> {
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
        if !p.iter().all(|c| c.is_finite()) {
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

/// The start of a field's `build_with` in either dimension: the map of `data` into the unit
/// cube (square), the tree of its unit points by `tree`, and the time both took.
pub(crate) fn unit_tree<const D: usize>(
    data: &ScatteredData<D>,
    tree: impl FnOnce(&[Point<D>]) -> Tree<D>,
) -> (Normalization<D>, Tree<D>, Duration) {
    let t0 = Instant::now();
    let norm = Normalization::fit(&data.bounds());
    let unit: Vec<Point<D>> = data.positions().iter().map(|p| norm.to_unit(p)).collect();
    let tree = tree(&unit);
    (norm, tree, t0.elapsed())
}
