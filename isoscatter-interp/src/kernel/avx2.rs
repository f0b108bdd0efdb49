//! The multiquadric sums with AVX2 and FMA (x86-64 without AVX-512): four points per step
//! and the reciprocal square root `r = 1/sqrt(d²)` from the single-precision estimate
//! `rsqrtps` (relative error below 1.5 × 2⁻¹²) refined by three Newton steps in double
//! precision `r ← r (3/2 - d²/2 r²)` (error about 2⁻⁵², a few ulp with rounding):
//! `φ = d² r`, `∇φ = r (x - p)`, no square root and no division.
//!
//! The estimate needs `d²` in the range of `f32`: `d² ≥ c²` must be at least
//! [`MIN_C2`]; the field falls back to the portable kernel otherwise
//! ([`Kernel::resolve_for`](super::Kernel::resolve_for)). Deterministic: fixed lanes
//! `k mod 4`, reduced in a fixed order; the value alone is bitwise the value of the sums with
//! gradient. No `unsafe` inside: the loads are `_mm256_set_pd` of blocks of four gathered through the
//! terms' point indices (the last block padded with `λ = 0`, which adds nothing).

use crate::block::SoaRef;
use std::arch::x86_64::{
    __m256d, _mm256_castpd256_pd128, _mm256_cvtpd_ps, _mm256_cvtps_pd, _mm256_extractf128_pd,
    _mm256_fmadd_pd, _mm256_fnmadd_pd, _mm256_mul_pd, _mm256_set1_pd, _mm256_set_pd,
    _mm256_setzero_pd, _mm256_sub_pd, _mm_cvtsd_f64, _mm_rsqrt_ps, _mm_unpackhi_pd,
};

/// The smallest `c²` whose `d² ≥ c²` the single-precision estimate takes (well above the
/// smallest normal `f32`, 1.2e-38, so that the estimate is a normal number).
pub(crate) const MIN_C2: f64 = 1e-36;

/// The lanes of one step.
const LANES: usize = 4;

/// Four values as one register (lane `k` holds `a[k]`).
#[inline]
#[target_feature(enable = "avx2,fma")]
fn reg(a: &[f64; LANES]) -> __m256d {
    _mm256_set_pd(a[3], a[2], a[1], a[0])
}

/// One step's `x - p` per axis, `λ` and `d² = |x - p|² + c²`, for the four points of the
/// blocks `p` (x, y, z) and `l`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn load(
    x: &[__m256d; 3],
    c2: __m256d,
    p: [&[f64; LANES]; 3],
    l: &[f64; LANES],
) -> ([__m256d; 3], __m256d, __m256d) {
    let d = [
        _mm256_sub_pd(x[0], reg(p[0])),
        _mm256_sub_pd(x[1], reg(p[1])),
        _mm256_sub_pd(x[2], reg(p[2])),
    ];
    let d2 = _mm256_fmadd_pd(
        d[0],
        d[0],
        _mm256_fmadd_pd(d[1], d[1], _mm256_fmadd_pd(d[2], d[2], c2)),
    );
    (d, reg(l), d2)
}

/// The terms of `s` as blocks of four (x, y, z, λ), gathered through their point indices,
/// the last one padded with `λ = 0` (which adds nothing) and coordinates 0.
#[inline]
fn for_each_block(s: &SoaRef<'_>, mut f: impl FnMut([&[f64; LANES]; 3], &[f64; LANES])) {
    let n = s.len();
    let full = n / LANES * LANES;
    for first in (0..full).step_by(LANES) {
        let ([x, y, z], l) = s.gather_full::<LANES>(first);
        f([&x, &y, &z], &l);
    }
    if full < n {
        let ([x, y, z], l) = s.gather::<LANES>(full);
        f([&x, &y, &z], &l);
    }
}

/// `1 / sqrt(d2)` per lane, `d2 ≥ MIN_C2`: the single-precision estimate and three Newton
/// steps.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn rsqrt(d2: __m256d) -> __m256d {
    let half_d2 = _mm256_mul_pd(d2, _mm256_set1_pd(0.5));
    let three_halves = _mm256_set1_pd(1.5);
    let mut r = _mm256_cvtps_pd(_mm_rsqrt_ps(_mm256_cvtpd_ps(d2)));
    for _ in 0..3 {
        let rr = _mm256_mul_pd(r, r);
        r = _mm256_mul_pd(r, _mm256_fnmadd_pd(half_d2, rr, three_halves));
    }
    r
}

/// `(a0 + a1) + (a2 + a3)`.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn sum(a: __m256d) -> f64 {
    let lo = _mm256_castpd256_pd128(a);
    let hi = _mm256_extractf128_pd::<1>(a);
    (_mm_cvtsd_f64(lo) + _mm_cvtsd_f64(_mm_unpackhi_pd(lo, lo)))
        + (_mm_cvtsd_f64(hi) + _mm_cvtsd_f64(_mm_unpackhi_pd(hi, hi)))
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`, `c2 ≥ MIN_C2`; with `GRAD = false` the value alone (the
/// gradient is zero), from the same operations, so bitwise the same value.
#[inline]
#[target_feature(enable = "avx2,fma")]
fn sums<const GRAD: bool>(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    let xv = [
        _mm256_set1_pd(x[0]),
        _mm256_set1_pd(x[1]),
        _mm256_set1_pd(x[2]),
    ];
    let c2v = _mm256_set1_pd(c2);
    let mut v = _mm256_setzero_pd();
    let mut g = [_mm256_setzero_pd(); 3];
    for_each_block(&s, |p, l| {
        let (d, l, d2) = load(&xv, c2v, p, l);
        let r = rsqrt(d2);
        v = _mm256_fmadd_pd(l, _mm256_mul_pd(d2, r), v);
        if GRAD {
            let q = _mm256_mul_pd(l, r);
            for a in 0..3 {
                g[a] = _mm256_fmadd_pd(q, d[a], g[a]);
            }
        }
    });
    (sum(v), [sum(g[0]), sum(g[1]), sum(g[2])])
}

/// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))`, as [`crate::block::multiquadric`], `c2 ≥ MIN_C2`.
#[target_feature(enable = "avx2,fma")]
pub(crate) fn multiquadric(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
    sums::<true>(x, s, c2)
}

/// `Σ λ_k φ_k(x)` alone: bitwise the value of [`multiquadric`].
#[target_feature(enable = "avx2,fma")]
pub(crate) fn multiquadric_value(x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> f64 {
    sums::<false>(x, s, c2).0
}
