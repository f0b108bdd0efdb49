//! The null-space solve of a local system with a polynomial term
//! ([`Factorization::NullSpace`](crate::Factorization::NullSpace)), without allocation once
//! a thread's [`Workspace`] has grown to the largest node.
//!
//! The bordered system `[A P; Pᵀ 0] [λ; a] = [f; 0]` (`A` the `n × n` multiquadric matrix,
//! `P` the `n × q` polynomial block, `q ≤ 4`) is solved through the null space of `Pᵀ`:
//! with the Householder QR `P = H [R; 0]` (`H = H₀ ⋯ H_{q-1}`, kept in compact WY form
//! `H = I - V T Vᵀ`), `λ = H [0; μ]`, and `μ` solves `B₂₂ μ = g₂` with `B = Hᵀ A H`,
//! `g = Hᵀ f`. The multiquadric is conditionally negative definite (Micchelli 1986): on
//! distinct points `λᵀ A λ < 0` for every `λ ≠ 0` with `Σ λ_i = 0`, so `-B₂₂` is positive
//! definite and a Cholesky factorization (no pivoting, `(n - q)³ / 3` flops against the
//! bordered LU's `2 (n + q)³ / 3`) solves it; then `R a = g₁ - B₁₂ μ`. `Pᵀ λ = 0` holds by
//! construction. A rank-deficient `P` (coplanar points with a linear term) or a
//! non-positive pivot (numerically not definite) returns `None`, and the caller solves the
//! bordered system with partial-pivoting LU as before.
//!
//! Every loop runs over contiguous columns in a fixed order, so the compiler vectorizes
//! the element-wise ones; on x86-64 the same code is also compiled with AVX2 enabled (no FMA:
//! each product and sum is rounded as in the baseline build), and chosen at run time — both
//! give the same bits.

/// Buffers reused across one thread's fits.
#[derive(Default)]
pub(crate) struct Workspace {
    /// `A`, column-major `n × n`, both triangles.
    pub a: Vec<f64>,
    /// `P`, column-major `n × q`.
    pub p: Vec<f64>,
    /// The right-hand side `f` (`n`).
    pub f: Vec<f64>,
    /// The solution `λ` (`n`).
    pub x: Vec<f64>,
    /// Scratch of the caller (the nearest-neighbour distances, the coordinates by axis).
    pub best: Vec<f64>,
    pub coords: Vec<f64>,
    /// Householder vectors, column-major `n × q` (zero above the diagonal).
    v: Vec<f64>,
    /// `A V`, then `W` (`n × q`).
    y: Vec<f64>,
    w: Vec<f64>,
    /// `-B₂₂` and then its Cholesky factor `L`, column-major `m × m` (`m = n - q`), lower.
    s: Vec<f64>,
    /// `B₂₁`, column-major `m × q`.
    b21: Vec<f64>,
    /// `g = Hᵀ f`, then scratch (`n`).
    g: Vec<f64>,
}

/// [`nullspace_solve`](crate::kernel::nullspace_solve) by the number of polynomial columns, with the baseline's or the
/// caller's (`#[target_feature]`) instructions.
#[inline(always)]
pub(crate) fn nullspace_dispatch(
    ws: &mut Workspace,
    n: usize,
    q: usize,
    scale: f64,
    poly: &mut [f64; 4],
) -> Option<f64> {
    match q {
        1 => solve_q::<1>(ws, n, scale, poly),
        2 => solve_q::<2>(ws, n, scale, poly),
        3 => solve_q::<3>(ws, n, scale, poly),
        4 => solve_q::<4>(ws, n, scale, poly),
        _ => None,
    }
}

/// The smallest ratio of a polynomial column's norm, orthogonal to the previous columns,
/// to its own norm: below it `P` counts as rank-deficient (the LU path decides then).
const RANK_RATIO: f64 = 1e-6;

