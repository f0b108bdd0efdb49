//! [`Kernel`]: which instructions sum the multiquadric terms, chosen once per field from what
//! the CPU offers at run time, so that a default (x86-64 baseline) build still uses AVX2 or
//! AVX-512 where the machine has them.
//!
//! - [`Kernel::Portable`]: the blocked sums of `block.rs`; on x86-64 written with SSE2
//!   (`kernel/sse2.rs`, bitwise the same results as the generic code).
//! - [`Kernel::Avx2`]: `kernel/avx2.rs`: four points per step, the reciprocal square root
//!   from the single-precision estimate and three Newton steps.
//! - [`Kernel::Avx512`]: `kernel/avx512.rs`: eight points per step, the reciprocal square
//!   root from `vrsqrt14pd` and two Newton steps.
//!
//! The last two spend no square root and no division per term (the portable kernel spends
//! one of each, and the divider is what bounds it). Their results differ from `Portable`
//! by rounding (a few ulp per term), deterministically.
//!
//! This module is the crate's only `unsafe` code: the calls into `#[target_feature]`
//! functions (SSE2, always there on x86-64; AVX2/FMA and AVX-512F after the CPU was checked
//! for them; also the local solves of `dense.rs` compiled with AVX2).

#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;
#[cfg(target_arch = "x86_64")]
mod sse2;

use crate::block::SoaRef;

