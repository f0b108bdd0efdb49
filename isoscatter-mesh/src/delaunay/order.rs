//! Insertion order: input order for small sets, a biased randomized insertion order (BRIO,
//! Amenta, Choi and Rote 2003) with Morton order inside each round for large ones.
//!
//! The "random" part is a fixed hash of the input index, so the order (and the result) depends
//! only on the input.

use isoscatter_core::internals::morton;
use isoscatter_core::Point3;

/// Bits per axis of the Morton key (3 × 20 = 60 bits, the top 4 bits hold the BRIO round).
const BITS: u32 = 20;

/// A fixed mixing function (splitmix64's finalizer) of the index.
#[inline]
fn mix(i: u64) -> u64 {
    let mut z = i.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Fills `order` with the BRIO order of `points`, using `keys` as scratch (no allocation once
/// both have the capacity). Round `r` (inserted first for the largest `r`) holds each point with
/// probability about `2^-(r+1)`, capped at 15 rounds; within a round the points follow the
/// Morton curve of their bounding box.
pub(crate) fn brio(points: &[Point3], order: &mut Vec<u32>, keys: &mut Vec<(u64, u32)>) {
    order.clear();
    keys.clear();
    let Some(b) = isoscatter_core::Aabb::from_points(points) else {
        return;
    };
    let ext = b.extent();
    let side = ext.x.max(ext.y).max(ext.z);
    let scale = if side > 0.0 { 1.0 / side } else { 0.0 };
    // Rounds: a large last round (half the points), then halves, as in BRIO.
    let max_round = (usize::BITS - points.len().leading_zeros()).min(15) as u64;
    for (i, p) in points.iter().enumerate() {
        let c = |a: usize| morton::lattice((p[a] - b.min[a]) * scale, BITS);
        let code = morton::encode([c(0), c(1), c(2)]);
        let round = (mix(i as u64).trailing_zeros() as u64).min(max_round);
        keys.push(((round << 60) | code, i as u32));
    }
    // Larger round first; ties broken by index, so the order is total and deterministic.
    keys.sort_unstable_by(|a, b| {
        (b.0 >> 60)
            .cmp(&(a.0 >> 60))
            .then(a.0.cmp(&b.0))
            .then(a.1.cmp(&b.1))
    });
    order.extend(keys.iter().map(|k| k.1));
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn brio_is_a_permutation_and_deterministic() {
        let pts = isoscatter_core::datasets::uniform_cube(5000, 3);
        let (mut o1, mut o2, mut k) = (Vec::new(), Vec::new(), Vec::new());
        brio(&pts, &mut o1, &mut k);
        brio(&pts, &mut o2, &mut k);
        assert_eq!(o1, o2);
        let mut s = o1.clone();
        s.sort_unstable();
        assert!(s.iter().enumerate().all(|(i, &v)| v as usize == i));
        // Rounds are inserted from the largest down.
        let cap = usize::BITS - pts.len().leading_zeros();
        let rounds: Vec<u32> = o1
            .iter()
            .map(|&i| mix(i as u64).trailing_zeros().min(cap))
            .collect();
        assert!(rounds.windows(2).all(|w| w[0] >= w[1]));
    }
}
