//! What the 3D and 2D field tests share: the interpolation error at the data points, in
//! either dimension.

use isoscatter_core::{Point, ScalarField};

/// Max |F(p) - f| / (value range) over the data points.
pub fn max_relative_error<F: ScalarField<D>, const D: usize>(
    field: &F,
    pts: &[Point<D>],
    vals: &[f64],
) -> f64 {
    let (lo, hi) = vals
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let range = (hi - lo).max(f64::MIN_POSITIVE);
    pts.iter()
        .zip(vals)
        .map(|(p, v)| (field.value(p) - v).abs() / range)
        .fold(0.0, f64::max)
}
