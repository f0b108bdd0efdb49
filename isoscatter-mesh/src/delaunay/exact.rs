//! An exact integer path for `insphere`, used when the floating-point filter fails.
//!
//! Every finite `f64` is an integer times a power of two. When the fifteen coordinates of an
//! `insphere` call span at most 62 bits between the highest bit of the largest and the lowest
//! set bit of the smallest (true for lattices, dyadic cell centres and any data in a box that
//! keeps away from the origin by more than `2^-9` of its size, such as voxel centres
//! `(i + ½)·0.1`), they are all exact integers in units of that lowest bit, below `2^62`. The
//! determinant of the differences is then computed exactly in fixed 384-bit two's-complement
//! integers (2×2 minors in `i128`, 3×3 minors in 193 bits, lifted terms in 322 bits), which is
//! several times faster than Shewchuk's adaptive expansions with their large scratch arrays.
//! Otherwise the caller falls back to the arbitrary-range integers of
//! [`bigint`](super::bigint).

/// A 384-bit two's-complement integer, little-endian limbs.
type W = [u64; 6];

#[inline(always)]
fn neg(x: &mut W) {
    let mut carry = 1u64;
    for l in x.iter_mut() {
        let (v, c) = (!*l).overflowing_add(carry);
        *l = v;
        carry = c as u64;
    }
}

#[inline(always)]
fn add(x: &mut W, y: &W) {
    let mut carry = 0u64;
    for i in 0..6 {
        let (a, c1) = x[i].overflowing_add(y[i]);
        let (b, c2) = a.overflowing_add(carry);
        x[i] = b;
        carry = (c1 | c2) as u64;
    }
}

/// Schoolbook product of magnitudes into a zeroed `out`.
#[inline(always)]
fn mul_mag(a: &[u64], b: &[u64], out: &mut W) {
    for i in 0..a.len() {
        let mut carry = 0u128;
        for j in 0..b.len() {
            let k = i + j;
            let t = a[i] as u128 * b[j] as u128 + out[k] as u128 + carry;
            out[k] = t as u64;
            carry = t >> 64;
        }
        if i + b.len() < 6 {
            out[i + b.len()] = carry as u64;
        }
    }
}

/// `a · m` for `|m| < 2^127`, exact, as a 384-bit integer.
#[inline(always)]
fn mul_i64_i128(a: i64, m: i128) -> W {
    let negative = (a < 0) != (m < 0);
    let am = [a.unsigned_abs()];
    let mm = m.unsigned_abs();
    let bm = [mm as u64, (mm >> 64) as u64];
    let mut out = [0u64; 6];
    mul_mag(&am, &bm, &mut out);
    if negative {
        neg(&mut out);
    }
    out
}

/// `lift · m` for `|m| < 2^193`, exact.
#[inline(always)]
fn mul_u128_w(lift: u128, m: &W) -> W {
    let negative = (m[5] as i64) < 0;
    let mut mag = *m;
    if negative {
        neg(&mut mag);
    }
    let l = [lift as u64, (lift >> 64) as u64];
    let mut out = [0u64; 6];
    mul_mag(&mag[..4], &l, &mut out);
    if negative {
        neg(&mut out);
    }
    out
}

/// `x·p − y·q + z·r` (3×3 minor by its first column), exact.
#[inline(always)]
fn minor3(x: i64, p: i128, y: i64, q: i128, z: i64, r: i128) -> W {
    let mut s = mul_i64_i128(x, p);
    let mut t = mul_i64_i128(y, q);
    neg(&mut t);
    add(&mut s, &t);
    add(&mut s, &mul_i64_i128(z, r));
    s
}

/// `|x| = m · 2^e` with the integer mantissa `m` (53 bits for normal numbers).
#[inline(always)]
pub(crate) fn mantissa(x: f64) -> (u64, i32) {
    let bits = x.to_bits();
    let e = ((bits >> 52) & 0x7ff) as i32;
    let frac = bits & ((1u64 << 52) - 1);
    if e == 0 {
        (frac, -1074)
    } else {
        (frac | 1 << 52, e - 1075)
    }
}

/// The exponents of the lowest set bit and of the highest bit of `x != 0`.
#[inline(always)]
fn bit_range(x: f64) -> (i32, i32) {
    let (m, e0) = mantissa(x);
    let lo = e0 + m.trailing_zeros() as i32;
    let hi = e0 + 63 - m.leading_zeros() as i32;
    (lo, hi)
}

/// The three coordinates of `p` as integers in units of `2^lo`.
#[inline(always)]
fn to_ints(p: &[f64; 3], lo: i32) -> [i64; 3] {
    [to_int(p[0], lo), to_int(p[1], lo), to_int(p[2], lo)]
}

