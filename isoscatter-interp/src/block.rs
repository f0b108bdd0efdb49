//! The points of the local interpolants as a structure of arrays (`x`, `y`, `z`, coefficient),
//! and the multiquadric sums over them, written in passes over short chunks so that the
//! square roots and divisions vectorize (SSE2, the x86-64 baseline).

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

const CHUNK: usize = 32;

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`, `φ_k(x) = sqrt(|x - p_k|² + c2)`: deterministic (fixed
/// order), allocation-free (stack chunks).
#[inline]
pub(crate) fn multiquadric(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    let mut phi = [0.0f64; CHUNK];
    let mut q = [0.0f64; CHUNK];
    let (mut v0, mut v1) = (0.0, 0.0);
    let (mut gx0, mut gx1, mut gy0, mut gy1, mut gz0, mut gz1) = (0.0, 0.0, 0.0, 0.0, 0.0, 0.0);
    let n = s.x.len();
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        let (xs, ys, zs, ls) = (
            &s.x[start..start + m],
            &s.y[start..start + m],
            &s.z[start..start + m],
            &s.l[start..start + m],
        );
        let (phi, q) = (&mut phi[..m], &mut q[..m]);
        for k in 0..m {
            let dx = x[0] - xs[k];
            let dy = x[1] - ys[k];
            let dz = x[2] - zs[k];
            phi[k] = (dx * dx + dy * dy + dz * dz + c2).sqrt();
        }
        for k in 0..m {
            q[k] = ls[k] / phi[k];
        }
        let mut k = 0;
        while k + 1 < m {
            v0 += ls[k] * phi[k];
            v1 += ls[k + 1] * phi[k + 1];
            gx0 += q[k] * (x[0] - xs[k]);
            gx1 += q[k + 1] * (x[0] - xs[k + 1]);
            gy0 += q[k] * (x[1] - ys[k]);
            gy1 += q[k + 1] * (x[1] - ys[k + 1]);
            gz0 += q[k] * (x[2] - zs[k]);
            gz1 += q[k + 1] * (x[2] - zs[k + 1]);
            k += 2;
        }
        if k < m {
            v0 += ls[k] * phi[k];
            gx0 += q[k] * (x[0] - xs[k]);
            gy0 += q[k] * (x[1] - ys[k]);
            gz0 += q[k] * (x[2] - zs[k]);
        }
        start += m;
    }
    (v0 + v1, [gx0 + gx1, gy0 + gy1, gz0 + gz1])
}

/// `Σ λ_k φ_k(x)` alone (no division); the same terms in the same order as
/// [`multiquadric`], so the value is bitwise the same.
#[inline]
pub(crate) fn multiquadric_value(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> f64 {
    let mut phi = [0.0f64; CHUNK];
    let (mut v0, mut v1) = (0.0, 0.0);
    let n = s.x.len();
    let mut start = 0;
    while start < n {
        let m = CHUNK.min(n - start);
        let (xs, ys, zs, ls) = (
            &s.x[start..start + m],
            &s.y[start..start + m],
            &s.z[start..start + m],
            &s.l[start..start + m],
        );
        let phi = &mut phi[..m];
        for k in 0..m {
            let dx = x[0] - xs[k];
            let dy = x[1] - ys[k];
            let dz = x[2] - zs[k];
            phi[k] = (dx * dx + dy * dy + dz * dz + c2).sqrt();
        }
        let mut k = 0;
        while k + 1 < m {
            v0 += ls[k] * phi[k];
            v1 += ls[k + 1] * phi[k + 1];
            k += 2;
        }
        if k < m {
            v0 += ls[k] * phi[k];
        }
        start += m;
    }
    v0 + v1
}
