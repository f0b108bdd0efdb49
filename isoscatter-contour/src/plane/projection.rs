//! Newton projection of a sample onto the isoline `F(x) = iso` of a
//! [`ScalarField<2>`](isoscatter_core::ScalarField): the 2D twin of [`crate::projection`], with the same stop rule and the
//! same drop reasons ([`DropReason`]).
//!
//! `x ← x − (F(x) − iso) ∇F(x) / |∇F(x)|²`; the iteration stops at the first iterate, after
//! at least one step, that satisfies `|F(x) − iso| <= tol · |∇F(x)|` (`F` and `∇F` evaluated
//! at the emitted point itself). A sample is dropped, with its reason, when the gradient
//! vanishes (or `F` is not finite), when it travels farther than `max_travel`, when it leaves
//! the domain (the covered box T) or when it does not converge in `max_iterations` steps.

use crate::params::ContourParams;
use crate::projection::DropReason;
use isoscatter_core::plane::{Aabb2, Point2, Vector2};
use isoscatter_core::ScalarField;

/// A sample projected onto the isoline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected2 {
    /// The point on `F = iso` (within the tolerance).
    pub position: Point2,
    /// The unit normal `∇F / |∇F|` at it (toward increasing value).
    pub normal: Vector2,
    /// Newton steps taken.
    pub iterations: u32,
}

/// Projects `x0` onto `field = iso` by Newton's method within `domain`; see the module docs.
///
/// # Examples
/// ```
/// use isoscatter_contour::{internals::plane::project, ContourParams};
/// use isoscatter_core::plane::{analytic::CircleDistance, Aabb2, Point2};
/// let c = CircleDistance { center: Point2::new(0.5, 0.5), radius: 0.3 };
/// let dom = Aabb2::new(Point2::origin(), Point2::new(1.0, 1.0));
/// let p = project(&c, 0.0, &Point2::new(0.9, 0.5), &dom, &ContourParams::for_cell_size(0.25))?;
/// assert!((p.position.x - 0.8).abs() < 1e-9);
/// # Ok::<(), isoscatter_contour::DropReason>(())
/// ```
///
/// # Errors
/// The [`DropReason`] when the sample cannot be projected.
pub fn project<F: ScalarField<2> + ?Sized>(
    field: &F,
    iso: f64,
    x0: &Point2,
    domain: &Aabb2,
    params: &ContourParams,
) -> Result<Projected2, DropReason> {
    let mut x = *x0;
    let (mut f, mut g) = field.value_and_gradient(&x);
    let travel2 = params.max_travel * params.max_travel;
    for it in 1..=params.max_iterations {
        let gn2 = g.norm_squared();
        let r = f - iso;
        if !(r.is_finite() && gn2.is_finite())
            || gn2 == 0.0
            || gn2 <= params.min_gradient * params.min_gradient
        {
            return Err(DropReason::VanishingGradient);
        }
        x -= g * (r / gn2);
        if (x - x0).norm_squared() > travel2 {
            return Err(DropReason::Diverged);
        }
        if !domain.contains(&x) {
            return Err(DropReason::LeftDomain);
        }
        (f, g) = field.value_and_gradient(&x);
        let gn = g.norm();
        if (f - iso).abs() <= params.tolerance * gn && gn > params.min_gradient && gn.is_finite() {
            return Ok(Projected2 {
                position: x,
                normal: g / gn,
                iterations: it,
            });
        }
    }
    Err(DropReason::NotConverged)
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::plane::analytic::{CircleDistance, Franke};

    struct Fn2<V, G>(V, G);
    impl<V, G> isoscatter_core::ScalarField<2> for Fn2<V, G>
    where
        V: Fn(&Point2) -> f64 + Send + Sync,
        G: Fn(&Point2) -> Vector2 + Send + Sync,
    {
        fn value_and_gradient(&self, p: &Point2) -> (f64, Vector2) {
            ((self.0)(p), (self.1)(p))
        }
    }

    fn dom() -> Aabb2 {
        Aabb2::new(Point2::origin(), Point2::new(1.0, 1.0))
    }

    #[test]
    fn the_guarantee_holds_and_the_normal_points_uphill() {
        let p = ContourParams::for_cell_size(0.1);
        for x0 in [
            Point2::new(0.3, 0.3),
            Point2::new(0.7, 0.4),
            Point2::new(0.5, 0.8),
        ] {
            // An isovalue slightly off the start's value: an isoline close by.
            let iso = Franke.value(&x0) + 0.01;
            let q = project(&Franke, iso, &x0, &dom(), &p).unwrap();
            let (f, g) = Franke.value_and_gradient(&q.position);
            assert!((f - iso).abs() <= p.tolerance * g.norm());
            approx::assert_relative_eq!(q.normal, g.normalize(), epsilon = 1e-12);
        }
    }

    #[test]
    fn drop_reasons() {
        let p = ContourParams::for_cell_size(0.1);
        let flat = Fn2(|_: &Point2| 1.0, |_: &Point2| Vector2::zeros());
        assert_eq!(
            project(&flat, 0.0, &Point2::new(0.5, 0.5), &dom(), &p),
            Err(DropReason::VanishingGradient)
        );
        let slope = Fn2(
            |q: &Point2| 1e-3 * q.x + 1.0,
            |_: &Point2| Vector2::new(1e-3, 0.0),
        );
        assert_eq!(
            project(&slope, 0.0, &Point2::new(0.5, 0.5), &dom(), &p),
            Err(DropReason::Diverged)
        );
        let c = CircleDistance {
            center: Point2::new(1.05, 0.5),
            radius: 0.02,
        };
        assert_eq!(
            project(&c, 0.0, &Point2::new(0.99, 0.5), &dom(), &p),
            Err(DropReason::LeftDomain)
        );
        let cycle = Fn2(
            |q: &Point2| (q.x - 0.5).powi(3) - 2.0 * (q.x - 0.5) + 2.0,
            |q: &Point2| Vector2::new(3.0 * (q.x - 0.5).powi(2) - 2.0, 0.0),
        );
        let mut p2 = p.clone();
        p2.max_travel = 10.0;
        let big = Aabb2::new(Point2::new(-9.0, -9.0), Point2::new(9.0, 9.0));
        assert_eq!(
            project(&cycle, 0.0, &Point2::new(0.5, 0.5), &big, &p2),
            Err(DropReason::NotConverged)
        );
    }
}
