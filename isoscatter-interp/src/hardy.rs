//! [`HardyRbf`]: Hardy's multiquadric interpolant over a small point set (the paper's §5),
//! `H(x) = Σ λ_i sqrt(|x - p_i|² + c²) (+ a)`.

use crate::block::Soa;
use crate::dense::Workspace;
use crate::error::InterpError;
use crate::kernel::nullspace_solve;
use crate::kernel::Kernel;
use crate::placement::dist2;
use crate::solve::{solve_checked, Factorization, SolveStatus};
use faer::Mat;
use isoscatter_core::{HardyConstant, Point3, ScalarField, Vector3};
use std::cell::RefCell;

/// The polynomial term added to each local multiquadric, with the side conditions that make
/// the bordered system square (`Pᵀλ = 0`, the standard saddle-point formulation).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, PartialOrd, Ord)]
#[non_exhaustive]
pub enum Polynomial {
    /// No polynomial: `H = f̄ + Σ λ_i φ_i` with `f̄` the mean of the fitted values (which
    /// reproduces constants exactly as well; the default before the linear term).
    None,
    /// A constant `a`, with `Σ λ_i = 0`.
    Constant,
    /// A linear polynomial `a + b·(x - x̄)` (`x̄` the centroid of the points), with
    /// `Σ λ_i = 0` and `Σ λ_i (p_i - x̄) = 0`: reproduces linear functions exactly. Needs the
    /// points to span the space (a node whose points are coplanar fails its solve and is
    /// retried, see [`MpuStats::retried`](crate::MpuStats::retried)). The default: measured
    /// more accurate between the data points (crate docs).
    #[default]
    Linear,
}

/// How a local multiquadric interpolant is fitted.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HardyOptions {
    /// Hardy's constant `c`: fixed, a factor of the mean nearest-neighbour distance of the
    /// fitted points, or the best of a ladder of such factors by leave-one-out
    /// cross-validation. Unit-cube units.
    pub c: HardyConstant,
    /// The polynomial term.
    pub polynomial: Polynomial,
    /// The dense factorization.
    pub factorization: Factorization,
    /// A solve is accepted when `max |f - A λ| <= tolerance × (value spread of the points)`.
    pub tolerance: f64,
}

impl Default for HardyOptions {
    fn default() -> Self {
        Self {
            c: isoscatter_core::Params::default().hardy_c,
            polynomial: Polynomial::Linear,
            factorization: Factorization::default(),
            tolerance: 1e-9,
        }
    }
}

/// Hardy's factor (0.815 × the mean nearest-neighbour distance): the retry of a node whose
/// solve failed with the chosen `c` (the best-conditioned rule measured), before the Shepard
/// fallback.
pub(crate) const RETRY_FACTOR: f64 = 0.815;

/// The result of fitting one local system (shared by [`HardyRbf`] and the MPU nodes).
#[derive(Clone, Debug)]
pub(crate) struct LocalFit {
    /// One coefficient per point (all 0 on [`SolveStatus::Fallback`]).
    pub lambdas: Vec<f64>,
    /// The constant added to the sum (the constant term, or the mean value), at `anchor`.
    pub offset: f64,
    /// The gradient `b` of the linear term `b·(x - anchor)` (zero without one; the first
    /// `D` entries are used).
    pub slope: [f64; 3],
    /// Where the linear term is zero (the centroid of the points).
    pub anchor: [f64; 3],
    /// Hardy's constant used.
    pub c: f64,
    pub status: SolveStatus,
    pub residual: f64,
    /// Whether the fit is the Hardy retry of a failed one.
    pub retried: bool,
}

/// The mean nearest-neighbour distance of `pts` (brute force: `pts` is a local set), in any
/// dimension `D` (3 for the volume, 2 for the plane).
pub(crate) fn mean_nearest_neighbour<const D: usize>(pts: &[[f64; D]]) -> f64 {
    let n = pts.len();
    if n < 2 {
        return 0.0;
    }
    // Each pair once (|a - b|² is |b - a|², bitwise): half the distances of the plain loop,
    // the same minima, summed in the same order.
    let mut stack = [f64::INFINITY; 128];
    let mut heap = Vec::new();
    let best: &mut [f64] = if n <= stack.len() {
        &mut stack[..n]
    } else {
        heap.resize(n, f64::INFINITY);
        &mut heap
    };
    for i in 0..n {
        for j in i + 1..n {
            let d2 = dist2(&pts[i], &pts[j]);
            best[i] = best[i].min(d2);
            best[j] = best[j].min(d2);
        }
    }
    let mut sum = 0.0;
    for b in best.iter() {
        sum += b.sqrt();
    }
    sum / n as f64
}

