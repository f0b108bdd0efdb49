//! Exact geometric predicates in the sign convention of this module, on top of `robust`.
//!
//! `robust` (pinned at `=1.2.0`) follows Shewchuk: `orient3d(a, b, c, d) > 0` when `d` lies
//! *below* the plane through `a, b, c` (below = the side from which `a, b, c` appear clockwise),
//! and `insphere(a, b, c, d, e) > 0` when `e` is inside the sphere through `a, b, c, d` *provided*
//! `orient3d(a, b, c, d) > 0`. This module calls a tetrahedron **positively oriented** when it is
//! right-handed, `(b − a) · ((c − a) × (d − a)) > 0`, which is `robust::orient3d(a, b, c, d) < 0`;
//! both predicates below are negated so that positive means "positively oriented" and "strictly
//! inside" for such tetrahedra. The unit tests pin both conventions.

/// Positive iff `(a, b, c, d)` is right-handed, i.e. `d` lies on the side of the plane `a b c`
/// from which `a, b, c` appear counterclockwise; zero iff coplanar. The sign is exact.
///
/// Evaluation: `robust`'s floating-point filter (its stage A, repeated here), only when every
/// coordinate passes [`coordinate_in_range`] (the filter's error bound assumes no underflow);
/// when it cannot decide, exact integer arithmetic: 384-bit fixed-width when the coordinates of the call span
/// at most 62 bits (lattices, cell centres, voxel centres, unit-cube data), else arbitrary
/// range. Unlike `robust`'s adaptive expansions this cannot underflow, so the sign is exact for
/// every finite input, subnormal numbers included.
#[inline]
pub fn orient(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3]) -> f64 {
    if in_range(&[a, b, cc, d]) {
        orient_in_range(a, b, cc, d)
    } else {
        -orient_exact(a, b, cc, d)
    }
}

/// The exact sign of `robust::orient3d`, without a filter.
fn orient_exact(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3]) -> f64 {
    match super::exact::orient3d_sign([a, b, cc, d]) {
        Some(s) => s,
        None => super::bigint::orient3d_sign([a, b, cc, d]),
    }
}

/// The exact sign of `robust::insphere`, without a filter.
fn insphere_exact(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    match super::exact::insphere_sign([a, b, cc, d, e]) {
        Some(s) => s,
        None => super::bigint::insphere_sign([a, b, cc, d, e]),
    }
}

/// The smallest and largest magnitudes of nonzero coordinates for which the floating-point
/// filters are valid: no intermediate value of `insphere` (degree 5 in coordinate
/// differences, which then lie in `{0} ∪ [2^-173, 2^121]`) underflows or overflows.
pub const FILTER_MIN: f64 = f64::from_bits((1023 - 120) << 52); // 2^-120
/// See [`FILTER_MIN`].
pub const FILTER_MAX: f64 = f64::from_bits((1023 + 120) << 52); // 2^120

/// Whether a coordinate is zero or within [`FILTER_MIN`, `FILTER_MAX`] in magnitude.
#[inline(always)]
pub fn coordinate_in_range(x: f64) -> bool {
    x == 0.0 || (FILTER_MIN..=FILTER_MAX).contains(&x.abs())
}

#[inline(always)]
fn in_range(pts: &[&[f64; 3]]) -> bool {
    pts.iter()
        .all(|p| p.iter().all(|&x| coordinate_in_range(x)))
}

/// [`orient`] for coordinates that satisfy [`coordinate_in_range`] (the caller checked them).
#[inline(always)]
pub(crate) fn orient_in_range(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3]) -> f64 {
    let s = orient_filter(a, b, cc, d);
    if s != 0.0 {
        s
    } else {
        -orient_exact(a, b, cc, d)
    }
}

/// `robust::orient3d`'s stage A in our sign convention: the floating-point value when its sign
/// is certain, else `0.0` (also for exactly coplanar points). Requires coordinates that satisfy
/// [`coordinate_in_range`].
#[inline(always)]
fn orient_filter(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3]) -> f64 {
    const EPS: f64 = f64::EPSILON / 2.0;
    const O3DERRBOUND_A: f64 = (7.0 + 56.0 * EPS) * EPS;
    let (adx, bdx, cdx) = (a[0] - d[0], b[0] - d[0], cc[0] - d[0]);
    let (ady, bdy, cdy) = (a[1] - d[1], b[1] - d[1], cc[1] - d[1]);
    let (adz, bdz, cdz) = (a[2] - d[2], b[2] - d[2], cc[2] - d[2]);
    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let errbound = O3DERRBOUND_A * permanent;
    if det > errbound || -det > errbound {
        -det
    } else {
        0.0
    }
}

