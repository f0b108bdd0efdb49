//! [`HardyRbf`]: Hardy's multiquadric interpolant over a small point set (the paper's §5),
//! `H(x) = Σ λ_i sqrt(|x - p_i|² + c²) (+ a)`.

use crate::block::Soa;
use crate::error::InterpError;
use crate::kernel::Kernel;
use crate::shepard::shepard;
use crate::solve::{solve_checked, Factorization, SolveStatus};
use faer::Mat;
use isoscatter_core::{HardyConstant, Point3, ScalarField, Vector3};

/// How a local multiquadric interpolant is fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardyOptions {
    /// Hardy's constant `c`: fixed, or a factor of the mean nearest-neighbour distance of the
    /// fitted points. Unit-cube units.
    pub c: HardyConstant,
    /// Add a constant term `a` with the side condition `Σ λ_i = 0` (reproduces constants
    /// exactly). Without it, `H = f̄ + Σ λ_i φ_i` with `f̄` the mean of the fitted values.
    pub constant_term: bool,
    /// The dense factorization.
    pub factorization: Factorization,
    /// A solve is accepted when `max |f - A λ| <= tolerance × (value spread of the points)`.
    pub tolerance: f64,
}

impl Default for HardyOptions {
    fn default() -> Self {
        Self {
            c: isoscatter_core::Params::default().hardy_c,
            constant_term: false,
            factorization: Factorization::default(),
            tolerance: 1e-9,
        }
    }
}

/// The result of fitting one local system (shared by [`HardyRbf`] and the MPU nodes).
#[derive(Clone, Debug)]
pub(crate) struct LocalFit {
    /// One coefficient per point (all 0 on [`SolveStatus::Fallback`]).
    pub lambdas: Vec<f64>,
    /// The constant added to the sum (the constant term, or the mean value).
    pub offset: f64,
    /// Hardy's constant used.
    pub c: f64,
    pub status: SolveStatus,
    pub residual: f64,
}

/// The mean nearest-neighbour distance of `pts` (brute force: `pts` is a local set), in any
/// dimension `D` (3 for the volume, 2 for the plane).
pub(crate) fn mean_nearest_neighbour<const D: usize>(pts: &[[f64; D]]) -> f64 {
    let n = pts.len();
    if n < 2 {
        return 0.0;
    }
    let mut sum = 0.0;
    for i in 0..n {
        let mut best = f64::INFINITY;
        for j in 0..n {
            if i != j {
                let d2 = dist2(&pts[i], &pts[j]);
                best = best.min(d2);
            }
        }
        sum += best.sqrt();
    }
    sum / n as f64
}

#[inline]
fn dist2<const D: usize>(a: &[f64; D], b: &[f64; D]) -> f64 {
    let mut s = 0.0;
    for k in 0..D {
        let d = a[k] - b[k];
        s += d * d;
    }
    s
}

/// Hardy's constant for the points `pts` under `rule`.
pub(crate) fn hardy_c<const D: usize>(
    rule: HardyConstant,
    pts: &[[f64; D]],
) -> Result<f64, InterpError> {
    let c = match rule {
        HardyConstant::Fixed(c) => c,
        HardyConstant::NearestNeighbour(f) => {
            if !(f.is_finite() && f > 0.0) {
                return Err(InterpError::BadHardyConstant(f));
            }
            let c = f * mean_nearest_neighbour(pts);
            // One point, or only coincident points: any positive c serves; take the factor.
            if c > 0.0 {
                c
            } else {
                f
            }
        }
        _ => return Err(InterpError::BadHardyConstant(f64::NAN)),
    };
    if c.is_finite() && c > 0.0 {
        Ok(c)
    } else {
        Err(InterpError::BadHardyConstant(c))
    }
}

