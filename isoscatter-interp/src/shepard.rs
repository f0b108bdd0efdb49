//! The local modified Shepard interpolant (Franke & Nielson 1980): inverse-distance weights
//! `w_k(x) = (1/d_k - 1/ρ)²` for `d_k = |x - p_k| < ρ`, `S(x) = Σ w_k f_k / Σ w_k`.
//!
//! It interpolates (`S(p_k) = f_k`), needs no solve, and is the second local method behind
//! [`MpuField`](crate::MpuField) (see [`LocalMethod`](crate::LocalMethod)); it is also the
//! fallback of a node whose multiquadric system cannot be solved. Its gradient vanishes at the
//! data points (the classic flat spots of Shepard's method).

use isoscatter_core::Vector;

/// Evaluates the modified Shepard interpolant of `n` points (`term(k)` = the point and its
/// value) at `x`, with support radius `rho` (`f64::INFINITY` for the global method), in any
/// dimension. Returns `None` when no point lies within `rho` of `x`.
#[inline]
pub(crate) fn shepard<const D: usize>(
    x: &[f64; D],
    n: usize,
    term: impl Fn(usize) -> ([f64; D], f64),
    rho: f64,
) -> Option<(f64, Vector<D>)> {
    let inv_rho = 1.0 / rho;
    let (mut sw, mut swf) = (0.0, 0.0);
    let (mut gw, mut gwf) = (Vector::<D>::zeros(), Vector::<D>::zeros());
    for k in 0..n {
        let (p, fk) = term(k);
        let d = Vector::<D>::from_fn(|a, _| x[a] - p[a]);
        let d2 = d.norm_squared();
        if d2 == 0.0 {
            return Some((fk, Vector::<D>::zeros()));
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
        swf += w * fk;
        gw += g;
        gwf += g * fk;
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
        let pts: Vec<[f64; 3]> = (0..4).map(|k| [xs[k], ys[k], zs[k]]).collect();
        let mut b = crate::block::Soa::default();
        b.push(&pts, &fs);
        let s = b.get(0..4);
        let sh = |p: &[f64; 3]| shepard(p, 4, |k| (*s.point(k), s.l[k]), 3.0);
        for k in 0..4 {
            let (v, _) = sh(&[xs[k], ys[k], zs[k]]).unwrap();
            assert_eq!(v, fs[k]);
        }
        let p = [0.4, 0.3, 0.35];
        let (_, g) = sh(&p).unwrap();
        for a in 0..3 {
            let (mut q, mut r) = (p, p);
            q[a] += 1e-6;
            r[a] -= 1e-6;
            let fd = (sh(&q).unwrap().0 - sh(&r).unwrap().0) / 2e-6;
            assert_relative_eq!(fd, g[a], epsilon = 1e-6, max_relative = 1e-6);
        }
        assert!(sh(&[10.0, 0.0, 0.0]).is_none());
    }
}
