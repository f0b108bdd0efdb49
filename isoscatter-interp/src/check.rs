//! [`MpuField::sanity_check`] and [`MpuField2::sanity_check`]: the blended field's
//! invariants, for tests and fuzzing, one check for both dimensions.

use crate::mpu::MpuField;
use crate::plane::MpuField2;
use isoscatter_core::{Aabb, Point, ScalarField, Vector};
#[cfg(test)]
use isoscatter_core::{Point3, Vector3};

/// Lattice points per axis at which [`MpuField::sanity_check`] tests the weights.
pub const SANITY_LATTICE: usize = 17;

impl MpuField {
    /// Checks the field's invariants: every node's sphere has a finite centre and a positive
    /// finite radius; at the nodes of a lattice of [`SANITY_LATTICE`]³ points over
    /// [`domain`](Self::domain) (its corners, faces and interior) and at every node's centre
    /// that lies in the domain, the partition-of-unity weights sum to a positive finite
    /// number (the spheres cover the domain) and the value and gradient are finite.
    ///
    /// # Errors
    /// The first broken invariant, in words, with the point.
    ///
    /// # Runtime
    /// O((SANITY_LATTICE³ + nodes) × the cost of an evaluation).
    pub fn sanity_check(&self) -> Result<(), String> {
        check_field(self.domain(), self.node_spheres(), |x| {
            let (v, g) = self.value_and_gradient(x);
            (self.weight_sum(x), v, g)
        })
    }
}

impl MpuField2 {
    /// [`MpuField::sanity_check`] in the plane: finite node discs of positive radius, and
    /// at the nodes of a [`SANITY_LATTICE`]² lattice over [`domain`](Self::domain) and at
    /// every node's centre in it, weights summing to a positive finite number and a finite
    /// value and gradient.
    ///
    /// # Errors
    /// The first broken invariant, in words, with the point.
    ///
    /// # Runtime
    /// O((SANITY_LATTICE² + nodes) × the cost of an evaluation).
    pub fn sanity_check(&self) -> Result<(), String> {
        check_field(self.domain(), self.node_discs(), |x| {
            let (v, g) = self.value_and_gradient(x);
            (self.weight_sum(x), v, g)
        })
    }
}

/// The sanity check over a field's `spheres` and `eval` (weight sum, value and gradient at a
/// point), in any dimension.
fn check_field<const D: usize>(
    domain: &Aabb<D>,
    spheres: impl Iterator<Item = (Point<D>, f64)>,
    eval: impl Fn(&Point<D>) -> (f64, f64, Vector<D>),
) -> Result<(), String> {
    let d = domain;
    let mut centres = Vec::new();
    for (k, (c, r)) in spheres.enumerate() {
        if !c.iter().all(|x| x.is_finite()) {
            return Err(format!("node {k}: centre {c} is not finite"));
        }
        if !(r.is_finite() && r > 0.0) {
            return Err(format!("node {k}: radius {r}"));
        }
        if (0..D).all(|a| (d.min[a]..=d.max[a]).contains(&c[a])) {
            centres.push(c);
        }
    }
    let n = SANITY_LATTICE;
    let lattice = (0..n.pow(D as u32)).map(|i| {
        let ijk = isoscatter_core::internals::grid_coords(&[n; D], i);
        Point::from(std::array::from_fn(|a| {
            d.min[a] + (d.max[a] - d.min[a]) * ijk[a] as f64 / (n - 1) as f64
        }))
    });
    for x in lattice.chain(centres) {
        let (w, v, g) = eval(&x);
        if !(w.is_finite() && w > 0.0) {
            return Err(format!(
                "the weights sum to {w} at {x}: no sphere covers it"
            ));
        }
        if !(v.is_finite() && g.iter().all(|c| c.is_finite())) {
            return Err(format!("value {v} or gradient {g} at {x} is not finite"));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn unit() -> Aabb {
        Aabb::new(Point3::origin(), Point3::new(1.0, 1.0, 1.0))
    }

    #[test]
    fn the_plane_check_sees_a_hole() {
        let b = Aabb::new(Point::from([0.0, 0.0]), Point::from([1.0, 1.0]));
        let one = [(Point::from([0.5, 0.5]), 1.0)];
        let fine = |_: &Point<2>| (1.0, 0.0, Vector::<2>::zeros());
        assert_eq!(check_field(&b, one.into_iter(), fine), Ok(()));
        let hole = |x: &Point<2>| (f64::from(x.x + x.y < 1.9), 0.0, Vector::<2>::zeros());
        let e = check_field(&b, one.into_iter(), hole).unwrap_err();
        assert!(e.contains("no sphere covers it"), "{e}");
    }

    #[test]
    fn the_check_sees_holes_bad_spheres_and_non_finite_values() {
        let one = [(Point3::new(0.5, 0.5, 0.5), 1.0)];
        let fine = |_: &Point3| (1.0, 0.0, Vector3::zeros());
        assert_eq!(check_field(&unit(), one.into_iter(), fine), Ok(()));
        // a hole: no weight near the corner (1, 1, 1)
        let hole = |x: &Point3| {
            (
                if x.x + x.y + x.z > 2.9 { 0.0 } else { 1.0 },
                0.0,
                Vector3::zeros(),
            )
        };
        let e = check_field(&unit(), one.into_iter(), hole).unwrap_err();
        assert!(e.contains("no sphere covers it"), "{e}");
        let nan = |x: &Point3| {
            (
                1.0,
                if x.x == 0.5 { f64::NAN } else { 0.0 },
                Vector3::zeros(),
            )
        };
        assert!(check_field(&unit(), one.into_iter(), nan).is_err());
        let flat = [(Point3::new(0.5, 0.5, 0.5), 0.0)];
        assert!(check_field(&unit(), flat.into_iter(), fine).is_err());
        let lost = [(Point3::new(f64::NAN, 0.5, 0.5), 1.0)];
        assert!(check_field(&unit(), lost.into_iter(), fine).is_err());
    }
}