/// The most candidates a rule can give ([`HardyConstant::CrossValidated`] allows 16 steps).
const MAX_CANDIDATES: usize = 16;

/// The candidate constants of `rule` for the points `pts` (one for `Fixed` and
/// `NearestNeighbour`), smallest first, and how many there are.
pub(crate) fn hardy_candidates<const D: usize>(
    rule: HardyConstant,
    pts: &[[f64; D]],
) -> Result<([f64; MAX_CANDIDATES], usize), InterpError> {
    let mut out = [0.0; MAX_CANDIDATES];
    let check = |c: f64| {
        if c.is_finite() && c > 0.0 {
            Ok(c)
        } else {
            Err(InterpError::BadHardyConstant(c))
        }
    };
    if let HardyConstant::Fixed(c) = rule {
        out[0] = check(c)?;
        return Ok((out, 1));
    }
    candidates_from(rule, mean_nearest_neighbour(pts))
}

/// [`hardy_candidates`] of a rule that is not [`HardyConstant::Fixed`], from the mean
/// nearest-neighbour distance `h` of the points.
fn candidates_from(
    rule: HardyConstant,
    h: f64,
) -> Result<([f64; MAX_CANDIDATES], usize), InterpError> {
    let mut out = [0.0; MAX_CANDIDATES];
    let check = |c: f64| {
        if c.is_finite() && c > 0.0 {
            Ok(c)
        } else {
            Err(InterpError::BadHardyConstant(c))
        }
    };
    let mut n = 0;
    for f in rule.factors() {
        if n == MAX_CANDIDATES || !(f.is_finite() && f > 0.0) {
            return Err(InterpError::BadHardyConstant(f));
        }
        // One point, or only coincident points: any positive c serves; take the factor.
        let c = f * h;
        out[n] = check(if c > 0.0 { c } else { f })?;
        n += 1;
    }
    if n == 0 {
        return Err(InterpError::BadHardyConstant(f64::NAN));
    }
    Ok((out, n))
}

/// Hardy's constant for the points `pts` under `rule` (the first candidate of a
/// cross-validated rule).
pub(crate) fn hardy_c<const D: usize>(
    rule: HardyConstant,
    pts: &[[f64; D]],
) -> Result<f64, InterpError> {
    hardy_candidates(rule, pts).map(|(c, _)| c[0])
}

/// The system of the local fit: `A` (bordered by the polynomial block) and the right-hand
/// side. `pts` are relative to their centroid when there is a linear term.
fn system<const D: usize>(
    pts: &[[f64; D]],
    centred: &[f64],
    c: f64,
    polynomial: Polynomial,
    a: &mut Mat<f64>,
    b: &mut Mat<f64>,
    anchor: &[f64; D],
) {
    let n = pts.len();
    let q = match polynomial {
        Polynomial::None => 0,
        Polynomial::Constant => 1,
        Polynomial::Linear => 1 + D,
    };
    let m = n + q;
    a.resize_with(m, m, |_, _| 0.0);
    b.resize_with(m, 1, |_, _| 0.0);
    let c2 = c * c;
    for j in 0..n {
        a[(j, j)] = c;
        for i in j + 1..n {
            let v = (dist2(&pts[i], &pts[j]) + c2).sqrt();
            a[(i, j)] = v;
            a[(j, i)] = v;
        }
    }
    if q > 0 {
        for i in 0..n {
            a[(i, n)] = 1.0;
            a[(n, i)] = 1.0;
            for k in 1..q {
                let v = pts[i][k - 1] - anchor[k - 1];
                a[(i, n + k)] = v;
                a[(n + k, i)] = v;
            }
        }
        for i in n..m {
            for j in n..m {
                a[(i, j)] = 0.0;
            }
        }
    }
    for i in 0..m {
        b[(i, 0)] = if i < n { centred[i] } else { 0.0 };
    }
}

thread_local! {
    /// Each thread's buffers for [`fit_nullspace`].
    static WORKSPACE: RefCell<Workspace> = RefCell::new(Workspace::default());
}