/// `Σ a_i b_i` in four interleaved partial sums (a fixed order: the same bits on every
/// build; not latency-bound like one running sum).
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let len = a.len().min(b.len());
    let (a, b) = (&a[..len], &b[..len]);
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    let mut s = (acc[0] + acc[1]) + (acc[2] + acc[3]);
    for (x, y) in ra.iter().zip(rb) {
        s += x * y;
    }
    s
}

/// The panel width of [`cholesky`].
const PANEL: usize = 4;

/// The lower Cholesky factor of the column-major `m × m` matrix `s` (lower triangle read
/// and overwritten); `false` at a pivot that is not positive (or NaN).
#[inline(always)]
fn cholesky(s: &mut [f64], m: usize) -> bool {
    let mut k0 = 0;
    while k0 < m {
        let k1 = (k0 + PANEL).min(m);
        // The panel's columns, each from the ones before it within the panel.
        for k in k0..k1 {
            let (left, right) = s.split_at_mut((k + 1) * m);
            let colk = &mut left[k * m..];
            let d = colk[k];
            if d.is_nan() || d <= 0.0 {
                return false;
            }
            let d = d.sqrt();
            colk[k] = d;
            let inv = 1.0 / d;
            for e in &mut colk[k + 1..] {
                *e *= inv;
            }
            let colk = &*colk;
            for j in k + 1..k1 {
                let l = colk[j];
                let cj = &mut right[(j - k - 1) * m + j..(j - k) * m];
                for (e, &lik) in cj.iter_mut().zip(&colk[j..]) {
                    *e -= lik * l;
                }
            }
        }
        // The trailing columns, by the whole panel at once.
        let (left, right) = s.split_at_mut(k1 * m);
        let panel = &left[k0 * m..];
        for j in k1..m {
            let cj = &mut right[(j - k1) * m + j..(j - k1 + 1) * m];
            if k1 - k0 == PANEL {
                let c: [&[f64]; PANEL] = std::array::from_fn(|t| &panel[t * m + j..(t + 1) * m]);
                let l: [f64; PANEL] = std::array::from_fn(|t| panel[t * m + j]);
                let len = cj.len();
                let (c0, c1, c2, c3) = (&c[0][..len], &c[1][..len], &c[2][..len], &c[3][..len]);
                for i in 0..len {
                    let mut e = cj[i];
                    e -= c0[i] * l[0];
                    e -= c1[i] * l[1];
                    e -= c2[i] * l[2];
                    e -= c3[i] * l[3];
                    cj[i] = e;
                }
            } else {
                for t in 0..k1 - k0 {
                    let ct = &panel[t * m + j..(t + 1) * m];
                    let l = ct[0];
                    for (e, &lik) in cj.iter_mut().zip(ct) {
                        *e -= lik * l;
                    }
                }
            }
        }
        k0 = k1;
    }
    true
}

