//! The portable kernel on x86-64: the blocked sums of `block.rs` written with SSE2 (the
//! x86-64 baseline, so no detection is needed), two registers per block of four points.
//! The same operations in the same order as the generic code, so **bitwise** its results,
//! but packed whatever the optimizer decides (the generic code's packing came and went with
//! inlining; measured: 1.5× slower when it went). The functions are `#[target_feature]`
//! (SSE2) so that the intrinsics are safe to call; SSE2 is always there on x86-64; the loads
//! are bounds-checked `_mm_set_pd` of points gathered through the terms' indices.

use crate::block::SoaRef;
use std::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_cvtsd_f64, _mm_div_pd, _mm_mul_pd, _mm_set1_pd, _mm_set_pd,
    _mm_setzero_pd, _mm_sqrt_pd, _mm_sub_pd, _mm_unpackhi_pd,
};

/// `a[o], a[o + 1]` as one register (low lane first).
#[inline]
#[target_feature(enable = "sse2")]
fn pair(a: &[f64; 4], o: usize) -> __m128d {
    _mm_set_pd(a[o + 1], a[o])
}

/// The lanes of two registers, in order.
#[inline]
#[target_feature(enable = "sse2")]
fn lanes(a: __m128d, b: __m128d) -> [f64; 4] {
    [
        _mm_cvtsd_f64(a),
        _mm_cvtsd_f64(_mm_unpackhi_pd(a, a)),
        _mm_cvtsd_f64(b),
        _mm_cvtsd_f64(_mm_unpackhi_pd(b, b)),
    ]
}

/// Two points' `x - p` per axis and `φ = sqrt(((dx² + dy²) + dz²) + c²)`.
#[inline]
#[target_feature(enable = "sse2")]
fn terms(x: &[__m128d; 3], c2: __m128d, p: [__m128d; 3]) -> ([__m128d; 3], __m128d) {
    let d = [
        _mm_sub_pd(x[0], p[0]),
        _mm_sub_pd(x[1], p[1]),
        _mm_sub_pd(x[2], p[2]),
    ];
    let sq = |a: usize| _mm_mul_pd(d[a], d[a]);
    let phi = _mm_sqrt_pd(_mm_add_pd(_mm_add_pd(_mm_add_pd(sq(0), sq(1)), sq(2)), c2));
    (d, phi)
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`; with `GRAD = false` the value alone (the gradient is
/// zero), from the same operations, so bitwise the same value.
#[inline]
#[target_feature(enable = "sse2")]
fn sums<const GRAD: bool>(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    let xv = x.map(|a| _mm_set1_pd(a));
    let c2v = _mm_set1_pd(c2);
    let mut v = [_mm_setzero_pd(); 2];
    let mut g = [[_mm_setzero_pd(); 2]; 3];
    let n = s.len();
    let full = n / 4 * 4;
    for first in (0..full).step_by(4) {
        let ([xb, yb, zb], lb) = s.gather_full::<4>(first);
        for h in 0..2 {
            let o = 2 * h;
            let (d, phi) = terms(&xv, c2v, [pair(&xb, o), pair(&yb, o), pair(&zb, o)]);
            let l = pair(&lb, o);
            v[h] = _mm_add_pd(v[h], _mm_mul_pd(l, phi));
            if GRAD {
                let q = _mm_div_pd(l, phi);
                for a in 0..3 {
                    g[a][h] = _mm_add_pd(g[a][h], _mm_mul_pd(q, d[a]));
                }
            }
        }
    }
    let mut v = lanes(v[0], v[1]);
    let mut g = g.map(|ga| lanes(ga[0], ga[1]));
    for k in 0..n - full {
        let j = full + k;
        let (p, lj) = (s.point(j), s.l[j]);
        let (dx, dy, dz) = (x[0] - p[0], x[1] - p[1], x[2] - p[2]);
        let phi = (dx * dx + dy * dy + dz * dz + c2).sqrt();
        v[k] += lj * phi;
        if GRAD {
            let q = lj / phi;
            g[0][k] += q * dx;
            g[1][k] += q * dy;
            g[2][k] += q * dz;
        }
    }
    let sum = |a: [f64; 4]| (a[0] + a[1]) + (a[2] + a[3]);
    (sum(v), g.map(sum))
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`: bitwise [`crate::block::multiquadric`].
#[inline]
#[target_feature(enable = "sse2")]
pub(crate) fn multiquadric(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    sums::<true>(x, s, c2)
}

/// `Σ λ_k φ_k(x)` alone: bitwise the value of [`multiquadric`].
#[inline]
#[target_feature(enable = "sse2")]
pub(crate) fn multiquadric_value(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> f64 {
    sums::<false>(x, s, c2).0
}
