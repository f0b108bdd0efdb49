//! Newton–Raphson projection of a sample onto `F(x) = iso` (paper §6).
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
use isoscatter_core::{Aabb, Point3, ScalarField, Vector3};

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
pub struct Projected {
    /// The point on `F = iso` (within the tolerance).
    pub position: Point3,
    /// The unit normal `∇F / |∇F|` at it (toward increasing value).
    pub normal: Vector3,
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
pub fn project<F: ScalarField + ?Sized>(
    field: &F,
    iso: f64,
    x0: &Point3,
    domain: &Aabb,
    params: &ContourParams,
) -> Result<Projected, DropReason> {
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
    use isoscatter_core::analytic::{SphereDistance, TorusDistance};
    use isoscatter_core::FnField;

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

    #[test]
    fn drop_reasons() {
        let p = ContourParams::for_cell_size(0.1);
        let flat = FnField::new(|_: &Point3| 1.0, |_: &Point3| Vector3::zeros());
        assert_eq!(
            project(&flat, 0.0, &Point3::new(0.5, 0.5, 0.5), &dom(), &p),
            Err(DropReason::VanishingGradient)
        );
        // A gentle slope: the first step jumps far.
        let slope = FnField::new(
            |q: &Point3| 1e-3 * q.x + 1.0,
            |_: &Point3| Vector3::new(1e-3, 0.0, 0.0),
        );
        assert_eq!(
            project(&slope, 0.0, &Point3::new(0.5, 0.5, 0.5), &dom(), &p),
            Err(DropReason::Diverged)
        );
        // A sphere just outside the domain's face.
        let s = SphereDistance {
            center: Point3::new(1.05, 0.5, 0.5),
            radius: 0.02,
        };
        assert_eq!(
            project(&s, 0.0, &Point3::new(0.99, 0.5, 0.5), &dom(), &p),
            Err(DropReason::LeftDomain)
        );
        // Newton cycles between t = 0 and t = 1 on t³ - 2t + 2 (t = x - 0.5).
        let cycle = FnField::new(
            |q: &Point3| (q.x - 0.5).powi(3) - 2.0 * (q.x - 0.5) + 2.0,
            |q: &Point3| Vector3::new(3.0 * (q.x - 0.5).powi(2) - 2.0, 0.0, 0.0),
        );
        let mut p2 = p.clone();
        p2.max_travel = 10.0;
        let big = Aabb::new(Point3::new(-9.0, -9.0, -9.0), Point3::new(9.0, 9.0, 9.0));
        let r = project(&cycle, 0.0, &Point3::new(0.5, 0.5, 0.5), &big, &p2);
        assert_eq!(r, Err(DropReason::NotConverged));
    }
}
