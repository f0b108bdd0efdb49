//! The quadratic B-spline of the partition-of-unity weights (Ohtake et al. 2003):
//! `w_i(x) = b(3 |x - c_i| / (2 R_i))`, supported on the open ball of radius `R_i`.

#[cfg(test)]
use isoscatter_core::Vector3;
use nalgebra::SVector;

/// The quadratic B-spline `b(t)`: `0.75 - t²` for `|t| <= 0.5`, `0.5 (1.5 - |t|)²` for
/// `|t| <= 1.5`, else 0. It is C¹, positive on `(-1.5, 1.5)` and integrates to 1.
#[inline]
#[cfg(test)]
pub fn bspline(t: f64) -> f64 {
    let t = t.abs();
    if t <= 0.5 {
        0.75 - t * t
    } else if t < 1.5 {
        let u = 1.5 - t;
        0.5 * u * u
    } else {
        0.0
    }
}

/// The weight of a node with centre offset `d = x - c` (`d2 = |d|²`) and radius `radius`,
/// with its exact gradient; `(0, 0)` outside the open ball `d2 < radius²`. In any dimension
/// `D` (the ball of the volume, the disc of the plane).
#[inline]
pub fn weight<const D: usize>(d: &SVector<f64, D>, d2: f64, radius: f64) -> (f64, SVector<f64, D>) {
    let r = d2.sqrt();
    let k = 1.5 / radius;
    let t = k * r;
    if t <= 0.5 {
        // b'(t) = -2t, and t / r = k: no division by r (which may be 0).
        (0.75 - t * t, d * (-2.0 * k * k))
    } else if t < 1.5 {
        let u = 1.5 - t;
        (0.5 * u * u, d * (-u * k / r))
    } else {
        (0.0, SVector::zeros())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn bspline_is_continuous_and_c1() {
        for &t in &[0.5, 1.5] {
            let e = 1e-9;
            assert_relative_eq!(bspline(t - e), bspline(t + e), epsilon = 1e-8);
            let dl = (bspline(t) - bspline(t - e)) / e;
            let dr = (bspline(t + e) - bspline(t)) / e;
            assert_relative_eq!(dl, dr, epsilon = 1e-6);
        }
        assert_eq!(bspline(1.5), 0.0);
        assert!(bspline(1.499) > 0.0);
        // Integral over the real line is 1 (a B-spline).
        let n = 30_000;
        let h = 3.0 / n as f64;
        let s: f64 = (0..n)
            .map(|i| bspline(-1.5 + (i as f64 + 0.5) * h) * h)
            .sum();
        assert_relative_eq!(s, 1.0, epsilon = 1e-6);
    }

    #[test]
    fn weight_gradient_matches_finite_differences() {
        let radius = 0.3;
        for &(x, y, z) in &[
            (0.01, 0.02, -0.03),
            (0.1, 0.1, 0.05),
            (0.2, -0.1, 0.12),
            (0.0, 0.0, 0.0),
        ] {
            let d = Vector3::new(x, y, z);
            let (_, g) = weight(&d, d.norm_squared(), radius);
            for a in 0..3 {
                let mut e = Vector3::zeros();
                e[a] = 1e-6;
                let (p, m) = (d + e, d - e);
                let fd = (weight(&p, p.norm_squared(), radius).0
                    - weight(&m, m.norm_squared(), radius).0)
                    / 2e-6;
                assert_relative_eq!(fd, g[a], epsilon = 1e-6);
            }
        }
        let far = Vector3::new(0.3, 0.0, 0.0);
        assert_eq!(weight(&far, far.norm_squared(), radius).0, 0.0);
    }
}