/// Calls the function `$f` of the module of kernel `$k` (resolved).
macro_rules! dispatch {
    ($k:expr, $f:ident($($arg:expr),*)) => {{
        #[cfg(target_arch = "x86_64")]
        {
            #[allow(unsafe_code)]
            match $k {
                Kernel::Avx512 => {
                    debug_assert!(Kernel::detect().1);
                    // SAFETY: a resolved `Avx512` means the CPU has AVX-512F (`resolve`).
                    unsafe { avx512::$f($($arg),*) }
                }
                Kernel::Avx2 => {
                    debug_assert!(Kernel::detect().0);
                    // SAFETY: a resolved `Avx2` means the CPU has AVX2 and FMA (`resolve`).
                    unsafe { avx2::$f($($arg),*) }
                }
                // SAFETY: SSE2 is part of the x86-64 baseline.
                _ => unsafe { sse2::$f($($arg),*) },
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            let _ = $k;
            crate::block::$f($($arg),*)
        }
    }};
}

/// Solves the bordered system of `ws.a` (`n × n`), `ws.p` (`n × q`) and `ws.f` (`n`): `λ`
/// into `ws.x[..n]`, the polynomial's coefficients into `poly[..q]`; returns
/// `max |residual| / scale` over all `n + q` rows of the bordered system (infinity when
/// anything is not finite), or `None` when the method does not apply (`q` not in `1..=4`,
/// `n <= q`, `P` of lower rank, `-B₂₂` not numerically positive definite).
pub(crate) fn nullspace_solve(
    ws: &mut crate::dense::Workspace,
    n: usize,
    q: usize,
    scale: f64,
    poly: &mut [f64; 4],
) -> Option<f64> {
    if n <= q {
        return None;
    }
    #[cfg(target_arch = "x86_64")]
    {
        if has_avx2() {
            return nullspace_avx2(ws, n, q, scale, poly);
        }
    }
    crate::dense::nullspace_dispatch(ws, n, q, scale, poly)
}

/// Whether this CPU has AVX2 (for the local solves, [`nullspace_avx2`]).
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn has_avx2() -> bool {
    std::arch::is_x86_feature_detected!("avx2")
}

/// [`crate::dense::nullspace_dispatch`] compiled with AVX2 (no FMA: the same roundings as
/// the baseline build, so the same bits).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
fn nullspace_avx2_imp(
    ws: &mut crate::dense::Workspace,
    n: usize,
    q: usize,
    scale: f64,
    poly: &mut [f64; 4],
) -> Option<f64> {
    crate::dense::nullspace_dispatch(ws, n, q, scale, poly)
}

/// [`crate::dense::nullspace_dispatch`] with AVX2; only after [`has_avx2`] said yes.
#[cfg(target_arch = "x86_64")]
#[inline]
pub(crate) fn nullspace_avx2(
    ws: &mut crate::dense::Workspace,
    n: usize,
    q: usize,
    scale: f64,
    poly: &mut [f64; 4],
) -> Option<f64> {
    debug_assert!(has_avx2());
    #[allow(unsafe_code)]
    // SAFETY: called only when `has_avx2()` (the caller checks).
    unsafe {
        nullspace_avx2_imp(ws, n, q, scale, poly)
    }
}

/// The instructions that evaluate the local multiquadrics ([`MpuOptions::kernel`]).
///
/// [`MpuOptions::kernel`]: crate::MpuOptions::kernel
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Kernel {
    /// The fastest kernel this CPU runs, detected when the field is built (the default).
    #[default]
    Auto,
    /// The baseline instruction set of the compilation target (SSE2 on x86-64): the same
    /// results on every machine that runs the same binary.
    Portable,
    /// AVX2 and FMA (x86-64): four points per step, reciprocal square roots from the
    /// single-precision estimate by Newton steps; each term within a few ulp of
    /// [`Portable`](Self::Portable). Needs `c² ≥ 1e-36` (unit-cube units) at every node,
    /// otherwise the field uses `Portable`.
    Avx2,
    /// AVX-512F (x86-64): eight points per step, reciprocal square roots from `vrsqrt14pd`
    /// by Newton steps; each term within a few ulp of [`Portable`](Self::Portable). Needs
    /// `c² ≥ 1e-300` at every node, otherwise the field uses `Portable`.
    Avx512,
}

impl Kernel {
    /// This kernel if the CPU runs it, otherwise the best one below it that the CPU runs
    /// (`Avx512` → `Avx2` → `Portable`); for [`Auto`](Self::Auto), the best kernel the CPU
    /// runs. Never `Auto`.
    pub fn resolve(self) -> Kernel {
        let (avx2, avx512) = Self::detect();
        match self {
            Kernel::Portable => Kernel::Portable,
            Kernel::Auto | Kernel::Avx512 if avx512 => Kernel::Avx512,
            Kernel::Auto | Kernel::Avx512 | Kernel::Avx2 if avx2 => Kernel::Avx2,
            _ => Kernel::Portable,
        }
    }

    /// [`resolve`](Self::resolve) for a field whose smallest squared Hardy constant is
    /// `min_c2`: `Avx2` needs `min_c2 ≥ 1e-36`, `Avx512` needs `min_c2 ≥ 1e-300`, and both
    /// give way to `Portable` below (or for NaN).
    pub(crate) fn resolve_for(self, min_c2: f64) -> Kernel {
        match self.resolve() {
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx2 if min_c2.is_nan() || min_c2 < avx2::MIN_C2 => Kernel::Portable,
            #[cfg(target_arch = "x86_64")]
            Kernel::Avx512 if min_c2.is_nan() || min_c2 < avx512::MIN_C2 => Kernel::Portable,
            k => k,
        }
    }

    /// Whether this CPU runs (AVX2 and FMA, AVX-512F).
    fn detect() -> (bool, bool) {
        #[cfg(target_arch = "x86_64")]
        {
            (
                std::arch::is_x86_feature_detected!("avx2")
                    && std::arch::is_x86_feature_detected!("fma"),
                std::arch::is_x86_feature_detected!("avx512f"),
            )
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            (false, false)
        }
    }

    /// `(Σ λ_k φ_k(x), Σ λ_k ∇φ_k(x))` over the points of `s`, `φ_k(x) = sqrt(|x - p_k|² + c2)`,
    /// `c2 > 0`. `self` is resolved ([`resolve_for`](Self::resolve_for)); `Auto` runs
    /// `Portable`.
    #[inline]
    pub(crate) fn multiquadric(self, x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> (f64, [f64; 3]) {
        dispatch!(self, multiquadric(x, s, c2))
    }

    /// `Σ λ_k φ_k(x)` alone: bitwise the value of [`multiquadric`](Self::multiquadric).
    #[inline]
    pub(crate) fn multiquadric_value(self, x: &[f64; 3], s: SoaRef<'_>, c2: f64) -> f64 {
        dispatch!(self, multiquadric_value(x, s, c2))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::block::{self, Soa};
    use isoscatter_core::datasets::Rng;
    use proptest::prelude::*;

    /// The kernels this CPU runs (resolved, distinct).
    fn available() -> Vec<Kernel> {
        let mut v = vec![Kernel::Portable];
        for k in [Kernel::Avx2, Kernel::Avx512] {
            if k.resolve() == k {
                v.push(k);
            } else {
                eprintln!("note: this CPU does not run {k:?}; that kernel is not tested here");
            }
        }
        v
    }

    /// Points in a ball of radius `scale` around `x`, coefficients of both signs.
    fn cloud(n: usize, seed: u64, scale: f64) -> (Soa, Vec<[f64; 3]>, Vec<f64>) {
        let mut r = Rng::new(seed);
        let pts: Vec<[f64; 3]> = (0..n)
            .map(|_| [0; 3].map(|_| r.range(-scale, scale)))
            .collect();
        let coef: Vec<f64> = (0..n).map(|_| r.range(-5.0, 5.0)).collect();
        let mut soa = Soa::default();
        soa.push(&pts, &coef);
        (soa, pts, coef)
    }

    /// The sums by the formula, and `Σ |λ_k| φ_k` (the scale of their rounding errors).
    fn reference(x: &[f64; 3], pts: &[[f64; 3]], coef: &[f64], c2: f64) -> (f64, [f64; 3], f64) {
        let (mut v, mut g, mut scale) = (0.0, [0.0; 3], 0.0);
        for (p, l) in pts.iter().zip(coef) {
            let d = [0, 1, 2].map(|a| x[a] - p[a]);
            let phi = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2] + c2).sqrt();
            v += l * phi;
            scale += l.abs() * phi;
            for a in 0..3 {
                g[a] += l * d[a] / phi;
            }
        }
        (v, g, scale)
    }

    #[test]
    fn every_kernel_matches_the_formula_for_every_tail_length() {
        let (soa, pts, coef) = cloud(41, 3, 0.1);
        let x = [0.02, -0.03, 0.05];
        for c2 in [1e-30, 1e-8, 6.25e-4, 0.3] {
            for k in available() {
                for n in 0..=41 {
                    let (v, g) = k.multiquadric(&x, soa.get(0..n), c2);
                    let (ev, eg, scale) = reference(&x, &pts[..n], &coef[..n], c2);
                    let gscale: f64 = coef[..n].iter().map(|l| l.abs()).sum();
                    assert!((v - ev).abs() <= 1e-14 * scale.max(1e-300), "{k:?} n={n}");
                    for a in 0..3 {
                        assert!(
                            (g[a] - eg[a]).abs() <= 1e-14 * gscale.max(1e-300),
                            "{k:?} n={n}"
                        );
                    }
                    let value = k.multiquadric_value(&x, soa.get(0..n), c2);
                    assert_eq!(value.to_bits(), v.to_bits(), "{k:?} n = {n}");
                }
            }
        }
    }

    #[test]
    fn the_portable_kernel_is_bitwise_the_generic_code() {
        let (soa, _, _) = cloud(37, 9, 1.0);
        let mut r = Rng::new(4);
        for _ in 0..200 {
            let x = [0; 3].map(|_| r.range(-1.5, 1.5));
            let n = (r.range(0.0, 38.0) as usize).min(37);
            let c2 = r.range(1e-6, 0.1);
            let (v, g) = Kernel::Portable.multiquadric(&x, soa.get(0..n), c2);
            let (bv, bg) = block::multiquadric(&x, soa.get(0..n), c2);
            assert_eq!(v.to_bits(), bv.to_bits());
            assert_eq!(g.map(f64::to_bits), bg.map(f64::to_bits));
            let bval = block::multiquadric_value(&x, soa.get(0..n), c2);
            assert_eq!(
                Kernel::Portable
                    .multiquadric_value(&x, soa.get(0..n), c2)
                    .to_bits(),
                bval.to_bits()
            );
        }
    }

    #[test]
    fn resolve_never_returns_auto_and_portable_stays_portable() {
        for k in [Kernel::Auto, Kernel::Portable, Kernel::Avx2, Kernel::Avx512] {
            assert_ne!(k.resolve(), Kernel::Auto);
            assert_ne!(k.resolve_for(1e-40), Kernel::Avx2);
            assert_eq!(k.resolve_for(1e-4), k.resolve());
            // Subnormal c² (c = 1e-160) and NaN: only the portable kernel.
            assert_eq!(k.resolve_for(1e-320), Kernel::Portable);
            assert_eq!(k.resolve_for(f64::NAN), Kernel::Portable);
            assert_eq!(k.resolve_for(1e-299), k.resolve().min_avx2_guard());
        }
        assert_eq!(Kernel::Portable.resolve(), Kernel::Portable);
        assert_eq!(Kernel::Auto.resolve(), Kernel::Avx512.resolve());
        assert_ne!(Kernel::Avx2.resolve(), Kernel::Avx512);
    }

    impl Kernel {
        /// `Avx2` gives way to `Portable` below 1e-36; the others keep their resolution.
        fn min_avx2_guard(self) -> Kernel {
            if self == Kernel::Avx2 {
                Kernel::Portable
            } else {
                self
            }
        }
    }

    /// At the smallest `c²` each kernel takes, it still matches the formula at the points
    /// themselves (`d² = c²`), where the NaN of a subnormal estimate would show.
    #[test]
    fn every_kernel_is_exact_at_its_smallest_c2() {
        let (soa, pts, coef) = cloud(19, 21, 1e-3);
        for k in available() {
            #[cfg(target_arch = "x86_64")]
            let c2 = match k {
                Kernel::Avx2 => avx2::MIN_C2,
                Kernel::Avx512 => avx512::MIN_C2,
                _ => 1e-320,
            };
            #[cfg(not(target_arch = "x86_64"))]
            let c2 = 1e-320;
            for p in &pts {
                let (v, g) = k.multiquadric(p, soa.get(0..19), c2);
                let (ev, _, scale) = reference(p, &pts, &coef, c2);
                assert!(v.is_finite() && g.iter().all(|x| x.is_finite()), "{k:?}");
                assert!((v - ev).abs() <= 1e-14 * scale, "{k:?}: {v} vs {ev}");
            }
        }
    }

    proptest! {
        /// Any scale of the points and of Hardy's constant (in unit-cube terms: spacing from
        /// 1e-6 to 1, c from 1e-17 to 3): the kernels agree with the formula to a few ulp of
        /// the sum of the magnitudes of the terms.
        #[test]
        fn kernels_agree_at_every_scale(
            n in 0usize..120,
            seed in 0u64..10_000,
            log_scale in -6.0f64..0.0,
            log_c in -17.0f64..0.5,
        ) {
            let scale = 10f64.powf(log_scale);
            let c2 = 10f64.powf(2.0 * log_c);
            let (soa, pts, coef) = cloud(n, seed, scale);
            let mut r = Rng::new(seed ^ 0x5eed);
            let x = [0; 3].map(|_| r.range(-2.0 * scale, 2.0 * scale));
            let (ev, eg, vs) = reference(&x, &pts, &coef, c2);
            let gs: f64 = coef.iter().map(|l| l.abs()).sum();
            for k in available() {
                let (v, g) = k.multiquadric(&x, soa.get(0..n), c2);
                prop_assert!((v - ev).abs() <= 1e-14 * vs.max(1e-300), "{:?}: {} vs {}", k, v, ev);
                for a in 0..3 {
                    prop_assert!((g[a] - eg[a]).abs() <= 1e-14 * gs.max(1e-300));
                }
            }
        }
    }
}
