//! [`Precision`]: the floating-point type the writers use (PLY `float`/`double`, VTK
//! `Float32`/`Float64`), and the rule that picks `double` when `float` would move the points.

/// The scalar type of the properties written: `float` (4 bytes, the default, what most
/// viewers expect) or `double` (8 bytes: for coordinates far from the origin relative to the
/// data's extent, where `float` would move the points by more than the projection tolerance).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Precision {
    /// `float`: 24-bit significand.
    #[default]
    Float,
    /// `double`: 53-bit significand.
    Double,
}

impl Precision {
    /// The PLY type name.
    pub fn name(self) -> &'static str {
        match self {
            Precision::Float => "float",
            Precision::Double => "double",
        }
    }

    /// Appends `v` in this precision, little-endian.
    #[inline]
    pub(crate) fn put(self, buf: &mut Vec<u8>, v: f64) {
        match self {
            Precision::Float => buf.extend_from_slice(&(v as f32).to_le_bytes()),
            Precision::Double => buf.extend_from_slice(&v.to_le_bytes()),
        }
    }

    /// The precision a surface of data inside `[min, max]` needs: `Double` when rounding its
    /// coordinates to `float` (relative error 2⁻²⁴ of the largest coordinate magnitude) could
    /// exceed a tenth of `tolerance`, the projection tolerance in the data's units; `Float`
    /// otherwise (and for non-finite input).
    pub fn for_bounds(min: [f64; 3], max: [f64; 3], tolerance: f64) -> Precision {
        let magnitude = min.iter().chain(&max).fold(0.0f64, |m, v| m.max(v.abs()));
        if magnitude.is_finite() && tolerance > 0.0 && magnitude * 2f64.powi(-24) > 0.1 * tolerance
        {
            Precision::Double
        } else {
            Precision::Float
        }
    }
}
