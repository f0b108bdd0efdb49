//! Exact geometric predicates in the sign convention of this module, on top of `robust`.
//!
//! `robust` (pinned at `=1.2.0`) follows Shewchuk: `orient3d(a, b, c, d) > 0` when `d` lies
//! *below* the plane through `a, b, c` (below = the side from which `a, b, c` appear clockwise),
//! and `insphere(a, b, c, d, e) > 0` when `e` is inside the sphere through `a, b, c, d` *provided*
//! `orient3d(a, b, c, d) > 0`. This module calls a tetrahedron **positively oriented** when it is
//! right-handed, `(b − a) · ((c − a) × (d − a)) > 0`, which is `robust::orient3d(a, b, c, d) < 0`;
//! both predicates below are negated so that positive means "positively oriented" and "strictly
//! inside" for such tetrahedra. The unit tests pin both conventions.

use robust::Coord3D;

#[inline(always)]
fn c(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

/// Positive iff `(a, b, c, d)` is right-handed, i.e. `d` lies on the side of the plane `a b c`
/// from which `a, b, c` appear counterclockwise; zero iff coplanar. The sign is exact.
#[inline(always)]
pub fn orient(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3]) -> f64 {
    -robust::orient3d(c(a), c(b), c(cc), c(d))
}

/// For a positively oriented `(a, b, c, d)`: positive iff `e` lies strictly inside their
/// circumsphere, zero iff the five points are cospherical. The sign is exact.
#[inline(always)]
pub fn insphere(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    -robust::insphere(c(a), c(b), c(cc), c(d), c(e))
}

/// Whether three points are collinear (exactly): all three coordinate projections are.
pub fn collinear(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3]) -> bool {
    [(0, 1), (1, 2), (2, 0)].iter().all(|&(i, j)| {
        let p = |q: &[f64; 3]| robust::Coord { x: q[i], y: q[j] };
        robust::orient2d(p(a), p(b), p(cc)) == 0.0
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const O: [f64; 3] = [0.0, 0.0, 0.0];
    const X: [f64; 3] = [1.0, 0.0, 0.0];
    const Y: [f64; 3] = [0.0, 1.0, 0.0];
    const Z: [f64; 3] = [0.0, 0.0, 1.0];

    #[test]
    fn robust_orient3d_is_positive_below_ccw_plane() {
        // a, b, c = O, X, Y are counterclockwise seen from +z ("above"): -z is below.
        let below = [0.2, 0.2, -1.0];
        let above = [0.2, 0.2, 1.0];
        let cd = |p: &[f64; 3]| Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        assert!(robust::orient3d(cd(&O), cd(&X), cd(&Y), cd(&below)) > 0.0);
        assert!(robust::orient3d(cd(&O), cd(&X), cd(&Y), cd(&above)) < 0.0);
        assert_eq!(
            robust::orient3d(cd(&O), cd(&X), cd(&Y), cd(&[5.0, -3.0, 0.0])),
            0.0
        );
    }

    #[test]
    fn robust_insphere_is_positive_inside_for_robust_positive_tets() {
        let cd = |p: &[f64; 3]| Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        };
        // (O, X, Y, -Z) has robust orient3d > 0.
        let mz = [0.0, 0.0, -1.0];
        assert!(robust::orient3d(cd(&O), cd(&X), cd(&Y), cd(&mz)) > 0.0);
        let inside = [0.3, 0.3, -0.3];
        let outside = [3.0, 3.0, 3.0];
        assert!(robust::insphere(cd(&O), cd(&X), cd(&Y), cd(&mz), cd(&inside)) > 0.0);
        assert!(robust::insphere(cd(&O), cd(&X), cd(&Y), cd(&mz), cd(&outside)) < 0.0);
        // (1, 1, -1) is on the sphere through O, X, Y, -Z (centre (½, ½, -½)).
        assert_eq!(
            robust::insphere(cd(&O), cd(&X), cd(&Y), cd(&mz), cd(&[1.0, 1.0, -1.0])),
            0.0
        );
    }

    #[test]
    fn our_orient_is_right_handed() {
        assert!(orient(&O, &X, &Y, &Z) > 0.0);
        assert!(orient(&X, &O, &Y, &Z) < 0.0);
        assert_eq!(orient(&O, &X, &Y, &[0.7, 0.1, 0.0]), 0.0);
        // Agrees with the sign of the triple product on a random-ish tet.
        let (a, b, cc, d) = (
            [0.1, 0.2, 0.3],
            [1.1, -0.2, 0.4],
            [0.3, 0.9, -0.5],
            [0.2, 0.1, 1.7],
        );
        let sub = |p: [f64; 3], q: [f64; 3]| [p[0] - q[0], p[1] - q[1], p[2] - q[2]];
        let (u, v, w) = (sub(b, a), sub(cc, a), sub(d, a));
        let triple = u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0])
            + u[2] * (v[0] * w[1] - v[1] * w[0]);
        assert_eq!(orient(&a, &b, &cc, &d).signum(), triple.signum());
    }

    #[test]
    fn our_insphere_is_positive_inside_for_right_handed_tets() {
        assert!(orient(&O, &X, &Y, &Z) > 0.0);
        assert!(insphere(&O, &X, &Y, &Z, &[0.25, 0.25, 0.25]) > 0.0);
        assert!(insphere(&O, &X, &Y, &Z, &[2.0, 2.0, 2.0]) < 0.0);
        assert_eq!(insphere(&O, &X, &Y, &Z, &[1.0, 1.0, 1.0]), 0.0);
        // A point of a face (not a vertex) is strictly inside the circumsphere.
        assert!(insphere(&O, &X, &Y, &Z, &[0.3, 0.3, 0.0]) > 0.0);
    }

    #[test]
    fn collinear_is_exact() {
        assert!(collinear(&O, &X, &[5.0, 0.0, 0.0]));
        assert!(collinear(&O, &[1.0, 1.0, 1.0], &[-3.0, -3.0, -3.0]));
        assert!(!collinear(&O, &X, &[5.0, 1e-300, 0.0]));
        assert!(!collinear(&O, &X, &[5.0, 0.0, 1e-300]));
    }
}