/// For a positively oriented `(a, b, c, d)`: positive iff `e` lies strictly inside their
/// circumsphere, zero iff the five points are cospherical. The sign is exact.
///
/// Evaluation: `robust`'s floating-point filter (its stage A, repeated here); when it cannot
/// decide, exact integer arithmetic (as [`orient`]).
#[inline]
pub fn insphere(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3], d: &[f64; 3], e: &[f64; 3]) -> f64 {
    if in_range(&[a, b, cc, d, e]) {
        insphere_in_range(a, b, cc, d, e)
    } else {
        -insphere_exact(a, b, cc, d, e)
    }
}

/// [`insphere`] for coordinates that satisfy [`coordinate_in_range`] (the caller checked them).
#[inline(always)]
pub(crate) fn insphere_in_range(
    a: &[f64; 3],
    b: &[f64; 3],
    cc: &[f64; 3],
    d: &[f64; 3],
    e: &[f64; 3],
) -> f64 {
    let det = insphere_filter(a, b, cc, d, e);
    if det != 0.0 {
        return -det;
    }
    -insphere_exact(a, b, cc, d, e)
}

/// `robust::insphere`'s stage A: the floating-point determinant when its sign is certain,
/// else `0.0`.
#[inline(always)]
fn insphere_filter(
    pa: &[f64; 3],
    pb: &[f64; 3],
    pc: &[f64; 3],
    pd: &[f64; 3],
    pe: &[f64; 3],
) -> f64 {
    const EPS: f64 = f64::EPSILON / 2.0;
    const ISPERRBOUND_A: f64 = (16.0 + 224.0 * EPS) * EPS;
    let (aex, bex, cex, dex) = (pa[0] - pe[0], pb[0] - pe[0], pc[0] - pe[0], pd[0] - pe[0]);
    let (aey, bey, cey, dey) = (pa[1] - pe[1], pb[1] - pe[1], pc[1] - pe[1], pd[1] - pe[1]);
    let (aez, bez, cez, dez) = (pa[2] - pe[2], pb[2] - pe[2], pc[2] - pe[2], pd[2] - pe[2]);
    let aexbey = aex * bey;
    let bexaey = bex * aey;
    let ab = aexbey - bexaey;
    let bexcey = bex * cey;
    let cexbey = cex * bey;
    let bc = bexcey - cexbey;
    let cexdey = cex * dey;
    let dexcey = dex * cey;
    let cd = cexdey - dexcey;
    let dexaey = dex * aey;
    let aexdey = aex * dey;
    let da = dexaey - aexdey;
    let aexcey = aex * cey;
    let cexaey = cex * aey;
    let ac = aexcey - cexaey;
    let bexdey = bex * dey;
    let dexbey = dex * bey;
    let bd = bexdey - dexbey;
    let abc = aez * bc - bez * ac + cez * ab;
    let bcd = bez * cd - cez * bd + dez * bc;
    let cda = cez * da + dez * ac + aez * cd;
    let dab = dez * ab + aez * bd + bez * da;
    let alift = aex * aex + aey * aey + aez * aez;
    let blift = bex * bex + bey * bey + bez * bez;
    let clift = cex * cex + cey * cey + cez * cez;
    let dlift = dex * dex + dey * dey + dez * dez;
    let det = (dlift * abc - clift * dab) + (blift * cda - alift * bcd);
    let (aezp, bezp, cezp, dezp) = (aez.abs(), bez.abs(), cez.abs(), dez.abs());
    let permanent = ((cexdey.abs() + dexcey.abs()) * bezp
        + (dexbey.abs() + bexdey.abs()) * cezp
        + (bexcey.abs() + cexbey.abs()) * dezp)
        * alift
        + ((dexaey.abs() + aexdey.abs()) * cezp
            + (aexcey.abs() + cexaey.abs()) * dezp
            + (cexdey.abs() + dexcey.abs()) * aezp)
            * blift
        + ((aexbey.abs() + bexaey.abs()) * dezp
            + (bexdey.abs() + dexbey.abs()) * aezp
            + (dexaey.abs() + aexdey.abs()) * bezp)
            * clift
        + ((bexcey.abs() + cexbey.abs()) * aezp
            + (cexaey.abs() + aexcey.abs()) * bezp
            + (aexbey.abs() + bexaey.abs()) * cezp)
            * dlift;
    let errbound = ISPERRBOUND_A * permanent;
    if det > errbound || -det > errbound {
        det
    } else {
        0.0
    }
}