/// The fit by [`Factorization::NullSpace`]: the squared distances once (for the nearest
/// neighbours and the matrix: the same values as [`mean_nearest_neighbour`] and
/// [`system`]), then [`nullspace_solve`]. `None` when that declines or fails the residual
/// check (the caller then solves as before). `q`: the polynomial's columns, `1` or `1 + D`.
#[allow(clippy::too_many_arguments)]
fn fit_nullspace<const D: usize>(
    ws: &mut Workspace,
    pts: &[[f64; D]],
    values: &[f64],
    mean: f64,
    spread: f64,
    anchor: &[f64; D],
    q: usize,
    opts: &HardyOptions,
) -> Result<Option<LocalFit>, InterpError> {
    let n = pts.len();
    ws.coords.clear();
    for k in 0..D {
        ws.coords.extend(pts.iter().map(|p| p[k]));
    }
    // Every entry of `A` is written before it is read: sized, not cleared.
    if ws.a.len() < n * n {
        ws.a.resize(n * n, 0.0);
    }
    ws.best.clear();
    let nn = !matches!(opts.c, HardyConstant::Fixed(_));
    for (j, col) in ws.a[..n * n].chunks_exact_mut(n).enumerate() {
        for k in 0..D {
            let pk = pts[j][k];
            let xs = &ws.coords[k * n..(k + 1) * n];
            if k == 0 {
                for (e, &x) in col.iter_mut().zip(xs) {
                    let d = x - pk;
                    *e = d * d;
                }
            } else {
                for (e, &x) in col.iter_mut().zip(xs) {
                    let d = x - pk;
                    *e += d * d;
                }
            }
        }
        if nn {
            // The nearest other point's squared distance: a min over the column without its
            // diagonal, in four lanes (min is exact, so any order gives the same value).
            col[j] = f64::INFINITY;
            let mut lanes = [f64::INFINITY; 4];
            let mut chunks = col.chunks_exact(4);
            for c in &mut chunks {
                for (l, &e) in lanes.iter_mut().zip(c) {
                    *l = l.min(e);
                }
            }
            let mut best = lanes[0].min(lanes[1]).min(lanes[2].min(lanes[3]));
            for &e in chunks.remainder() {
                best = best.min(e);
            }
            col[j] = 0.0;
            ws.best.push(best);
        }
    }
    let c = match opts.c {
        HardyConstant::Fixed(c) => hardy_candidates(HardyConstant::Fixed(c), pts)?.0[0],
        rule => {
            let mut sum = 0.0;
            for b in &ws.best {
                sum += b.sqrt();
            }
            candidates_from(rule, sum / n as f64)?.0[0]
        }
    };
    // The multiquadric below the diagonal, mirrored above it (the square roots are the
    // costly part: once a pair).
    let c2 = c * c;
    for j in 0..n {
        let col = &mut ws.a[j * n..(j + 1) * n];
        col[j] = c;
        for e in &mut col[j + 1..] {
            *e = (*e + c2).sqrt();
        }
    }
    for j in 1..n {
        for i in 0..j {
            ws.a[j * n + i] = ws.a[i * n + j];
        }
    }
    ws.p.clear();
    ws.p.resize(n, 1.0);
    for k in 0..q - 1 {
        ws.p.extend(pts.iter().map(|p| p[k] - anchor[k]));
    }
    ws.f.clear();
    ws.f.extend(values.iter().map(|v| v - mean));
    let mut poly = [0.0; 4];
    let residual = match nullspace_solve(ws, n, q, spread, &mut poly) {
        Some(r) if r <= opts.tolerance => r,
        _ => return Ok(None),
    };
    let mut slope = [0.0; 3];
    if q == 1 + D {
        slope[..D].copy_from_slice(&poly[1..1 + D]);
    }
    if !slope.iter().all(|v| v.is_finite()) {
        slope = [0.0; 3];
    }
    let mut anchor3 = [0.0; 3];
    anchor3[..D].copy_from_slice(anchor);
    Ok(Some(LocalFit {
        lambdas: ws.x[..n].to_vec(),
        offset: mean + poly[0],
        slope,
        anchor: anchor3,
        c,
        status: SolveStatus::Direct,
        residual,
        retried: false,
    }))
}

