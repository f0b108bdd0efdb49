//! The local modified Shepard interpolant (Franke & Nielson 1980): inverse-distance weights
//! `w_k(x) = (1/d_k - 1/ρ)²` for `d_k = |x - p_k| < ρ`, `S(x) = Σ w_k f_k / Σ w_k`.
//!
//! It interpolates (`S(p_k) = f_k`), needs no solve, and is the second local method behind
//! [`MpuField`](crate::MpuField) (see [`LocalMethod`](crate::LocalMethod)); it is also the
//! fallback of a node whose multiquadric system cannot be solved. Its gradient vanishes at the
//! data points (the classic flat spots of Shepard's method).

use isoscatter_core::Vector3;

/// Evaluates the modified Shepard interpolant of the points `(xs, ys, zs)` with values `fs` at
/// `x`, with support radius `rho` (use `f64::INFINITY` for the global method). Returns `None`
/// when no point lies within `rho` of `x`.
#[inline]
pub(crate) fn shepard(
    x: &[f64; 3],
    xs: &[f64],
    ys: &[f64],
    zs: &[f64],
    fs: &[f64],
    rho: f64,
) -> Option<(f64, Vector3)> {
    let inv_rho = 1.0 / rho;
    let (mut sw, mut swf) = (0.0, 0.0);
    let (mut gw, mut gwf) = (Vector3::zeros(), Vector3::zeros());
    for k in 0..xs.len() {
        let d = Vector3::new(x[0] - xs[k], x[1] - ys[k], x[2] - zs[k]);
        let d2 = d.norm_squared();
        if d2 == 0.0 {
            return Some((fs[k], Vector3::zeros()));
        }
        let dist = d2.sqrt();
        let u = 1.0 / dist - inv_rho;
        if u <= 0.0 {
            continue;
        }
        let w = u * u;
        // ∇w = 2u ∇(1/d) = -2u d / |d|³.
        let g = d * (-2.0 * u / (d2 * dist));
        sw += w;
        swf += w * fs[k];
        gw += g;
        gwf += g * fs[k];
    }
    if sw <= 0.0 {
        return None;
    }
    let s = swf / sw;
    Some((s, (gwf - gw * s) / sw))
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn interpolates_and_has_the_right_gradient() {
        let xs = [0.0, 1.0, 0.0, 0.3];
        let ys = [0.0, 0.0, 1.0, 0.4];
        let zs = [0.0, 0.2, 0.1, 0.9];
        let fs = [1.0, -2.0, 0.5, 3.0];
        for k in 0..4 {
            let (v, _) = shepard(&[xs[k], ys[k], zs[k]], &xs, &ys, &zs, &fs, 3.0).unwrap();
            assert_eq!(v, fs[k]);
        }
        let p = [0.4, 0.3, 0.35];
        let (_, g) = shepard(&p, &xs, &ys, &zs, &fs, 3.0).unwrap();
        for a in 0..3 {
            let (mut q, mut r) = (p, p);
            q[a] += 1e-6;
            r[a] -= 1e-6;
            let fd = (shepard(&q, &xs, &ys, &zs, &fs, 3.0).unwrap().0
                - shepard(&r, &xs, &ys, &zs, &fs, 3.0).unwrap().0)
                / 2e-6;
            assert_relative_eq!(fd, g[a], epsilon = 1e-6, max_relative = 1e-6);
        }
        assert!(shepard(&[10.0, 0.0, 0.0], &xs, &ys, &zs, &fs, 3.0).is_none());
    }
}