/// `x` as an integer in units of `2^lo` (the caller guarantees exactness and range).
#[inline(always)]
fn to_int(x: f64, lo: i32) -> i64 {
    if x == 0.0 {
        return 0;
    }
    let (m, e0) = mantissa(x);
    let tz = m.trailing_zeros();
    let v = ((m >> tz) << (e0 + tz as i32 - lo)) as i64;
    if x < 0.0 {
        -v
    } else {
        v
    }
}

/// The span of bits `(lowest set, highest)` over the nonzero coordinates, or `None` if all
/// are zero.
#[inline(always)]
fn span(pts: &[&[f64; 3]]) -> Option<(i32, i32)> {
    let (mut lo, mut hi) = (i32::MAX, i32::MIN);
    for p in pts {
        for &x in p.iter() {
            if x != 0.0 {
                let (l, h) = bit_range(x);
                lo = lo.min(l);
                hi = hi.max(h);
            }
        }
    }
    (lo != i32::MAX).then_some((lo, hi))
}

/// The sign of a 384-bit integer as `1.0`, `-1.0` or `0.0`.
#[inline(always)]
fn sign(det: &W) -> f64 {
    if (det[5] as i64) < 0 {
        -1.0
    } else if det.iter().all(|&l| l == 0) {
        0.0
    } else {
        1.0
    }
}

/// The exact sign of `robust::orient3d(a, b, c, d)` (`1.0`, `-1.0` or `0.0`), or `None` when
/// the coordinates span more than 62 bits.
pub(crate) fn orient3d_sign(pts: [&[f64; 3]; 4]) -> Option<f64> {
    let Some((lo, hi)) = span(&pts) else {
        return Some(0.0);
    };
    if hi - lo > 61 {
        return None;
    }
    let d = to_ints(pts[3], lo);
    let row = |p: &[f64; 3]| {
        let q = to_ints(p, lo);
        [q[0] - d[0], q[1] - d[1], q[2] - d[2]]
    };
    let (a, b, c) = (row(pts[0]), row(pts[1]), row(pts[2]));
    let m2 = |p: &[i64; 3], q: &[i64; 3]| p[0] as i128 * q[1] as i128 - q[0] as i128 * p[1] as i128;
    // As robust: adz·(bdx·cdy − cdx·bdy) + bdz·(cdx·ady − adx·cdy) + cdz·(adx·bdy − bdx·ady).
    let det = minor3(a[2], m2(&b, &c), -b[2], m2(&c, &a), c[2], m2(&a, &b));
    Some(sign(&det))
}

/// The exact sign of `robust::insphere(a, b, c, d, e)` (`1.0`, `-1.0` or `0.0`), or `None`
/// when the coordinates span more than 62 bits.
pub(crate) fn insphere_sign(pts: [&[f64; 3]; 5]) -> Option<f64> {
    let Some((lo, hi)) = span(&pts) else {
        return Some(0.0); // all at the origin
    };
    if hi - lo > 61 {
        return None;
    }
    let e = to_ints(pts[4], lo);
    let row = |p: &[f64; 3]| {
        let q = to_ints(p, lo);
        let d = [q[0] - e[0], q[1] - e[1], q[2] - e[2]];
        let lift = (d[0] as i128 * d[0] as i128) as u128
            + (d[1] as i128 * d[1] as i128) as u128
            + (d[2] as i128 * d[2] as i128) as u128;
        (d, lift)
    };
    let (a, al) = row(pts[0]);
    let (b, bl) = row(pts[1]);
    let (c, cl) = row(pts[2]);
    let (d, dl) = row(pts[3]);
    let m2 = |p: &[i64; 3], q: &[i64; 3]| p[0] as i128 * q[1] as i128 - q[0] as i128 * p[1] as i128;
    let ab = m2(&a, &b);
    let bc = m2(&b, &c);
    let cd = m2(&c, &d);
    let da = m2(&d, &a);
    let ac = m2(&a, &c);
    let bd = m2(&b, &d);
    // As robust: abc = aez·bc − bez·ac + cez·ab, and so on.
    let abc = minor3(a[2], bc, b[2], ac, c[2], ab);
    let bcd = minor3(b[2], cd, c[2], bd, d[2], bc);
    let cda = minor3(c[2], da, -d[2], ac, a[2], cd);
    let dab = minor3(d[2], ab, -a[2], bd, b[2], da);
    // det = (dlift·abc − clift·dab) + (blift·cda − alift·bcd)
    let mut det = mul_u128_w(dl, &abc);
    let mut t = mul_u128_w(cl, &dab);
    neg(&mut t);
    add(&mut det, &t);
    add(&mut det, &mul_u128_w(bl, &cda));
    let mut t = mul_u128_w(al, &bcd);
    neg(&mut t);
    add(&mut det, &t);
    Some(sign(&det))
}