#[inline(always)]
fn solve_q<const Q: usize>(
    ws: &mut Workspace,
    n: usize,
    scale: f64,
    poly: &mut [f64; 4],
) -> Option<f64> {
    let m = n - Q;
    let Workspace {
        a,
        p,
        f,
        x,
        v,
        y,
        w,
        s,
        b21,
        g,
        ..
    } = ws;
    let a = &a[..n * n];
    let p = &p[..n * Q];
    let f = &f[..n];
    for buf in [&mut *v, &mut *y, &mut *w] {
        buf.clear();
        buf.resize(n * Q, 0.0);
    }
    // `s` (its lower triangle), `b21`, `g` and `x[Q..]` are written before they are read:
    // they are only sized, not cleared (stale values above `s`'s diagonal are never read).
    if s.len() < m * m {
        s.resize(m * m, 0.0);
    }
    if b21.len() < m * Q {
        b21.resize(m * Q, 0.0);
    }
    if g.len() < n {
        g.resize(n, 0.0);
    }
    if x.len() < n {
        x.resize(n, 0.0);
    }
    let (s, b21, g, x) = (&mut s[..m * m], &mut b21[..m * Q], &mut g[..n], &mut x[..n]);
    x[..Q].fill(0.0);

    // Householder QR of P: V (column k zero above row k), β, R.
    v.copy_from_slice(p);
    let mut r = [[0.0f64; Q]; Q];
    let mut beta = [0.0f64; Q];
    for k in 0..Q {
        let norm0 = dot(&p[k * n..(k + 1) * n], &p[k * n..(k + 1) * n]).sqrt();
        let (left, right) = v.split_at_mut((k + 1) * n);
        let col = &mut left[k * n..];
        let norm = dot(&col[k..], &col[k..]).sqrt();
        if norm.is_nan() || norm0.is_nan() || norm <= RANK_RATIO * norm0 {
            return None;
        }
        let alpha = if col[k] >= 0.0 { -norm } else { norm };
        col[k] -= alpha;
        for e in &mut col[..k] {
            *e = 0.0;
        }
        let bk = 2.0 / dot(&col[k..], &col[k..]);
        beta[k] = bk;
        r[k][k] = alpha;
        for j in k + 1..Q {
            let cj = &mut right[(j - k - 1) * n..(j - k) * n];
            let t = bk * dot(&col[k..], &cj[k..]);
            for (e, &vi) in cj[k..].iter_mut().zip(&col[k..]) {
                *e -= t * vi;
            }
            r[k][j] = cj[k];
        }
    }
    // T (upper): H = I - V T Vᵀ.
    let mut t = [[0.0f64; Q]; Q];
    for k in 0..Q {
        let vk = &v[k * n..(k + 1) * n];
        let mut z = [0.0f64; Q];
        for (i, zi) in z.iter_mut().enumerate().take(k) {
            *zi = dot(&v[i * n..(i + 1) * n], vk);
        }
        for i in 0..k {
            let mut acc = 0.0;
            for l in i..k {
                acc += t[i][l] * z[l];
            }
            t[i][k] = -beta[k] * acc;
        }
        t[k][k] = beta[k];
    }
    // Y = A V, one pass over A (column k of V is zero above row k).
    for j in 0..n {
        let aj = &a[j * n..(j + 1) * n];
        for k in 0..Q.min(j + 1) {
            let vj = v[k * n + j];
            for (e, &aij) in y[k * n..(k + 1) * n].iter_mut().zip(aj) {
                *e += aij * vj;
            }
        }
    }
    // C = Vᵀ Y, M = Tᵀ C T, W = Y T - V M / 2.
    let mut c = [[0.0f64; Q]; Q];
    for k in 0..Q {
        for l in 0..Q {
            c[k][l] = dot(&v[k * n..(k + 1) * n], &y[l * n..(l + 1) * n]);
        }
    }
    let mut ct = [[0.0f64; Q]; Q];
    for k in 0..Q {
        for l in 0..Q {
            let mut acc = 0.0;
            for i in 0..=l {
                acc += c[k][i] * t[i][l];
            }
            ct[k][l] = acc;
        }
    }
    let mut mm = [[0.0f64; Q]; Q];
    for k in 0..Q {
        for l in 0..Q {
            let mut acc = 0.0;
            for i in 0..=k {
                acc += t[i][k] * ct[i][l];
            }
            mm[k][l] = 0.5 * acc;
        }
    }
    for l in 0..Q {
        let (wl, _) = w[l * n..].split_at_mut(n);
        for k in 0..=l {
            let tk = t[k][l];
            for (e, &yi) in wl.iter_mut().zip(&y[k * n..(k + 1) * n]) {
                *e += yi * tk;
            }
        }
        for k in 0..Q {
            let mk = mm[k][l];
            for (e, &vi) in wl.iter_mut().zip(&v[k * n..(k + 1) * n]) {
                *e -= vi * mk;
            }
        }
    }
    // B = A - V Wᵀ - W Vᵀ: the rows Q.. of the lower triangle, B₂₁ and -B₂₂.
    for j in 0..n {
        let mut vj = [0.0f64; Q];
        let mut wj = [0.0f64; Q];
        for k in 0..Q {
            vj[k] = v[k * n + j];
            wj[k] = w[k * n + j];
        }
        let lo = j.max(Q);
        let (out, sign) = if j < Q {
            (&mut b21[j * m + (lo - Q)..(j + 1) * m], 1.0)
        } else {
            (&mut s[(j - Q) * m + (lo - Q)..(j - Q + 1) * m], -1.0)
        };
        let len = n - lo;
        let aj = &a[j * n + lo..(j + 1) * n];
        let vk: [&[f64]; Q] = std::array::from_fn(|k| &v[k * n + lo..(k + 1) * n]);
        let wk: [&[f64]; Q] = std::array::from_fn(|k| &w[k * n + lo..(k + 1) * n]);
        let out = &mut out[..len];
        for i in 0..len {
            let mut b = aj[i];
            for k in 0..Q {
                b -= vk[k][i] * wj[k] + wk[k][i] * vj[k];
            }
            out[i] = sign * b;
        }
    }
    // g = Hᵀ f = f - V Tᵀ Vᵀ f.
    let mut u = [0.0f64; Q];
    for k in 0..Q {
        u[k] = dot(&v[k * n..(k + 1) * n], f);
    }
    let mut u2 = [0.0f64; Q];
    for k in 0..Q {
        let mut acc = 0.0;
        for i in 0..=k {
            acc += t[i][k] * u[i];
        }
        u2[k] = acc;
    }
    g.copy_from_slice(f);
    for k in 0..Q {
        let uk = u2[k];
        for (e, &vi) in g.iter_mut().zip(&v[k * n..(k + 1) * n]) {
            *e -= vi * uk;
        }
    }
    // Cholesky -B₂₂ = L Lᵀ: right-looking, panels of four columns, each element updated by
    // the columns before it in increasing order (as the unblocked algorithm does).
    if !cholesky(s, m) {
        return None;
    }
    // L Lᵀ μ = -g₂: μ into x[Q..].
    let mu = &mut x[Q..];
    for (e, &gi) in mu.iter_mut().zip(&g[Q..]) {
        *e = -gi;
    }
    for k in 0..m {
        let colk = &s[k * m..(k + 1) * m];
        let zk = mu[k] / colk[k];
        mu[k] = zk;
        for (e, &lik) in mu[k + 1..].iter_mut().zip(&colk[k + 1..]) {
            *e -= lik * zk;
        }
    }
    for k in (0..m).rev() {
        let colk = &s[k * m..(k + 1) * m];
        let acc = mu[k] - dot(&colk[k + 1..], &mu[k + 1..]);
        mu[k] = acc / colk[k];
    }
    // R a = g₁ - B₁₂ μ.
    let mut coef = [0.0f64; Q];
    for k in 0..Q {
        coef[k] = g[k] - dot(&b21[k * m..(k + 1) * m], &x[Q..]);
    }
    for k in (0..Q).rev() {
        let mut acc = coef[k];
        for j in k + 1..Q {
            acc -= r[k][j] * coef[j];
        }
        coef[k] = acc / r[k][k];
    }
    poly[..Q].copy_from_slice(&coef);
    // λ = H [0; μ] = x - V T Vᵀ x.
    for k in 0..Q {
        u[k] = dot(&v[k * n..(k + 1) * n], x);
    }
    for k in 0..Q {
        let mut acc = 0.0;
        for i in k..Q {
            acc += t[k][i] * u[i];
        }
        u2[k] = acc;
    }
    for k in 0..Q {
        let uk = u2[k];
        for (e, &vi) in x.iter_mut().zip(&v[k * n..(k + 1) * n]) {
            *e -= vi * uk;
        }
    }
    // The residual of the bordered system: f - A λ - P a, and Pᵀ λ.
    let ax = g;
    for e in ax.iter_mut() {
        *e = 0.0;
    }
    for j in 0..n {
        let xj = x[j];
        for (e, &aij) in ax.iter_mut().zip(&a[j * n..(j + 1) * n]) {
            *e += aij * xj;
        }
    }
    for k in 0..Q {
        let ck = coef[k];
        for (e, &pik) in ax.iter_mut().zip(&p[k * n..(k + 1) * n]) {
            *e += pik * ck;
        }
    }
    let mut worst = 0.0f64;
    for (&fi, &ai) in f.iter().zip(ax.iter()) {
        worst = worst.max((fi - ai).abs());
    }
    for k in 0..Q {
        worst = worst.max(dot(&p[k * n..(k + 1) * n], x).abs());
    }
    let worst = worst / scale;
    Some(if worst.is_finite() {
        worst
    } else {
        f64::INFINITY
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::nullspace_solve;
    use isoscatter_core::datasets::Rng;

    /// The bordered system of `n` random points of a ball with a linear (`q = 4`) or
    /// constant (`q = 1`) term, and the values `f`.
    fn system(n: usize, q: usize, seed: u64, c: f64) -> Workspace {
        let mut r = Rng::new(seed);
        let pts: Vec<[f64; 3]> = (0..n)
            .map(|_| [r.uniform() * 0.1, r.uniform() * 0.1, r.uniform() * 0.1])
            .collect();
        let a = (0..n * n)
            .map(|k| {
                let (i, j) = (k % n, k / n);
                let d2: f64 = (0..3).map(|a| (pts[i][a] - pts[j][a]).powi(2)).sum();
                (d2 + c * c).sqrt()
            })
            .collect();
        let p = (0..n * q)
            .map(|k| {
                let (i, col) = (k % n, k / n);
                if col == 0 {
                    1.0
                } else {
                    pts[i][col - 1] - 0.05
                }
            })
            .collect();
        let f = pts
            .iter()
            .map(|p| (30.0 * p[0]).sin() + p[1] * p[2])
            .collect();
        Workspace {
            a,
            p,
            f,
            ..Workspace::default()
        }
    }

    #[test]
    fn solves_the_bordered_system_with_the_side_conditions() {
        for (n, q) in [(5, 4), (20, 4), (48, 4), (100, 4), (2, 1), (30, 1), (30, 3)] {
            let mut ws = system(n, q, n as u64, 0.02);
            let mut poly = [0.0; 4];
            let res = nullspace_solve(&mut ws, n, q, 1.0, &mut poly).expect("applies");
            assert!(res < 1e-9, "n {n} q {q}: residual {res}");
            // The residual is recomputed here independently.
            for i in 0..n {
                let mut s = ws.f[i];
                for j in 0..n {
                    s -= ws.a[j * n + i] * ws.x[j];
                }
                for k in 0..q {
                    s -= ws.p[k * n + i] * poly[k];
                }
                assert!(s.abs() < 1e-9, "row {i}: {s}");
            }
            for k in 0..q {
                let s: f64 = (0..n).map(|i| ws.p[k * n + i] * ws.x[i]).sum();
                assert!(s.abs() < 1e-9);
            }
        }
    }

    #[test]
    fn the_avx2_and_baseline_builds_agree_bitwise() {
        let mut ws = system(61, 4, 9, 0.03);
        let mut poly = [0.0; 4];
        let r1 = nullspace_dispatch(&mut ws, 61, 4, 1.0, &mut poly);
        let x1 = ws.x.clone();
        let mut poly2 = [0.0; 4];
        let r2 = nullspace_solve(&mut ws, 61, 4, 1.0, &mut poly2);
        assert_eq!(r1.map(f64::to_bits), r2.map(f64::to_bits));
        assert_eq!(poly.map(f64::to_bits), poly2.map(f64::to_bits));
        assert!(x1
            .iter()
            .zip(&ws.x)
            .all(|(a, b)| a.to_bits() == b.to_bits()));
    }

    #[test]
    fn coplanar_points_with_a_linear_term_decline() {
        let mut ws = system(20, 4, 3, 0.02);
        // z - 0.05 = 0 for every point: P has rank 3.
        for i in 0..20 {
            ws.p[3 * 20 + i] = 0.0;
        }
        let mut poly = [0.0; 4];
        assert!(nullspace_solve(&mut ws, 20, 4, 1.0, &mut poly).is_none());
        assert!(nullspace_solve(&mut ws, 4, 4, 1.0, &mut poly).is_none());
    }
}