/// Fits the multiquadric interpolant of `values` at `pts` (any dimension `D`).
pub(crate) fn fit_local<const D: usize>(
    pts: &[[f64; D]],
    values: &[f64],
    opts: &HardyOptions,
) -> Result<LocalFit, InterpError> {
    let n = pts.len();
    let q = match opts.polynomial {
        Polynomial::None => 0,
        Polynomial::Constant => 1,
        Polynomial::Linear => 1 + D,
    };
    let nullspace = opts.factorization == Factorization::NullSpace
        && q > 0
        && n > q
        && !matches!(opts.c, HardyConstant::CrossValidated { .. });
    if nullspace {
        let mean = values.iter().sum::<f64>() / n as f64;
        let (lo, hi) = values
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
                (l.min(v), h.max(v))
            });
        let spread = hi - lo;
        if spread > 0.0 && spread.is_finite() {
            let mut anchor = [0.0; D];
            for p in pts {
                for k in 0..D {
                    anchor[k] += p[k];
                }
            }
            for a in &mut anchor {
                *a /= n as f64;
            }
            let fit = WORKSPACE.with(|ws| {
                fit_nullspace(
                    &mut ws.borrow_mut(),
                    pts,
                    values,
                    mean,
                    spread,
                    &anchor,
                    q,
                    opts,
                )
            })?;
            if let Some(fit) = fit {
                return Ok(fit);
            }
        }
    }
    let (cands, ncand) = hardy_candidates(opts.c, pts)?;
    let mean = values.iter().sum::<f64>() / n.max(1) as f64;
    let (lo, hi) = values
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    let spread = hi - lo;
    let mut anchor = [0.0; D];
    if n > 0 {
        for p in pts {
            for k in 0..D {
                anchor[k] += p[k];
            }
        }
        for a in &mut anchor {
            *a /= n as f64;
        }
    }
    let mut anchor3 = [0.0; 3];
    anchor3[..D].copy_from_slice(&anchor);
    if n == 0 || spread <= 0.0 || !spread.is_finite() {
        // Constant data: the interpolant is the constant, exactly.
        return Ok(LocalFit {
            lambdas: vec![0.0; n],
            offset: if n == 0 { 0.0 } else { mean },
            slope: [0.0; 3],
            anchor: anchor3,
            c: cands[(ncand - 1) / 2],
            status: SolveStatus::Direct,
            residual: 0.0,
            retried: false,
        });
    }
    let centred: Vec<f64> = values.iter().map(|v| v - mean).collect();
    let mut a = Mat::<f64>::zeros(0, 0);
    let mut b = Mat::<f64>::zeros(0, 0);
    // Leave-one-out cross-validation over the candidates (Rippa 1999): the residual of the
    // fit without point i at point i is λ_i / (A⁻¹)_ii, from one factorization per candidate.
    let mut c = cands[0];
    if ncand > 1 {
        let mut best = f64::INFINITY;
        for &cand in &cands[..ncand] {
            system(
                pts,
                &centred,
                cand,
                opts.polynomial,
                &mut a,
                &mut b,
                &anchor,
            );
            let e = crate::solve::loo_error(&a, &b, n);
            if e < best {
                best = e;
                c = cand;
            }
        }
        if !best.is_finite() {
            // No candidate factored: the middle one goes to the checked solve (and its
            // rescues).
            c = cands[(ncand - 1) / 2];
        }
    }
    system(pts, &centred, c, opts.polynomial, &mut a, &mut b, &anchor);
    let s = solve_checked(&a, &b, opts.factorization, spread, opts.tolerance);
    let mut x = s.x;
    let ok = s.status != SolveStatus::Fallback;
    let (offset, mut slope) = match opts.polynomial {
        Polynomial::None => (mean, [0.0; 3]),
        _ if !ok => (mean, [0.0; 3]),
        Polynomial::Constant => (mean + x[n], [0.0; 3]),
        Polynomial::Linear => {
            let mut g = [0.0; 3];
            g[..D].copy_from_slice(&x[n + 1..n + 1 + D]);
            (mean + x[n], g)
        }
    };
    if !slope.iter().all(|v| v.is_finite()) {
        slope = [0.0; 3];
    }
    x.truncate(n);
    Ok(LocalFit {
        lambdas: x,
        offset,
        slope,
        anchor: anchor3,
        c,
        status: s.status,
        residual: s.residual,
        retried: false,
    })
}

