//! The exact fallback for predicates whose coordinates span more than 62 bits (say `1.0` and
//! `1e-30` in one call, or subnormal numbers): every finite `f64` is an integer in units of
//! `2^-1074`, below `2^2098`, so the determinants are evaluated exactly in sign-magnitude
//! integers of at most 170 limbs (10,880 bits; the insphere determinant needs 10,500).
//! Slow (tens of microseconds) but never wrong, and never reached on sane data; unlike
//! floating-point expansions it cannot underflow.

use std::cmp::Ordering;

const L: usize = 170;

/// A signed integer of at most `64 · L` bits, little-endian limbs, `n` of them in use.
#[derive(Clone)]
pub(crate) struct Big {
    neg: bool,
    n: usize,
    d: [u64; L],
}

impl Big {
    fn zero() -> Self {
        Big {
            neg: false,
            n: 0,
            d: [0; L],
        }
    }

    fn trim(mut self) -> Self {
        while self.n > 0 && self.d[self.n - 1] == 0 {
            self.n -= 1;
        }
        if self.n == 0 {
            self.neg = false;
        }
        self
    }

    /// `x · 2^-lo`, which must be an integer (`lo` at most the exponent of `x`'s lowest bit).
    pub(crate) fn from_scaled(x: f64, lo: i32) -> Self {
        let mut b = Big::zero();
        if x == 0.0 {
            return b;
        }
        let (m, e0) = super::exact::mantissa(x);
        let tz = m.trailing_zeros();
        let m = m >> tz;
        let s = (e0 + tz as i32 - lo) as usize;
        let (k, off) = (s / 64, s % 64);
        b.d[k] = m << off;
        if off > 0 && k + 1 < L {
            b.d[k + 1] = m >> (64 - off);
        }
        b.n = (k + 2).min(L);
        b.neg = x < 0.0;
        b.trim()
    }

    /// `-1.0`, `0.0` or `1.0`.
    pub(crate) fn signum(&self) -> f64 {
        if self.n == 0 {
            0.0
        } else if self.neg {
            -1.0
        } else {
            1.0
        }
    }
}

fn cmp_mag(a: &Big, b: &Big) -> Ordering {
    if a.n != b.n {
        return a.n.cmp(&b.n);
    }
    for i in (0..a.n).rev() {
        if a.d[i] != b.d[i] {
            return a.d[i].cmp(&b.d[i]);
        }
    }
    Ordering::Equal
}

/// `|a| + |b|` with the sign `neg`.
fn add_mag(a: &Big, b: &Big, neg: bool) -> Big {
    let mut r = Big::zero();
    let n = a.n.max(b.n);
    let mut carry = 0u64;
    for i in 0..n {
        let (s1, c1) = a.d[i].overflowing_add(b.d[i]);
        let (s2, c2) = s1.overflowing_add(carry);
        r.d[i] = s2;
        carry = (c1 | c2) as u64;
    }
    r.n = n;
    if carry > 0 && n < L {
        r.d[n] = carry;
        r.n = n + 1;
    }
    r.neg = neg;
    r.trim()
}

/// `|a| − |b|` (requires `|a| ≥ |b|`) with the sign `neg`.
fn sub_mag(a: &Big, b: &Big, neg: bool) -> Big {
    let mut r = Big::zero();
    let mut borrow = 0u64;
    for i in 0..a.n {
        let (s1, b1) = a.d[i].overflowing_sub(b.d[i]);
        let (s2, b2) = s1.overflowing_sub(borrow);
        r.d[i] = s2;
        borrow = (b1 | b2) as u64;
    }
    r.n = a.n;
    r.neg = neg;
    r.trim()
}

/// `a + b · (−1)^negate_b`.
fn add_signed(a: &Big, b: &Big, negate_b: bool) -> Big {
    let bneg = b.neg != negate_b;
    if a.neg == bneg {
        return add_mag(a, b, a.neg);
    }
    match cmp_mag(a, b) {
        Ordering::Less => sub_mag(b, a, bneg),
        _ => sub_mag(a, b, a.neg),
    }
}

