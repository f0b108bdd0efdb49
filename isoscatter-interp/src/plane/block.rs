//! The points of the local interpolants in the plane as a structure of arrays (`x`, `y`,
//! coefficient), and the sums over them: the multiquadric (over fixed blocks of four points,
//! so that the square roots and divisions vectorize) and the modified Shepard fallback (the
//! volume's generic [`shepard`](crate::shepard::shepard)). The 2D twin of the volume's
//! `block` module.

use isoscatter_core::plane::Vector2;
use std::ops::Range;

/// Points and coefficients (multiquadric `λ`, or the values of a Shepard node).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Soa2 {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub l: Vec<f64>,
}

/// A borrowed range of a [`Soa2`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Soa2Ref<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub l: &'a [f64],
}

impl Soa2 {
    /// Reserves room for `n` more points.
    pub(crate) fn reserve_exact(&mut self, n: usize) {
        self.x.reserve_exact(n);
        self.y.reserve_exact(n);
        self.l.reserve_exact(n);
    }
    /// Number of points.
    pub(crate) fn len(&self) -> usize {
        self.x.len()
    }
    /// Appends the point `p` with coefficient `coef`.
    pub(crate) fn push(&mut self, p: &[f64; 2], coef: f64) {
        self.x.push(p[0]);
        self.y.push(p[1]);
        self.l.push(coef);
    }
    /// The points of `r`.
    #[inline]
    pub(crate) fn get(&self, r: Range<usize>) -> Soa2Ref<'_> {
        Soa2Ref {
            x: &self.x[r.clone()],
            y: &self.y[r.clone()],
            l: &self.l[r],
        }
    }
}

impl Soa2Ref<'_> {
    /// The modified Shepard interpolant of the points (values in the coefficients) at `x`
    /// with support radius `rho` ([`shepard`](crate::shepard::shepard)).
    #[inline]
    pub(crate) fn shepard(&self, x: &[f64; 2], rho: f64) -> Option<(f64, Vector2)> {
        crate::shepard::shepard(
            x,
            self.x.len(),
            |k| ([self.x[k], self.y[k]], self.l[k]),
            rho,
        )
    }
}

/// Lanes of the sums: four independent partial sums per quantity, over fixed-size blocks of
/// four points, so that the compiler emits packed square roots, divisions and products (the
/// volume's kernel with one coordinate fewer).
const LANES: usize = 4;

