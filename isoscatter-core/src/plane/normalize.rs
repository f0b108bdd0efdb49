//! [`Normalization2`]: the uniform scale and shift that maps 2D data into the unit square.

use super::geometry::{Aabb2, Point2, Vector2};

/// A uniform scale and shift (aspect ratio kept) from the caller's coordinates ("world") into
/// the unit square: `unit = (world - origin) * scale`. The 2D twin of
/// [`Normalization`](crate::Normalization): the longest side of the data's bounding rectangle
/// maps to length 1, and every constant of the method is in these units.
///
/// ```
/// use isoscatter_core::plane::{Aabb2, Normalization2, Point2};
/// let n = Normalization2::fit(&Aabb2::new(Point2::new(-2.0, 0.0), Point2::new(2.0, 1.0)));
/// assert_eq!(n.to_unit(&Point2::new(2.0, 1.0)), Point2::new(1.0, 0.25));
/// assert_eq!(n.to_world(&Point2::new(1.0, 0.25)), Point2::new(2.0, 1.0));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalization2 {
    /// The world point that maps to the unit square's origin.
    pub origin: Point2,
    /// Unit-square lengths per world length.
    pub scale: f64,
}

impl Normalization2 {
    /// The normalization that fits `bounds` into the unit square (longest side to 1).
    /// A rectangle of zero extent gets scale 1.
    pub fn fit(bounds: &Aabb2) -> Self {
        let e = bounds.extent().max();
        Self {
            origin: bounds.min,
            scale: if e > 0.0 { 1.0 / e } else { 1.0 },
        }
    }

    /// The identity map.
    pub fn identity() -> Self {
        Self {
            origin: Point2::origin(),
            scale: 1.0,
        }
    }

    /// World point to unit-square point.
    #[inline]
    pub fn to_unit(&self, p: &Point2) -> Point2 {
        Point2::from((p - self.origin) * self.scale)
    }

    /// Unit-square point to world point.
    #[inline]
    pub fn to_world(&self, u: &Point2) -> Point2 {
        self.origin + u.coords / self.scale
    }

    /// A world length in unit-square units.
    #[inline]
    pub fn length_to_unit(&self, l: f64) -> f64 {
        l * self.scale
    }

    /// A unit-square length in world units.
    #[inline]
    pub fn length_to_world(&self, l: f64) -> f64 {
        l / self.scale
    }

    /// A world gradient per unit-square length.
    #[inline]
    pub fn gradient_to_unit(&self, g: &Vector2) -> Vector2 {
        g / self.scale
    }

    /// A unit-square gradient per world length.
    #[inline]
    pub fn gradient_to_world(&self, g: &Vector2) -> Vector2 {
        g * self.scale
    }
}