/// `a + b`.
pub(crate) fn add(a: &Big, b: &Big) -> Big {
    add_signed(a, b, false)
}

/// `a − b`.
pub(crate) fn sub(a: &Big, b: &Big) -> Big {
    add_signed(a, b, true)
}

/// `a · b` (the caller keeps `a.n + b.n ≤ 170`).
pub(crate) fn mul(a: &Big, b: &Big) -> Big {
    let mut r = Big::zero();
    if a.n == 0 || b.n == 0 {
        return r;
    }
    for i in 0..a.n {
        let mut carry = 0u128;
        for j in 0..b.n {
            let t = a.d[i] as u128 * b.d[j] as u128 + r.d[i + j] as u128 + carry;
            r.d[i + j] = t as u64;
            carry = t >> 64;
        }
        if i + b.n < L {
            r.d[i + b.n] = carry as u64;
        }
    }
    r.n = (a.n + b.n).min(L);
    r.neg = a.neg != b.neg;
    r.trim()
}

/// The lowest-set-bit exponent over the nonzero coordinates (`None`: all zero).
fn lowest(pts: &[&[f64; 3]]) -> Option<i32> {
    pts.iter()
        .flat_map(|p| p.iter())
        .filter(|x| **x != 0.0)
        .map(|&x| {
            let (m, e0) = super::exact::mantissa(x);
            e0 + m.trailing_zeros() as i32
        })
        .min()
}

fn rows<const N: usize>(pts: [&[f64; 3]; N], origin: &[f64; 3], lo: i32) -> [[Big; 3]; N] {
    let o = origin.map(|x| Big::from_scaled(x, lo));
    pts.map(|p| {
        let q = p.map(|x| Big::from_scaled(x, lo));
        [sub(&q[0], &o[0]), sub(&q[1], &o[1]), sub(&q[2], &o[2])]
    })
}

fn m2(p: &[Big; 3], q: &[Big; 3]) -> Big {
    sub(&mul(&p[0], &q[1]), &mul(&q[0], &p[1]))
}

fn m3(x: &Big, p: &Big, y: &Big, q: &Big, z: &Big, r: &Big) -> Big {
    add(&sub(&mul(x, p), &mul(y, q)), &mul(z, r))
}

/// The exact sign of `robust::orient3d(a, b, c, d)` for any finite coordinates.
pub(crate) fn orient3d_sign(pts: [&[f64; 3]; 4]) -> f64 {
    let Some(lo) = lowest(&pts) else {
        return 0.0;
    };
    let r = rows([pts[0], pts[1], pts[2]], pts[3], lo);
    let (a, b, c) = (&r[0], &r[1], &r[2]);
    // adz·(bdx·cdy − cdx·bdy) + bdz·(cdx·ady − adx·cdy) + cdz·(adx·bdy − bdx·ady)
    let t = add(&mul(&a[2], &m2(b, c)), &mul(&b[2], &m2(c, a)));
    add(&t, &mul(&c[2], &m2(a, b))).signum()
}

/// The exact sign of `robust::insphere(a, b, c, d, e)` for any finite coordinates.
pub(crate) fn insphere_sign(pts: [&[f64; 3]; 5]) -> f64 {
    let Some(lo) = lowest(&pts) else {
        return 0.0;
    };
    let r = rows([pts[0], pts[1], pts[2], pts[3]], pts[4], lo);
    let (a, b, c, d) = (&r[0], &r[1], &r[2], &r[3]);
    let lift = |p: &[Big; 3]| {
        add(
            &add(&mul(&p[0], &p[0]), &mul(&p[1], &p[1])),
            &mul(&p[2], &p[2]),
        )
    };
    let (ab, bc, cd, da, ac, bd) = (m2(a, b), m2(b, c), m2(c, d), m2(d, a), m2(a, c), m2(b, d));
    let abc = m3(&a[2], &bc, &b[2], &ac, &c[2], &ab);
    let bcd = m3(&b[2], &cd, &c[2], &bd, &d[2], &bc);
    let cda = add(&add(&mul(&c[2], &da), &mul(&d[2], &ac)), &mul(&a[2], &cd));
    let dab = add(&add(&mul(&d[2], &ab), &mul(&a[2], &bd)), &mul(&b[2], &da));
    let t1 = sub(&mul(&lift(d), &abc), &mul(&lift(c), &dab));
    let t2 = sub(&mul(&lift(b), &cda), &mul(&lift(a), &bcd));
    add(&t1, &t2).signum()
}

