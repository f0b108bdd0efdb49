//! [`Normalization`]: the uniform scale and shift that maps the data into the unit cube (the
//! unit square in the plane).

use crate::geometry::{Aabb, Point, Vector};

/// A uniform scale and shift (aspect ratio kept) from the caller's coordinates ("world") into
/// the unit cube (`D = 3`, the default) or the unit square (`D = 2`, [`Normalization2`](crate::plane::Normalization2)):
/// `unit = (world - origin) * scale`.
///
/// The data's bounding box maps to `[0, e_x] × [0, e_y] × [0, e_z]` with `max(e) = 1`: its
/// minimum corner goes to the origin and its longest side to length 1. Every constant of the
/// paper (Hardy's c, alpha, the Newton threshold, spacings) is in these unit-cube units;
/// results are mapped back with [`to_world`](Self::to_world).
///
/// # Examples
/// ```
/// use isoscatter_core::{Aabb, Normalization, Point3};
/// let b = Aabb::new(Point3::new(-2.0, 0.0, 10.0), Point3::new(2.0, 1.0, 12.0));
/// let n = Normalization::fit(&b);
/// assert_eq!(n.to_unit(&Point3::new(2.0, 1.0, 12.0)), Point3::new(1.0, 0.25, 0.5));
/// assert_eq!(n.to_world(&Point3::new(1.0, 0.25, 0.5)), Point3::new(2.0, 1.0, 12.0));
/// ```
///
/// ```
/// use isoscatter_core::plane::{Aabb2, Normalization2, Point2};
/// let n = Normalization2::fit(&Aabb2::new(Point2::new(-2.0, 0.0), Point2::new(2.0, 1.0)));
/// assert_eq!(n.to_unit(&Point2::new(2.0, 1.0)), Point2::new(1.0, 0.25));
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Normalization<const D: usize = 3> {
    /// The world point that maps to the unit cube's origin.
    pub origin: Point<D>,
    /// Unit-cube lengths per world length.
    pub scale: f64,
}

/// The plane's normalization into the unit square.
pub type Normalization2 = Normalization<2>;

impl<const D: usize> Normalization<D> {
    /// The normalization that fits `bounds` into the unit cube (longest side to 1).
    /// A box of zero extent gets scale 1.
    pub fn fit(bounds: &Aabb<D>) -> Self {
        let e = bounds.extent().max();
        Self {
            origin: bounds.min,
            scale: if e > 0.0 { 1.0 / e } else { 1.0 },
        }
    }

    /// The identity map (for data that is already in unit-cube units).
    pub fn identity() -> Self {
        Self {
            origin: Point::origin(),
            scale: 1.0,
        }
    }

    /// World point to unit-cube point.
    #[inline]
    pub fn to_unit(&self, p: &Point<D>) -> Point<D> {
        Point::from((p - self.origin) * self.scale)
    }

    /// Unit-cube point to world point.
    #[inline]
    pub fn to_world(&self, u: &Point<D>) -> Point<D> {
        self.origin + u.coords / self.scale
    }

    /// A world length in unit-cube units.
    #[inline]
    pub fn length_to_unit(&self, l: f64) -> f64 {
        l * self.scale
    }

    /// A unit-cube length in world units.
    #[inline]
    pub fn length_to_world(&self, l: f64) -> f64 {
        l / self.scale
    }

    /// A gradient taken with respect to world coordinates, expressed per unit-cube length
    /// (chain rule: `d/du = d/dw / scale`).
    #[inline]
    pub fn gradient_to_unit(&self, g: &Vector<D>) -> Vector<D> {
        g / self.scale
    }

    /// A gradient per unit-cube length, expressed per world length.
    #[inline]
    pub fn gradient_to_world(&self, g: &Vector<D>) -> Vector<D> {
        g * self.scale
    }

    /// A world box in unit-cube coordinates.
    pub fn aabb_to_unit(&self, b: &Aabb<D>) -> Aabb<D> {
        Aabb::new(self.to_unit(&b.min), self.to_unit(&b.max))
    }

    /// A unit-cube box in world coordinates.
    pub fn aabb_to_world(&self, b: &Aabb<D>) -> Aabb<D> {
        Aabb::new(self.to_world(&b.min), self.to_world(&b.max))
    }
}
