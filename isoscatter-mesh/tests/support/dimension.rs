//! A test oracle for `Delaunay3`'s refusals: whether a point set spans 3D, decided exactly
//! and independently of the tetrahedrizer's own search for its first simplex (the points
//! are scanned in reverse order; the affine hull's dimension does not depend on the order).
//! Shared by the proptests, the fuzz regressions and the `delaunay_small` fuzz target.

use isoscatter_core::{Degeneracy, Point3};
use isoscatter_mesh::internals::predicates::{collinear, orient};
use isoscatter_mesh::DelaunayError;

/// `None` when the points span 3D, else why they do not (exact predicates, any finite input).
pub fn degeneracy(pts: &[Point3]) -> Option<Degeneracy> {
    let p: Vec<[f64; 3]> = pts.iter().rev().map(|q| [q.x, q.y, q.z]).collect();
    let Some(a) = p.first() else {
        return Some(Degeneracy::Coincident);
    };
    let Some(b) = p.iter().find(|q| *q != a) else {
        return Some(Degeneracy::Coincident);
    };
    let Some(c) = p.iter().find(|q| !collinear(a, b, q)) else {
        return Some(Degeneracy::Collinear);
    };
    if p.iter().all(|q| orient(a, b, c, q) == 0.0) {
        Some(Degeneracy::Coplanar)
    } else {
        None
    }
}

/// Checks the outcome of `Delaunay3::triangulate` on finite `pts` against the oracle: a
/// success on every set that spans 3D, with a tetrahedrization that passes `sanity_check`,
/// and on every other set the refusal that names its degeneracy. Returns what went wrong.
pub fn check_outcome(
    pts: &[Point3],
    outcome: Result<(), DelaunayError>,
    sanity: impl FnOnce() -> Result<(), String>,
) -> Result<(), String> {
    match (degeneracy(pts), outcome) {
        (None, Ok(())) => sanity().map_err(|e| format!("sanity check failed: {e}")),
        (Some(d), Err(DelaunayError::NotThreeDimensional(e))) if d == e => Ok(()),
        (expected, got) => Err(format!(
            "expected {}, got {got:?}",
            expected.map_or("a tetrahedrization".to_string(), |d| format!(
                "the refusal {d:?}"
            ))
        )),
    }
}
