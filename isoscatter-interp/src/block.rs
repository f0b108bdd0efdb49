//! The points of the local interpolants as a structure of arrays (`x`, `y`, `z`, coefficient),
//! and the multiquadric sums over them, over fixed blocks of four points: the generic code
//! of the portable kernel ([`Kernel::Portable`](crate::Kernel::Portable) off x86-64) and the
//! reference the x86-64 kernels (`kernel/`) are tested against.

use std::ops::Range;

/// Points and coefficients (multiquadric `λ`, or the values of a Shepard node).
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Soa {
    pub x: Vec<f64>,
    pub y: Vec<f64>,
    pub z: Vec<f64>,
    pub l: Vec<f64>,
}

/// A borrowed range of a [`Soa`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct SoaRef<'a> {
    pub x: &'a [f64],
    pub y: &'a [f64],
    pub z: &'a [f64],
    pub l: &'a [f64],
}

impl Soa {
    /// Reserves room for `n` more points.
    pub fn reserve_exact(&mut self, n: usize) {
        self.x.reserve_exact(n);
        self.y.reserve_exact(n);
        self.z.reserve_exact(n);
        self.l.reserve_exact(n);
    }
    /// Number of points.
    pub fn len(&self) -> usize {
        self.x.len()
    }
    /// Appends the points `pts` with coefficients `coef`.
    pub fn push(&mut self, pts: &[[f64; 3]], coef: &[f64]) {
        for (p, c) in pts.iter().zip(coef) {
            self.x.push(p[0]);
            self.y.push(p[1]);
            self.z.push(p[2]);
            self.l.push(*c);
        }
    }
    /// The points of `r`.
    #[inline]
    pub fn get(&self, r: Range<usize>) -> SoaRef<'_> {
        SoaRef {
            x: &self.x[r.clone()],
            y: &self.y[r.clone()],
            z: &self.z[r.clone()],
            l: &self.l[r],
        }
    }
}

/// Lanes of the sums: four independent partial sums per quantity, over fixed-size blocks of
/// four points, so that the compiler emits packed square roots, divisions and products (two
/// SSE2 registers per block; one AVX register where enabled).
const LANES: usize = 4;

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`, `φ_k(x) = sqrt(|x - p_k|² + c2)`: deterministic (fixed
/// order: lane `k mod 4` of the blocks, then the tail, then the lanes in order),
/// allocation-free.
#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
#[inline]
pub(crate) fn multiquadric(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    let n = s.x.len();
    let (xs, ys, zs, ls) = (&s.x[..n], &s.y[..n], &s.z[..n], &s.l[..n]);
    let (xb, xt) = xs.as_chunks::<LANES>();
    let (yb, yt) = ys.as_chunks::<LANES>();
    let (zb, zt) = zs.as_chunks::<LANES>();
    let (lb, lt) = ls.as_chunks::<LANES>();
    let mut v = [0.0f64; LANES];
    let mut gx = [0.0f64; LANES];
    let mut gy = [0.0f64; LANES];
    let mut gz = [0.0f64; LANES];
    for (((xb, yb), zb), lb) in xb.iter().zip(yb).zip(zb).zip(lb) {
        let dx: [f64; LANES] = std::array::from_fn(|k| x[0] - xb[k]);
        let dy: [f64; LANES] = std::array::from_fn(|k| x[1] - yb[k]);
        let dz: [f64; LANES] = std::array::from_fn(|k| x[2] - zb[k]);
        let phi: [f64; LANES] =
            std::array::from_fn(|k| (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k] + c2).sqrt());
        let q: [f64; LANES] = std::array::from_fn(|k| lb[k] / phi[k]);
        for k in 0..LANES {
            v[k] += lb[k] * phi[k];
            gx[k] += q[k] * dx[k];
            gy[k] += q[k] * dy[k];
            gz[k] += q[k] * dz[k];
        }
    }
    for k in 0..xt.len().min(yt.len()).min(zt.len()).min(lt.len()) {
        let (dx, dy, dz) = (x[0] - xt[k], x[1] - yt[k], x[2] - zt[k]);
        let phi = (dx * dx + dy * dy + dz * dz + c2).sqrt();
        let q = lt[k] / phi;
        v[k] += lt[k] * phi;
        gx[k] += q * dx;
        gy[k] += q * dy;
        gz[k] += q * dz;
    }
    let sum = |a: [f64; LANES]| (a[0] + a[1]) + (a[2] + a[3]);
    (sum(v), [sum(gx), sum(gy), sum(gz)])
}

#[cfg_attr(target_arch = "x86_64", allow(dead_code))]
/// `Σ λ_k φ_k(x)` alone (no division); the same terms in the same order as
/// [`multiquadric`], so the value is bitwise the same.
#[inline]
pub(crate) fn multiquadric_value(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> f64 {
    let n = s.x.len();
    let (xs, ys, zs, ls) = (&s.x[..n], &s.y[..n], &s.z[..n], &s.l[..n]);
    let (xb, xt) = xs.as_chunks::<LANES>();
    let (yb, yt) = ys.as_chunks::<LANES>();
    let (zb, zt) = zs.as_chunks::<LANES>();
    let (lb, lt) = ls.as_chunks::<LANES>();
    let mut v = [0.0f64; LANES];
    for (((xb, yb), zb), lb) in xb.iter().zip(yb).zip(zb).zip(lb) {
        let dx: [f64; LANES] = std::array::from_fn(|k| x[0] - xb[k]);
        let dy: [f64; LANES] = std::array::from_fn(|k| x[1] - yb[k]);
        let dz: [f64; LANES] = std::array::from_fn(|k| x[2] - zb[k]);
        let phi: [f64; LANES] =
            std::array::from_fn(|k| (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k] + c2).sqrt());
        for k in 0..LANES {
            v[k] += lb[k] * phi[k];
        }
    }
    for k in 0..xt.len().min(yt.len()).min(zt.len()).min(lt.len()) {
        let (dx, dy, dz) = (x[0] - xt[k], x[1] - yt[k], x[2] - zt[k]);
        v[k] += lt[k] * (dx * dx + dy * dy + dz * dz + c2).sqrt();
    }
    (v[0] + v[1]) + (v[2] + v[3])
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn sums_match_the_formula_and_each_other_for_every_tail_length() {
        let mut soa = Soa::default();
        let pts: Vec<[f64; 3]> = (0..23)
            .map(|i| {
                let t = i as f64;
                [(0.37 * t).sin(), (0.71 * t).cos(), 0.05 * t]
            })
            .collect();
        let coef: Vec<f64> = (0..23).map(|i| (i as f64 - 11.0) * 0.3).collect();
        soa.push(&pts, &coef);
        let x = [0.2, -0.4, 0.6];
        let c2 = 0.01;
        for n in 0..=23 {
            let (v, g) = multiquadric(&x, soa.get(0..n), c2);
            let (mut ev, mut eg) = (0.0, [0.0; 3]);
            for k in 0..n {
                let d = [0, 1, 2].map(|a| x[a] - pts[k][a]);
                let phi = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + c2).sqrt();
                ev += coef[k] * phi;
                for a in 0..3 {
                    eg[a] += coef[k] * d[a] / phi;
                }
            }
            assert_relative_eq!(v, ev, epsilon = 1e-13, max_relative = 1e-13);
            for a in 0..3 {
                assert_relative_eq!(g[a], eg[a], epsilon = 1e-13, max_relative = 1e-13);
            }
            let value = multiquadric_value(&x, soa.get(0..n), c2);
            assert_eq!(value.to_bits(), v.to_bits(), "n = {n}");
        }
    }
}
