//! Newton–Raphson projection of a sample onto `F(x) = iso` (paper §6), in any dimension (the
//! plane's isolines use the same function, with the same stop rule and drop reasons).
//!
//! `x ← x − (F(x) − iso) ∇F(x) / |∇F(x)|²`, the step along the gradient that zeroes the
//! linearization of `F`. The iteration stops at the first iterate, after at least one step,
//! that satisfies `|F(x) − iso| <= tol · |∇F(x)|`: the next step would be shorter than `tol`
//! (the paper's rule "stop when a step moves less than the threshold", checked one step
//! ahead, so that the emitted point itself carries the guarantee, with `F` and `∇F`
//! evaluated at it). A sample is dropped, with its reason counted, when
//! - the gradient vanishes: `|∇F| <= min_gradient` or `F` or `∇F` is not finite;
//! - it diverges: the iterate moves farther than `max_travel` from its start;
//! - it leaves the domain (the covered box T, where the stencils and the field live);
//! - it does not converge within `max_iterations` steps.

use crate::params::ContourParams;
use isoscatter_core::{Aabb, Point, ScalarField, Vector};

/// Why a sample was dropped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum DropReason {
    /// `|∇F|` at or below `min_gradient`, or a non-finite value or gradient.
    VanishingGradient,
    /// The iterate moved farther than `max_travel` from the sample.
    Diverged,
    /// The iterate left the domain.
    LeftDomain,
    /// No convergence within `max_iterations` steps.
    NotConverged,
}

/// A sample projected onto the isosurface.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Projected<const D: usize = 3> {
    /// The point on `F = iso` (within the tolerance).
    pub position: Point<D>,
    /// The unit normal `∇F / |∇F|` at it (toward increasing value).
    pub normal: Vector<D>,
    /// Newton steps taken.
    pub iterations: u32,
}

/// Projects `x0` onto `field = iso` by Newton's method; see the module docs.
///
/// # Examples
/// ```
/// use isoscatter_contour::{internals::project, ContourParams};
/// use isoscatter_core::{analytic::SphereDistance, Aabb, Point3};
/// let f = SphereDistance { center: Point3::new(0.5, 0.5, 0.5), radius: 0.3 };
/// let dom = Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0));
/// let p = project(&f, 0.0, &Point3::new(0.9, 0.5, 0.5), &dom, &ContourParams::for_cell_size(0.25))?;
/// assert!((p.position.x - 0.8).abs() < 1e-9);
/// # Ok::<(), isoscatter_contour::DropReason>(())
/// ```
///
/// # Errors
/// The [`DropReason`] when the sample is dropped.
pub fn project<F: ScalarField<D> + ?Sized, const D: usize>(
    field: &F,
    iso: f64,
    x0: &Point<D>,
    domain: &Aabb<D>,
    params: &ContourParams,
) -> Result<Projected<D>, DropReason> {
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
            return Ok(Projected {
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
    use isoscatter_core::analytic::TorusDistance;
    use isoscatter_core::{FnField, Point3};

    fn dom() -> Aabb {
        Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0))
    }

    #[test]
    fn the_guarantee_holds_and_the_normal_points_uphill() {
        let t = TorusDistance {
            center: Point3::new(0.5, 0.5, 0.5),
            major: 0.3,
            minor: 0.1,
        };
        let p = ContourParams::for_cell_size(0.1);
        for x0 in [
            Point3::new(0.85, 0.52, 0.5),
            Point3::new(0.5, 0.2, 0.55),
            Point3::new(0.3, 0.3, 0.6),
        ] {
            let q = project(&t, 0.0, &x0, &dom(), &p).unwrap();
            let (f, g) = t.value_and_gradient(&q.position);
            assert!(f.abs() <= p.tolerance * g.norm());
            approx::assert_relative_eq!(q.normal, g.normalize(), epsilon = 1e-12);
        }
    }

    /// Each drop reason, from fields along the first axis, in `D` dimensions.
    pub(crate) fn assert_drop_reasons<const D: usize>() {
        let p = ContourParams::for_cell_size(0.1);
        let at = |x: f64| Point::<D>::from(std::array::from_fn(|a| if a == 0 { x } else { 0.5 }));
        let e0 = |s: f64| Vector::<D>::from_fn(|i, _| if i == 0 { s } else { 0.0 });
        let dom = Aabb::new(Point::<D>::origin(), Point::from([1.0; D]));
        let flat = FnField::new(|_: &Point<D>| 1.0, |_: &Point<D>| Vector::<D>::zeros());
        assert_eq!(
            project(&flat, 0.0, &at(0.5), &dom, &p),
            Err(DropReason::VanishingGradient)
        );
        let slope = FnField::new(|q: &Point<D>| 1e-3 * q[0] + 1.0, |_: &Point<D>| e0(1e-3));
        assert_eq!(
            project(&slope, 0.0, &at(0.5), &dom, &p),
            Err(DropReason::Diverged)
        );
        // A small sphere (circle) centred just outside the domain.
        let c = at(1.05);
        let sphere = FnField::new(
            move |q: &Point<D>| (q - c).norm() - 0.02,
            move |q: &Point<D>| (q - c).normalize(),
        );
        assert_eq!(
            project(&sphere, 0.0, &at(0.99), &dom, &p),
            Err(DropReason::LeftDomain)
        );
        let cycle = FnField::new(
            |q: &Point<D>| (q[0] - 0.5).powi(3) - 2.0 * (q[0] - 0.5) + 2.0,
            |q: &Point<D>| e0(3.0 * (q[0] - 0.5).powi(2) - 2.0),
        );
        let mut p2 = p.clone();
        p2.max_travel = 10.0;
        let big = Aabb::new(Point::from([-9.0; D]), Point::from([9.0; D]));
        let r = project(&cycle, 0.0, &at(0.5), &big, &p2);
        assert_eq!(r, Err(DropReason::NotConverged));
    }

    #[test]
    fn drop_reasons() {
        assert_drop_reasons::<3>();
    }
}

#[cfg(test)]
mod plane_tests {
    use super::*;
    use isoscatter_core::plane::analytic::Franke;
    use isoscatter_core::plane::{Aabb2, Point2};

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
        super::tests::assert_drop_reasons::<2>();
    }
}