/// [`fit_local`], and when its solve fails, one retry with Hardy's own rule
/// ([`RETRY_FACTOR`]) and at most a constant term, before the Shepard fallback; a retry that
/// passes is counted as rescued (and as retried).
pub(crate) fn fit_local_with_retry<const D: usize>(
    pts: &[[f64; D]],
    values: &[f64],
    opts: &HardyOptions,
) -> Result<LocalFit, InterpError> {
    let f = fit_local(pts, values, opts)?;
    if f.status != SolveStatus::Fallback {
        return Ok(f);
    }
    let retry = HardyOptions {
        c: HardyConstant::NearestNeighbour(RETRY_FACTOR),
        polynomial: opts.polynomial.min(Polynomial::Constant),
        ..*opts
    };
    Ok(match fit_local(pts, values, &retry) {
        Ok(r) if r.status != SolveStatus::Fallback => LocalFit {
            status: SolveStatus::Rescued,
            retried: true,
            ..r
        },
        _ => f,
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
    slope: Vector3,
    anchor: Point3,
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
        crate::input::validate(points, values)?;
        let pts: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
        let fit = fit_local_with_retry(&pts, values, opts)?;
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
            slope: Vector3::from(fit.slope),
            anchor: Point3::from(fit.anchor),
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
    /// The constant `a` added to the sum (the value of the polynomial term at
    /// [`anchor`](Self::anchor)).
    pub fn constant(&self) -> f64 {
        self.offset
    }
    /// The gradient `b` of the linear term `b·(x - anchor)` (zero unless
    /// [`Polynomial::Linear`]).
    pub fn slope(&self) -> Vector3 {
        self.slope
    }
    /// The centroid of the points, where the linear term vanishes.
    pub fn anchor(&self) -> Point3 {
        self.anchor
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
            return (self.points.get(0..self.points.len()))
                .shepard(&x, f64::INFINITY)
                .unwrap_or((self.offset, Vector3::zeros()));
        }
        let (v, g) = Kernel::Portable.multiquadric(
            &x,
            self.points.get(0..self.points.len()),
            self.c * self.c,
        );
        let lin = self.slope.dot(&(p - self.anchor));
        (self.offset + lin + v, Vector3::from(g) + self.slope)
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

    const POLYNOMIALS: [Polynomial; 3] =
        [Polynomial::None, Polynomial::Constant, Polynomial::Linear];

    #[test]
    fn interpolates_with_every_polynomial_rule_and_factorization() {
        let pts = cloud(80, 1, 0.2);
        let vals: Vec<f64> = pts.iter().map(|p| (7.0 * p.x).sin() + p.y * p.z).collect();
        for polynomial in POLYNOMIALS {
            for factorization in [
                Factorization::Lblt,
                Factorization::PartialPivLu,
                Factorization::FullPivLu,
                Factorization::NullSpace,
            ] {
                for c in [
                    HardyConstant::Fixed(0.025),
                    HardyConstant::NearestNeighbour(0.815),
                    HardyConstant::CrossValidated {
                        min: 0.5,
                        max: 8.0,
                        steps: 5,
                    },
                ] {
                    let o = HardyOptions {
                        c,
                        polynomial,
                        factorization,
                        tolerance: 1e-9,
                    };
                    let h = HardyRbf::fit(&pts, &vals, &o).unwrap();
                    assert_eq!(h.status(), SolveStatus::Direct, "{o:?}");
                    for (p, v) in pts.iter().zip(&vals) {
                        assert!((h.value(p) - v).abs() < 1e-8, "{o:?}");
                    }
                    if polynomial != Polynomial::None {
                        let s: f64 = h.lambdas().iter().sum();
                        let scale = h.lambdas().iter().map(|l| l.abs()).sum::<f64>();
                        assert!(s.abs() < 1e-6 * scale);
                    }
                    if polynomial == Polynomial::Linear {
                        // Σ λ_i (p_i - x̄) = 0, the side condition of the linear term.
                        let mut m = Vector3::zeros();
                        for (p, l) in pts.iter().zip(h.lambdas()) {
                            m += (p - h.anchor()) * *l;
                        }
                        let scale = h.lambdas().iter().map(|l| l.abs()).sum::<f64>();
                        assert!(m.norm() < 1e-6 * scale, "{m:?}");
                    } else {
                        assert_eq!(h.slope(), Vector3::zeros());
                    }
                }
            }
        }
    }

    #[test]
    fn every_polynomial_rule_reproduces_constants_exactly() {
        let pts = cloud(30, 2, 0.1);
        for polynomial in POLYNOMIALS {
            let o = HardyOptions {
                polynomial,
                ..HardyOptions::default()
            };
            let h = HardyRbf::fit(&pts, &[4.5; 30], &o).unwrap();
            assert_eq!(h.value(&Point3::new(0.3, 0.2, 0.9)), 4.5);
        }
    }

    #[test]
    fn the_linear_term_reproduces_linear_functions() {
        let pts = cloud(40, 5, 0.1);
        let f = |p: &Point3| 2.0 - 3.0 * p.x + 0.5 * p.y + 7.0 * p.z;
        let vals: Vec<f64> = pts.iter().map(f).collect();
        let o = HardyOptions {
            polynomial: Polynomial::Linear,
            ..HardyOptions::default()
        };
        let h = HardyRbf::fit(&pts, &vals, &o).unwrap();
        for q in [Point3::new(0.05, 0.02, 0.07), Point3::new(0.3, -0.2, 0.5)] {
            assert!(
                (h.value(&q) - f(&q)).abs() < 1e-9,
                "{}",
                h.value(&q) - f(&q)
            );
            let g = h.gradient(&q);
            assert!((g - Vector3::new(-3.0, 0.5, 7.0)).norm() < 1e-8);
        }
        // Without it, a multiquadric does not reproduce the plane away from the points.
        let none = HardyOptions {
            polynomial: Polynomial::None,
            ..HardyOptions::default()
        };
        let h0 = HardyRbf::fit(&pts, &vals, &none).unwrap();
        let q = Point3::new(0.3, -0.2, 0.5);
        assert!((h0.value(&q) - f(&q)).abs() > 1e-6);
    }

    /// Rippa's rule: λ_i / (A⁻¹)_ii is the residual at p_i of the fit without p_i, checked
    /// against the refits themselves; and cross-validation picks the candidate whose
    /// brute-force leave-one-out error is smallest.
    #[test]
    fn rippa_residuals_are_the_leave_one_out_residuals() {
        let pts = cloud(25, 6, 0.2);
        let f = |p: &Point3| (9.0 * p.x).sin() * (5.0 * p.y).cos() + p.z;
        let vals: Vec<f64> = pts.iter().map(f).collect();
        let brute = |factor: f64, polynomial: Polynomial| -> f64 {
            // The fit of the full set gives c (as a fixed constant for the refits).
            let o = HardyOptions {
                c: HardyConstant::NearestNeighbour(factor),
                polynomial,
                ..HardyOptions::default()
            };
            let c = HardyRbf::fit(&pts, &vals, &o).unwrap().c();
            let mut e = 0.0;
            for i in 0..pts.len() {
                let (mut p2, mut v2) = (pts.clone(), vals.clone());
                p2.remove(i);
                v2.remove(i);
                let oi = HardyOptions {
                    c: HardyConstant::Fixed(c),
                    ..o
                };
                let hi = HardyRbf::fit(&p2, &v2, &oi).unwrap();
                let r = hi.value(&pts[i]) - vals[i];
                e += r * r;
            }
            e
        };
        for polynomial in [Polynomial::Constant, Polynomial::Linear] {
            // (Rippa's rule is exact with a polynomial block; without one the node mean is
            // the offset, which changes when a point leaves.)
            let p3: Vec<[f64; 3]> = pts.iter().map(|p| [p.x, p.y, p.z]).collect();
            let mut errs = Vec::new();
            for factor in [0.5, 2.0, 8.0] {
                let c = factor * mean_nearest_neighbour(&p3);
                let mean = vals.iter().sum::<f64>() / vals.len() as f64;
                let centred: Vec<f64> = vals.iter().map(|v| v - mean).collect();
                let mut anchor = [0.0; 3];
                for p in &p3 {
                    for k in 0..3 {
                        anchor[k] += p[k] / p3.len() as f64;
                    }
                }
                let (mut a, mut b) = (Mat::zeros(0, 0), Mat::zeros(0, 0));
                system(&p3, &centred, c, polynomial, &mut a, &mut b, &anchor);
                let rippa = crate::solve::loo_error(&a, &b, p3.len());
                let bf = brute(factor, polynomial);
                assert!(
                    (rippa - bf).abs() <= 1e-6 * bf,
                    "{polynomial:?} {factor}: {rippa} vs {bf}"
                );
                errs.push((bf, factor));
            }
            let best =
                errs.iter()
                    .cloned()
                    .fold((f64::INFINITY, 0.0), |a, b| if b.0 < a.0 { b } else { a });
            let o = HardyOptions {
                c: HardyConstant::CrossValidated {
                    min: 0.5,
                    max: 8.0,
                    steps: 3,
                },
                polynomial,
                ..HardyOptions::default()
            };
            let h = HardyRbf::fit(&pts, &vals, &o).unwrap();
            let expect = best.1 * mean_nearest_neighbour(&p3);
            assert!(
                (h.c() - expect).abs() <= 1e-12 * expect,
                "{} vs {expect}",
                h.c()
            );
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