/// `s` as blocks of [`LANES`] values and the tail.
#[inline(always)]
fn blocks(s: &[f64]) -> (impl Iterator<Item = &[f64; LANES]>, &[f64]) {
    let it = s.chunks_exact(LANES);
    let tail = it.remainder();
    (
        it.map(|c| <&[f64; LANES]>::try_from(c).expect("chunks_exact yields LANES values")),
        tail,
    )
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`, `φ_k(x) = sqrt(|x - p_k|² + c2)`: deterministic (fixed
/// order: lane `k mod 4` of the blocks, then the tail, then the lanes in order),
/// allocation-free.
#[inline]
pub(crate) fn multiquadric(x: &[f64; 2], s: Soa2Ref<'_>, c2: f64) -> (f64, [f64; 2]) {
    let n = s.x.len();
    let (xs, ys, ls) = (&s.x[..n], &s.y[..n], &s.l[..n]);
    let (xb, xt) = blocks(xs);
    let (yb, yt) = blocks(ys);
    let (lb, lt) = blocks(ls);
    let mut v = [0.0f64; LANES];
    let mut gx = [0.0f64; LANES];
    let mut gy = [0.0f64; LANES];
    for ((xb, yb), lb) in xb.zip(yb).zip(lb) {
        let dx: [f64; LANES] = std::array::from_fn(|k| x[0] - xb[k]);
        let dy: [f64; LANES] = std::array::from_fn(|k| x[1] - yb[k]);
        let phi: [f64; LANES] =
            std::array::from_fn(|k| (dx[k] * dx[k] + dy[k] * dy[k] + c2).sqrt());
        let q: [f64; LANES] = std::array::from_fn(|k| lb[k] / phi[k]);
        for k in 0..LANES {
            v[k] += lb[k] * phi[k];
            gx[k] += q[k] * dx[k];
            gy[k] += q[k] * dy[k];
        }
    }
    for k in 0..xt.len().min(yt.len()).min(lt.len()) {
        let (dx, dy) = (x[0] - xt[k], x[1] - yt[k]);
        let phi = (dx * dx + dy * dy + c2).sqrt();
        let q = lt[k] / phi;
        v[k] += lt[k] * phi;
        gx[k] += q * dx;
        gy[k] += q * dy;
    }
    let sum = |a: [f64; LANES]| (a[0] + a[1]) + (a[2] + a[3]);
    (sum(v), [sum(gx), sum(gy)])
}

/// `Σ λ_k φ_k(x)` alone (no division); the same terms in the same order as
/// [`multiquadric`], so the value is bitwise the same.
#[inline]
pub(crate) fn multiquadric_value(x: &[f64; 2], s: Soa2Ref<'_>, c2: f64) -> f64 {
    let n = s.x.len();
    let (xs, ys, ls) = (&s.x[..n], &s.y[..n], &s.l[..n]);
    let (xb, xt) = blocks(xs);
    let (yb, yt) = blocks(ys);
    let (lb, lt) = blocks(ls);
    let mut v = [0.0f64; LANES];
    for ((xb, yb), lb) in xb.zip(yb).zip(lb) {
        let dx: [f64; LANES] = std::array::from_fn(|k| x[0] - xb[k]);
        let dy: [f64; LANES] = std::array::from_fn(|k| x[1] - yb[k]);
        let phi: [f64; LANES] =
            std::array::from_fn(|k| (dx[k] * dx[k] + dy[k] * dy[k] + c2).sqrt());
        for k in 0..LANES {
            v[k] += lb[k] * phi[k];
        }
    }
    for k in 0..xt.len().min(yt.len()).min(lt.len()) {
        let (dx, dy) = (x[0] - xt[k], x[1] - yt[k]);
        v[k] += lt[k] * (dx * dx + dy * dy + c2).sqrt();
    }
    (v[0] + v[1]) + (v[2] + v[3])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn soa(pts: &[[f64; 2]], l: &[f64]) -> Soa2 {
        let mut s = Soa2::default();
        for (p, c) in pts.iter().zip(l) {
            s.push(p, *c);
        }
        s
    }

    #[test]
    fn multiquadric_sums_match_the_formula_and_each_other() {
        let pts: Vec<[f64; 2]> = (0..77)
            .map(|k| [(k as f64 * 0.37).sin(), (k as f64 * 0.91).cos()])
            .collect();
        let l: Vec<f64> = (0..77).map(|k| (k as f64 * 1.3).sin()).collect();
        let s = soa(&pts, &l);
        let x = [0.2, -0.1];
        let c2 = 0.01;
        let (v, g) = multiquadric(&x, s.get(0..77), c2);
        let mut ev = 0.0;
        let mut eg = [0.0; 2];
        for (p, c) in pts.iter().zip(&l) {
            let phi = ((x[0] - p[0]).powi(2) + (x[1] - p[1]).powi(2) + c2).sqrt();
            ev += c * phi;
            eg[0] += c * (x[0] - p[0]) / phi;
            eg[1] += c * (x[1] - p[1]) / phi;
        }
        assert_relative_eq!(v, ev, epsilon = 1e-12);
        assert_relative_eq!(g[0], eg[0], epsilon = 1e-12);
        assert_relative_eq!(g[1], eg[1], epsilon = 1e-12);
        assert_eq!(
            multiquadric_value(&x, s.get(0..77), c2).to_bits(),
            v.to_bits()
        );
    }

    #[test]
    fn shepard_interpolates_and_has_the_right_gradient() {
        let pts = [[0.0, 0.0], [1.0, 0.2], [0.1, 1.0], [0.3, 0.4]];
        let fs = [1.0, -2.0, 0.5, 3.0];
        let s = soa(&pts, &fs);
        let sh = |p: &[f64; 2]| s.get(0..4).shepard(p, 3.0);
        for k in 0..4 {
            assert_eq!(sh(&pts[k]).unwrap().0, fs[k]);
        }
        let p = [0.4, 0.3];
        let (_, g) = sh(&p).unwrap();
        for a in 0..2 {
            let (mut q, mut r) = (p, p);
            q[a] += 1e-6;
            r[a] -= 1e-6;
            let fd = (sh(&q).unwrap().0 - sh(&r).unwrap().0) / 2e-6;
            assert_relative_eq!(fd, g[a], epsilon = 1e-6, max_relative = 1e-6);
        }
        assert!(sh(&[10.0, 0.0]).is_none());
    }
}
