//! Morton (Z-order) codes in the plane: 31 bits per axis, the quadtree's sort key.
//!
//! The lattice rule is the 3D one ([`crate::morton::lattice`]); only the interleaving differs.

pub use crate::morton::lattice;

/// Bits per axis in a 2D Morton code; also the quadtree's deepest level (cells of
/// `2^-31` ≈ 4.7e-10 unit-square units).
pub const MORTON_BITS_2D: u32 = 31;

#[inline]
fn spread(v: u32) -> u64 {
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
    spread(c[0]) | spread(c[1]) << 1
}

/// The Morton code of the unit-square point `(x, y)` (clamped into the unit square).
#[inline]
pub fn code_of(x: f64, y: f64) -> u64 {
    encode2([lattice(x, MORTON_BITS_2D), lattice(y, MORTON_BITS_2D)])
}

/// The child slot (0..4) that a code takes below a node at `level`.
#[inline]
pub fn child_slot2(code: u64, level: u32) -> usize {
    ((code >> (2 * (MORTON_BITS_2D - level - 1))) & 3) as usize
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn encode_interleaves() {
        assert_eq!(encode2([1, 0]), 1);
        assert_eq!(encode2([0, 1]), 2);
        assert_eq!(encode2([3, 0]), 0b101);
        assert_eq!(encode2([2, 3]), 0b1110);
        let m = (1 << MORTON_BITS_2D) - 1;
        assert_eq!(encode2([m, m]), (1u64 << 62) - 1);
        assert_eq!(child_slot2(encode2([m, 0]), 0), 1);
        assert_eq!(child_slot2(encode2([0, m]), 0), 2);
        assert_eq!(code_of(1.0, 1.0), (1u64 << 62) - 1);
    }
}