#[cfg(test)]
mod tests {
    use super::*;
    use isoscatter_core::datasets::Rng;
    use robust::Coord3D;

    fn robust_sign(p: [&[f64; 3]; 5]) -> f64 {
        let c = |q: &[f64; 3]| Coord3D {
            x: q[0],
            y: q[1],
            z: q[2],
        };
        let s = robust::insphere(c(p[0]), c(p[1]), c(p[2]), c(p[3]), c(p[4]));
        if s > 0.0 {
            1.0
        } else if s < 0.0 {
            -1.0
        } else {
            0.0
        }
    }

    fn agree(p: [[f64; 3]; 5]) -> bool {
        let r = [&p[0], &p[1], &p[2], &p[3], &p[4]];
        match insphere_sign(r) {
            Some(s) => s == robust_sign(r),
            None => true,
        }
    }

    #[test]
    fn agrees_with_robust_on_random_voxel_and_lattice_points() {
        let mut rng = Rng::new(5);
        let mut used = 0;
        for trial in 0..200_000 {
            let mut p = [[0.0; 3]; 5];
            for q in p.iter_mut() {
                for x in q.iter_mut() {
                    *x = match trial % 4 {
                        0 => rng.uniform(),
                        1 => (rng.below(4) as f64 + 0.5) * 0.1,
                        2 => rng.below(3) as f64 - 1.0,
                        _ => (rng.below(5) as f64 + 0.5) * 0.125 - 0.3,
                    };
                }
            }
            let r = [&p[0], &p[1], &p[2], &p[3], &p[4]];
            if insphere_sign(r).is_some() {
                used += 1;
            }
            assert!(agree(p), "trial {trial}: {p:?}");
        }
        assert!(used > 150_000);
    }

    #[test]
    fn orient3d_agrees_with_robust() {
        let mut rng = Rng::new(6);
        let c = |q: &[f64; 3]| Coord3D {
            x: q[0],
            y: q[1],
            z: q[2],
        };
        let mut zeros = 0;
        for trial in 0..200_000 {
            let mut p = [[0.0; 3]; 4];
            for q in p.iter_mut() {
                for x in q.iter_mut() {
                    *x = match trial % 3 {
                        0 => rng.uniform(),
                        1 => (rng.below(4) as f64 + 0.5) * 0.1,
                        _ => rng.below(3) as f64 - 1.0,
                    };
                }
            }
            let s = orient3d_sign([&p[0], &p[1], &p[2], &p[3]]).expect("in range");
            let r = robust::orient3d(c(&p[0]), c(&p[1]), c(&p[2]), c(&p[3]));
            assert_eq!(
                s,
                if r > 0.0 {
                    1.0
                } else if r < 0.0 {
                    -1.0
                } else {
                    0.0
                },
                "{p:?}"
            );
            zeros += (s == 0.0) as usize;
        }
        assert!(zeros > 1000);
    }

    #[test]
    fn exact_on_cospherical_and_extreme_inputs() {
        let s = 2.0f64.powi(40);
        let cube = [
            [0.0, 0.0, 0.0],
            [s, 0.0, 0.0],
            [0.0, s, 0.0],
            [0.0, 0.0, s],
            [s, s, s],
        ];
        let r = [&cube[0], &cube[1], &cube[2], &cube[3], &cube[4]];
        assert_eq!(insphere_sign(r), Some(0.0));
        let mut nudged = cube;
        nudged[4][0] = f64::from_bits(s.to_bits() - 1);
        assert!(agree(nudged));
        let r = [&nudged[0], &nudged[1], &nudged[2], &nudged[3], &nudged[4]];
        assert!(insphere_sign(r).is_some());
        // Too wide a range of exponents: no integer path.
        let mut wide = cube;
        wide[4][1] = 1e-30;
        let r = [&wide[0], &wide[1], &wide[2], &wide[3], &wide[4]];
        assert_eq!(insphere_sign(r), None);
        // Values near the top of the range.
        let big = 2.0f64.powi(61) - 2.0f64.powi(9);
        let corners = [
            [-big, -big, -big],
            [big, -big, -big],
            [-big, big, -big],
            [-big, -big, big],
            [big, big, big],
        ];
        assert!(agree(corners));
    }
}
