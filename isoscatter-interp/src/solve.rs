//! The dense solve of one local multiquadric system, with its checks and its fallbacks.
//!
//! The multiquadric matrix `A_ij = sqrt(|p_i - p_j|² + c²)` is symmetric and indefinite (one
//! positive eigenvalue, the others negative: Micchelli 1986), and so is the system bordered by
//! the constant term. A Cholesky factorization does not apply; Bunch–Kaufman `LBLᵀ`
//! ([`Factorization::Lblt`]) exploits the symmetry, partial- and full-pivoting LU do not. The
//! default, partial-pivoting LU, was chosen by measurement (benchmark `factorization` and the
//! residuals over all nodes; see the crate docs).

use faer::linalg::solvers::{DenseSolveCore, FullPivLu, Lblt, PartialPivLu, Solve};
use faer::{Mat, Side};

/// The dense factorization that solves the local systems.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
#[non_exhaustive]
pub enum Factorization {
    /// Bunch–Kaufman `LBLᵀ` (faer's default pivoting), exploiting the symmetry.
    Lblt,
    /// LU with partial (row) pivoting (faster than faer's `LBLᵀ` at these sizes, with smaller
    /// residuals; see the crate docs); the default before [`NullSpace`](Self::NullSpace).
    PartialPivLu,
    /// LU with full pivoting (slowest, most robust; also the rescue of the other two).
    FullPivLu,
    /// The default: with a polynomial term, the null space of the side conditions
    /// (Householder QR of the polynomial block) and a Cholesky factorization of the
    /// projected multiquadric matrix, negative definite on it (Micchelli 1986): about a
    /// third of the bordered LU's arithmetic, no allocation, no pivoting. A system it does
    /// not apply to (no polynomial term, cross-validated `c`, coplanar points with a linear
    /// term, a pivot that is not positive) or whose residual fails the check is solved as
    /// with [`PartialPivLu`](Self::PartialPivLu) (refinement and rescue included).
    #[default]
    NullSpace,
}

/// How a local system was solved; counted in the field's statistics.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SolveStatus {
    /// The factorization's solution passed the residual check.
    Direct,
    /// One step of iterative refinement was needed to pass the check.
    Refined,
    /// The full-pivoting LU rescue passed the check after the chosen factorization failed.
    Rescued,
    /// No solve passed: the node falls back to a local modified Shepard interpolant of its
    /// points (which still interpolates them), never to NaN.
    Fallback,
}

/// The outcome of [`solve_checked`]: the solution and how it was found.
#[derive(Clone, Debug)]
pub(crate) struct Solved {
    pub x: Vec<f64>,
    pub status: SolveStatus,
    /// `max |b - A x|` relative to `scale`.
    pub residual: f64,
}

fn factor_and_solve(a: &Mat<f64>, b: &Mat<f64>, f: Factorization) -> Mat<f64> {
    let mut x = b.clone();
    match f {
        Factorization::Lblt => Lblt::new(a.as_ref(), Side::Lower).solve_in_place(&mut x),
        Factorization::PartialPivLu | Factorization::NullSpace => {
            PartialPivLu::new(a.as_ref()).solve_in_place(&mut x)
        }
        Factorization::FullPivLu => FullPivLu::new(a.as_ref()).solve_in_place(&mut x),
    }
    x
}

/// `max_i |b_i - (A x)_i| / scale`, or infinity when anything is not finite.
pub(crate) fn residual(a: &Mat<f64>, x: &Mat<f64>, b: &Mat<f64>, scale: f64) -> f64 {
    let n = a.nrows();
    let mut worst = 0.0f64;
    for i in 0..n {
        let mut s = b[(i, 0)];
        for j in 0..n {
            s -= a[(i, j)] * x[(j, 0)];
        }
        if !s.is_finite() {
            return f64::INFINITY;
        }
        worst = worst.max(s.abs());
    }
    worst / scale
}