/// Fits the multiquadric interpolant of `values` at `pts` (any dimension `D`).
pub(crate) fn fit_local<const D: usize>(
    pts: &[[f64; D]],
    values: &[f64],
    opts: &HardyOptions,
) -> Result<LocalFit, InterpError> {
    let n = pts.len();
    let c = hardy_c(opts.c, pts)?;
    let mean = values.iter().sum::<f64>() / n.max(1) as f64;
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let spread = hi - lo;
    if n == 0 || spread <= 0.0 || !spread.is_finite() {
        // Constant data: the interpolant is the constant, exactly.
        return Ok(LocalFit {
            lambdas: vec![0.0; n],
            offset: if n == 0 { 0.0 } else { mean },
            c,
            status: SolveStatus::Direct,
            residual: 0.0,
        });
    }
    let c2 = c * c;
    let m = if opts.constant_term { n + 1 } else { n };
    let mut a = Mat::<f64>::zeros(m, m);
    for j in 0..n {
        a[(j, j)] = c;
        for i in j + 1..n {
            let v = (dist2(&pts[i], &pts[j]) + c2).sqrt();
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
    if opts.constant_term {
        for i in 0..n {
            a[(i, n)] = 1.0;
            a[(n, i)] = 1.0;
        }
    }
    let b = Mat::<f64>::from_fn(m, 1, |i, _| if i < n { values[i] - mean } else { 0.0 });
    let s = solve_checked(&a, &b, opts.factorization, spread, opts.tolerance);
    let mut x = s.x;
    let offset = if opts.constant_term && s.status != SolveStatus::Fallback {
        mean + x[n]
    } else {
        mean
    };
    x.truncate(n);
    Ok(LocalFit {
        lambdas: x,
        offset,
        c,
        status: s.status,
        residual: s.residual,
    })
}

/// Hardy's multiquadric interpolant over a small point set:
/// `H(x) = a + Σ λ_i sqrt(|x - p_i|² + c²)`, interpolating `H(p_i) = f_i`.
///
/// The dense system is solved with faer ([`Factorization`]), its residual checked, refined
/// once and rescued by full-pivoting LU when needed; a system that still fails (coincident
/// points, say) makes the interpolant a modified Shepard one of the same points
/// ([`status`](Self::status) says [`SolveStatus::Fallback`]): it still interpolates, and never
/// returns NaN. It evaluates with [`Kernel::Portable`] (the blended
/// [`MpuField`](crate::MpuField) picks its kernel from the CPU).
///
/// # Examples
/// ```
/// use isoscatter_core::{Point3, ScalarField};
/// use isoscatter_interp::{HardyOptions, HardyRbf};
/// let pts: Vec<Point3> = (0..20)
///     .map(|i| Point3::new((i % 3) as f64 * 0.1, (i / 3 % 3) as f64 * 0.1, (i / 9) as f64 * 0.1))
///     .collect();
/// let vals: Vec<f64> = pts.iter().map(|p| p.x + 2.0 * p.y - p.z).collect();
/// let h = HardyRbf::fit(&pts, &vals, &HardyOptions::default())?;
/// for (p, v) in pts.iter().zip(&vals) {
///     assert!((h.value(p) - v).abs() < 1e-9);
/// }
/// # Ok::<(), isoscatter_interp::InterpError>(())
/// ```
///
/// # Performance
/// Fitting is O(n³) (one dense factorization); evaluation O(n).
#[derive(Clone, Debug)]
pub struct HardyRbf {
    points: Soa,
    lambdas: Vec<f64>,
    offset: f64,
    c: f64,
    status: SolveStatus,
    residual: f64,
}

impl HardyRbf {
    /// Fits the interpolant of `values` at `points`.
    ///
    /// # Errors
    /// [`InterpError::Empty`], [`InterpError::LengthMismatch`], [`InterpError::NonFinite`],
    /// [`InterpError::BadHardyConstant`].
    pub fn fit(
        points: &[Point3],
        values: &[f64],
        opts: &HardyOptions,
    ) -> Result<Self, InterpError> {
        crate::mpu::validate(points, values)?;
        let pts: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let fit = fit_local(&pts, values, opts)?;
        let mut soa = Soa::default();
        let coef = if fit.status == SolveStatus::Fallback {
            values
        } else {
            &fit.lambdas[..]
        };
        soa.push(&pts, coef);
        Ok(Self {
            points: soa,
            lambdas: fit.lambdas,
            offset: fit.offset,
            c: fit.c,
            status: fit.status,
            residual: fit.residual,
        })
    }

    /// Hardy's constant used.
    pub fn c(&self) -> f64 {
        self.c
    }
    /// The coefficients `λ_i`, one per point.
    pub fn lambdas(&self) -> &[f64] {
        &self.lambdas
    }
    /// The constant `a` added to the sum.
    pub fn constant(&self) -> f64 {
        self.offset
    }
    /// How the system was solved.
    pub fn status(&self) -> SolveStatus {
        self.status
    }
    /// The relative residual `max |f - A λ| / (value spread)` of the accepted solve.
    pub fn residual(&self) -> f64 {
        self.residual
    }
}

impl ScalarField for HardyRbf {
    fn value_and_gradient(&self, p: &Point3) -> (f64, Vector3) {
        let x = [p.x, p.y, p.z];
        if self.status == SolveStatus::Fallback {
            return shepard(&x, self.points.get(0..self.points.len()), f64::INFINITY)
                .unwrap_or((self.offset, Vector3::zeros()));
        }
        let (v, g) = Kernel::Portable.multiquadric(
            &x,
            self.points.get(0..self.points.len()),
            self.c * self.c,
        );
        (self.offset + v, Vector3::from(g))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::Rng;

    fn cloud(n: usize, seed: u64, s: f64) -> Vec<Point3> {
        let mut r = Rng::new(seed);
        (0..n)
            .map(|_| Point3::new(r.uniform() * s, r.uniform() * s, r.uniform() * s))
            .collect()
    }

    #[test]
    fn interpolates_with_and_without_constant_term_for_every_factorization() {
        let pts = cloud(80, 1, 0.2);
        let vals: Vec<f64> = pts.iter().map(|p| (7.0 * p.x).sin() + p.y * p.z).collect();
        for constant_term in [false, true] {
            for factorization in [
                Factorization::Lblt,
                Factorization::PartialPivLu,
                Factorization::FullPivLu,
            ] {
                for c in [
                    HardyConstant::Fixed(0.025),
                    HardyConstant::NearestNeighbour(0.815),
                ] {
                    let o = HardyOptions {
                        c,
                        constant_term,
                        factorization,
                        tolerance: 1e-9,
                    };
                    let h = HardyRbf::fit(&pts, &vals, &o).unwrap();
                    assert_ne!(h.status(), SolveStatus::Fallback);
                    for (p, v) in pts.iter().zip(&vals) {
                        assert!((h.value(p) - v).abs() < 1e-8, "{o:?}");
                    }
                    if constant_term {
                        let s: f64 = h.lambdas().iter().sum();
                        assert!(s.abs() < 1e-6 * h.lambdas().iter().map(|l| l.abs()).sum::<f64>());
                    }
                }
            }
        }
    }

    #[test]
    fn constant_term_reproduces_constants_exactly() {
        let pts = cloud(30, 2, 0.1);
        for constant_term in [false, true] {
            let o = HardyOptions {
                constant_term,
                ..HardyOptions::default()
            };
            let h = HardyRbf::fit(&pts, &[4.5; 30], &o).unwrap();
            assert_eq!(h.value(&Point3::new(0.3, 0.2, 0.9)), 4.5);
        }
    }

    #[test]
    fn coincident_points_fall_back_to_shepard_without_nan() {
        let mut pts = cloud(20, 3, 0.1);
        pts[5] = pts[4];
        let mut vals: Vec<f64> = (0..20).map(|i| i as f64).collect();
        vals[5] = vals[4];
        vals[4] = -1.0;
        let h = HardyRbf::fit(&pts, &vals, &HardyOptions::default()).unwrap();
        assert_eq!(h.status(), SolveStatus::Fallback);
        let (v, g) = h.value_and_gradient(&Point3::new(0.05, 0.05, 0.05));
        assert!(v.is_finite() && g.iter().all(|x| x.is_finite()));
        assert_eq!(h.value(&pts[7]), 7.0);
    }

    #[test]
    fn gradient_matches_central_differences() {
        let pts = cloud(50, 4, 0.3);
        let vals: Vec<f64> = pts
            .iter()
            .map(|p| p.x * p.x - p.y + (3.0 * p.z).cos())
            .collect();
        let h = HardyRbf::fit(&pts, &vals, &HardyOptions::default()).unwrap();
        let p = Point3::new(0.13, 0.17, 0.11);
        let g = h.gradient(&p);
        for a in 0..3 {
            let mut e = Vector3::zeros();
            e[a] = 1e-6;
            let fd = (h.value(&(p + e)) - h.value(&(p - e))) / 2e-6;
            assert!(
                (fd - g[a]).abs() < 1e-5 * (1.0 + g.norm()),
                "{fd} vs {}",
                g[a]
            );
        }
    }
}
