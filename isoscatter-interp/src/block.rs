//! The terms of the local interpolants: one shared table of points (`[x, y, z]`, each data
//! point once) and, per term, the index of its point and its coefficient; and the multiquadric
//! sums over them, over fixed blocks of four terms: the generic code of the portable kernel
//! ([`Kernel::Portable`](crate::Kernel::Portable) off x86-64) and the reference the x86-64
//! kernels (`kernel/`) are tested against.
//!
//! A data point lies in about nine spheres of influence (the sphere's volume over the cell's at
//! `alpha = 0.75`), so storing its coordinates once and an index per term costs
//! 24 + 12 × 9 bytes a point instead of 32 × 9 (issue 16). The sums read the same coordinates
//! in the same order as from a copy: the results are bitwise those of the copied layout.

use std::ops::Range;

/// The point table and the terms (point index, coefficient: multiquadric `λ`, or the values
/// of a Shepard node).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Soa {
    /// The points, each once.
    pub pts: Vec<[f64; 3]>,
    /// Per term: the index of its point in `pts`.
    pub idx: Vec<u32>,
    /// Per term: its coefficient.
    pub l: Vec<f64>,
}

/// A borrowed range of the terms of a [`Soa`], with the whole point table.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SoaRef<'a> {
    /// The whole point table.
    pub pts: &'a [[f64; 3]],
    /// The terms' point indices.
    pub idx: &'a [u32],
    /// The terms' coefficients.
    pub l: &'a [f64],
}

impl Soa {
    /// Number of terms.
    pub(crate) fn len(&self) -> usize {
        self.idx.len()
    }
    /// Appends the points `pts` to the table and one term per point, with coefficients
    /// `coef` (tests and stand-alone interpolants: no point is shared).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(crate) fn push(&mut self, pts: &[[f64; 3]], coef: &[f64]) {
        for (p, c) in pts.iter().zip(coef) {
            self.idx.push(self.pts.len() as u32);
            self.pts.push(*p);
            self.l.push(*c);
        }
    }
    /// The terms of `r`.
    #[inline]
    pub(crate) fn get(&self, r: Range<usize>) -> SoaRef<'_> {
        SoaRef {
            pts: &self.pts,
            idx: &self.idx[r.clone()],
            l: &self.l[r],
        }
    }
}

impl<'a> SoaRef<'a> {
    /// Number of terms.
    #[inline]
    pub(crate) fn len(&self) -> usize {
        self.idx.len().min(self.l.len())
    }
    /// The point of term `k`.
    #[inline]
    pub(crate) fn point(&self, k: usize) -> &'a [f64; 3] {
        &self.pts[self.idx[k] as usize]
    }
    /// The modified Shepard interpolant of the terms (values in the coefficients) at `x`
    /// with support radius `rho` ([`shepard`](crate::shepard::shepard)). Out of line: the
    /// fallback is rare, and inlined it made the multiquadric path around it slower.
    #[inline(never)]
    pub(crate) fn shepard(
        &self,
        x: &[f64; 3],
        rho: f64,
    ) -> Option<(f64, isoscatter_core::Vector3)> {
        crate::shepard::shepard(x, self.len(), |k| (*self.point(k), self.l[k]), rho)
    }
    /// The coordinates of the terms `ks` (axis by axis) and their coefficients; past the end,
    /// coordinates 0 and coefficient 0 (which adds nothing).
    #[inline]
    pub(crate) fn gather<const N: usize>(&self, first: usize) -> ([[f64; N]; 3], [f64; N]) {
        let n = self.len();
        let mut p = [[0.0; N]; 3];
        let mut l = [0.0; N];
        for k in 0..N {
            if first + k < n {
                let q = self.point(first + k);
                p[0][k] = q[0];
                p[1][k] = q[1];
                p[2][k] = q[2];
                l[k] = self.l[first + k];
            }
        }
        (p, l)
    }
    /// The coordinates of the `N` terms from `first` (all in range) and their coefficients.
    #[inline]
    pub(crate) fn gather_full<const N: usize>(&self, first: usize) -> ([[f64; N]; 3], [f64; N]) {
        let idx: &[u32; N] = self.idx[first..first + N].try_into().expect("N terms");
        let l: [f64; N] = self.l[first..first + N].try_into().expect("N terms");
        let mut p = [[0.0; N]; 3];
        for k in 0..N {
            let q = &self.pts[idx[k] as usize];
            p[0][k] = q[0];
            p[1][k] = q[1];
            p[2][k] = q[2];
        }
        (p, l)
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
    let n = s.len();
    let full = n / LANES * LANES;
    let mut v = [0.0f64; LANES];
    let mut gx = [0.0f64; LANES];
    let mut gy = [0.0f64; LANES];
    let mut gz = [0.0f64; LANES];
    for first in (0..full).step_by(LANES) {
        let ([xb, yb, zb], lb) = s.gather_full::<LANES>(first);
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
    for k in 0..n - full {
        let (p, lt) = (s.point(full + k), s.l[full + k]);
        let (dx, dy, dz) = (x[0] - p[0], x[1] - p[1], x[2] - p[2]);
        let phi = (dx * dx + dy * dy + dz * dz + c2).sqrt();
        let q = lt / phi;
        v[k] += lt * phi;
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
    let n = s.len();
    let full = n / LANES * LANES;
    let mut v = [0.0f64; LANES];
    for first in (0..full).step_by(LANES) {
        let ([xb, yb, zb], lb) = s.gather_full::<LANES>(first);
        let dx: [f64; LANES] = std::array::from_fn(|k| x[0] - xb[k]);
        let dy: [f64; LANES] = std::array::from_fn(|k| x[1] - yb[k]);
        let dz: [f64; LANES] = std::array::from_fn(|k| x[2] - zb[k]);
        let phi: [f64; LANES] =
            std::array::from_fn(|k| (dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k] + c2).sqrt());
        for k in 0..LANES {
            v[k] += lb[k] * phi[k];
        }
    }
    for k in 0..n - full {
        let (p, lt) = (s.point(full + k), s.l[full + k]);
        let (dx, dy, dz) = (x[0] - p[0], x[1] - p[1], x[2] - p[2]);
        v[k] += lt * (dx * dx + dy * dy + dz * dz + c2).sqrt();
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
