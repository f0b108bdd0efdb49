//! The multiquadric sums with AVX-512 (x86-64): eight points per step (gathered through the
//! terms' point indices, the last step padded with `λ = 0`), and the reciprocal square root `r = 1/sqrt(d²)` from `vrsqrt14pd` (relative
//! error below 2⁻¹⁴) refined by two Newton steps `r ← r (3/2 - d²/2 r²)` (error about
//! 2⁻⁵², a few ulp with rounding): `φ = d² r` and `∇φ = r (x - p)`. No square root and no
//! division, which the baseline kernel spends two divider operations per point on.
//!
//! The sums are not bitwise those of the portable kernel (different rounding: fused
//! multiply-adds, the refined reciprocal), but they are deterministic: fixed lanes `k mod 8`,
//! reduced in a fixed order; the value alone is bitwise the value of the sums with gradient.
//!
//! No `unsafe` inside; the crate documents the one call site that enters these functions
//! after the CPU was checked for the feature.

use crate::block::SoaRef;
use std::arch::x86_64::{
    __m512d, _mm512_fmadd_pd, _mm512_fnmadd_pd, _mm512_mul_pd, _mm512_reduce_add_pd,
    _mm512_rsqrt14_pd, _mm512_set1_pd, _mm512_set_pd, _mm512_setzero_pd, _mm512_sub_pd,
};

/// The smallest `c²` this kernel takes: `vrsqrt14pd` treats subnormal inputs as zero (its
/// estimate is then infinite and `φ = d² r` NaN), and the Newton steps square the estimate, so
/// `d² ≥ c²` must be a normal number with `1 / d²` finite, with room to spare. Below it the
/// field uses the portable kernel ([`Kernel::resolve_for`](super::Kernel::resolve_for)).
pub(crate) const MIN_C2: f64 = 1e-300;

/// The lanes of one step.
const LANES: usize = 8;

/// Eight values as one register (lane `k` holds `a[k]`).
#[inline]
#[target_feature(enable = "avx512f")]
fn reg(a: &[f64; LANES]) -> __m512d {
    _mm512_set_pd(a[7], a[6], a[5], a[4], a[3], a[2], a[1], a[0])
}

/// One step's inputs: `x - p` per axis and `λ`, for the terms `i..i + 8` gathered through
/// their point indices (past the end: coordinates 0 and `λ = 0`, which adds nothing, as the
/// masked loads of the copied layout gave).
#[inline]
#[target_feature(enable = "avx512f")]
fn load(x: &[__m512d; 3], s: &SoaRef<'_>, i: usize) -> ([__m512d; 3], __m512d) {
    let ([px, py, pz], l) = if i + LANES <= s.len() {
        s.gather_full::<LANES>(i)
    } else {
        s.gather::<LANES>(i)
    };
    (
        [
            _mm512_sub_pd(x[0], reg(&px)),
            _mm512_sub_pd(x[1], reg(&py)),
            _mm512_sub_pd(x[2], reg(&pz)),
        ],
        reg(&l),
    )
}

/// `1 / sqrt(d2)` per lane and `d2 ≥ c² > 0`: the 14-bit estimate and two Newton steps.
#[inline]
#[target_feature(enable = "avx512f")]
fn rsqrt(d2: __m512d) -> __m512d {
    let half_d2 = _mm512_mul_pd(d2, _mm512_set1_pd(0.5));
    let three_halves = _mm512_set1_pd(1.5);
    let mut r = _mm512_rsqrt14_pd(d2);
    for _ in 0..2 {
        let rr = _mm512_mul_pd(r, r);
        r = _mm512_mul_pd(r, _mm512_fnmadd_pd(half_d2, rr, three_halves));
    }
    r
}

/// `|d|² + c²` per lane.
#[inline]
#[target_feature(enable = "avx512f")]
fn norm2(d: &[__m512d; 3], c2: __m512d) -> __m512d {
    _mm512_fmadd_pd(
        d[0],
        d[0],
        _mm512_fmadd_pd(d[1], d[1], _mm512_fmadd_pd(d[2], d[2], c2)),
    )
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`; with `GRAD = false` the value alone (the gradient is
/// zero), from the same operations, so bitwise the same value.
#[inline]
#[target_feature(enable = "avx512f")]
fn sums<const GRAD: bool>(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    let xv = x.map(|a| _mm512_set1_pd(a));
    let c2v = _mm512_set1_pd(c2);
    let mut v = _mm512_setzero_pd();
    let mut g = [_mm512_setzero_pd(); 3];
    let mut i = 0;
    while i < s.len() {
        let (d, l) = load(&xv, &s, i);
        let d2 = norm2(&d, c2v);
        let r = rsqrt(d2);
        v = _mm512_fmadd_pd(l, _mm512_mul_pd(d2, r), v);
        if GRAD {
            let q = _mm512_mul_pd(l, r);
            for a in 0..3 {
                g[a] = _mm512_fmadd_pd(q, d[a], g[a]);
            }
        }
        i += LANES;
    }
    (
        _mm512_reduce_add_pd(v),
        g.map(|ga| _mm512_reduce_add_pd(ga)),
    )
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`, as [`crate::block::multiquadric`].
#[target_feature(enable = "avx512f")]
pub(crate) fn multiquadric(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    sums::<true>(x, s, c2)
}

/// `Σ λ_k φ_k(x)` alone: bitwise the value of [`multiquadric`].
#[target_feature(enable = "avx512f")]
pub(crate) fn multiquadric_value(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> f64 {
    sums::<false>(x, s, c2).0
}