/// Whether three points are collinear, exactly (integer arithmetic, any finite input).
pub fn collinear(a: &[f64; 3], b: &[f64; 3], cc: &[f64; 3]) -> bool {
    super::bigint::collinear(a, b, cc)
}

#[cfg(test)]
mod tests {
    use super::*;
    use robust::Coord3D;

    fn c(p: &[f64; 3]) -> Coord3D<f64> {
        Coord3D {
            x: p[0],
            y: p[1],
            z: p[2],
        }
    }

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
    fn insphere_agrees_with_robust() {
        let mut rng = isoscatter_core::datasets::Rng::new(9);
        for trial in 0..100_000 {
            let mut p = [[0.0; 3]; 5];
            for q in p.iter_mut() {
                for x in q.iter_mut() {
                    *x = match trial % 3 {
                        0 => rng.uniform(),
                        1 => (rng.below(4) as f64 + 0.5) * 0.1,
                        _ => (rng.below(3) as f64) * 1e-30 + rng.below(2) as f64,
                    };
                }
            }
            let ours = insphere(&p[0], &p[1], &p[2], &p[3], &p[4]);
            let theirs = -robust::insphere(c(&p[0]), c(&p[1]), c(&p[2]), c(&p[3]), c(&p[4]));
            assert_eq!(
                ours.signum() * (ours != 0.0) as i32 as f64,
                theirs.signum() * (theirs != 0.0) as i32 as f64,
                "{p:?}"
            );
        }
    }

    #[test]
    fn orient_agrees_with_robust() {
        let mut rng = isoscatter_core::datasets::Rng::new(10);
        for trial in 0..100_000 {
            let mut p = [[0.0; 3]; 4];
            for q in p.iter_mut() {
                for x in q.iter_mut() {
                    *x = match trial % 3 {
                        0 => rng.uniform(),
                        1 => (rng.below(4) as f64 + 0.5) * 0.1,
                        _ => (rng.below(3) as f64) * 1e-30 + rng.below(2) as f64,
                    };
                }
            }
            let ours = orient(&p[0], &p[1], &p[2], &p[3]);
            let theirs = -robust::orient3d(c(&p[0]), c(&p[1]), c(&p[2]), c(&p[3]));
            assert_eq!(ours > 0.0, theirs > 0.0, "{p:?}");
            assert_eq!(ours < 0.0, theirs < 0.0, "{p:?}");
        }
    }

    #[test]
    fn filter_range_constants() {
        assert_eq!(FILTER_MIN, 2f64.powi(-120));
        assert_eq!(FILTER_MAX, 2f64.powi(120));
        assert!(coordinate_in_range(0.0) && coordinate_in_range(-0.0));
        assert!(!coordinate_in_range(f64::from_bits(1)));
    }

    #[test]
    fn subnormal_input_skips_the_filter() {
        // Found by cargo fuzz: the filter's error bound underflows here and it returned a wrong
        // sign. Exact: a = (0, t, 0), b, c, d with t = 2^-1074.
        let t = f64::from_bits(1);
        let (a, b) = ([0.0, t, 0.0], [0.7499999999999999, 1.25, 0.0]);
        let (cc, d) = (
            [0.75, 0.25000000000000006, t],
            [0.25, 0.5000000000000001, 0.0],
        );
        let exact = -super::super::bigint::orient3d_sign([&a, &b, &cc, &d]);
        assert_ne!(exact, 0.0);
        assert_eq!(orient(&a, &b, &cc, &d).signum(), exact);
    }

    #[test]
    fn collinear_is_exact() {
        assert!(collinear(&O, &X, &[5.0, 0.0, 0.0]));
        assert!(collinear(&O, &[1.0, 1.0, 1.0], &[-3.0, -3.0, -3.0]));
        assert!(!collinear(&O, &X, &[5.0, 1e-300, 0.0]));
        assert!(!collinear(&O, &X, &[5.0, 0.0, 1e-300]));
    }
}
