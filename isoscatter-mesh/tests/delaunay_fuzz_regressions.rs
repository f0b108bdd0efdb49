//! Regression cases found by the `cargo fuzz` target `delaunay_small` (isoscatter-mesh/fuzz),
//! kept as plain tests. The raw inputs are in `fuzz/regressions/delaunay_small/`.

use isoscatter_core::Point3;
use isoscatter_mesh::Delaunay3;

mod support {
    pub mod dimension;
}

/// What the fuzz target asserts: a tetrahedrization that passes `sanity_check` exactly when
/// the set spans 3D, else the refusal naming its degeneracy.
fn check(pts: &[Point3]) {
    let mut dt = Delaunay3::new();
    let outcome = dt.triangulate(pts);
    if let Err(e) = support::dimension::check_outcome(pts, outcome, || dt.sanity_check(pts)) {
        panic!("{e}: {pts:?}");
    }
}

/// A subnormal z (5e-324) next to coordinates near 1: `robust`'s adaptive `orient3d`
/// underflows here and called a flat-looking hull inconsistent; the exact integer fallback
/// does not.
#[test]
fn crash_9afb460c_subnormal_coordinate() {
    let pts = [
        Point3::new(0.0, 0.0, 0.0),
        Point3::new(0.0, 0.7499999999999999, 0.0),
        Point3::new(0.5000000000000001, 0.7499999999999999, 0.0),
        Point3::new(0.75, 0.7499999999999999, 5e-324),
    ];
    check(&pts);
    let mut dt = Delaunay3::new();
    dt.triangulate(&pts).unwrap();
    assert_eq!(dt.tets().len(), 1);
}

/// Another subnormal coordinate: the floating-point filter itself is invalid when products
/// underflow (its error bound underflows with them), so inputs with coordinates outside
/// `[2^-120, 2^120]` skip it.
#[test]
fn crash_48a891b6_filter_underflow() {
    let pts = [
        Point3::new(0.0, 5e-324, 0.0),
        Point3::new(0.7499999999999999, 1.25, 0.0),
        Point3::new(0.75, 0.25000000000000006, 5e-324),
        Point3::new(0.25, 0.5000000000000001, 0.0),
    ];
    check(&pts);
    let mut dt = Delaunay3::new();
    dt.triangulate(&pts).unwrap();
    assert_eq!(dt.tets().len(), 1);
}

/// Huge and tiny coordinates in one set (the wide-range exact path everywhere).
#[test]
fn wide_exponent_range() {
    let t = f64::from_bits(1);
    let mut pts = Vec::new();
    for k in 0..3 {
        for j in 0..3 {
            for i in 0..3 {
                pts.push(Point3::new(
                    i as f64 * 1e200,
                    j as f64 * 1e200,
                    k as f64 * t,
                ));
            }
        }
    }
    check(&pts);
}
