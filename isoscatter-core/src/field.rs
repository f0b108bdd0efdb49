//! The [`ScalarField`] trait: what the contouring needs of an interpolant, and adapters
//! between the caller's coordinates and the unit cube; in any dimension `D` (3 by default, 2
//! in the plane).

use crate::geometry::{Point, Vector};
use crate::normalize::Normalization;

/// A scalar field with its gradient: the interpolant the isosurface (in the plane, `D = 2`,
/// the isoline) is taken of.
///
/// One required method, [`value_and_gradient`](Self::value_and_gradient); the others are
/// provided and may be overridden where a cheaper path exists. Implemented by the analytic
/// fields of [`analytic`](crate::analytic), by `MpuField` of `isoscatter-interp`, and by any
/// user type. Evaluation takes `&self` and must be safe from many threads at once.
///
/// # Examples
/// ```
/// use isoscatter_core::{Point3, ScalarField, Vector3};
/// struct Plane;
/// impl ScalarField for Plane {
///     fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
///         (p.z, Vector3::z())
///     }
/// }
/// assert_eq!(Plane.value(&Point3::new(1.0, 2.0, 3.0)), 3.0);
/// ```
///
/// In the plane:
/// ```
/// use isoscatter_core::plane::{Point2, Vector2};
/// use isoscatter_core::ScalarField;
/// struct Ramp;
/// impl ScalarField<2> for Ramp {
///     fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
///         (p.x, Vector2::x())
///     }
/// }
/// assert_eq!(Ramp.value(&Point2::new(3.0, 1.0)), 3.0);
/// ```
pub trait ScalarField<const D: usize = 3>: Send + Sync {
    /// The value and the gradient at `p`.
    fn value_and_gradient(&self, p: &Point<D>) -> (f64, Vector<D>);

    /// The value at `p`.
    fn value(&self, p: &Point<D>) -> f64 {
        self.value_and_gradient(p).0
    }

    /// The gradient at `p`.
    fn gradient(&self, p: &Point<D>) -> Vector<D> {
        self.value_and_gradient(p).1
    }
}

macro_rules! forward_field {
    ($($t:ty),*) => {$(
        impl<F: ScalarField<D> + ?Sized, const D: usize> ScalarField<D> for $t {
            fn value_and_gradient(&self, p: &Point<D>) -> (f64, Vector<D>) {
                (**self).value_and_gradient(p)
            }
            fn value(&self, p: &Point<D>) -> f64 {
                (**self).value(p)
            }
            fn gradient(&self, p: &Point<D>) -> Vector<D> {
                (**self).gradient(p)
            }
        }
    )*};
}
forward_field!(&F, Box<F>, std::sync::Arc<F>);

/// A field given by two closures, value and gradient.
///
/// ```
/// use isoscatter_core::{FnField, Point3, ScalarField};
/// let f = FnField::new(|p: &Point3| p.x * p.y, |p: &Point3| [p.y, p.x, 0.0].into());
/// assert_eq!(f.value(&Point3::new(2.0, 3.0, 0.0)), 6.0);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct FnField<V, G> {
    value: V,
    gradient: G,
}

impl<V, G> FnField<V, G> {
    /// The field with this value and gradient.
    pub fn new(value: V, gradient: G) -> Self {
        Self { value, gradient }
    }
}

impl<V, G, const D: usize> ScalarField<D> for FnField<V, G>
where
    V: Fn(&Point<D>) -> f64 + Send + Sync,
    G: Fn(&Point<D>) -> Vector<D> + Send + Sync,
{
    fn value_and_gradient(&self, p: &Point<D>) -> (f64, Vector<D>) {
        ((self.value)(p), (self.gradient)(p))
    }
    fn value(&self, p: &Point<D>) -> f64 {
        (self.value)(p)
    }
    fn gradient(&self, p: &Point<D>) -> Vector<D> {
        (self.gradient)(p)
    }
}

/// A field defined in the caller's ("world") coordinates, seen from the unit cube ([`InUnitSquare`](crate::plane::InUnitSquare) in the plane): evaluating
/// it at a unit-cube point evaluates the inner field at the matching world point, and the
/// gradient is per unit-cube length.
#[derive(Clone, Copy, Debug)]
pub struct InUnitCube<F, const D: usize = 3> {
    /// The field in world coordinates.
    pub field: F,
    /// The world-to-unit map.
    pub map: Normalization<D>,
}

impl<F: ScalarField<D>, const D: usize> ScalarField<D> for InUnitCube<F, D> {
    fn value_and_gradient(&self, u: &Point<D>) -> (f64, Vector<D>) {
        let (v, g) = self.field.value_and_gradient(&self.map.to_world(u));
        (v, self.map.gradient_to_unit(&g))
    }
    fn value(&self, u: &Point<D>) -> f64 {
        self.field.value(&self.map.to_world(u))
    }
}

/// A field defined in unit-cube coordinates (such as an interpolant built on normalized data),
/// seen from the caller's ("world") coordinates ([`InWorld2`](crate::plane::InWorld2) in the plane).
#[derive(Clone, Copy, Debug)]
pub struct InWorld<F, const D: usize = 3> {
    /// The field in unit-cube coordinates.
    pub field: F,
    /// The world-to-unit map.
    pub map: Normalization<D>,
}

impl<F: ScalarField<D>, const D: usize> ScalarField<D> for InWorld<F, D> {
    fn value_and_gradient(&self, w: &Point<D>) -> (f64, Vector<D>) {
        let (v, g) = self.field.value_and_gradient(&self.map.to_unit(w));
        (v, self.map.gradient_to_world(&g))
    }
    fn value(&self, w: &Point<D>) -> f64 {
        self.field.value(&self.map.to_unit(w))
    }
}