/// The leave-one-out error of the interpolant of `b` by the system `A` (the first `n` rows
/// are the data, the rest a polynomial block): `Σ_{i<n} (x_i / (A⁻¹)_ii)²` with `x = A⁻¹ b`
/// (Rippa 1999: `x_i / (A⁻¹)_ii` is the residual at point `i` of the fit without it). One
/// partial-pivoting LU and its inverse; infinity when anything is not finite.
pub(crate) fn loo_error(a: &Mat<f64>, b: &Mat<f64>, n: usize) -> f64 {
    let lu = PartialPivLu::new(a.as_ref());
    let mut x = b.clone();
    lu.solve_in_place(&mut x);
    let inv = lu.inverse();
    let mut e = 0.0;
    for i in 0..n {
        let r = x[(i, 0)] / inv[(i, i)];
        e += r * r;
    }
    if e.is_finite() {
        e
    } else {
        f64::INFINITY
    }
}

/// Solves `A x = b` (A symmetric, both triangles stored) with `f`, checks the residual against
/// `tol * scale`, refines once, rescues with full-pivoting LU, and reports
/// [`SolveStatus::Fallback`] (with `x` zero) when all of that fails. `NullSpace` is
/// partial-pivoting LU here (its own solve is `dense.rs`, tried before).
pub(crate) fn solve_checked(
    a: &Mat<f64>,
    b: &Mat<f64>,
    f: Factorization,
    scale: f64,
    tol: f64,
) -> Solved {
    let n = a.nrows();
    let to_vec = |x: &Mat<f64>| (0..n).map(|i| x[(i, 0)]).collect::<Vec<f64>>();
    let attempt = |f: Factorization| {
        let x = factor_and_solve(a, b, f);
        let r = residual(a, &x, b, scale);
        (x, r)
    };
    let (x, r) = attempt(f);
    if r <= tol {
        return Solved {
            x: to_vec(&x),
            status: SolveStatus::Direct,
            residual: r,
        };
    }
    // One step of iterative refinement: x += A⁻¹ (b - A x).
    if r.is_finite() {
        let mut res = Mat::<f64>::zeros(n, 1);
        for i in 0..n {
            let mut s = b[(i, 0)];
            for j in 0..n {
                s -= a[(i, j)] * x[(j, 0)];
            }
            res[(i, 0)] = s;
        }
        let d = factor_and_solve(a, &res, f);
        let x2 = Mat::<f64>::from_fn(n, 1, |i, _| x[(i, 0)] + d[(i, 0)]);
        let r2 = residual(a, &x2, b, scale);
        if r2 <= tol {
            return Solved {
                x: to_vec(&x2),
                status: SolveStatus::Refined,
                residual: r2,
            };
        }
    }
    if f != Factorization::FullPivLu {
        let (x3, r3) = attempt(Factorization::FullPivLu);
        if r3 <= tol {
            return Solved {
                x: to_vec(&x3),
                status: SolveStatus::Rescued,
                residual: r3,
            };
        }
    }
    Solved {
        x: vec![0.0; n],
        status: SolveStatus::Fallback,
        residual: r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_factorization_solves_a_small_indefinite_system() {
        // [[0, 1], [1, 0]]: no Cholesky, no unpivoted LDLᵀ.
        let a = Mat::from_fn(2, 2, |i, j| if i == j { 0.0 } else { 1.0 });
        let b = Mat::from_fn(2, 1, |i, _| (i + 1) as f64);
        for f in [
            Factorization::Lblt,
            Factorization::PartialPivLu,
            Factorization::FullPivLu,
        ] {
            let s = solve_checked(&a, &b, f, 1.0, 1e-12);
            assert_eq!(s.status, SolveStatus::Direct);
            assert_eq!(s.x, vec![2.0, 1.0]);
        }
    }

    #[test]
    fn a_singular_system_falls_back_without_nan() {
        let a = Mat::from_fn(3, 3, |_, _| 1.0);
        let b = Mat::from_fn(3, 1, |i, _| i as f64);
        let s = solve_checked(&a, &b, Factorization::Lblt, 2.0, 1e-10);
        assert_eq!(s.status, SolveStatus::Fallback);
        assert!(s.x.iter().all(|v| v.is_finite()));
    }
}
