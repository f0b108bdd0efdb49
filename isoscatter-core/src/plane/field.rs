//! [`ScalarField2`]: what the 2D contouring needs of an interpolant, and the adapters between
//! the caller's coordinates and the unit square.

use super::geometry::{Point2, Vector2};
use super::normalize::Normalization2;

/// A scalar field in the plane with its gradient: the 2D twin of
/// [`ScalarField`](crate::ScalarField). One required method; evaluation takes `&self` and
/// must be safe from many threads at once.
///
/// ```
/// use isoscatter_core::plane::{Point2, ScalarField2, Vector2};
/// struct Ramp;
/// impl ScalarField2 for Ramp {
///     fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
///         (p.x, Vector2::x())
///     }
/// }
/// assert_eq!(Ramp.value(&Point2::new(3.0, 1.0)), 3.0);
/// ```
pub trait ScalarField2: Send + Sync {
    /// The value and the gradient at `p`.
    fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2);

    /// The value at `p`.
    fn value(&self, p: &Point2) -> f64 {
        self.value_and_gradient(p).0
    }

    /// The gradient at `p`.
    fn gradient(&self, p: &Point2) -> Vector2 {
        self.value_and_gradient(p).1
    }
}

macro_rules! forward_field2 {
    ($($t:ty),*) => {$(
        impl<F: ScalarField2 + ?Sized> ScalarField2 for $t {
            fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
                (**self).value_and_gradient(p)
            }
            fn value(&self, p: &Point2) -> f64 {
                (**self).value(p)
            }
            fn gradient(&self, p: &Point2) -> Vector2 {
                (**self).gradient(p)
            }
        }
    )*};
}
forward_field2!(&F, Box<F>, std::sync::Arc<F>);

/// A field in world coordinates seen from the unit square (gradient per unit-square length).
#[derive(Clone, Copy, Debug)]
pub struct InUnitSquare<F> {
    /// The field in world coordinates.
    pub field: F,
    /// The world-to-unit map.
    pub map: Normalization2,
}

impl<F: ScalarField2> ScalarField2 for InUnitSquare<F> {
    fn value_and_gradient(&self, u: &Point2) -> (f64, Vector2) {
        let (v, g) = self.field.value_and_gradient(&self.map.to_world(u));
        (v, self.map.gradient_to_unit(&g))
    }
    fn value(&self, u: &Point2) -> f64 {
        self.field.value(&self.map.to_world(u))
    }
}

/// A field in unit-square coordinates (an interpolant of normalized data) seen from the
/// caller's coordinates.
#[derive(Clone, Copy, Debug)]
pub struct InWorld2<F> {
    /// The field in unit-square coordinates.
    pub field: F,
    /// The world-to-unit map.
    pub map: Normalization2,
}

impl<F: ScalarField2> ScalarField2 for InWorld2<F> {
    fn value_and_gradient(&self, w: &Point2) -> (f64, Vector2) {
        let (v, g) = self.field.value_and_gradient(&self.map.to_unit(w));
        (v, self.map.gradient_to_world(&g))
    }
    fn value(&self, w: &Point2) -> f64 {
        self.field.value(&self.map.to_unit(w))
    }
}
