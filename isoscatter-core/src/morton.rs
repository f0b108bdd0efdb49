//! Morton (Z-order) codes, the trees' sort key: 21 bits per axis in space, 31 in the plane.

/// Bits per axis in a Morton code; also the octree's deepest level.
pub const MORTON_BITS: u32 = 21;

/// The lattice coordinate of `u` (unit-cube units) at `level`: `floor(u * 2^level)`,
/// clamped to `[0, 2^level - 1]` (the root cell is closed on every side).
#[inline]
pub fn lattice(u: f64, level: u32) -> u32 {
    let n = (1u64 << level) as f64;
    let k = (u * n).floor();
    if k <= 0.0 {
        0
    } else if k >= n - 1.0 {
        (n - 1.0) as u32
    } else {
        k as u32
    }
}

#[inline]
fn spread(v: u32) -> u64 {
    let mut x = v as u64 & 0x1f_ffff;
    x = (x | x << 32) & 0x1f00000000ffff;
    x = (x | x << 16) & 0x1f0000ff0000ff;
    x = (x | x << 8) & 0x100f00f00f00f00f;
    x = (x | x << 4) & 0x10c30c30c30c30c3;
    x = (x | x << 2) & 0x1249249249249249;
    x
}

/// The Morton code of lattice coordinates `(x, y, z)` at level [`MORTON_BITS`]
/// (x in bit 0 of each triple, then y, then z).
#[inline]
pub fn encode(c: [u32; 3]) -> u64 {
    spread(c[0]) | spread(c[1]) << 1 | spread(c[2]) << 2
}

/// The child slot (0..8) that a code takes below a node at `level`.
#[inline]
pub fn child_slot(code: u64, level: u32) -> usize {
    ((code >> (3 * (MORTON_BITS - level - 1))) & 7) as usize
}

/// Bits per axis in a 2D Morton code; also the quadtree's deepest level (cells of
/// `2^-31` ≈ 4.7e-10 unit-square units).
pub const MORTON_BITS_2D: u32 = 31;

#[inline]
fn spread2(v: u32) -> u64 {
    let mut x = v as u64 & 0x7fff_ffff;
    x = (x | x << 16) & 0x0000_ffff_0000_ffff;
    x = (x | x << 8) & 0x00ff_00ff_00ff_00ff;
    x = (x | x << 4) & 0x0f0f_0f0f_0f0f_0f0f;
    x = (x | x << 2) & 0x3333_3333_3333_3333;
    x = (x | x << 1) & 0x5555_5555_5555_5555;
    x
}

/// The Morton code of lattice coordinates `(x, y)` at level [`MORTON_BITS_2D`]
/// (x in bit 0 of each pair, then y).
#[inline]
pub fn encode2(c: [u32; 2]) -> u64 {
    spread2(c[0]) | spread2(c[1]) << 1
}

/// The child slot (0..4) that a code takes below a node at `level`.
#[inline]
pub fn child_slot2(code: u64, level: u32) -> usize {
    ((code >> (2 * (MORTON_BITS_2D - level - 1))) & 3) as usize
}

/// Bits per axis of a Morton code in `d` dimensions (21 in space, 31 in the plane): the
/// tree's deepest level.
pub const fn bits(d: usize) -> u32 {
    if d == 2 {
        MORTON_BITS_2D
    } else {
        MORTON_BITS
    }
}

/// The Morton code of lattice coordinates at level [`bits`]`(D)`, in space or in the plane.
#[inline]
pub fn encode_of<const D: usize>(c: [u32; D]) -> u64 {
    let mut full = [0u32; 3];
    full[..D].copy_from_slice(&c);
    if D == 2 {
        encode2([full[0], full[1]])
    } else {
        encode(full)
    }
}

/// The Morton code of the unit-cube (unit-square) point `p`, clamped into the cell lattice.
#[inline]
pub fn code_of<const D: usize>(p: &crate::geometry::Point<D>) -> u64 {
    encode_of::<D>(std::array::from_fn(|a| lattice(p[a], bits(D))))
}

/// The child slot (0..2^D) that a code takes below a node at `level`.
#[inline]
pub fn child_slot_of<const D: usize>(code: u64, level: u32) -> usize {
    ((code >> (D as u32 * (bits(D) - level - 1))) & ((1 << D) - 1)) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_interleaves() {
        assert_eq!(encode([1, 0, 0]), 1);
        assert_eq!(encode([0, 1, 0]), 2);
        assert_eq!(encode([0, 0, 1]), 4);
        assert_eq!(encode([3, 0, 0]), 0b1001);
        let m = (1 << MORTON_BITS) - 1;
        assert_eq!(encode([m, m, m]), (1u64 << 63) - 1);
    }

    #[test]
    fn lattice_clamps() {
        assert_eq!(lattice(1.0, 3), 7);
        assert_eq!(lattice(-0.5, 3), 0);
        assert_eq!(lattice(0.125, 3), 1);
        assert_eq!(lattice(0.1249, 3), 0);
    }

    #[test]
    fn encode2_interleaves() {
        assert_eq!(encode2([1, 0]), 1);
        assert_eq!(encode2([0, 1]), 2);
        assert_eq!(encode2([3, 0]), 0b101);
        assert_eq!(encode2([2, 3]), 0b1110);
        let m = (1 << MORTON_BITS_2D) - 1;
        assert_eq!(encode2([m, m]), (1u64 << 62) - 1);
        assert_eq!(child_slot2(encode2([m, 0]), 0), 1);
        assert_eq!(child_slot2(encode2([0, m]), 0), 2);
        assert_eq!(
            code_of(&crate::geometry::Point::<2>::new(1.0, 1.0)),
            (1u64 << 62) - 1
        );
    }

    #[test]
    fn generic_forms_are_the_dimension_s_own() {
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..1000 {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            let c3 = [0, 1, 2].map(|k| (x >> (k * 21)) as u32 & ((1 << MORTON_BITS) - 1));
            let c2 = [0, 1].map(|k| (x >> (k * 31)) as u32 & ((1 << MORTON_BITS_2D) - 1));
            assert_eq!(encode_of(c3), encode(c3));
            assert_eq!(encode_of(c2), encode2(c2));
            for level in [0, 5, 20] {
                assert_eq!(
                    child_slot_of::<3>(encode(c3), level),
                    child_slot(encode(c3), level)
                );
            }
            for level in [0, 7, 30] {
                assert_eq!(
                    child_slot_of::<2>(encode2(c2), level),
                    child_slot2(encode2(c2), level)
                );
            }
        }
    }
}