/// Whether three points are collinear, exactly: the cross product of `b − a` and `c − a`
/// vanishes.
pub(crate) fn collinear(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    let Some(lo) = lowest(&[a, b, c]) else {
        return true;
    };
    let r = rows([b, c], a, lo);
    let (u, v) = (&r[0], &r[1]);
    let cross = |i: usize, j: usize| sub(&mul(&u[i], &v[j]), &mul(&u[j], &v[i])).signum();
    cross(0, 1) == 0.0 && cross(1, 2) == 0.0 && cross(2, 0) == 0.0
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::Rng;

    #[test]
    fn agrees_with_the_integer_path() {
        let mut rng = Rng::new(3);
        for trial in 0..20_000 {
            let mut p = [[0.0; 3]; 5];
            for q in p.iter_mut() {
                for x in q.iter_mut() {
                    *x = match trial % 2 {
                        0 => rng.uniform() - 0.5,
                        _ => (rng.below(4) as f64 + 0.5) * 0.1,
                    };
                }
            }
            let r5 = [&p[0], &p[1], &p[2], &p[3], &p[4]];
            assert_eq!(
                Some(insphere_sign(r5)),
                super::super::exact::insphere_sign(r5)
            );
            let r4 = [&p[0], &p[1], &p[2], &p[3]];
            assert_eq!(
                Some(orient3d_sign(r4)),
                super::super::exact::orient3d_sign(r4)
            );
        }
    }

    #[test]
    fn exact_where_floating_point_underflows() {
        // A positively oriented (robust) unit tetrahedron scaled by 1e-300: its volume
        // underflows in floating point, not here.
        let s = 1e-300;
        let (a, b, c, d) = (
            [0.0, 0.0, 0.0],
            [s, 0.0, 0.0],
            [0.0, s, 0.0],
            [0.0, 0.0, -s],
        );
        assert_eq!(orient3d_sign([&a, &b, &c, &d]), 1.0);
        assert_eq!(orient3d_sign([&b, &a, &c, &d]), -1.0);
        assert_eq!(
            insphere_sign([&a, &b, &c, &d, &[0.25 * s, 0.25 * s, -0.25 * s]]),
            1.0
        );
        assert_eq!(insphere_sign([&a, &b, &c, &d, &[s, s, -s]]), 0.0);
        assert_eq!(insphere_sign([&a, &b, &c, &d, &[2.0 * s, s, -s]]), -1.0);
        // Subnormal and huge coordinates together.
        let t = f64::from_bits(1);
        let big = 1e300;
        let (a, b, c) = ([0.0, 0.0, 0.0], [big, 0.0, 0.0], [0.0, big, 0.0]);
        assert_eq!(orient3d_sign([&a, &b, &c, &[0.0, 0.0, -t]]), 1.0);
        assert_eq!(orient3d_sign([&a, &b, &c, &[0.0, 0.0, 0.0]]), 0.0);
        assert!(collinear(&a, &b, &[3.0 * big, 0.0, 0.0]));
        assert!(!collinear(&a, &b, &[3.0 * big, t, 0.0]));
        let far = [big, big, big];
        assert_eq!(insphere_sign([&a, &b, &c, &[0.0, 0.0, -big], &far]), -1.0);
    }
}
