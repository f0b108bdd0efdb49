//! Morton (Z-order) codes of 21 bits per axis, the octree's sort key.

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
}
